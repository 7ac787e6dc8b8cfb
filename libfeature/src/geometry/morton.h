#pragma once
// Space-filling-curve order of a point set, for cache locality of the
// neighbor queries and of every per-point loop after them.

#include <cstdint>
#include <vector>

#include "featline/types.h"

namespace featline::detail {

/// Permutation of 0..N-1 sorting the points along a 3D Morton curve over
/// their bounding box (21 bits per axis; ties by input index). `codes`, if
/// given, gets the code of each point in that order (equal points have
/// equal codes).
std::vector<std::int32_t> morton_order(const Points& points, int threads = 0,
                                       std::vector<std::uint64_t>* codes = nullptr);

}  // namespace featline::detail
