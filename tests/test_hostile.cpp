/// @file test_hostile.cpp
/// Geometry that breaks naive code: every case either works or fails with a
/// clear error, never a crash or a NaN in the outputs of extract, enrich and
/// mesh.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>
#include <string>

#include "featline/enrich.h"
#include "featline/mesher/mesher.h"
#include "featline/extract.h"
#include "metrics.h"
#include "shapes.h"

namespace featline {
namespace {

using testing::Shape;

// Every per-point output of a result is finite and sized N.
void expect_sound(const FeatureResult& r, std::size_t n) {
  ASSERT_EQ(r.labels.size(), n);
  ASSERT_EQ(static_cast<std::size_t>(r.normals.rows()), n);
  EXPECT_TRUE(r.normals.allFinite());
  EXPECT_TRUE(r.density.allFinite());
  EXPECT_TRUE(r.curvature.allFinite());
  EXPECT_TRUE(r.crease_penalty.allFinite());
  EXPECT_TRUE(r.border_penalty.allFinite());
  EXPECT_TRUE(r.corner_penalty.allFinite());
  if (r.recovered) {
    ASSERT_EQ(static_cast<std::size_t>(r.recovery.positions.rows()), n);
    EXPECT_TRUE(r.recovery.positions.allFinite());
    for (const Points& line : r.recovery.lines) EXPECT_TRUE(line.allFinite());
    for (const Eigen::Vector3d& c : r.recovery.corners) EXPECT_TRUE(c.allFinite());
  }
}

// The points followed by `extra`, one row each.
PointCloud appended(const Points& points, const Points& extra) {
  PointCloud c;
  c.points.resize(points.rows() + extra.rows(), 3);
  c.points << points, extra;
  return c;
}

// extract, then enrich and mesh on its result: each works with finite
// outputs or throws std::invalid_argument with a message.
FeatureResult run_all(const std::string& name, const PointCloud& cloud, bool mesh = true) {
  SCOPED_TRACE(name);
  FeatureResult r;
  EXPECT_NO_THROW(r = extract_features(cloud));
  expect_sound(r, cloud.size());
  if (r.recovered) {
    EnrichOptions eo;
    eo.snap = true;
    EnrichResult e;
    EXPECT_NO_THROW(e = enrich_point_cloud(cloud, r, eo));
    EXPECT_TRUE(e.points.allFinite());
    EXPECT_TRUE(e.normals.allFinite());
    EXPECT_EQ(e.added.size(), static_cast<std::size_t>(e.points.rows()));
  }
  if (mesh) {
    try {
      const mesher::MeshResult m = mesher::mesh_point_cloud(cloud.points, r);
      EXPECT_TRUE(m.vertices.allFinite());
      for (const auto& t : m.triangles)
        for (const std::int32_t v : t) EXPECT_TRUE(v >= 0 && v < m.vertices.rows());
    } catch (const std::invalid_argument& e) {
      EXPECT_FALSE(std::string(e.what()).empty());
    }
  }
  const FeatureCounts c = count_features(r);
  std::cout << name << ": " << cloud.size() << " points, status " << (r.status == Status::Ok ? "ok" : "degenerate")
            << ", " << c.crease_points << " crease points, " << c.junctions << " junctions, " << c.border_points
            << " border points\n";
  return r;
}

TEST(Hostile, AllPointsIdentical) {
  PointCloud c;
  c.points = Points::Constant(200, 3, -7.25);
  const FeatureResult r = run_all("identical", c);
  EXPECT_EQ(r.status, Status::Degenerate);
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(count_features(r).crease_points, 0u);
  // Enrichment needs a recovery: a clear error, not a crash.
  EXPECT_THROW(enrich_point_cloud(c, r), std::invalid_argument);
}

// Subnormal coordinates with copies: the spacing underflows to 0, the
// extraction stops as degenerate before the normal jumps, and the copies'
// per-point arrays are spread back to the input without them (found by
// fuzz_extract).
TEST(Hostile, SubnormalCopiesStopBeforeTheJumps) {
  PointCloud c;
  c.points.resize(300, 3);
  for (Eigen::Index i = 0; i < 300; ++i) {
    const Eigen::Index k = i % 150;  // every point twice
    c.points.row(i) << std::ldexp(static_cast<double>(k % 10), -1070), std::ldexp(static_cast<double>(k / 10), -1070),
        std::ldexp(static_cast<double>((k * 7) % 3), -1070);
  }
  const FeatureResult r = extract_features(c);
  EXPECT_EQ(r.status, Status::Degenerate);
  EXPECT_TRUE(r.normal_jump.size() == 0 || r.normal_jump.size() == 300);
  EXPECT_EQ(r.labels.size(), 300u);
}

TEST(Hostile, TwoPointsAreRejectedClearly) {
  PointCloud c;
  c.points.resize(2, 3);
  c.points << 0, 0, 0, 1, 1, 1;
  try {
    extract_features(c);
    FAIL() << "two points were accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("more than k points"), std::string::npos) << e.what();
  }
}

TEST(Hostile, CollinearPoints) {
  PointCloud c;
  c.points.resize(1000, 3);
  for (Eigen::Index i = 0; i < 1000; ++i)
    c.points.row(i) = Eigen::RowVector3d(1, 2, -1) * (0.01 * static_cast<double>(i));
  const FeatureResult r = run_all("collinear", c);
  EXPECT_EQ(count_features(r).junctions, 0u);
}

TEST(Hostile, CoplanarGrid) {
  // A regular grid: every neighborhood is exactly flat and cospherical.
  PointCloud c;
  c.points.resize(60 * 60, 3);
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) c.points.row(i * 60 + j) = Eigen::RowVector3d(0.1 * i, 0.1 * j, 5.0);
  const FeatureResult r = run_all("grid", c);
  EXPECT_EQ(count_features(r).crease_points, 0u);
  EXPECT_GT(count_features(r).border_points, 0u);  // its rim
}

TEST(Hostile, ManyExactDuplicates) {
  // Every point of a cube five times over.
  const Shape s = testing::sample_cube_surface(6000, 31);
  PointCloud c;
  const Eigen::Index n = s.cloud.points.rows();
  c.points.resize(5 * n, 3);
  for (int k = 0; k < 5; ++k) c.points.middleRows(k * n, n) = s.cloud.points;
  const FeatureResult r = run_all("5x duplicates", c);
  const testing::FeatureQuality q =
      testing::feature_quality(Shape{c, s.creases, s.borders, s.corners, s.spacing, s.area}, r.labels, 1.5 * s.spacing);
  EXPECT_GE(q.crease.recall, 0.9);
  EXPECT_EQ(count_features(r).junctions, 8u);
}

TEST(Hostile, CopiesAmongPointsThatShareAMortonCell) {
  // A far point makes the Morton cells about 0.5 wide, so runs of a
  // hundred cube points share a code; copies of every third point follow in
  // reverse order. Each copy must take its own original's values.
  const Shape s = testing::sample_cube_surface(6000, 33);
  const Eigen::Index n = s.cloud.points.rows();
  const PointCloud base = appended(s.cloud.points, Eigen::RowVector3d(1e6, 0, 0));
  std::vector<Eigen::Index> copied;
  for (Eigen::Index i = n - 1; i >= 0; i -= 3) copied.push_back(i);
  const PointCloud with_copies = appended(base.points, base.points(copied, Eigen::all));
  const FeatureResult a = extract_features(base);
  const FeatureResult b = extract_features(with_copies);
  ASSERT_FALSE(b.timings.empty());
  EXPECT_EQ(b.timings.front().name, "duplicates");
  EXPECT_EQ(count_features(a).junctions, count_features(b).junctions);
  for (Eigen::Index i = 0; i <= n; ++i) {
    ASSERT_EQ(a.labels[static_cast<std::size_t>(i)], b.labels[static_cast<std::size_t>(i)]) << "point " << i;
    ASSERT_EQ(a.crease_penalty[i], b.crease_penalty[i]) << "point " << i;
  }
  constexpr auto kVertexBits = static_cast<std::uint8_t>(kLabelJunction | kLabelEnd);
  for (std::size_t c = 0; c < copied.size(); ++c) {
    const auto copy = static_cast<std::size_t>(n + 1) + c;
    const auto original = static_cast<std::size_t>(copied[c]);
    EXPECT_EQ(b.labels[copy], static_cast<std::uint8_t>(b.labels[original] & ~kVertexBits)) << "copy " << c;
    EXPECT_EQ(b.normals.row(static_cast<Eigen::Index>(copy)), b.normals.row(static_cast<Eigen::Index>(original)));
  }
}

TEST(Hostile, TranslatedByAMillionMatchesTheOriginal) {
  const Shape s = testing::sample_cube_surface(20000, 32, 0.1);
  PointCloud moved = s.cloud;
  const Eigen::RowVector3d shift(1e6, -2e6, 3e6);
  moved.points.rowwise() += shift;
  const FeatureResult a = extract_features(s.cloud);
  const FeatureResult b = run_all("translated by 1e6", moved, false);
  // The coordinates keep about 1e-10 relative precision there: the same
  // labels almost everywhere, the same recovered positions within 1e-6 mu.
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.labels.size(); ++i) differ += a.labels[i] != b.labels[i];
  std::cout << "  labels differing: " << differ << " of " << a.labels.size() << '\n';
  EXPECT_LE(differ, a.labels.size() / 1000);
  EXPECT_EQ(count_features(a).junctions, count_features(b).junctions);
  EXPECT_NEAR(a.mean_density, b.mean_density, 1e-6 * a.mean_density);
  ASSERT_TRUE(a.recovered && b.recovered);
  if (differ == 0) {
    const Points back = b.recovery.positions.rowwise() - shift;
    const double worst = (back - a.recovery.positions).cwiseAbs().maxCoeff();
    std::cout << "  recovered positions differ by " << worst / a.mean_density << " mu at most\n";
    EXPECT_LT(worst, 1e-3 * a.mean_density);
  }
}

