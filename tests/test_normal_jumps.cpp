// One-sided normals and their jumps (detect/normal_jumps.h,
// docs/design.md#normal-jumps): a crease shows as a jump of about its angle
// within a spacing of it whatever the neighborhood's size; smooth parts,
// curved or flat, show a few degrees. The extraction uses them to keep the
// edges of creases too shallow for the ellipsoid penalties (Sec. 3.1).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <vector>

#include "detect/density.h"
#include "detect/neighbor_graph.h"
#include "detect/normal_jumps.h"
#include "featline/extract.h"
#include "metrics.h"
#include "shapes.h"

namespace featline {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

double distance_to(const Eigen::Vector3d& p, const std::vector<testing::Segment>& segs) {
  double best = std::numeric_limits<double>::infinity();
  for (const testing::Segment& s : segs) best = std::min(best, testing::point_segment_distance(p, s));
  return best;
}

struct Jumps {
  NormalJumps j;
  double mu = 0;
};

Jumps jumps_of(const testing::Shape& s) {
  KnnOptions ko;
  ko.long_edge_factor = 4.0;
  const NeighborGraph g = knn_graph(s.cloud.points, ko);
  const Eigen::VectorXd mu = sampling_density(s.cloud.points, g);
  return {normal_jumps(s.cloud.points, g, mu, 0.0), mu.mean()};
}

// On the cube: next to an edge the jump is the edge's 90 degrees; on the
// faces away from the edges it is nearly 0.
TEST(NormalJumps, CubeEdgesJumpFacesDoNot) {
  const testing::Shape s = testing::sample_cube_surface(20000, 3);
  const Jumps r = jumps_of(s);
  std::vector<double> edge, face;
  for (Eigen::Index i = 0; i < s.cloud.points.rows(); ++i) {
    const Eigen::Vector3d p = s.cloud.points.row(i).transpose();
    const double d = distance_to(p, s.creases);
    double corner = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& c : s.corners) corner = std::min(corner, (p - c).norm());
    if (d < 0.25 * r.mu && corner > 2 * r.mu) edge.push_back(r.j.jump[i] / kDegree);
    if (d > 2 * r.mu) face.push_back(r.j.jump[i] / kDegree);
  }
  std::cout << "  edge jumps p25/p50 " << quantile(edge, 0.25) << ' ' << quantile(edge, 0.5) << ", face p99 "
            << quantile(face, 0.99) << " degrees\n";
  ASSERT_GT(edge.size(), 200u);
  EXPECT_GT(quantile(edge, 0.25), 60.0);
  EXPECT_LT(quantile(face, 0.99), 2.0);
  // The normals are one-sided: on the faces they are the face's.
  std::size_t off = 0;
  for (Eigen::Index i = 0; i < s.cloud.points.rows(); ++i) {
    const Eigen::Vector3d p = s.cloud.points.row(i).transpose();
    if (distance_to(p, s.creases) <= 2 * r.mu) continue;
    Eigen::Index axis = 0;
    p.cwiseAbs().maxCoeff(&axis);
    off += std::abs(r.j.normal(i, axis)) < std::cos(1 * kDegree) ? 1 : 0;
  }
  EXPECT_EQ(off, 0u);
}

// A curved face is not a crease: on the side of a cylinder the 1-ring
// planes fit about equally well and blend into a smoothly turning normal.
// Of radius about 22 mu the jumps stay within a few degrees; of about 7.5
// mu (a fillet's size) they grow to about twice the 1-ring's turn, still
// under the extraction's 25 degrees in 99 of 100 points.
TEST(NormalJumps, CurvedSideHasNoJump) {
  for (const double radius : {1.0, 0.08}) {
    SCOPED_TRACE(radius);
    const testing::Shape s = testing::sample_closed_cylinder(20000, 4, 0.0, radius, 2.0);
    const Jumps r = jumps_of(s);
    std::vector<double> side;
    for (Eigen::Index i = 0; i < s.cloud.points.rows(); ++i) {
      const Eigen::Vector3d p = s.cloud.points.row(i).transpose();
      if (distance_to(p, s.creases) > 2 * r.mu) side.push_back(r.j.jump[i] / kDegree);
    }
    std::cout << "  cylinder of radius " << radius / r.mu << " mu: side jumps p50/p99/max " << quantile(side, 0.5)
              << ' ' << quantile(side, 0.99) << ' ' << quantile(side, 1.0) << " degrees\n";
    ASSERT_GT(side.size(), 5000u);
    EXPECT_LT(quantile(side, 0.99), radius > 0.5 ? 10.0 : 22.0);
  }
}

