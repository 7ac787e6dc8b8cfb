/// @file test_mesh_metrics.cpp
/// The mesh quality metrics of tests/support/mesh_metrics.h on known answers.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "featline/io.h"
#include "featline/mesher/check.h"
#include "mesh_metrics.h"
#include "shapes.h"

#ifndef FEATLINE_DATA
#define FEATLINE_DATA "data"
#endif

namespace featline::testing {
namespace {

using Vec3 = Eigen::Vector3d;
using mesher::Triangles;

constexpr double kPi = 3.14159265358979323846;

Triangles triangles_of(const TriangleMesh& m) {
  Triangles t(static_cast<std::size_t>(m.faces.rows()));
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f) t[static_cast<std::size_t>(f)] = {m.faces(f, 0), m.faces(f, 1), m.faces(f, 2)};
  return t;
}

double signed_volume(const TriangleMesh& m) {
  double v = 0;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f) {
    const Vec3 a = m.vertices.row(m.faces(f, 0)).transpose(), b = m.vertices.row(m.faces(f, 1)).transpose(),
               c = m.vertices.row(m.faces(f, 2)).transpose();
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

/// The cube [-1, 1]^3 with its 12 edges cut by 45-degree bands of width w
/// along each face (and its 8 corners by triangles): the convex hull of the
/// points with one coordinate +-1 and the others +-(1 - w).
TriangleMesh chamfered_cube(double w) {
  TriangleMesh m;
  m.vertices.resize(24, 3);
  // Vertex 8 k + bits: coordinate k is +-1, bit i of `bits` is the sign of coordinate i.
  auto id = [](int k, int bits) { return 8 * k + bits; };
  for (int k = 0; k < 3; ++k)
    for (int bits = 0; bits < 8; ++bits)
      for (int i = 0; i < 3; ++i)
        m.vertices(id(k, bits), i) = ((bits >> i) & 1 ? 1.0 : -1.0) * (i == k ? 1.0 : 1.0 - w);
  std::vector<std::array<int, 3>> f;
  auto tri = [&](int a, int b, int c) {  // outward: the hull contains the origin
    const Vec3 pa = m.vertices.row(a).transpose(), pb = m.vertices.row(b).transpose(),
               pc = m.vertices.row(c).transpose();
    if ((pb - pa).cross(pc - pa).dot(pa + pb + pc) < 0) std::swap(b, c);
    f.push_back({a, b, c});
  };
  auto quad = [&](int a, int b, int c, int d) {
    tri(a, b, c);
    tri(a, c, d);
  };
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    for (int s = 0; s < 2; ++s) {
      const int base = s << k;
      // Face k = +-1: the other two signs run (--, +-, ++, -+).
      quad(id(k, base), id(k, base | 1 << i), id(k, base | 1 << i | 1 << j), id(k, base | 1 << j));
    }
    // Bands along the edges parallel to axis k, between the faces i and j.
    for (int si = 0; si < 2; ++si)
      for (int sj = 0; sj < 2; ++sj) {
        const int base = si << i | sj << j;
        quad(id(i, base), id(i, base | 1 << k), id(j, base | 1 << k), id(j, base));
      }
  }
  for (int bits = 0; bits < 8; ++bits) tri(id(0, bits), id(1, bits), id(2, bits));
  m.faces.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t t = 0; t < f.size(); ++t)
    for (int c = 0; c < 3; ++c) m.faces(static_cast<Eigen::Index>(t), c) = f[t][static_cast<std::size_t>(c)];
  return m;
}

