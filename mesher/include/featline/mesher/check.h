#pragma once
/// @file check.h
/// Validity of a triangle mesh: the checks the mesher runs on its output
/// before it writes anything, and the tests use on every mesh they make.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "featline/types.h"

namespace featline::mesher {

/// Triangles as vertex ids into an N x 3 position array.
using Triangles = std::vector<std::array<std::int32_t, 3>>;

/// Options of check_mesh.
struct CheckOptions {
  /// A triangle is degenerate when its smallest angle is below this
  /// (degrees) or its area is below 1e-12 of the squared bounding-box
  /// diagonal.
  double min_angle_deg = 1.0;
  /// Two triangles sharing an edge are folded when their normals make an
  /// angle above this (degrees): a flipped triangle.
  double fold_angle_deg = 170.0;
  /// Test every pair of triangles that share no vertex for intersection
  /// (uniform grid over the triangles' boxes); false skips the test.
  /// Contact within 1e-9 of the pair's longest edge (touching at a point or
  /// along an edge) counts as intersecting. Zero-area triangles are skipped.
  bool self_intersections = true;
  /// Fill MeshCheck::problem_triangles.
  bool list_problems = false;
};

/// What check_mesh found. A mesh is valid when `problems` is empty.
struct MeshCheck {
  std::size_t vertices = 0;           ///< vertices used by at least one triangle
  std::size_t unused_vertices = 0;    ///< positions no triangle uses
  std::size_t triangles = 0;
  std::size_t edges = 0;              ///< distinct undirected edges
  std::size_t border_edges = 0;       ///< edges of exactly one triangle
  std::size_t border_loops = 0;       ///< closed chains of border edges
  std::size_t components = 0;         ///< edge-connected components of triangles
  long euler = 0;                     ///< V - E + F over the used vertices
  std::size_t non_manifold_edges = 0; ///< edges of three or more triangles
  std::size_t non_manifold_vertices = 0;  ///< vertices whose triangles form more than one fan
  std::size_t inconsistent_edges = 0; ///< interior edges both of whose triangles run it the same way
  std::size_t degenerate = 0;         ///< triangles with repeated ids, tiny area or tiny angle
  std::size_t folded = 0;             ///< interior edges whose two triangles fold onto each other
  std::size_t intersecting = 0;       ///< pairs of vertex-disjoint triangles that intersect
  std::size_t min_angle_below_20 = 0; ///< triangles with a smallest angle under 20 degrees
  double min_angle_deg = 0.0;         ///< smallest angle of any non-degenerate triangle
  bool closed() const { return border_edges == 0; }
  bool manifold() const { return non_manifold_edges == 0 && non_manifold_vertices == 0; }
  /// One line per kind of problem found ("3 non-manifold edges (first: 17-42)"),
  /// empty for a valid mesh. Unused vertices and border edges are no problem.
  std::vector<std::string> problems;
  /// With CheckOptions::list_problems: every triangle a problem involves
  /// (degenerate; on a non-manifold, inconsistent or folded edge; at a
  /// non-manifold vertex; in an intersecting pair), ascending.
  std::vector<std::int32_t> problem_triangles;
};

/// Checks the triangles `tris` over `positions`. Triangles with a repeated id
/// count as triangles and as degenerate but add no edges.
/// @throws std::invalid_argument for ids out of range or non-finite positions
/// (also of unused vertices).
MeshCheck check_mesh(const Points& positions, const Triangles& tris, const CheckOptions& opt = {});

}  // namespace featline::mesher