// Sampled along scan rows (rows 2 spacings apart, the points of a row
// about 4 times closer together than that), most of a point's 13
// neighbors lie on its own row: its 1-ring lies along a line and fits
// every plane through it. Such rings give no normal, so the faces away
// from the edges keep jumps of a few degrees, clean and under noise of 0.1
// spacing (about 0.2 h); they took 2% of the face points over 25 degrees
// at that noise, crease candidates on flat faces.
TEST(NormalJumps, ScanRowsGiveNoJumpOnFaces) {
  testing::SampleOptions iso;
  iso.noise_model = testing::NoiseModel::Isotropic;
  for (const double noise : {0.0, 0.1}) {
    SCOPED_TRACE(noise);
    const testing::Shape s = testing::sample_cube_rows(30000, 5, 2.0, noise, 2.0, iso);
    const Jumps r = jumps_of(s);
    std::size_t face = 0, high = 0;
    for (Eigen::Index i = 0; i < s.cloud.points.rows(); ++i) {
      const Eigen::Vector3d p = s.cloud.points.row(i).transpose();
      if (distance_to(p, s.creases) <= 3 * r.mu) continue;
      ++face;
      high += r.j.jump[i] > 25 * kDegree ? 1 : 0;
    }
    std::cout << "  noise " << noise << " spacing: " << high << " of " << face << " face points jump over 25 degrees\n";
    ASSERT_GT(face, 10000u);
    EXPECT_LT(static_cast<double>(high), 0.002 * static_cast<double>(face));
  }
}

// A 40-degree crease (a wedge of dihedral 140 degrees): the ellipsoid
// penalties alone keep none of its edges under tau; with the jumps the
// crease is found, clean and noisy.
TEST(NormalJumps, ShallowCreaseFoundEndToEnd) {
  for (const double noise : {0.0, 0.1}) {
    SCOPED_TRACE(noise);
    const testing::Shape s = testing::sample_wedge(20000, 7, 140.0, noise);
    ExtractOptions with, without;
    without.tuning.normal_jumps = false;
    const FeatureResult a = extract_features(s.cloud, with);
    const FeatureResult b = extract_features(s.cloud, without);
    const std::uint8_t mask = kLabelCrease | kLabelJunction | kLabelEnd;
    const testing::LineQuality qa = testing::line_quality(s.cloud.points, a.labels, mask, s.creases, a.mean_density);
    const testing::LineQuality qb = testing::line_quality(s.cloud.points, b.labels, mask, s.creases, b.mean_density);
    std::cout << "  noise " << noise << ": with jumps P/R " << qa.precision << " / " << qa.recall
              << ", without " << qb.precision << " / " << qb.recall << "\n";
    EXPECT_GT(qa.recall, 0.9);
    EXPECT_GT(qa.precision, 0.9);
    EXPECT_LT(qb.recall, 0.2);
  }
}

// In a dense cloud the 40-degree crease's jumps have gaps (where the other
// side's nearest points lie beyond the 6 nearest neighbors), so its spanning
// graph comes in pieces of 15-150 edges. rho / 2 grows with sqrt(N) (79
// edges at 100k points) and dropped them all; the pieces' evidence keeps
// them (docs/design.md#detached-branches). The paper's pruning alone
// (branch_rings 0) is the control.
TEST(NormalJumps, ShallowCreaseFoundInDenseClouds) {
  for (const std::uint64_t seed : {1u, 4u}) {
    SCOPED_TRACE(seed);
    const testing::Shape s = testing::sample_wedge(100000, seed, 140.0);
    ExtractOptions with, paper;
    paper.tuning.branch_rings = 0;
    const FeatureResult a = extract_features(s.cloud, with);
    const FeatureResult b = extract_features(s.cloud, paper);
    const std::uint8_t mask = kLabelCrease | kLabelJunction | kLabelEnd;
    const testing::LineQuality qa = testing::line_quality(s.cloud.points, a.labels, mask, s.creases, a.mean_density);
    const testing::LineQuality qb = testing::line_quality(s.cloud.points, b.labels, mask, s.creases, b.mean_density);
    std::cout << "  seed " << seed << ": P/R " << qa.precision << " / " << qa.recall << ", paper's pruning "
              << qb.precision << " / " << qb.recall << "\n";
    EXPECT_GT(qa.recall, 0.6);
    EXPECT_GT(qa.precision, 0.95);
    EXPECT_LT(qb.recall, 0.2);
  }
}

// Thresholds given as options: a strong jump of 90 degrees keeps no edge
// whatever tau, and the wedge's crease is lost as without the jumps.
TEST(NormalJumps, StrongThresholdIsAnOption) {
  const testing::Shape s = testing::sample_wedge(20000, 7, 140.0);
  ExtractOptions o;
  o.tuning.jump_strong = 90.0;
  const FeatureResult r = extract_features(s.cloud, o);
  const testing::LineQuality q =
      testing::line_quality(s.cloud.points, r.labels, kLabelCrease | kLabelJunction | kLabelEnd, s.creases,
                            r.mean_density);
  EXPECT_LT(q.recall, 0.2);
  ExtractOptions bad;
  bad.tuning.jump_gate = 91.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace featline