TEST(TrueSurfaces, AreClosedOutwardAndFine) {
  struct Case {
    TriangleMesh mesh;
    double volume;
    std::size_t border_loops;
  };
  const std::vector<Case> cases = {{true_surface_cube(), 8.0, 0},
                                   {true_surface_open_box(), 8.0, 1},
                                   {true_surface_closed_cylinder(), 2.0 * kPi, 0},
                                   {true_surface_sphere(), 4.0 / 3.0 * kPi, 0}};
  for (const Case& c : cases) {
    const mesher::MeshCheck check = mesher::check_mesh(c.mesh.vertices, triangles_of(c.mesh));
    EXPECT_TRUE(check.problems.empty()) << check.problems.front();
    EXPECT_EQ(check.border_loops, c.border_loops);
    EXPECT_EQ(check.components, 1u);
    if (c.border_loops == 0) {
      EXPECT_EQ(check.euler, 2);
      EXPECT_NEAR(signed_volume(c.mesh), c.volume, 1e-3 * c.volume);
    } else {
      // Open: the signed volume of the box against the origin is 5/6 of the cube's.
      EXPECT_NEAR(signed_volume(c.mesh), c.volume * 5.0 / 6.0, 1e-12);
    }
  }
  EXPECT_EQ(true_surface_cube().faces.rows(), 12);
  EXPECT_EQ(true_surface_open_box().faces.rows(), 10);
  EXPECT_EQ(true_surface_sphere(1.0, 5).faces.rows(), 20 * 1024);
  EXPECT_THROW(true_surface_sphere(1.0, -1), std::invalid_argument);
  EXPECT_THROW(true_surface_closed_cylinder(1.0, 2.0, 2), std::invalid_argument);
}

TEST(TrueSurfaces, MatchTheSamplers) {
  // Every clean sample lies on the true surface, up to the tessellation
  // error (< 1e-3 of the radius for the curved ones).
  struct Case {
    Shape shape;
    TriangleMesh mesh;
    double tol;
  };
  const std::vector<Case> cases = {
      {sample_cube_surface(5000, 1), true_surface_cube(), 1e-12},
      {sample_open_box(5000, 1), true_surface_open_box(), 1e-12},
      {sample_cube_surface(5000, 1, 0.0, 3.0), true_surface_cube(3.0), 1e-12},
      {sample_closed_cylinder(5000, 1), true_surface_closed_cylinder(), 1e-4},
      {sample_closed_cylinder(5000, 1, 0.0, 0.5, 3.0), true_surface_closed_cylinder(0.5, 3.0), 0.5e-4},
      {sample_sphere(5000, 1), true_surface_sphere(), 1e-3},
      {sample_sphere(5000, 1, 0.0, 2.0), true_surface_sphere(2.0), 2e-3}};
  for (const Case& c : cases) {
    const SurfaceDistance d(c.mesh);
    double worst = 0;
    for (Eigen::Index i = 0; i < c.shape.cloud.points.rows(); ++i)
      worst = std::max(worst, d.distance(c.shape.cloud.points.row(i).transpose()));
    EXPECT_LT(worst, c.tol);
  }
  const Shape s = sample_sphere(5000, 1, 0.0, 2.0);
  const SurfaceDistance d(sphere_distance(2.0));
  for (Eigen::Index i = 0; i < s.cloud.points.rows(); ++i) EXPECT_LT(d.distance(s.cloud.points.row(i).transpose()), 1e-12);
  const Shape c = sample_closed_cylinder(5000, 1, 0.0, 0.5, 3.0);
  const SurfaceDistance dc(closed_cylinder_distance(0.5, 3.0));
  for (Eigen::Index i = 0; i < c.cloud.points.rows(); ++i) EXPECT_LT(dc.distance(c.cloud.points.row(i).transpose()), 1e-12);
}

TEST(PointTriangleDistance, KnownCases) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_DOUBLE_EQ(point_triangle_distance(Vec3(0.2, 0.2, 3), a, b, c), 3.0);         // above the inside
  EXPECT_DOUBLE_EQ(point_triangle_distance(Vec3(-3, -4, 0), a, b, c), 5.0);           // beyond a vertex
  EXPECT_DOUBLE_EQ(point_triangle_distance(Vec3(0.5, -2, 0), a, b, c), 2.0);          // beyond an edge
  EXPECT_NEAR(point_triangle_distance(Vec3(1, 1, 0), a, b, c), std::sqrt(0.5), 1e-15);  // beyond the hypotenuse
  EXPECT_DOUBLE_EQ(point_triangle_distance(Vec3(2, 0, 1), a, b, Vec3(0.5, 0, 0)), std::sqrt(2.0));  // degenerate
  EXPECT_DOUBLE_EQ(point_triangle_distance(Vec3(0, 3, 4), a, a, a), 5.0);
}

