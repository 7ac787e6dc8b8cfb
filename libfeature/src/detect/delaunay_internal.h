#pragma once
/// @file delaunay_internal.h
/// Shared internals of delaunay_graph (delaunay.h, ALGORITHM.md Sec. 1): the
/// Qhull run (delaunay_qhull.cpp), the Gabriel triangles of the distinct
/// points (delaunay_gabriel.cpp), the umbrella and long-triangle filters
/// (delaunay_filters.cpp) and the graph of the kept triangles
/// (delaunay_graph.cpp). All work in local ids: the distinct points,
/// centered and scaled to unit extent.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "featline/types.h"

namespace featline::detect {

using Vec3 = Eigen::Vector3d;
using Tri = std::array<std::int32_t, 3>;

// A triangle is degenerate when the sine of its angle at the first vertex is
// below this; its smallest sphere is then undefined.
constexpr double kDegenerateSine = 1e-12;
// "Strictly inside" a sphere: closer to its center than (1 - kInsideTol) r^2,
// so that cospherical points (grids) count as on the sphere despite roundoff.
constexpr double kInsideTol = 1e-10;
// Distinct points thinner than this fraction of their extent are coplanar
// (collinear for the second axis).
constexpr double kFlatTol = 1e-10;

// The smallest sphere through a, b, c: centered at the triangle's
// circumcenter. False for a degenerate triangle.
inline bool smallest_sphere(const Vec3& a, const Vec3& b, const Vec3& c, Vec3* center, double* r2) {
  const Vec3 u = b - a;
  const Vec3 v = c - a;
  const Vec3 w = u.cross(v);
  const double uu = u.squaredNorm();
  const double vv = v.squaredNorm();
  const double ww = w.squaredNorm();
  if (!(ww > kDegenerateSine * kDegenerateSine * uu * vv)) return false;
  const Vec3 o = (uu * v.cross(w) + vv * w.cross(u)) / (2.0 * ww);
  *center = a + o;
  *r2 = o.squaredNorm();
  return true;
}

// The vertices of t ordered by position (lexicographically), so that
// quantities computed from them round the same way whatever the point ids.
inline std::array<Vec3, 3> by_position(const Points& q, const std::array<std::int32_t, 3>& t) {
  std::array<Vec3, 3> v = {q.row(t[0]).transpose(), q.row(t[1]).transpose(), q.row(t[2]).transpose()};
  auto less = [](const Vec3& x, const Vec3& y) {
    return x[0] < y[0] || (x[0] == y[0] && (x[1] < y[1] || (x[1] == y[1] && x[2] < y[2])));
  };
  if (less(v[1], v[0])) std::swap(v[0], v[1]);
  if (less(v[2], v[1])) std::swap(v[1], v[2]);
  if (less(v[1], v[0])) std::swap(v[0], v[1]);
  return v;
}

inline bool strictly_inside(const Vec3& center, double r2, const Vec3& d) {
  return (d - center).squaredNorm() < r2 * (1.0 - kInsideTol);
}

inline Tri sorted_tri(std::int32_t a, std::int32_t b, std::int32_t c) {
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  return {a, b, c};
}

template <class Pred>
std::vector<Tri> keep_if(const std::vector<Tri>& tris, Pred keep) {
  std::vector<Tri> out;
  out.reserve(tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t)
    if (keep(t)) out.push_back(tris[t]);
  return out;
}

// ---------------------------------------------------------------------------
// The Qhull run (delaunay_qhull.cpp)

// Delaunay simplices of one Qhull run, in local point ids.
struct Simplices {
  int dim = 3;
  std::vector<std::int32_t> v;   // (dim + 1) vertex ids per simplex
  std::vector<std::int32_t> nb;  // per vertex slot: the simplex opposite it, -1 on the hull
  std::vector<std::pair<std::int32_t, std::int32_t>> left_out;  // (point, nearby vertex or -1)
  std::size_t size() const { return v.size() / static_cast<std::size_t>(dim + 1); }
};

// Delaunay triangulation of the points `ids` of q (dim 2: their coordinates
// in the plane of axes u, v; dim 3: as they are), by Qhull. Returns Qhull's
// exit code; on an error `message` gets Qhull's line.
int qhull_delaunay(const Points& q, const std::vector<std::int32_t>& ids, int dim, const Vec3& u, const Vec3& v,
                   double extent, int threads, Simplices* out, std::string* message);

// Throws DelaunayError with Qhull's exit code and error line.
[[noreturn]] void throw_qhull(int code, const std::string& message);

// ---------------------------------------------------------------------------
// Gabriel triangles (delaunay_gabriel.cpp)

// The distinct points in local ids, centered at their bounding box and
// scaled to unit extent, with their principal axes.
struct Frame {
  Points q;
  Vec3 lo, hi;  // bounding box of the distinct input points (not scaled)
  double extent = 1.0;
  Eigen::Matrix3d axes;              // columns, ascending eigenvalues
  double thickness[2] = {0.0, 0.0};  // along the normal and the middle axis
};

// Per point: the direction to its pole (the farthest Voronoi vertex, Amenta
// and Bern), or for a point on the convex hull the sum of the outward normals
// of its hull triangles (its Voronoi cell is unbounded that way).
struct Poles {
  std::vector<Vec3> dir;
  std::vector<std::uint8_t> on_hull;
};

// The Gabriel triangles of a frame and what the umbrella filter needs.
struct Gabriel {
  std::vector<Tri> tris;  // sorted, unique, local ids
  // host[l] is l, or for a point Qhull left out, the vertex it is attached
  // to (-1: none).
  std::vector<std::int32_t> host;
  Poles poles;
  bool planar = false;        // 2D Delaunay in the plane of the points
  std::size_t simplices = 0;  // DelaunayResult::tetrahedra
};

// Delaunay by Qhull in `pieces` slabs (0: automatic) and the Gabriel test
// (Sec. 1.2); coplanar points in 2D, collinear ones give no triangle.
Gabriel gabriel_triangles(const Frame& f, int pieces, int threads);

// ---------------------------------------------------------------------------
// Filters (delaunay_filters.cpp)

// The simplified umbrella filter (Sec. 1.3): keep[t] = 1 for every triangle
// in the umbrellas of at least two of its vertices (a point without a closed
// fan votes for all its triangles); a point left without any kept triangle
// then keeps its own umbrella. Returns the number of points with triangles
// but no closed fan.
std::size_t umbrella_filter(const Points& q, const std::vector<Tri>& tris, const Poles& poles, int threads,
                            std::vector<std::uint8_t>* keep);

// The long-triangle filter (Sec. 1.4): the triangles none of whose edges is
// longer than `factor` times the mean incident edge length at both its ends.
std::vector<Tri> long_triangle_filter(const Points& q, const std::vector<Tri>& tris, double factor, int threads);

// Symmetric CSR graph of the edges of `tris` on m vertices
// (delaunay_graph.cpp).
NeighborGraph triangle_graph(std::size_t m, const std::vector<Tri>& tris, int threads);

}  // namespace featline::detect
