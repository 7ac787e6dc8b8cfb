/// @file test_mesher.cpp
/// The advancing-front mesher on smooth surfaces (Sec. 5.1).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <iostream>

#include "featline/mesher/mesher.h"
#include "shapes.h"

namespace featline::mesher {
namespace {

void print(const char* name, const MeshResult& r, double ms) {
  const MeshCheck& c = r.check;
  std::cout << name << ": " << c.vertices << " vertices, " << c.triangles << " triangles, euler " << c.euler
            << ", border edges " << c.border_edges << ", open fronts " << r.open_fronts << ", min angle "
            << c.min_angle_deg << ", below 20 degrees " << c.min_angle_below_20 << ", " << ms << " ms";
  for (const std::string& p : c.problems) std::cout << "; " << p;
  std::cout << '\n';
}

TEST(Mesher, SphereIsClosedManifoldAndOnTheSurface) {
  for (const double noise : {0.0, 0.2}) {
    SCOPED_TRACE(noise);
    const testing::Shape s = testing::sample_sphere(20000, 11, noise);
    const auto t0 = std::chrono::steady_clock::now();
    const MeshResult r = mesh_surface(s.cloud.points);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    print(noise == 0 ? "sphere 20k" : "sphere 20k, noise 0.2", r, ms);
    EXPECT_TRUE(r.check.problems.empty());
    EXPECT_TRUE(r.check.closed());
    EXPECT_EQ(r.check.euler, 2);
    EXPECT_EQ(r.check.components, 1u);
    EXPECT_EQ(r.open_fronts, 0u);
    EXPECT_FALSE(r.capped);
    double worst = 0, sum = 0;
    for (Eigen::Index i = 0; i < r.vertices.rows(); ++i) {
      const double d = std::abs(r.vertices.row(i).norm() - 1.0);
      worst = std::max(worst, d);
      sum += d;
    }
    const double mean = sum / static_cast<double>(r.vertices.rows());
    std::cout << "  distance to the sphere in mu: mean " << mean / r.mu << ", max " << worst / r.mu << '\n';
    EXPECT_LT(mean, (noise == 0 ? 0.01 : 0.1) * r.mu);
    EXPECT_LT(worst, (noise == 0 ? 0.05 : 0.5) * r.mu);
    EXPECT_LT(static_cast<double>(r.check.min_angle_below_20), 0.02 * static_cast<double>(r.check.triangles));
    // Outward: positive volume.
    double vol = 0;
    for (const auto& t : r.triangles)
      vol += r.vertices.row(t[0]).dot(r.vertices.row(t[1]).cross(r.vertices.row(t[2])));
    EXPECT_GT(vol, 0);
  }
}

// Edge lengths follow the option or the curvature.
TEST(Mesher, EdgeLengthsFollowTheSizing) {
  const testing::Shape s = testing::sample_sphere(20000, 12);
  MeshOptions o;
  const MeshResult coarse = mesh_surface(s.cloud.points, o);
  o.edge = 2.0 * coarse.mu;
  const MeshResult fine = mesh_surface(s.cloud.points, o);
  print("sphere 20k, edge 2 mu", fine, 0);
  EXPECT_TRUE(fine.check.problems.empty());
  EXPECT_TRUE(fine.check.closed());
  double sum = 0;
  std::size_t count = 0;
  for (const auto& t : fine.triangles)
    for (int e = 0; e < 3; ++e, ++count) sum += (fine.vertices.row(t[e]) - fine.vertices.row(t[(e + 1) % 3])).norm();
  const double mean = sum / static_cast<double>(count);
  EXPECT_NEAR(mean, o.edge, 0.15 * o.edge);
  EXPECT_GT(fine.check.triangles, 2 * coarse.check.triangles);
  // A tighter chordal error gives more triangles.
  MeshOptions tight;
  tight.max_error = 0.01;
  EXPECT_GT(mesh_surface(s.cloud.points, tight).check.triangles, coarse.check.triangles);
}

// An open surface: the front stops where the samples end and leaves one
// border loop.
TEST(Mesher, DiscHasOneBorderLoop) {
  const testing::Shape s = testing::sample_disc(20000, 13);
  const MeshResult r = mesh_surface(s.cloud.points);
  print("disc 20k", r, 0);
  EXPECT_TRUE(r.check.problems.empty());
  EXPECT_EQ(r.check.border_loops, 1u);
  EXPECT_EQ(r.check.euler, 1);
  EXPECT_EQ(r.open_fronts, 1u);
  for (Eigen::Index i = 0; i < r.vertices.rows(); ++i) {
    EXPECT_NEAR(r.vertices(i, 2), 0.0, 1e-9);
    EXPECT_LT(r.vertices.row(i).head<2>().norm(), 1.0 + 0.5 * MeshOptions{}.max_edge * r.mu);  // the support test
  }
}

TEST(Mesher, DeterministicAndBadInput) {
  const testing::Shape s = testing::sample_sphere(5000, 14, 0.1);
  const MeshResult a = mesh_surface(s.cloud.points), b = mesh_surface(s.cloud.points);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_TRUE(a.vertices == b.vertices);
  EXPECT_THROW(mesh_surface(s.cloud.points.topRows(5)), std::invalid_argument);
  MeshOptions o;
  o.min_edge = 3;
  o.max_edge = 2;
  EXPECT_THROW(mesh_surface(s.cloud.points, o), std::invalid_argument);
  Points bad = s.cloud.points;
  bad(3, 1) = std::nan("");
  EXPECT_THROW(mesh_surface(bad), std::invalid_argument);
}

}  // namespace
}  // namespace featline::mesher
