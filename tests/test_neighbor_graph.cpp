/// @file test_neighbor_graph.cpp
/// The kNN graph against brute force, its CSR invariants and determinism,
/// and the sampling density (paper Sec. 2.1, 2.2).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include "detect/density.h"
#include "detect/neighbor_graph.h"
#include "shapes.h"

namespace featline {
namespace {

using testing::Rng;

Points random_points(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  Points p(static_cast<Eigen::Index>(n), 3);
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    for (Eigen::Index d = 0; d < 3; ++d) p(i, d) = rng.uniform();
  return p;
}

/// Independent reference: the k nearest other points of each point, ordered
/// by (squared distance, id), as a sorted id list per point.
std::vector<std::vector<std::int32_t>> reference_knn(const Points& p, int k) {
  const Eigen::Index n = p.rows();
  std::vector<std::vector<std::int32_t>> out(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    std::vector<std::pair<double, std::int32_t>> d;
    for (Eigen::Index j = 0; j < n; ++j)
      if (j != i) d.emplace_back((p.row(i) - p.row(j)).squaredNorm(), static_cast<std::int32_t>(j));
    std::sort(d.begin(), d.end());
    auto& row = out[static_cast<std::size_t>(i)];
    for (int j = 0; j < k; ++j) row.push_back(d[static_cast<std::size_t>(j)].second);
    std::sort(row.begin(), row.end());
  }
  return out;
}

/// Symmetric union of directed lists as sorted adjacency sets.
std::vector<std::vector<std::int32_t>> symmetric_union(const std::vector<std::vector<std::int32_t>>& directed) {
  std::vector<std::set<std::int32_t>> s(directed.size());
  for (std::size_t i = 0; i < directed.size(); ++i)
    for (const std::int32_t j : directed[i]) {
      s[i].insert(j);
      s[static_cast<std::size_t>(j)].insert(static_cast<std::int32_t>(i));
    }
  std::vector<std::vector<std::int32_t>> out(directed.size());
  for (std::size_t i = 0; i < s.size(); ++i) out[i].assign(s[i].begin(), s[i].end());
  return out;
}

std::vector<std::vector<std::int32_t>> rows_of(const NeighborGraph& g) {
  std::vector<std::vector<std::int32_t>> out(g.num_vertices());
  for (std::size_t i = 0; i < g.num_vertices(); ++i) out[i].assign(g.begin(i), g.end(i));
  return out;
}

/// CSR invariants of types.h: offsets well formed, rows strictly ascending,
/// no self loops, every edge stored both ways.
void expect_csr_invariants(const NeighborGraph& g, std::size_t n, int min_degree) {
  ASSERT_EQ(g.offsets.size(), n + 1);
  ASSERT_EQ(g.offsets.front(), 0);
  ASSERT_EQ(static_cast<std::size_t>(g.offsets.back()), g.targets.size());
  ASSERT_EQ(g.targets.size() % 2, 0u);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_LE(g.offsets[i], g.offsets[i + 1]) << "vertex " << i;
    EXPECT_GE(g.degree(i), min_degree) << "vertex " << i;
    for (const std::int32_t* t = g.begin(i); t != g.end(i); ++t) {
      ASSERT_GE(*t, 0);
      ASSERT_LT(static_cast<std::size_t>(*t), n);
      EXPECT_NE(static_cast<std::size_t>(*t), i) << "self loop at " << i;
      if (t + 1 != g.end(i)) {
        EXPECT_LT(*t, *(t + 1)) << "row " << i << " not strictly ascending";
      }
      const auto j = static_cast<std::size_t>(*t);
      EXPECT_TRUE(std::binary_search(g.begin(j), g.end(j), static_cast<std::int32_t>(i)))
          << "edge " << i << "-" << j << " not symmetric";
    }
  }
}

void expect_sorted_rows_equal(std::vector<std::vector<std::int32_t>> a, std::vector<std::vector<std::int32_t>> b) {
  ASSERT_EQ(a.size(), b.size());
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::sort(a[i].begin(), a[i].end());
    std::sort(b[i].begin(), b[i].end());
    if (a[i] != b[i] && ++mismatches <= 5) ADD_FAILURE() << "row " << i << " differs";
  }
  EXPECT_EQ(mismatches, 0u);
}

TEST(KnnBruteForce, MatchesIndependentReference) {
  const Points p = random_points(300, 11);
  expect_sorted_rows_equal(knn_brute_force(p, 10), reference_knn(p, 10));
}

