#pragma once
// Repair of the finished triangle list: edge flips, local re-meshing of
// what check_mesh finds, and small pieces dropped.

#include <cstddef>
#include <cstdint>
#include <unordered_set>
#include <vector>

#include "common.h"
#include "featline/mesher/check.h"
#include "geometry/kdtree.h"

namespace featline::mesher::detail {

// Edge flips that raise the smallest angle of the two triangles of an
// interior edge (no feature edge, the two nearly coplanar, consistently
// oriented); sweeps until none is left or `sweeps` ran. Returns the flips.
std::size_t flip_edges(const std::vector<Vec3>& V, Triangles& T, const std::unordered_set<std::uint64_t>& fixed,
                       int sweeps);

// What check_mesh finds, repaired locally: the triangles of each problem
// and their neighbors up to `depth` edges away (never across a feature
// edge) are removed and the holes closed by ears. A round is kept only
// when it leaves fewer problem triangles and no more holes; after a failed
// round the region widens, and as a last resort it may cross feature
// edges. What is still broken then is cut out and its holes left open
// where closing them adds a problem. Returns the rounds kept.
std::size_t repair_problems(const std::vector<Vec3>& V, Triangles& T, const std::unordered_set<std::uint64_t>& features,
                            const std::unordered_set<std::uint64_t>& borders, int max_hole);

// Drops the edge-connected pieces with fewer than `share` of the largest
// piece's triangles that cover fewer than `min_points` points of the
// cloud (`points`, `cloud` its tree) on their own (within `near` of the
// piece and farther from the big pieces): shells the fronts closed off
// over the surface another front meshed, flaps off it. A small piece over
// points of its own (a part of the cloud apart from the rest) stays.
// Returns the pieces dropped.
std::size_t drop_small_pieces(const std::vector<Vec3>& V, Triangles& T, double share, const Points& points,
                              const KdTree3& cloud, double near, std::size_t min_points);

}  // namespace featline::mesher::detail