TEST(Hostile, DensityVaryingTenfold) {
  // A cube whose x > 0 half is sampled ten times as densely as the rest.
  const Shape dense = testing::sample_cube_surface(60000, 33);
  const Shape sparse = testing::sample_cube_surface(6000, 34);
  std::vector<Eigen::Index> keep_dense, keep_sparse;
  for (Eigen::Index i = 0; i < dense.cloud.points.rows(); ++i)
    if (dense.cloud.points(i, 0) > 0) keep_dense.push_back(i);
  for (Eigen::Index i = 0; i < sparse.cloud.points.rows(); ++i)
    if (sparse.cloud.points(i, 0) <= 0) keep_sparse.push_back(i);
  PointCloud c;
  c.points.resize(static_cast<Eigen::Index>(keep_dense.size() + keep_sparse.size()), 3);
  Eigen::Index k = 0;
  for (const Eigen::Index i : keep_dense) c.points.row(k++) = dense.cloud.points.row(i);
  for (const Eigen::Index i : keep_sparse) c.points.row(k++) = sparse.cloud.points.row(i);
  const FeatureResult r = run_all("density 10x", c);
  const testing::FeatureQuality q =
      testing::feature_quality(Shape{c, dense.creases, dense.borders, dense.corners, sparse.spacing, dense.area},
                               r.labels, 1.5 * sparse.spacing);
  std::cout << "  crease recall " << q.crease.recall << ", precision " << q.crease.precision << '\n';
  EXPECT_GE(q.crease.recall, 0.8);
  EXPECT_GE(q.crease.precision, 0.8);
}