TEST(KnnGraph, RandomPointsMatchBruteForceUnion) {
  for (const int k : {1, 6, 13, 16}) {
    SCOPED_TRACE(k);
    const Points p = random_points(500, 100 + static_cast<std::uint64_t>(k));
    KnnOptions opt;
    opt.k = k;
    const NeighborGraph g = knn_graph(p, opt);
    expect_csr_invariants(g, 500, k);
    expect_sorted_rows_equal(rows_of(g), symmetric_union(knn_brute_force(p, k)));
  }
}

TEST(KnnGraph, SurfaceSampleMatchesBruteForceUnion) {
  const testing::Shape s = testing::sample_cube_surface(800, 3);
  const NeighborGraph g = knn_graph(s.cloud.points);
  expect_csr_invariants(g, 800, 13);
  expect_sorted_rows_equal(rows_of(g), symmetric_union(reference_knn(s.cloud.points, 13)));
}

/// A 3D grid with spacing 0.25 has exact distance ties (all arithmetic is
/// exact), so the result pins down tie-breaking by point id.
TEST(KnnGraph, ExactTiesOnAGridAreBrokenById) {
  Points p(6 * 6 * 6, 3);
  Eigen::Index r = 0;
  for (int x = 0; x < 6; ++x)
    for (int y = 0; y < 6; ++y)
      for (int z = 0; z < 6; ++z) p.row(r++) << 0.25 * x, 0.25 * y, 0.25 * z;
  // Shuffle so that id order differs from the grid order.
  const std::vector<std::int32_t> perm = testing::random_permutation(216, 5);
  Points q(216, 3);
  for (Eigen::Index i = 0; i < 216; ++i) q.row(i) = p.row(perm[static_cast<std::size_t>(i)]);
  for (const int k : {6, 10, 13}) {
    SCOPED_TRACE(k);
    KnnOptions opt;
    opt.k = k;
    const auto expected = reference_knn(q, k);
    expect_sorted_rows_equal(knn_brute_force(q, k), expected);
    const NeighborGraph g = knn_graph(q, opt);
    expect_csr_invariants(g, 216, k);
    expect_sorted_rows_equal(rows_of(g), symmetric_union(expected));
  }
}

TEST(KnnGraph, IndependentOfThreads) {
  const testing::Shape s = testing::sample_sphere(5000, 8);
  KnnOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const NeighborGraph a = knn_graph(s.cloud.points, one);
  const NeighborGraph b = knn_graph(s.cloud.points, two);
  EXPECT_EQ(a.offsets, b.offsets);
  EXPECT_EQ(a.targets, b.targets);
}

TEST(KnnGraph, ExactDuplicatesAreOrdinaryNeighbors) {
  const Points base = random_points(100, 21);
  Points p(100 * 3 + 20, 3);
  for (Eigen::Index i = 0; i < 100; ++i)
    for (Eigen::Index c = 0; c < 3; ++c) p.row(3 * i + c) = base.row(i);
  for (Eigen::Index c = 0; c < 20; ++c) p.row(300 + c) = base.row(7);  // 23 copies in all
  const NeighborGraph g = knn_graph(p);
  expect_csr_invariants(g, 320, 13);
  expect_sorted_rows_equal(rows_of(g), symmetric_union(reference_knn(p, 13)));
  // A copy of point 7 has 22 coincident others: its 13 neighbors are all copies.
  const auto brute = knn_brute_force(p, 13);
  for (const std::int32_t j : brute[300]) EXPECT_EQ((p.row(j) - p.row(300)).squaredNorm(), 0.0);
}

TEST(KnnGraph, InvalidArgumentsThrow) {
  const Points p = random_points(50, 1);
  for (const int k : {0, -1}) {
    KnnOptions opt;
    opt.k = k;
    EXPECT_THROW(opt.validate(), std::invalid_argument) << k;
    EXPECT_THROW(knn_graph(p, opt), std::invalid_argument) << k;
  }
  KnnOptions opt;
  opt.k = 50;  // N must exceed k
  EXPECT_THROW(knn_graph(p, opt), std::invalid_argument);
  opt.k = 49;
  EXPECT_NO_THROW(knn_graph(p, opt));
  EXPECT_THROW(knn_graph(Points(0, 3), KnnOptions{}), std::invalid_argument);
}

/// CSR graph from an undirected edge list.
NeighborGraph make_graph(std::size_t n, std::vector<std::pair<int, int>> edges) {
  std::vector<std::vector<std::int32_t>> rows(n);
  for (const auto& [a, b] : edges) {
    rows[static_cast<std::size_t>(a)].push_back(b);
    rows[static_cast<std::size_t>(b)].push_back(a);
  }
  NeighborGraph g;
  g.offsets.push_back(0);
  for (auto& r : rows) {
    std::sort(r.begin(), r.end());
    g.targets.insert(g.targets.end(), r.begin(), r.end());
    g.offsets.push_back(static_cast<std::int64_t>(g.targets.size()));
  }
  return g;
}

