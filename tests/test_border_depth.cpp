// The rim depth of border points (PointPenalties::border_depth) and its
// share of the border edge weight (Tuning::border_depth,
// docs/design.md#border-depth): a border line that keeps to the outermost
// points of a sheet instead of zig-zagging into it.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "detect/density.h"
#include "detect/neighbor_graph.h"
#include "detect/penalties.h"
#include "featline/extract.h"
#include "metrics.h"
#include "shapes.h"

namespace featline {
namespace {

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

// On a half plane (border y = 0): points on the rim see no neighbor beyond
// them toward their gap, points one to two spacings in see the rim.
TEST(BorderDepth, RimAndInside) {
  const testing::Shape s = testing::sample_half_plane(6000, 5, 0.0, 2.0);
  KnnOptions ko;
  ko.long_edge_factor = 4.0;
  const NeighborGraph g = knn_graph(s.cloud.points, ko);
  const Eigen::VectorXd mu = sampling_density(s.cloud.points, g);
  PenaltyOptions po;
  po.rings = 2;
  const PointPenalties pen = compute_penalties(s.cloud.points, g, mu, po);
  const double m = mu.mean();
  std::vector<double> rim, inside;
  for (Eigen::Index i = 0; i < s.cloud.points.rows(); ++i) {
    const double x = s.cloud.points(i, 0), y = s.cloud.points(i, 1);
    if (std::abs(x) > 1.0 - 5.0 * m) continue;
    if (y < 0.1 * m) rim.push_back(pen.border_depth[i]);
    if (y > 1.2 * m && y < 2.0 * m) inside.push_back(pen.border_depth[i]);
  }
  ASSERT_GE(rim.size(), 10u);
  ASSERT_GE(inside.size(), 40u);
  EXPECT_LT(quantile(rim, 0.9), 0.3);
  EXPECT_GT(quantile(inside, 0.5), 1.0);
}

// Border points at most 1 mu from the true border, on a square with a hole
// and on an open box, clean and noisy: without the depth term the line
// wanders up to 2-3 spacings into the sheet where the rim's points are
// sparse (precision 0.81-0.86).
TEST(BorderDepth, BorderLinesKeepToTheRim) {
  const testing::Shape shapes[] = {testing::sample_plane_with_hole(30000, 3),
                                   testing::sample_open_box(30000, 4)};
  for (const testing::Shape& s : shapes) {
    for (const double noise : {0.0, 0.5}) {
      PointCloud c = s.cloud;
      testing::Rng rng(9);
      // noise in units of h, about mu / 2.9
      for (Eigen::Index i = 0; i < c.points.rows(); ++i)
        for (int k = 0; k < 3; ++k) c.points(i, k) += noise * s.spacing * 0.5 * rng.normal();
      double f1[2];
      for (const int with : {0, 1}) {
        ExtractOptions o;
        o.recover = false;
        o.tuning.border_depth = with ? 1.0 : 0.0;
        const FeatureResult r = extract_features(c, o);
        const testing::LineQuality q =
            testing::line_quality(c.points, r.labels, kLabelBorder, s.borders, r.mean_density);
        f1[with] = q.f1;
      }
      SCOPED_TRACE(noise);
      EXPECT_GT(f1[1], 0.92);
      EXPECT_GT(f1[1], f1[0] + 0.03);
    }
  }
}

}  // namespace
}  // namespace featline

namespace featline {
namespace {

// Points on scan rows two spacings apart give every neighborhood an
// elongated ellipse, which Eq. (6) alone reads as a half-disc; the centroid,
// which a border's half-disc has well inside, keeps the closed cube free of
// border points (a few, where noise shifts a centroid).
TEST(BorderPenalty, ScanRowsMakeNoBorder) {
  for (const double noise : {0.0, 0.1}) {
    SCOPED_TRACE(noise);
    const testing::Shape s = testing::sample_cube_rows(30000, 5, 2.0, noise);
    ExtractOptions opt;
    opt.recover = false;
    const FeatureResult r = extract_features(s.cloud, opt);
    std::size_t border = 0;
    for (const std::uint8_t l : r.labels) border += (l & kLabelBorder) ? 1 : 0;
    std::cout << "border points " << border << "\n";
    // Eq. (6) alone: about 1,300 (4%), in loops along the rows.
    EXPECT_LT(border, s.cloud.size() / 200);
    // The creases are still found.
    EXPECT_GT(testing::feature_quality(s, r.labels, r.mean_density).crease.recall, 0.95);
  }
}

}  // namespace
}  // namespace featline
