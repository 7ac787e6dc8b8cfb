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

// The edge-connected pieces of `T`: for each triangle, the lowest id of
// its piece.
std::vector<std::size_t> triangle_pieces(const Triangles& T);

// The area of the edge-connected piece of `T` each vertex of `V` lies on
// (0 for a vertex of no triangle), and with `piece` the piece's id (-1 for
// none).
std::vector<double> piece_areas(const std::vector<Vec3>& V, const Triangles& T,
                                std::vector<std::int64_t>* piece = nullptr);

// Is the closed loop `pts` (in order, the unmeshed side on its left about
// the normal `n` of the triangles along it) the outline of its piece of
// area `piece_area` rather than a hole in it? A hole's loop turns
// counterclockwise about the surface; an outline turns clearly the other
// way (its vector area within 60 degrees of -n). It is the outline when
// it is the piece's whole border (`whole_border`: a seed triangle whose
// front could not grow, a small patch) and encloses a good part of the
// piece, or when it encloses more than the piece (the rim of a ring).
// Closing an outline would lay a second sheet over the piece. A hole
// around a tube (a missing cap) lies across the normals beside it, and a
// hole in a large piece encloses little of it, whichever way they turn.
bool is_outline(const std::vector<Vec3>& pts, const Vec3& n, double piece_area, bool whole_border);

// Holes left: connected sets of edges of one triangle, borders aside.
std::size_t count_holes(const Triangles& T, const std::unordered_set<std::uint64_t>& borders);

}  // namespace featline::mesher::detail