TEST(DropLongEdges, CutsFarOutliersOffAndKeepsTheSurface) {
  const testing::Shape s = testing::sample_plane(4000, 41, 0.05);
  const Eigen::Index n = s.cloud.points.rows();
  Points pts(n + 3, 3);
  pts.topRows(n) = s.cloud.points;
  pts.row(n) = Eigen::RowVector3d(0.1, 0.2, 0.6);  // three outliers far above the plane
  pts.row(n + 1) = Eigen::RowVector3d(-0.3, 0.1, 0.8);
  pts.row(n + 2) = Eigen::RowVector3d(-0.3, 0.12, 0.8);
  const int k = 13;
  const NeighborGraph g = knn_graph(pts, {k, 2});
  const NeighborGraph h = drop_long_edges(pts, g, k, 4.0, 2);
  ASSERT_EQ(h.num_vertices(), g.num_vertices());
  // Symmetric, a subgraph of g.
  for (std::size_t i = 0; i < h.num_vertices(); ++i)
    for (const std::int32_t* j = h.begin(i); j != h.end(i); ++j) {
      EXPECT_TRUE(std::binary_search(h.begin(static_cast<std::size_t>(*j)), h.end(static_cast<std::size_t>(*j)),
                                     static_cast<std::int32_t>(i)));
      EXPECT_TRUE(std::binary_search(g.begin(i), g.end(i), *j));
    }
  // The outliers lose their edges to the plane and keep those among themselves.
  for (Eigen::Index o = n; o < n + 3; ++o) {
    EXPECT_EQ(h.degree(static_cast<std::size_t>(o)), 2);
    for (const std::int32_t* j = h.begin(static_cast<std::size_t>(o)); j != h.end(static_cast<std::size_t>(o)); ++j)
      EXPECT_GE(*j, n);
  }
  // The plane's own edges all stay.
  std::size_t plane_g = 0, plane_h = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (const std::int32_t* j = g.begin(static_cast<std::size_t>(i)); j != g.end(static_cast<std::size_t>(i)); ++j)
      plane_g += *j < n;
    for (const std::int32_t* j = h.begin(static_cast<std::size_t>(i)); j != h.end(static_cast<std::size_t>(i)); ++j)
      plane_h += *j < n;
  }
  EXPECT_EQ(plane_h, plane_g);
  EXPECT_GT(g.degree(static_cast<std::size_t>(n)), 0);
  EXPECT_THROW(drop_long_edges(pts, g, k, 0.5), std::invalid_argument);
  EXPECT_THROW(drop_long_edges(pts.topRows(10), g, k, 4.0), std::invalid_argument);
  // Built in one pass by knn_graph, the same graph.
  const NeighborGraph fused = knn_graph(pts, {k, 2, 4.0});
  EXPECT_EQ(fused.offsets, h.offsets);
  EXPECT_EQ(fused.targets, h.targets);
  EXPECT_THROW(knn_graph(pts, {k, 2, 0.5}), std::invalid_argument);
}

// The fused drop gives drop_long_edges' graph on a cloud with many outliers
// and on a tight factor that removes surface edges too.
TEST(DropLongEdges, FusedIntoKnnGraphGivesTheSameGraph) {
  testing::Shape s = testing::sample_cube_surface(6000, 7, 0.2);
  Points& p = s.cloud.points;
  const Eigen::Index n = p.rows();
  p.conservativeResize(n + 300, 3);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (Eigen::Index i = n; i < n + 300; ++i) p.row(i) = Eigen::RowVector3d(u(rng), u(rng), u(rng));
  for (const double factor : {1.0, 1.5, 4.0}) {
    const NeighborGraph a = drop_long_edges(p, knn_graph(p, {13, 2}), 13, factor, 2);
    const NeighborGraph b = knn_graph(p, {13, 1, factor});
    EXPECT_EQ(a.offsets, b.offsets) << factor;
    EXPECT_EQ(a.targets, b.targets) << factor;
    if (factor == 1.0) {
      EXPECT_LT(b.num_edges(), knn_graph(p, {13, 2}).num_edges());
    }
  }
}

