/// @file test_mesh_cover.cpp
/// The parts of the mesher that make it cover a whole cloud of any kind
/// (issue 25): new fronts where the first ones did not reach (cover.h),
/// the outline of a piece told from a hole (holes.h), small pieces kept
/// when they cover points of their own (repair.h), and clouds whose
/// normal columns are placeholders.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <unordered_set>

#include "featline/extract.h"
#include "featline/mesher/mesher.h"
#include "geometry/kdtree.h"
#include "holes.h"
#include "mesh_metrics.h"
#include "metrics.h"
#include "repair.h"
#include "shapes.h"

namespace featline::mesher {
namespace {

using Vec3 = Eigen::Vector3d;

// Two clouds as one.
PointCloud join(const PointCloud& a, const PointCloud& b, const Vec3& shift_b) {
  PointCloud c;
  c.points.resize(a.points.rows() + b.points.rows(), 3);
  c.points.topRows(a.points.rows()) = a.points;
  c.points.bottomRows(b.points.rows()) = b.points.rowwise() + shift_b.transpose();
  return c;
}

// Share of the points within `r` of the mesh.
double coverage(const Points& points, const MeshResult& m, double r) {
  const testing::SurfaceDistance d(testing::to_triangle_mesh(m.vertices, m.triangles));
  std::size_t in = 0;
  for (Eigen::Index i = 0; i < points.rows(); ++i) in += d.distance(points.row(i).transpose()) <= r;
  return static_cast<double>(in) / static_cast<double>(points.rows());
}

// One seed triangle reaches one sphere only; the second sphere, apart from
// it, gets a front of its own.
TEST(Cover, TwoSpheresApartAreBothMeshed) {
  const testing::Shape a = testing::sample_sphere(10000, 21), b = testing::sample_sphere(10000, 22);
  const PointCloud both = join(a.cloud, b.cloud, Vec3(3.0, 0.0, 0.0));
  const MeshResult m = mesh_surface(both.points);
  const double cov = coverage(both.points, m, 2.0 * testing::mean_nn_spacing(both.points));
  std::cout << "two spheres: " << m.check.triangles << " triangles, " << m.check.components << " components, "
            << m.seeds << " seeds, coverage " << cov << '\n';
  EXPECT_TRUE(m.check.problems.empty());
  EXPECT_EQ(m.check.components, 2u);
  EXPECT_TRUE(m.check.closed());
  EXPECT_EQ(m.check.euler, 4);  // two spheres
  EXPECT_GE(m.seeds, 1u);
  EXPECT_GE(cov, 0.999);
}

// With features the fronts start from the walks around the faces; a smooth
// piece of the cloud without any feature line (a sphere beside a cube)
// has no walk and is reached by a seed.
TEST(Cover, FeaturelessPieceBesideACreasedOne) {
  const testing::Shape cube = testing::sample_cube_surface(24000, 23);
  const testing::Shape ball = testing::sample_sphere(12000, 24);
  const PointCloud both = join(cube.cloud, ball.cloud, Vec3(4.0, 0.0, 0.0));
  const FeatureResult f = extract_features(both);
  const MeshResult m = mesh_point_cloud(both.points, f);
  const double mu = testing::mean_nn_spacing(both.points);
  const Points sphere_points = both.points.bottomRows(ball.cloud.points.rows());
  const double cov = coverage(both.points, m, 2.0 * mu), cov_ball = coverage(sphere_points, m, 2.0 * mu);
  std::cout << "cube and sphere: " << m.check.triangles << " triangles, " << m.check.components << " components, "
            << m.faces << " faces, " << m.seeds << " seeds, coverage " << cov << " (sphere " << cov_ball << ")\n";
  EXPECT_TRUE(m.check.problems.empty());
  EXPECT_EQ(m.check.components, 2u);
  EXPECT_GE(m.seeds, 1u);
  EXPECT_GE(cov_ball, 0.999);
  EXPECT_GE(cov, 0.99);
}

// A border the detection did not close (a scan's ragged edge: here the
// disc's border loop with a quarter of it cut away) bounds no face; as a
// barrier it kept the fronts a triangle short of the samples beside it.
// It is dropped, and the mesh reaches the disc's rim all round.
TEST(Cover, OpenBorderIsNoBarrier) {
  const testing::Shape s = testing::sample_disc(12000, 26);
  FeatureResult f = extract_features(s.cloud);
  std::size_t broken = 0;
  for (std::size_t i = 0; i < f.strips.size(); ++i) {
    Strip& st = f.strips[i];
    if (st.kind != FeatureKind::Border || !st.closed) continue;
    const std::size_t keep = st.vertices.size() * 3 / 4;
    st.vertices.resize(keep);
    st.closed = false;
    Points& line = f.recovery.lines[i];
    line.conservativeResize(static_cast<Eigen::Index>(keep), 3);
    ++broken;
  }
  ASSERT_EQ(broken, 1u);
  const MeshResult m = mesh_point_cloud(s.cloud.points, f);
  const double cov = coverage(s.cloud.points, m, 2.0 * testing::mean_nn_spacing(s.cloud.points));
  std::cout << "disc with an open border: " << m.check.triangles << " triangles, " << m.seeds << " seeds, coverage "
            << cov << '\n';
  EXPECT_TRUE(m.check.problems.empty());
  EXPECT_EQ(m.check.components, 1u);
  EXPECT_EQ(m.check.border_loops, 1u);
  EXPECT_GE(cov, 0.99);
}

// Near an open border a flatter triangle still reaches the last samples:
// the mesh of a disc covers its rim, not up to an edge short of it.
TEST(Cover, MeshReachesTheBorder) {
  for (const std::uint64_t seed : {27, 28, 29}) {
  SCOPED_TRACE(seed);
  const testing::Shape s = testing::sample_disc(12000, seed);
  const MeshResult m = mesh_surface(s.cloud.points);
  const double mu = testing::mean_nn_spacing(s.cloud.points);
  const double cov = coverage(s.cloud.points, m, 2.0 * mu);
  // The rim: the points within 2 spacings of the true border.
  Points rim(s.cloud.points.rows(), 3);
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < s.cloud.points.rows(); ++i)
    if (s.cloud.points.row(i).head<2>().norm() > 1.0 - 2.0 * mu) rim.row(r++) = s.cloud.points.row(i);
  rim.conservativeResize(r, 3);
  const double cov_rim = coverage(rim, m, 2.0 * mu);
  std::cout << "disc: coverage " << cov << ", of the rim " << cov_rim << '\n';
  EXPECT_TRUE(m.check.problems.empty());
  EXPECT_EQ(m.check.border_loops, 1u);
  EXPECT_GE(cov, 0.995);
  EXPECT_GE(cov_rim, 0.93);  // 0.95-0.97 over these seeds; 0.84-0.89 with the mesh an edge short of the rim
  }
}

// A lone triangle's border is its outline, not a hole: closing it would
// lay a second triangle onto it. A hole in a ring of triangles is closed.
TEST(Cover, OutlineIsNoHole) {
  const std::unordered_set<std::uint64_t> none;
  {
    const std::vector<Vec3> V = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
    Triangles T = {{0, 1, 2}};
    EXPECT_EQ(detail::close_small_holes(V, T, none, 48, nullptr), 0u);
    EXPECT_EQ(T.size(), 1u);
  }
  {
    // The square [-2, 2]^2 with the square hole [-1, 1]^2: a ring of 8
    // quads between 8 points on each square.
    std::vector<Vec3> V;
    const double outer[8][2] = {{-2, -2}, {0, -2}, {2, -2}, {2, 0}, {2, 2}, {0, 2}, {-2, 2}, {-2, 0}};
    const double inner[8][2] = {{-1, -1}, {0, -1}, {1, -1}, {1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}};
    for (const auto& p : outer) V.emplace_back(p[0], p[1], 0);
    for (const auto& p : inner) V.emplace_back(p[0], p[1], 0);
    Triangles T;
    for (std::int32_t i = 0; i < 8; ++i) {
      const std::int32_t j = (i + 1) % 8;
      T.push_back({i, j, 8 + j});  // counterclockwise about +z
      T.push_back({i, 8 + j, 8 + i});
    }
    Points P(16, 3);
    for (int v = 0; v < 16; ++v) P.row(v) = V[static_cast<std::size_t>(v)].transpose();
    ASSERT_EQ(check_mesh(P, T).border_loops, 2u);
    EXPECT_EQ(detail::close_small_holes(V, T, none, 48, nullptr), 1u);
    const MeshCheck after = check_mesh(P, T);
    EXPECT_EQ(after.border_loops, 1u);
    EXPECT_TRUE(after.problems.empty());
    double area = 0;
    for (const auto& t : T)
      area += 0.5 * (V[static_cast<std::size_t>(t[1])] - V[static_cast<std::size_t>(t[0])])
                        .cross(V[static_cast<std::size_t>(t[2])] - V[static_cast<std::size_t>(t[0])])
                        .z();
    EXPECT_NEAR(area, 16.0, 1e-9);  // the whole square, once
  }
}

// A small piece over points the big one covers (a shell) is dropped; a
// small piece over points of its own (a part of the cloud apart) stays.
TEST(Cover, SmallPiecesStayWhereTheyCoverPointsOfTheirOwn) {
  // The cloud: a grid on [0, 10]^2 and one on [20, 22]^2, spacing 0.1.
  std::vector<Vec3> pts;
  for (int i = 0; i <= 100; ++i)
    for (int j = 0; j <= 100; ++j) pts.emplace_back(0.1 * i, 0.1 * j, 0);
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 20; ++j) pts.emplace_back(20 + 0.1 * i, 0.1 * j, 0);
  Points cloud(static_cast<Eigen::Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) cloud.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  const KdTree3 tree(cloud);
  // The mesh: the big square in 200 triangles, a 2-triangle shell just over
  // it, and a 2-triangle piece over the far grid.
  std::vector<Vec3> V;
  Triangles T;
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 10; ++j) V.emplace_back(i, j, 0);
  for (std::int32_t i = 0; i < 10; ++i)
    for (std::int32_t j = 0; j < 10; ++j) {
      const std::int32_t a = i * 11 + j, b = (i + 1) * 11 + j;
      T.push_back({a, b, b + 1});
      T.push_back({a, b + 1, a + 1});
    }
  const auto quad = [&](const Vec3& o, double s) {
    const auto k = static_cast<std::int32_t>(V.size());
    V.push_back(o);
    V.push_back(o + Vec3(s, 0, 0));
    V.push_back(o + Vec3(s, s, 0));
    V.push_back(o + Vec3(0, s, 0));
    T.push_back({k, k + 1, k + 2});
    T.push_back({k, k + 2, k + 3});
  };
  quad(Vec3(4, 4, 0.05), 2.0);  // the shell
  quad(Vec3(20, 0, 0), 2.0);    // the far piece
  EXPECT_EQ(detail::drop_small_pieces(V, T, 0.05, cloud, tree, 0.2, 24), 1u);
  ASSERT_EQ(T.size(), 202u);
  for (std::size_t t = 200; t < T.size(); ++t) EXPECT_GE(V[static_cast<std::size_t>(T[t][0])].x(), 20.0);
}

// Normal columns that are all zero (a file's placeholders) are no
// normals: they are estimated and oriented as for a cloud without any.
TEST(Cover, ZeroNormalsAreEstimated) {
  const testing::Shape s = testing::sample_sphere(5000, 25);
  PointCloud zero = s.cloud;
  zero.normals = Points::Zero(zero.points.rows(), 3);
  EXPECT_FALSE(zero.has_usable_normals());
  const FeatureResult with_zero = extract_features(zero), bare = extract_features(s.cloud);
  ASSERT_EQ(with_zero.normals.rows(), bare.normals.rows());
  EXPECT_EQ(with_zero.normals, bare.normals);
  // Oriented: outward or inward everywhere, never mixed.
  std::size_t out = 0;
  for (Eigen::Index i = 0; i < zero.points.rows(); ++i) out += with_zero.normals.row(i).dot(zero.points.row(i)) > 0;
  EXPECT_TRUE(out == 0 || out == static_cast<std::size_t>(zero.points.rows()));
}

}  // namespace
}  // namespace featline::mesher