TEST(PointTriangleDistance, MatchesDenseSampling) {
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 a = rng.unit_vector(), b = rng.unit_vector(), c = rng.unit_vector();
    const Vec3 p = 1.5 * rng.unit_vector();
    const double d = point_triangle_distance(p, a, b, c);
    double best = std::numeric_limits<double>::infinity();
    constexpr int kSteps = 300;
    for (int i = 0; i <= kSteps; ++i)
      for (int j = 0; i + j <= kSteps; ++j) {
        const double u = double(i) / kSteps, v = double(j) / kSteps;
        best = std::min(best, (a + u * (b - a) + v * (c - a) - p).norm());
      }
    EXPECT_LE(d, best + 1e-12);
    EXPECT_GE(d, best - 2.0 * 2.0 / kSteps);  // grid steps are at most 2 / kSteps long
  }
}

TEST(SurfaceDistance, MatchesBruteForce) {
  const std::vector<TriangleMesh> meshes = {true_surface_sphere(1.0, 2), read_triangle_mesh(FEATLINE_DATA "/fandisk.off"),
                                            chamfered_cube(0.3)};
  Rng rng(3);
  for (const TriangleMesh& m : meshes) {
    const SurfaceDistance d(m);
    EXPECT_EQ(d.triangles(), static_cast<std::size_t>(m.faces.rows()));
    const Vec3 lo = m.vertices.colwise().minCoeff().transpose(), hi = m.vertices.colwise().maxCoeff().transpose();
    const Vec3 pad = 0.2 * (hi - lo);
    for (int q = 0; q < 500; ++q) {
      Vec3 p;
      for (int i = 0; i < 3; ++i) p[i] = rng.uniform(lo[i] - pad[i], hi[i] + pad[i]);
      double brute = std::numeric_limits<double>::infinity();
      for (Eigen::Index f = 0; f < m.faces.rows(); ++f)
        brute = std::min(brute, point_triangle_distance(p, m.vertices.row(m.faces(f, 0)).transpose(),
                                                        m.vertices.row(m.faces(f, 1)).transpose(),
                                                        m.vertices.row(m.faces(f, 2)).transpose()));
      EXPECT_NEAR(d.distance(p), brute, 1e-12);
    }
  }
  EXPECT_EQ(SurfaceDistance(TriangleMesh{}).distance(Vec3::Zero()), std::numeric_limits<double>::infinity());
}

TEST(SurfaceDistance, AnalyticCylinderMatchesTheMesh) {
  const SurfaceDistance mesh(true_surface_closed_cylinder(1.0, 2.0, 512));
  const SurfaceDistance exact(closed_cylinder_distance(1.0, 2.0));
  Rng rng(5);
  for (int q = 0; q < 2000; ++q) {
    const Vec3 p(rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5));
    // The chords lie inside the circle by at most 1 - cos(pi / 512) < 2e-5.
    EXPECT_NEAR(mesh.distance(p), exact.distance(p), 2e-5);
  }
  EXPECT_DOUBLE_EQ(exact.distance(Vec3(0, 0, 0)), 1.0);
  EXPECT_DOUBLE_EQ(exact.distance(Vec3(2, 0, 2)), std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(exact.distance(Vec3(0.5, 0, 3)), 2.0);
  EXPECT_DOUBLE_EQ(SurfaceDistance(sphere_distance(2.0)).distance(Vec3(0, 0.5, 0)), 1.5);
}

