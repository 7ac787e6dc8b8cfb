/// @file test_feature_lines.cpp
/// The feature lines resampled as the mesher's constrained edges.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "featline/extract.h"
#include "featline/feature_lines.h"
#include "shapes.h"

namespace featline {
namespace {

double distance_to(const std::vector<testing::Segment>& segs, const Eigen::Vector3d& p) {
  double best = 1e300;
  for (const auto& s : segs) {
    const Eigen::Vector3d ab = s.b - s.a;
    const double t = std::clamp((p - s.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - (s.a + t * ab)).norm());
  }
  return best;
}

TEST(FeatureLines, CubeEdgesMeetAtSharedCorners) {
  const testing::Shape s = testing::sample_cube_surface(40000, 3, 0.0);
  const FeatureResult r = extract_features(s.cloud);
  const double h = 3.0 * r.mean_density;
  const ResampledLines f = resample_feature_lines(s.cloud.points, r, h);
  ASSERT_EQ(f.chains.size(), 12u);
  ASSERT_EQ(f.junction_vertex.size(), 8u);
  std::map<std::int32_t, int> ends;
  for (std::size_t c = 0; c < f.chains.size(); ++c) {
    const auto& chain = f.chains[c];
    ASSERT_GE(chain.size(), 2u);
    EXPECT_FALSE(f.closed[c]);
    ++ends[chain.front()];
    ++ends[chain.back()];
    for (std::size_t k = 0; k < chain.size(); ++k) {
      const Eigen::Vector3d x = f.vertices.row(chain[k]).transpose();
      EXPECT_LT(distance_to(s.creases, x), 1e-6);  // the recovered lines of a clean cube are exact
      if (k > 0) {
        const double len = (x - f.vertices.row(chain[k - 1]).transpose()).norm();
        EXPECT_NEAR(len, h, 0.35 * h);
      }
    }
  }
  // Every corner vertex ends three chains and sits on a true corner.
  for (const std::int32_t v : f.junction_vertex) {
    ASSERT_GE(v, 0);
    EXPECT_EQ(ends[v], 3);
    double best = 1e300;
    for (const auto& c : s.corners) best = std::min(best, (f.vertices.row(v).transpose() - c).norm());
    EXPECT_LT(best, 1e-6);
  }
  EXPECT_EQ(ends.size(), 8u);
  EXPECT_THROW(resample_feature_lines(s.cloud.points, r, 0.0), std::invalid_argument);
}

TEST(FeatureLines, CylinderLoopsAreClosedChains) {
  const testing::Shape s = testing::sample_closed_cylinder(40000, 4, 0.0, 1.0, 2.0);
  const FeatureResult r = extract_features(s.cloud);
  const double h = 4.0 * r.mean_density;
  const ResampledLines f = resample_feature_lines(s.cloud.points, r, h);
  ASSERT_EQ(f.chains.size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    EXPECT_TRUE(f.closed[c]);
    const auto& chain = f.chains[c];
    EXPECT_NEAR(static_cast<double>(chain.size()), 2.0 * 3.14159265358979 / h, 2.0);
    for (const std::int32_t v : chain) {
      const Eigen::Vector3d x = f.vertices.row(v).transpose();
      EXPECT_NEAR(x.head<2>().norm(), 1.0, 0.05 * r.mean_density);
      EXPECT_NEAR(std::abs(x.z()), 1.0, 0.05 * r.mean_density);
    }
  }
}

}  // namespace
}  // namespace featline
