#pragma once
/// @file neighborhoods.h
/// r-ring neighborhoods in the neighbor graph (paper Sec. 3.1).

#include <cstdint>
#include <vector>

#include "featline/types.h"

namespace featline {

/// Collects the points within graph distance `rings` of a center, reusing
/// its buffers between calls (one instance per thread). Visit stamps avoid a
/// reset per query.
class RingCollector {
 public:
  explicit RingCollector(std::size_t num_vertices);

  /// Fills `out` with `center` first, then every vertex at graph distance
  /// 1..rings in breadth-first order (ascending id within a ring for
  /// rings = 1).
  void collect(const NeighborGraph& graph, std::int32_t center, int rings, std::vector<std::int32_t>& out);

 private:
  std::vector<std::uint32_t> stamp_;
  std::vector<std::int32_t> buf_;  // the rings as they are gathered
  std::uint32_t current_ = 0;
};

}  // namespace featline