TEST(MeshQuality, CubeAgainstItself) {
  const TriangleMesh m = true_surface_cube();
  const Shape s = sample_cube_surface(20000, 2);
  const double mu = 0.05;
  const MeshQuality q =
      mesh_quality(m.vertices, triangles_of(m), SurfaceDistance(m), as_vectors(s.cloud.points), s.creases, mu);
  EXPECT_LT(q.hausdorff_mu, 1e-12);
  EXPECT_LT(q.mean_mu, 1e-12);
  EXPECT_DOUBLE_EQ(q.sharp_recall, 1.0);
  EXPECT_EQ(q.sharp_edges, 12u);
  EXPECT_NEAR(q.sharp_length, 24.0 / mu, 1e-9);
  EXPECT_NEAR(q.true_sharp_length, 24.0 / mu, 1e-9);
  EXPECT_EQ(q.false_sharp_length, 0.0);
  EXPECT_EQ(q.triangles, 12u);
  EXPECT_EQ(q.below20_share, 0.0);
  EXPECT_NEAR(q.min_angle_deg, 45.0, 1e-9);
  // A sharper dihedral limit than 90 degrees: no sharp edge, no recall.
  const MeshQuality blunt = mesh_quality(m.vertices, triangles_of(m), SurfaceDistance(m), as_vectors(s.cloud.points),
                                         s.creases, mu, 95.0);
  EXPECT_EQ(blunt.sharp_edges, 0u);
  EXPECT_EQ(blunt.sharp_recall, 0.0);
}

TEST(MeshQuality, ShiftedCube) {
  const TriangleMesh truth = true_surface_cube();
  TriangleMesh m = truth;
  m.vertices.col(0).array() += 0.1;
  const Shape s = sample_cube_surface(20000, 2);
  const double mu = 0.04;  // tol 0.04, false beyond 0.08
  const MeshQuality q =
      mesh_quality(m.vertices, triangles_of(m), SurfaceDistance(truth), as_vectors(s.cloud.points), s.creases, mu);
  EXPECT_NEAR(q.mesh_to_truth_max_mu, 0.1 / mu, 1e-9);
  EXPECT_NEAR(q.truth_to_mesh_max_mu, 0.1 / mu, 1e-9);
  EXPECT_NEAR(q.hausdorff_mu, 0.1 / mu, 1e-9);
  EXPECT_GT(q.mean_mu, 0.0);
  EXPECT_LT(q.mean_mu, 0.1 / mu);
  // The 4 edges along x, shifted along themselves, are covered where the
  // shift leaves them within tol (x >= -0.94); the 8 others are 0.1 away,
  // but the 4 at x = +1 end on shifted x edges (0.04 covered at each end).
  EXPECT_NEAR(q.sharp_recall, (4 * 1.94 + 8 * 0.04) / 24.0, 0.003);
  EXPECT_NEAR(q.false_sharp_length, 8 * 2.0 / mu, 1e-9);
}

TEST(MeshQuality, SmoothSphere) {
  const TriangleMesh m = true_surface_sphere(1.0, 4);
  const Shape s = sample_sphere(20000, 2);
  const double mu = 0.02;
  const MeshQuality q =
      mesh_quality(m.vertices, triangles_of(m), SurfaceDistance(sphere_distance(1.0)), as_vectors(s.cloud.points), {}, mu);
  EXPECT_EQ(q.sharp_edges, 0u);
  EXPECT_EQ(q.false_sharp_length, 0.0);
  EXPECT_EQ(q.sharp_recall, 1.0);
  EXPECT_EQ(q.true_sharp_length, 0.0);
  EXPECT_LT(q.hausdorff_mu, 0.1);  // depth of the level-4 icosphere's faces, about 1.1e-3
  EXPECT_GT(q.hausdorff_mu, 0.0);
  EXPECT_EQ(q.triangles, 5120u);
  EXPECT_GT(q.min_angle_deg, 50.0);
  EXPECT_EQ(q.below20_share, 0.0);
  // Every sharp edge of a faceted sphere is false.
  const TriangleMesh coarse = true_surface_sphere(1.0, 0);
  const MeshQuality c = mesh_quality(coarse.vertices, triangles_of(coarse), SurfaceDistance(sphere_distance(1.0)),
                                     as_vectors(s.cloud.points), {}, mu);
  EXPECT_EQ(c.sharp_edges, 30u);  // icosahedron: dihedral 41.8 degrees
  EXPECT_NEAR(c.false_sharp_length, c.sharp_length, 1e-9);
}

