#pragma once
// Hole filling of the mesher: the loops of the front left open, and the
// small holes of the finished triangle list.

#include <cstddef>
#include <cstdint>
#include <unordered_set>
#include <vector>

#include "common.h"
#include "featline/mesher/check.h"

namespace featline::mesher::detail {

// Holes of the oriented mesh with at most `max_edges` edges, none of them
// in `borders`, closed by ears, sharpest first (in the plane of the
// hole's triangles), never adding an edge the mesh has. Returns the holes
// closed.
std::size_t close_small_holes(const std::vector<Vec3>& V, Triangles& T,
                              const std::unordered_set<std::uint64_t>& borders, int max_edges,
                              const std::unordered_set<std::uint64_t>* features);

// Holes left: connected sets of edges of one triangle, borders aside.
std::size_t count_holes(const Triangles& T, const std::unordered_set<std::uint64_t>& borders);

}  // namespace featline::mesher::detail
