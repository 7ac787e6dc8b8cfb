/// @file test_sheets.cpp
/// The separation of the sides of thin sheets in the neighbor graph
/// (detect/sheets.h): a plate one mu thick loses most of the kNN edges
/// between its two faces; surfaces without sheets (a cube, a noisy plane, a
/// small cylinder, a sphere under heavy noise) keep their edges; under noise
/// of half a spacing the plate's sides still come apart; the result is a
/// symmetric graph that does not depend on the thread count. And end to
/// end: the plate's creases are found with the separation and mostly missed
/// without it, and under noise its faces carry few crease points.

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <set>
#include <utility>
#include <vector>

#include "detect/density.h"
#include "detect/neighbor_graph.h"
#include "detect/sheets.h"
#include "featline/extract.h"
#include "metrics.h"
#include "shapes.h"

namespace featline {
namespace {

struct Cut {
  NeighborGraph graph;
  std::size_t cut = 0;
};

Cut separate(const Points& p, int threads = 0) {
  KnnOptions ko;
  ko.long_edge_factor = 4;
  const NeighborGraph g = knn_graph(p, ko);
  const Eigen::VectorXd mu = sampling_density(p, g);
  SheetOptions so;
  so.threads = threads;
  Cut c;
  c.graph = g;
  c.cut = separate_sheets(p, c.graph, mu, so);
  return c;
}

// Directed edges between the two large faces of a slab (z of opposite sign),
// both ends away from its rim.
std::size_t cross_edges(const Points& p, const NeighborGraph& g, double inner) {
  std::size_t cross = 0;
  auto interior = [&](std::int64_t i) { return std::abs(p(i, 0)) < inner && std::abs(p(i, 1)) < inner; };
  for (std::size_t i = 0; i < g.num_vertices(); ++i)
    for (const std::int32_t* j = g.begin(i); j != g.end(i); ++j)
      if (interior(static_cast<std::int64_t>(i)) && interior(*j) &&
          (p(static_cast<Eigen::Index>(i), 2) > 0) != (p(*j, 2) > 0))
        ++cross;
  return cross;
}

TEST(Sheets, ThinPlateLosesItsCrossEdges) {
  // Faces 1.5 spacings apart, about one mu: a quarter of the kNN edges of a
  // face point reach the other face.
  const testing::Shape s = testing::sample_slab(50000, 1, 1.5);
  KnnOptions ko;
  ko.long_edge_factor = 4;
  const NeighborGraph before = knn_graph(s.cloud.points, ko);
  const Cut after = separate(s.cloud.points);
  const std::size_t c0 = cross_edges(s.cloud.points, before, 0.9);
  const std::size_t c1 = cross_edges(s.cloud.points, after.graph, 0.9);
  ASSERT_GT(c0, 100000u);
  EXPECT_LT(static_cast<double>(c1), 0.25 * static_cast<double>(c0)) << c0 << " -> " << c1;
}

// Isotropic noise of `sigma_h` mean nearest-neighbor distances per axis.
Points with_noise(const Points& clean, double sigma_h, std::uint64_t seed) {
  const NeighborGraph g = knn_graph(clean, KnnOptions{1, 0, 0});
  double h = 0;
  for (std::size_t i = 0; i < g.num_vertices(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (const std::int32_t* j = g.begin(i); j != g.end(i); ++j)
      best = std::min(best, (clean.row(*j) - clean.row(static_cast<Eigen::Index>(i))).norm());
    h += best;
  }
  h /= static_cast<double>(g.num_vertices());
  Points p = clean;
  testing::Rng rng(seed);
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    for (int d = 0; d < 3; ++d) p(i, d) += sigma_h * h * rng.normal();
  return p;
}

TEST(Sheets, ThinPlateSidesApartEverywhere) {
  // In places a face point's nearest neighbors hold as many points of the
  // other face as of its own; a single plane's consensus then tilts through
  // both faces and leaves the point's cross edges. The consensus of two
  // parallel planes (and the neighbors' vote on the normal, under noise)
  // separates the sides at nearly every point: cleanly and at 0.2 h.
  const testing::Shape s = testing::sample_slab(50000, 1, 1.5);
  KnnOptions ko;
  ko.long_edge_factor = 4;
  for (double sigma_h : {0.0, 0.2}) {
    const Points p = sigma_h > 0 ? with_noise(s.cloud.points, sigma_h, 2) : s.cloud.points;
    const NeighborGraph before = knn_graph(p, ko);
    const Cut after = separate(p);
    // Sides by the clean points (noise may move a point across z = 0).
    const std::size_t c0 = cross_edges(s.cloud.points, before, 0.9);
    const std::size_t c1 = cross_edges(s.cloud.points, after.graph, 0.9);
    EXPECT_LT(static_cast<double>(c1), 0.02 * static_cast<double>(c0)) << sigma_h << ": " << c0 << " -> " << c1;
  }
}

TEST(Sheets, SurfacesWithoutSheetsKeepTheirEdges) {
  testing::SampleOptions iso;
  iso.noise_model = testing::NoiseModel::Isotropic;
  const std::vector<testing::Shape> shapes = {
      testing::sample_cube_surface(30000, 2),
      testing::sample_plane(30000, 3, 0.1, 2.0, iso),
      // radius about 10 spacings: strongly curved, but one sheet
      testing::sample_closed_cylinder(30000, 4, 0.0, 0.1, 2.0),
  };
  for (const testing::Shape& s : shapes) {
    const Cut c = separate(s.cloud.points);
    const std::size_t edges = c.graph.num_edges() + c.cut;
    EXPECT_LT(static_cast<double>(c.cut), 0.002 * static_cast<double>(edges)) << c.cut << " of " << edges;
  }
}

TEST(Sheets, SymmetricAndThreadIndependent) {
  const testing::Shape s = testing::sample_slab(20000, 5, 1.5);
  const Cut one = separate(s.cloud.points, 1);
  const Cut two = separate(s.cloud.points, 2);
  EXPECT_EQ(one.graph.offsets, two.graph.offsets);
  EXPECT_EQ(one.graph.targets, two.graph.targets);
  std::set<std::pair<std::int32_t, std::int32_t>> arcs;
  for (std::size_t i = 0; i < one.graph.num_vertices(); ++i)
    for (const std::int32_t* j = one.graph.begin(i); j != one.graph.end(i); ++j)
      arcs.emplace(static_cast<std::int32_t>(i), *j);
  for (const auto& [a, b] : arcs) EXPECT_TRUE(arcs.count({b, a})) << a << " " << b;
}

TEST(Sheets, PlateCreasesFoundEndToEnd) {
  const testing::Shape s = testing::sample_slab(50000, 1, 1.5);
  ExtractOptions on;
  on.recover = false;
  ExtractOptions off = on;
  off.tuning.separate_sheets = false;
  const FeatureResult a = extract_features(s.cloud, on);
  const FeatureResult b = extract_features(s.cloud, off);
  EXPECT_GT(a.sheet_edges_cut, 0u);
  EXPECT_EQ(b.sheet_edges_cut, 0u);
  const double tol = b.mean_density;
  const double ra = testing::feature_quality(s, a.labels, tol).crease.recall;
  const double rb = testing::feature_quality(s, b.labels, tol).crease.recall;
  EXPECT_GT(ra, 0.5);
  EXPECT_LT(rb, 0.2);
}

TEST(Sheets, NoisyPlateSidesApart) {
  // Noise of half a spacing h per axis on the plate one mu thick: its sides
  // are 6 noise deviations apart. The 1-ring's planes scatter there, and
  // the noise bound of 5 deviations keeps most cross edges; the split of the
  // 2-ring's offsets into two runs (sheets.cpp) finds both sides at nearly
  // every point.
  const testing::Shape s = testing::sample_slab(50000, 1, 1.5);
  KnnOptions ko;
  ko.long_edge_factor = 4;
  for (double sigma_h : {0.35, 0.5}) {
    const Points p = with_noise(s.cloud.points, sigma_h, 2);
    const NeighborGraph before = knn_graph(p, ko);
    const Cut after = separate(p);
    const std::size_t c0 = cross_edges(s.cloud.points, before, 0.9);
    const std::size_t c1 = cross_edges(s.cloud.points, after.graph, 0.9);
    // Without the split, 25% and 73% of them stay.
    EXPECT_LT(static_cast<double>(c1), (sigma_h < 0.4 ? 0.05 : 0.2) * static_cast<double>(c0))
        << sigma_h << ": " << c0 << " -> " << c1;
  }
}

TEST(Sheets, NoisySurfacesKeepTheirEdges) {
  // Noise alone, up to 1.4 h per axis: its offsets split into two runs about
  // 2.7 deviations apart, short of a sheet's evidence, and the few chance
  // splits have no support around them. What goes is the noise bound's
  // (sheets.cpp): about 0.02% of the edges at 0.5 h, 1% at 1.4 h.
  const testing::Shape sphere = testing::sample_sphere(50000, 3);
  for (double sigma_h : {0.5, 1.4}) {
    const Cut c = separate(with_noise(sphere.cloud.points, sigma_h, 5));
    const std::size_t edges = c.graph.num_edges() + c.cut;
    EXPECT_LT(static_cast<double>(c.cut), (sigma_h < 1 ? 0.002 : 0.015) * static_cast<double>(edges))
        << sigma_h << ": " << c.cut << " of " << edges;
  }
}

TEST(Sheets, NoisyPlateCreasesEndToEnd) {
  // The plate at 0.5 h: with most cross edges left (the 1-ring's planes
  // alone), crease points covered its faces (on the yardstick, bench/eval,
  // precision 0.03 and recall 0.25).
  const testing::Shape s = testing::sample_slab(50000, 1, 1.5);
  testing::Shape noisy = s;
  noisy.cloud.points = with_noise(s.cloud.points, 0.5, 2);
  ExtractOptions opt;
  opt.recover = false;
  const FeatureResult r = extract_features(noisy.cloud, opt);
  const testing::FeatureQuality q = testing::feature_quality(s, r.labels, r.mean_density);
  EXPECT_GT(q.crease.precision, 0.15);
  EXPECT_GT(q.crease.recall, 0.35);
}

}  // namespace
}  // namespace featline