TEST(MeshQuality, ChamferedCube) {
  const Shape s = sample_cube_surface(20000, 2);
  const SurfaceDistance truth(true_surface_cube());
  const double mu = 0.05;
  {
    // Bands 0.3 wide: every sharp edge is at least 0.3 / sqrt(2) from the true edges.
    const TriangleMesh m = chamfered_cube(0.3);
    const MeshQuality q = mesh_quality(m.vertices, triangles_of(m), truth, as_vectors(s.cloud.points), s.creases, mu);
    EXPECT_EQ(q.sharp_edges, 48u);  // 24 face-band edges (45 degrees), 24 band-corner edges (35.3 degrees)
    EXPECT_LT(q.sharp_recall, 0.01);
    EXPECT_NEAR(q.false_sharp_length, q.sharp_length, 1e-9);
    // Truth to mesh: up to 0.3 / sqrt(2) from the true edges, 0.6 / sqrt(3) from the corners.
    EXPECT_GT(q.hausdorff_mu, 0.9 * 0.3 / std::sqrt(2.0) / mu);
    EXPECT_LE(q.hausdorff_mu, 0.6 / std::sqrt(3.0) / mu + 1e-9);
    EXPECT_LE(q.mesh_to_truth_max_mu, 0.2 / mu + 1e-9);  // the middle of a corner triangle
    const MeshQuality d40 =
        mesh_quality(m.vertices, triangles_of(m), truth, as_vectors(s.cloud.points), s.creases, mu, 40.0);
    EXPECT_EQ(d40.sharp_edges, 24u);
  }
  {
    // Bands narrower than tol: their edges cover the true ones.
    const TriangleMesh m = chamfered_cube(0.02);
    const MeshQuality q = mesh_quality(m.vertices, triangles_of(m), truth, as_vectors(s.cloud.points), s.creases, mu);
    EXPECT_EQ(q.sharp_edges, 48u);
    EXPECT_DOUBLE_EQ(q.sharp_recall, 1.0);
    EXPECT_EQ(q.false_sharp_length, 0.0);
  }
}

TEST(MeshQuality, EmptyAndBadInput) {
  const Shape s = sample_cube_surface(1000, 2);
  const SurfaceDistance truth(true_surface_cube());
  const MeshQuality q = mesh_quality(Points(0, 3), {}, truth, as_vectors(s.cloud.points), s.creases, 0.1);
  EXPECT_EQ(q.hausdorff_mu, std::numeric_limits<double>::infinity());
  EXPECT_EQ(q.sharp_recall, 0.0);
  EXPECT_EQ(q.triangles, 0u);
  const TriangleMesh m = true_surface_cube();
  EXPECT_THROW(mesh_quality(m.vertices, triangles_of(m), truth, {}, {}, 0.0), std::invalid_argument);
  EXPECT_THROW(mesh_quality(m.vertices, {{0, 1, 8}}, truth, {}, {}, 0.1), std::invalid_argument);
}

TEST(MeshQuality, OpenBoxBorderIsNotSharp) {
  const TriangleMesh m = true_surface_open_box();
  const Shape s = sample_open_box(20000, 2);
  const MeshQuality q =
      mesh_quality(m.vertices, triangles_of(m), SurfaceDistance(m), as_vectors(s.cloud.points), s.creases, 0.05);
  EXPECT_EQ(q.sharp_edges, 8u);
  EXPECT_DOUBLE_EQ(q.sharp_recall, 1.0);
  EXPECT_EQ(q.false_sharp_length, 0.0);
  EXPECT_LT(q.hausdorff_mu, 1e-12);
}

}  // namespace
}  // namespace featline::testing
