#pragma once
// Thread-count resolution for the OpenMP loops.

#include <omp.h>

namespace featline::detail {

/// `requested` if positive, else OpenMP's default.
inline int resolve_threads(int requested) { return requested > 0 ? requested : omp_get_max_threads(); }

}  // namespace featline::detail
