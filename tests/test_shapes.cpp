/// @file test_shapes.cpp
/// The generators of tests/support added for the yardstick (bench/eval):
/// the thin plate, the graded-density cube and the row-sampled cube, checked
/// against their definitions.

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "shapes.h"

namespace featline {
namespace {

// Distance of p to the surface of the box [-a, a] x [-b, b] x [-c, c].
double box_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& half) {
  const Eigen::Vector3d q = p.cwiseAbs() - half;
  if ((q.array() <= 0).all()) return -q.maxCoeff();
  return q.cwiseMax(0.0).norm();
}

TEST(Shapes, SlabHasTheAskedThickness) {
  const testing::Shape s = testing::sample_slab(20000, 3, 1.5);
  ASSERT_EQ(s.creases.size(), 12u);
  ASSERT_EQ(s.corners.size(), 8u);
  // The thickness is the shortest crease, 1.5 spacings of the cloud.
  double thickness = 1e9;
  for (const testing::Segment& e : s.creases) thickness = std::min(thickness, (e.b - e.a).norm());
  EXPECT_NEAR(thickness, 1.5 * s.spacing, 1e-9);
  EXPECT_NEAR(s.area, 2 * 2.0 * 2.0 + 4 * 2.0 * thickness, 1e-9);
  const Eigen::Vector3d half(1.0, 1.0, thickness / 2);
  for (Eigen::Index i = 0; i < s.cloud.points.rows(); ++i)
    ASSERT_LT(box_distance(s.cloud.points.row(i).transpose(), half), 1e-12);
}

TEST(Shapes, GradedCubeDensityGrowsByTheRatio) {
  const testing::Shape s = testing::sample_cube_graded(60000, 4, 10.0);
  // On the face z = -1: points per area near x = -1 and near x = +1.
  double lo = 0, hi = 0;
  for (Eigen::Index i = 0; i < s.cloud.points.rows(); ++i) {
    const Eigen::Vector3d p = s.cloud.points.row(i).transpose();
    ASSERT_LT(box_distance(p, Eigen::Vector3d::Ones()), 1e-12);
    if (std::abs(p.z() + 1) > 1e-12) continue;
    if (p.x() < -0.8) lo += 1;
    if (p.x() > 0.8) hi += 1;
  }
  // Expected ratio of the strips' counts: the density's mean over [0.8, 1] against [-1, -0.8].
  const double expected = std::pow(10.0, 0.9);
  EXPECT_NEAR(hi / lo, expected, 0.15 * expected) << lo << " " << hi;
}

TEST(Shapes, RowCubePointsLieOnRows) {
  const testing::Shape s = testing::sample_cube_rows(30000, 5, 2.0);
  const auto rows = static_cast<double>(std::lround(2.0 / (2.0 * s.spacing)));
  std::set<long> seen;
  for (Eigen::Index i = 0; i < s.cloud.points.rows(); ++i) {
    const Eigen::Vector3d p = s.cloud.points.row(i).transpose();
    ASSERT_LT(box_distance(p, Eigen::Vector3d::Ones()), 1e-12);
    if (std::abs(p.z() - 1) > 1e-12) continue;  // the top face: rows along x at fixed y
    const double t = (p.y() + 1) / 2 * rows - 0.5;
    ASSERT_NEAR(t, std::round(t), 1e-9);
    seen.insert(std::lround(t));
  }
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(rows));
}

}  // namespace
}  // namespace featline