TEST(Hostile, FivePercentOutliers) {
  const Shape s = testing::sample_cube_surface(20000, 35);
  const Eigen::Index n = s.cloud.points.rows(), m = n / 20;
  PointCloud c;
  c.points.resize(n + m, 3);
  c.points.topRows(n) = s.cloud.points;
  std::mt19937_64 rng(36);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (Eigen::Index i = 0; i < m; ++i) {
    Eigen::RowVector3d p;
    do p = Eigen::RowVector3d(u(rng), u(rng), u(rng));
    while (p.cwiseAbs().maxCoeff() < 1.5);  // far from the surface
    c.points.row(n + i) = p;
  }
  const FeatureResult r = run_all("5% outliers", c);
  // The cube's edges are still found among its own points.
  std::vector<std::uint8_t> labels(r.labels.begin(), r.labels.begin() + n);
  const testing::FeatureQuality q = testing::feature_quality(s, labels, 1.5 * s.spacing);
  std::cout << "  crease recall " << q.crease.recall << ", precision " << q.crease.precision << '\n';
  EXPECT_GE(q.crease.recall, 0.8);
}

TEST(Hostile, IsolatedClusterOfThreePoints) {
  const Shape s = testing::sample_cube_surface(10000, 37);
  Points cluster(3, 3);
  cluster << 10, 10, 10, 10.01, 10, 10, 10, 10.01, 10;
  const PointCloud c = appended(s.cloud.points, cluster);
  const FeatureResult r = run_all("3-point cluster", c);
  EXPECT_EQ(count_features(r).junctions, 8u);
}

}  // namespace
}  // namespace featline
