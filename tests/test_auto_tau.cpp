/// @file test_auto_tau.cpp
/// The automatic crease tolerance tau near the top of the clean regime
/// (detect/noise.cpp, choose_parameters): it falls from the clean row's value
/// to the noisy row's over the upper third of the clean estimates, so that a
/// cloud whose noise lies just under the regime bound does not take the
/// clean tolerance, under which its noisy face edges form false crease
/// strips off the true creases.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "detect/neighbor_graph.h"
#include "featline/extract.h"
#include "shapes.h"

namespace featline {
namespace {

double tau_at(double sigma, GraphKind graph = GraphKind::Knn) {
  NoiseEstimate e;
  e.sigma = sigma;
  return choose_parameters(e, graph).tau;
}

TEST(AutoTau, FallsContinuouslyToTheNoisyRowAtTheCleanBound) {
  for (const GraphKind graph : {GraphKind::Knn, GraphKind::Delaunay}) {
    SCOPED_TRACE(graph == GraphKind::Knn ? "knn" : "delaunay");
    const AutoChoice* clean = nullptr;
    const AutoChoice* noisy = nullptr;
    for (const AutoChoice& c : auto_choices()) {
      if (c.graph != graph) continue;
      if (!clean)
        clean = &c;
      else if (!noisy)
        noisy = &c;
    }
    ASSERT_TRUE(clean && noisy);
    const double bound = clean->sigma_below;
    // Low noise keeps the clean tolerance.
    EXPECT_DOUBLE_EQ(tau_at(0.0, graph), clean->values.tau);
    EXPECT_DOUBLE_EQ(tau_at(0.6 * bound, graph), clean->values.tau);
    // Just under the bound the tolerance is nearly the noisy row's: no jump.
    EXPECT_NEAR(tau_at(0.99 * bound, graph), noisy->values.tau, 0.02);
    EXPECT_DOUBLE_EQ(tau_at(bound, graph), noisy->values.tau);
    // Never rising with the noise, the regime's other values unchanged.
    double last = tau_at(0.0, graph);
    for (double s = 0.0; s < bound; s += bound / 50) {
      const double t = tau_at(s, graph);
      EXPECT_LE(t, last + 1e-12);
      last = t;
      NoiseEstimate e;
      e.sigma = s;
      EXPECT_EQ(choose_parameters(e, graph).regime, clean->values.regime);
      EXPECT_EQ(choose_parameters(e, graph).bridge_hops, clean->values.bridge_hops);
    }
  }
}

// A closed cylinder with isotropic noise of half its mean neighbor distance
// (the yardstick's bench/eval noise 0.5 h), whose estimate lies just under
// the clean bound: every crease point lies near a rim, none on a strip up
// the side or over a cap.
TEST(AutoTau, NoisyCylinderNearTheCleanBoundHasNoFalseStrips) {
  testing::Shape s = testing::sample_closed_cylinder(50000, 1);
  Points& pts = s.cloud.points;
  const NeighborGraph g = knn_graph(pts);
  double h = 0;
  for (Eigen::Index i = 0; i < pts.rows(); ++i) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const std::int32_t* j = g.begin(static_cast<std::size_t>(i)); j != g.end(static_cast<std::size_t>(i)); ++j)
      nearest = std::min(nearest, (pts.row(*j) - pts.row(i)).norm());
    h += nearest;
  }
  h /= static_cast<double>(pts.rows());
  testing::Rng rng(2);
  for (Eigen::Index i = 0; i < pts.rows(); ++i)
    for (int d = 0; d < 3; ++d) pts(i, d) += 0.5 * h * rng.normal();
  ExtractOptions opt;
  opt.threads = 2;
  const FeatureResult res = extract_features(s.cloud, opt);
  ASSERT_EQ(res.status, Status::Ok);
  EXPECT_GT(res.noise.sigma, 0.1);
  EXPECT_LT(res.noise.sigma, 0.15);
  double worst = 0;
  std::size_t crease = 0;
  for (Eigen::Index i = 0; i < s.cloud.points.rows(); ++i) {
    if (!(res.labels[static_cast<std::size_t>(i)] & kLabelCrease)) continue;
    ++crease;
    const double r = std::hypot(s.cloud.points(i, 0), s.cloud.points(i, 1));
    worst = std::max(worst, std::hypot(r - 1.0, std::abs(s.cloud.points(i, 2)) - 1.0));
  }
  EXPECT_GT(crease, 500u);
  EXPECT_LT(worst, 5 * s.spacing) << "a crease point " << worst / s.spacing << " spacings off the rims";
  double worst_line = 0;
  for (const Points& line : res.recovery.lines)
    for (Eigen::Index v = 0; v < line.rows(); ++v) {
      const double r = std::hypot(line(v, 0), line(v, 1));
      worst_line = std::max(worst_line, std::hypot(r - 1.0, std::abs(line(v, 2)) - 1.0));
    }
  EXPECT_LT(worst_line, 5 * s.spacing) << "a line vertex " << worst_line / s.spacing << " spacings off the rims";
}

}  // namespace
}  // namespace featline
