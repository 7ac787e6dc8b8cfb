#pragma once
/// @file delaunay.h
/// The Delaunay-filtered neighbor graph (paper Sec. 2.1, ALGORITHM.md Sec. 1
/// "Delaunay filtering"): Delaunay tetrahedralization by Qhull, Gabriel
/// triangles, the simplified umbrella filter and the long-triangle filter.

#include <array>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "featline/types.h"

namespace featline {

/// Options of delaunay_graph.
struct DelaunayOptions {
  /// Long-triangle filter (paper Sec. 2.1, ALGORITHM.md Sec. 1.4): a
  /// triangle is dropped when one of its edges is longer than this times the
  /// average incident edge length at both of the edge's end points.
  /// Unitless, > 1; paper: 3.
  double long_edge_factor = 3.0;
  /// The simplified umbrella filter (paper Sec. 2.1, Sec. 1.3); false keeps
  /// every Gabriel triangle.
  bool umbrella = true;
  /// The long-triangle filter (Sec. 1.4); false skips it.
  bool long_triangle_filter = true;
  /// Threads of the parallel parts; 0: OpenMP's default. The result does not
  /// depend on it.
  int threads = 0;
  /// Pieces of the Delaunay step, one Qhull run each, run in parallel
  /// (0: 1 below 32768 distinct points, else 2). The Gabriel triangles do
  /// not depend on it except for triangles whose smallest sphere is larger
  /// than the overlap of two pieces; the filters may then differ in rare
  /// fans (measured: 0.07% of the triangles at 200k points). Never depends
  /// on `threads`.
  int pieces = 0;
  /// Throws std::invalid_argument unless long_edge_factor is finite and > 1,
  /// threads >= 0 and pieces lies in [0, 64].
  void validate() const;
};

/// The kept triangles, their edge graph and the counts of every stage.
struct DelaunayResult {
  /// Kept triangles as point ids, ascending within a triangle, the list
  /// sorted; not consistently oriented. Exact duplicate points appear
  /// through their representative only (the smallest id of each set of
  /// equal points).
  std::vector<std::array<std::int32_t, 3>> triangles;
  /// The edges of `triangles` as a symmetric CSR graph on all N input points.
  /// Every copy of a duplicated point has the row of its representative,
  /// expanded to every copy of each neighbor; copies of one point are not
  /// joined to each other (a zero-length edge has no direction).
  NeighborGraph graph;
  /// Delaunay simplices from Qhull: tetrahedra, or triangles when `planar`.
  /// With several pieces, each simplex is counted by the piece that owns its
  /// centroid.
  std::size_t tetrahedra = 0;
  /// Triangles left after the Gabriel test (Sec. 1.2).
  std::size_t gabriel_triangles = 0;
  /// Triangles left after the umbrella filter (= gabriel_triangles when it
  /// is off).
  std::size_t umbrella_triangles = 0;
  /// Distinct points with Gabriel triangles whose umbrella search found no
  /// closed fan; such a point takes (votes for) all its Gabriel triangles.
  /// 0 when the filter is off.
  std::size_t points_without_fan = 0;
  /// Input points equal to an earlier point (N - #distinct points).
  std::size_t duplicates = 0;
  /// Distinct points Qhull left out of the triangulation for precision
  /// reasons (none are expected: Qhull runs with joggle); each shares the
  /// row of the nearest vertex of its facet, like a duplicate.
  std::size_t points_left_out = 0;
  /// True when the distinct points were coplanar (thickness <= 1e-10 of
  /// their extent, or a flat initial simplex for Qhull): they were then
  /// triangulated in 2D in their best-fit plane, where every Delaunay
  /// triangle is Gabriel.
  bool planar = false;
};

/// The Delaunay-filtered neighbor graph of a point cloud (paper Sec. 2.1;
/// ALGORITHM.md Sec. 1.1-1.4).
///
/// 1. Delaunay (Sec. 1.1). Exact duplicates are merged. The distinct points,
///    centered and scaled to unit extent (so any scale works), go to Qhull
///    in Morton order with the options `d Qbb Qc QJ<1e-7>`: `d` Delaunay,
///    `Qbb` scales the paraboloid coordinate, `QJ` joggles the input by 1e-7
///    of the extent, which makes every facet simplicial and every point a
///    vertex for cospherical input (a sampled sphere, a regular grid) and
///    coplanar subsets (planar faces), with no facet merging (the merging
///    alternative `Qt` is far slower on large coplanar subsets); the amount
///    is above what Qhull's automatic joggle escalates to on surface samples,
///    so Qhull does not restart. `Qc` keeps points Qhull would leave out.
///    Four points are their own tetrahedron (Qhull needs five). Coplanar
///    input is triangulated in 2D; collinear input (or fewer than 3
///    distinct points) gives no triangles and a graph without edges.
///    From 32768 distinct points on the cloud is cut into two slabs along
///    the longest axis at the median, each extended into the other by 5%
///    of its points (at least 4096), and the slabs run Qhull in parallel;
///    a slab keeps the triangles whose smallest sphere is centered in its
///    half; one whose sphere leaves the slab is confirmed against every
///    point with a kd-tree.
/// 2. Gabriel test (Sec. 1.2) of every Delaunay triangle on its incident
///    tetrahedra: kept when the fourth vertex of each lies outside the
///    triangle's smallest sphere. This is equivalent to the circumcenter
///    test of ALGORITHM.md and does not need the far circumcenters of flat
///    (sliver) tetrahedra. Degenerate (collinear) triangles fail.
/// 3. Umbrella filter (Sec. 1.3). Every point gets a normal from its pole
///    (Amenta and Bern: the direction to the farthest circumcenter of its
///    tetrahedra; on the convex hull, the sum of the outward normals of its
///    hull triangles; a flat tetrahedron's circumcenter is at infinity along
///    its plane normal). Score of a triangle (surface-likeness, smaller is
///    better, the same from each vertex): sin^2 of its angle to the mean
///    normal of its vertices plus 0.3 times its squared circumradius over
///    the mean of its vertices' median squared circumradius. Per point, its
///    Gabriel triangles are taken by ascending score; each adds the link
///    edge of its two other vertices to a disjoint-set over the point's
///    neighbors; a link edge joining two connected neighbors closes a cycle,
///    whose triangles (the forest path plus this one) form the umbrella if
///    they wind once around the point in its tangent plane (else the
///    closing triangle is skipped: a fan folded onto itself). A triangle is
///    kept when it is in the umbrellas of at least two of its vertices (a
///    point without a closed fan votes for all its triangles); a point left
///    with no kept triangle keeps its own umbrella. Two of three, not one,
///    because neighbors' umbrellas disagree on noisy data: measured on a
///    sphere with noise 0.1 spacing, 4641 of 5000 vertices
///    end with one closed fan (about 3650 with one vote).
/// 4. Long-triangle filter (Sec. 1.4): the average incident edge length of
///    a point is the mean of its 6 shortest incident edges (of the remaining
///    triangles), so that the long edges the filter looks for (a fan of
///    chords across a hole) do not inflate it; each triangle with an edge
///    longer than `long_edge_factor` times that average at both of the
///    edge's end points is dropped.
///
/// Known limit: where a surface ends (the border of a sheet) the umbrella
/// of a border point can close only through a nearby parallel sheet, and
/// edges of 2-2.5 spacings survive the long-triangle filter; away from the
/// border, sheets 2 spacings apart stay separate.
/// @param[in] points N x 3 finite positions, 4 <= N < 2^31.
/// @param[in] opt    filter switches, long-edge factor, threads, pieces.
/// @return triangles, graph on N vertices and per-stage counts; the result
///         does not depend on `threads`. Prints nothing.
/// @throws std::invalid_argument for N < 4, non-finite points or bad options.
/// @throws DelaunayError when Qhull fails.
DelaunayResult delaunay_graph(const Points& points, const DelaunayOptions& opt = {});

/// The Gabriel test of one triangle by brute force, as a reference for
/// tests: true when no point of `points` other than a, b, c lies strictly
/// inside the smallest sphere through a, b, c (centered at the triangle's
/// circumcenter). "Strictly" allows a relative 1e-10 of the squared radius
/// for roundoff, as delaunay_graph does; a degenerate (collinear) triangle
/// is never Gabriel.
/// @param[in] points  N x 3 positions.
/// @param[in] a, b, c distinct point ids in [0, N).
/// @throws std::invalid_argument for ids out of range or not distinct.
bool is_gabriel_brute_force(const Points& points, std::int32_t a, std::int32_t b, std::int32_t c);

}  // namespace featline