TEST(SamplingDensity, StarGraphMeans) {
  Points p(4, 3);
  p << 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3;
  const Eigen::VectorXd mu = sampling_density(p, make_graph(4, {{0, 1}, {0, 2}, {0, 3}}));
  ASSERT_EQ(mu.size(), 4);
  EXPECT_DOUBLE_EQ(mu[0], 2.0);  // (1 + 2 + 3) / 3
  EXPECT_DOUBLE_EQ(mu[1], 1.0);
  EXPECT_DOUBLE_EQ(mu[2], 2.0);
  EXPECT_DOUBLE_EQ(mu[3], 3.0);
}

/// Regular planar grid of spacing h: with k = 4 every point at least two
/// rows inside has exactly its 4 axis neighbors (boundary points reach at
/// most one row in), so mu = h; with k = 8 points three rows inside have
/// the 4 axis and 4 diagonal neighbors, mu = h (1 + sqrt 2) / 2.
TEST(SamplingDensity, RegularGridEqualsSpacing) {
  const int m = 12;
  const double h = 0.25;
  Points p(m * m, 3);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) p.row(i * m + j) << h * i, h * j, 0.0;
  for (const int k : {4, 8}) {
    SCOPED_TRACE(k);
    KnnOptions opt;
    opt.k = k;
    const Eigen::VectorXd mu = sampling_density(p, knn_graph(p, opt));
    const int margin = k == 4 ? 2 : 3;
    const double expected = k == 4 ? h : h * (1.0 + std::sqrt(2.0)) / 2.0;
    for (int i = margin; i < m - margin; ++i)
      for (int j = margin; j < m - margin; ++j) EXPECT_NEAR(mu[i * m + j], expected, 1e-12 * h);
    // Boundary points see farther neighbors.
    EXPECT_GT(mu[0], expected);
  }
}

TEST(SamplingDensity, FloorForCoincidentPoints) {
  // 0 and 1 coincide and only see each other; the chain 2-3-4-5 has edge
  // lengths 1, 2, 2 (mu = 1, 1.5, 2, 2); the pair 6-7 is 4 apart (mu = 4).
  Points p(8, 3);
  p << 5, 5, 5, 5, 5, 5,                   // 0, 1
      0, 0, 0, 1, 0, 0, 3, 0, 0, 5, 0, 0,  // 2..5
      0, 9, 0, 4, 9, 0;                    // 6, 7
  const NeighborGraph g = make_graph(8, {{0, 1}, {2, 3}, {3, 4}, {4, 5}, {6, 7}});
  const Eigen::VectorXd mu = sampling_density(p, g);
  // Positive values 1, 1.5, 2, 2, 4, 4: both middle ones are 2, so the
  // median is 2 whichever convention is used.
  EXPECT_DOUBLE_EQ(mu[2], 1.0);
  EXPECT_DOUBLE_EQ(mu[3], 1.5);
  EXPECT_DOUBLE_EQ(mu[4], 2.0);
  EXPECT_DOUBLE_EQ(mu[5], 2.0);
  EXPECT_DOUBLE_EQ(mu[6], 4.0);
  EXPECT_DOUBLE_EQ(mu[0], 1e-3 * 2.0);
  EXPECT_DOUBLE_EQ(mu[1], 1e-3 * 2.0);
}

TEST(SamplingDensity, AllCoincidentGivesZero) {
  Points p = Points::Constant(20, 3, 0.5);
  const Eigen::VectorXd mu = sampling_density(p, knn_graph(p));
  ASSERT_EQ(mu.size(), 20);
  EXPECT_EQ(mu.cwiseAbs().maxCoeff(), 0.0);
}

TEST(SamplingDensity, SizeMismatchThrows) {
  const Points p = random_points(30, 2);
  const NeighborGraph g = knn_graph(p);
  EXPECT_THROW(sampling_density(p.topRows(29), g), std::invalid_argument);
}

TEST(SamplingDensity, ScalesWithInput) {
  const testing::Shape s = testing::sample_plane(2000, 4);
  const NeighborGraph g = knn_graph(s.cloud.points);
  const Eigen::VectorXd mu = sampling_density(s.cloud.points, g);
  const Points scaled = 8.0 * s.cloud.points;
  const Eigen::VectorXd mu8 = sampling_density(scaled, g);
  EXPECT_LT((mu8 - 8.0 * mu).cwiseAbs().maxCoeff(), 1e-12);
  // Mean over 13+ nearest neighbors of a uniform sample is of order the spacing.
  const double mean = mu.mean() / s.spacing;
  std::cout << "plane mean density / spacing = " << mean << "\n";
  EXPECT_GT(mean, 1.0);
  EXPECT_LT(mean, 2.5);
}

}  // namespace
}  // namespace featline
