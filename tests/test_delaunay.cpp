/// @file test_delaunay.cpp
/// The Delaunay-filtered neighbor graph (paper Sec. 2.1, ALGORITHM.md Sec. 1):
/// Gabriel triangles against brute force, closed fans on a sphere, holes and
/// nearby sheets after the long-triangle filter, degenerate input,
/// determinism and invariance.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "detect/delaunay.h"
#include "detect/density.h"
#include "gabriel_reference.h"
#include "geometry/triangles.h"
#include "shapes.h"

namespace featline {
namespace {

using testing::Rng;
using Tri = std::array<std::int32_t, 3>;

Points random_points(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  Points p(static_cast<Eigen::Index>(n), 3);
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    for (Eigen::Index d = 0; d < 3; ++d) p(i, d) = rng.uniform();
  return p;
}

Tri sorted(std::int32_t a, std::int32_t b, std::int32_t c) {
  Tri t{a, b, c};
  std::sort(t.begin(), t.end());
  return t;
}

/// CSR invariants of types.h: offsets well formed, rows strictly ascending,
/// no self loops, every edge stored both ways.
void expect_csr_invariants(const NeighborGraph& g, std::size_t n) {
  ASSERT_EQ(g.offsets.size(), n + 1);
  ASSERT_EQ(g.offsets.front(), 0);
  ASSERT_EQ(static_cast<std::size_t>(g.offsets.back()), g.targets.size());
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_LE(g.offsets[i], g.offsets[i + 1]) << "vertex " << i;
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

/// Triangles ascending within and sorted, and exactly their edges in the graph.
void expect_triangles_match_graph(const DelaunayResult& r, std::size_t n) {
  EXPECT_TRUE(std::is_sorted(r.triangles.begin(), r.triangles.end()));
  EXPECT_EQ(std::adjacent_find(r.triangles.begin(), r.triangles.end()), r.triangles.end());
  std::set<std::pair<std::int32_t, std::int32_t>> edges;
  for (const Tri& t : r.triangles) {
    ASSERT_LT(t[0], t[1]);
    ASSERT_LT(t[1], t[2]);
    ASSERT_LT(static_cast<std::size_t>(t[2]), n);
    edges.insert({t[0], t[1]});
    edges.insert({t[0], t[2]});
    edges.insert({t[1], t[2]});
  }
  std::set<std::pair<std::int32_t, std::int32_t>> graph;
  for (std::size_t i = 0; i < r.graph.num_vertices(); ++i)
    for (const std::int32_t* t = r.graph.begin(i); t != r.graph.end(i); ++t)
      if (static_cast<std::int32_t>(i) < *t) graph.insert({static_cast<std::int32_t>(i), *t});
  EXPECT_EQ(edges, graph);
}

/// True when the triangles incident on v form exactly one closed cycle
/// around it: every link vertex has link degree 2 and the link is connected.
bool single_closed_fan(const std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>>& link, std::size_t v) {
  const auto& l = link[v];
  if (l.size() < 3) return false;
  std::map<std::int32_t, std::vector<std::int32_t>> adj;
  for (const auto& [a, b] : l) {
    adj[a].push_back(b);
    adj[b].push_back(a);
  }
  for (const auto& [x, nb] : adj)
    if (nb.size() != 2) return false;
  // Walk the cycle from any vertex; it must visit every link vertex.
  std::int32_t prev = -1;
  std::int32_t cur = adj.begin()->first;
  std::size_t steps = 0;
  do {
    const auto& nb = adj[cur];
    const std::int32_t next = nb[0] != prev ? nb[0] : nb[1];
    prev = cur;
    cur = next;
    ++steps;
  } while (cur != adj.begin()->first && steps <= adj.size());
  return steps == adj.size();
}

std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>> links(const DelaunayResult& r, std::size_t n) {
  std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>> link(n);
  for (const Tri& t : r.triangles)
    for (int k = 0; k < 3; ++k) link[static_cast<std::size_t>(t[k])].push_back({t[(k + 1) % 3], t[(k + 2) % 3]});
  return link;
}

double max_edge(const Points& p, const NeighborGraph& g) {
  double m = 0.0;
  for (std::size_t i = 0; i < g.num_vertices(); ++i)
    for (const std::int32_t* t = g.begin(i); t != g.end(i); ++t)
      m = std::max(m, (p.row(static_cast<Eigen::Index>(i)) - p.row(*t)).norm());
  return m;
}

DelaunayOptions gabriel_only() {
  DelaunayOptions opt;
  opt.umbrella = false;
  opt.long_triangle_filter = false;
  return opt;
}

TEST(IsGabrielReference, SmallCases) {
  // Equilateral triangle in z = 0 with circumradius 1 (centered at origin),
  // and a probe point.
  Points p(4, 3);
  p << 1, 0, 0, -0.5, std::sqrt(3.0) / 2, 0, -0.5, -std::sqrt(3.0) / 2, 0, 0, 0, 0.9;
  EXPECT_FALSE(testing::is_gabriel_reference(p, 0, 1, 2));  // probe inside the unit sphere
  p(3, 2) = 1.1;
  EXPECT_TRUE(testing::is_gabriel_reference(p, 0, 1, 2));
  p(3, 2) = 1.0;  // on the sphere: not strictly inside
  EXPECT_TRUE(testing::is_gabriel_reference(p, 0, 1, 2));
  p.row(3) = p.row(0);  // a duplicate of a vertex lies on the sphere
  EXPECT_TRUE(testing::is_gabriel_reference(p, 0, 1, 2));
  Points line(3, 3);
  line << 0, 0, 0, 1, 0, 0, 2, 0, 0;
  EXPECT_FALSE(testing::is_gabriel_reference(line, 0, 1, 2));  // degenerate
  EXPECT_THROW(testing::is_gabriel_reference(p, 0, 1, 4), std::invalid_argument);
  EXPECT_THROW(testing::is_gabriel_reference(p, 0, 1, 1), std::invalid_argument);
}

/// The library's own brute-force test (public API) agrees with the
/// reference on the triangles of the Delaunay tetrahedralization (most of
/// them Gabriel) and on random triples (nearly none).
TEST(IsGabrielReference, LibraryBruteForceAgrees) {
  const Points p = random_points(200, 41);
  DelaunayOptions all = gabriel_only();
  std::vector<Tri> triples = delaunay_graph(p, all).triangles;
  Rng rng(42);
  for (int t = 0; t < 2000; ++t) {
    const auto a = static_cast<std::int32_t>(rng.index(200));
    const auto b = static_cast<std::int32_t>((a + 1 + rng.index(199)) % 200);
    std::int32_t c = a;
    while (c == a || c == b) c = static_cast<std::int32_t>(rng.index(200));
    triples.push_back({a, b, c});
  }
  std::size_t gabriel = 0;
  for (const Tri& t : triples) {
    const bool ref = testing::is_gabriel_reference(p, t[0], t[1], t[2]);
    gabriel += ref ? 1 : 0;
    EXPECT_EQ(is_gabriel_brute_force(p, t[0], t[1], t[2]), ref) << t[0] << ' ' << t[1] << ' ' << t[2];
  }
  EXPECT_GT(gabriel, 100u);  // both answers occur
  EXPECT_GT(triples.size() - gabriel, 1000u);
}

/// Every triangle kept before the umbrella and long-triangle filters is
/// Gabriel, and every Gabriel triangle of the point set (a Gabriel triangle
/// is always a Delaunay face) is kept: all C(300, 3) triples are tested.
TEST(DelaunayGraph, GabrielTrianglesMatchBruteForce) {
  const std::size_t n = 300;
  const Points p = random_points(n, 31);
  const DelaunayResult r = delaunay_graph(p, gabriel_only());
  EXPECT_GT(r.tetrahedra, n);
  EXPECT_EQ(r.gabriel_triangles, r.triangles.size());
  EXPECT_EQ(r.umbrella_triangles, r.triangles.size());
  expect_triangles_match_graph(r, n);
  for (const Tri& t : r.triangles) EXPECT_TRUE(testing::is_gabriel_reference(p, t[0], t[1], t[2]));

  // Reference: each point's nearest others first, so that most triples are
  // rejected after a few tests; survivors are confirmed by brute force.
  std::vector<std::vector<std::int32_t>> near(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<std::pair<double, std::int32_t>> d;
    for (std::size_t j = 0; j < n; ++j)
      if (j != i)
        d.push_back({(p.row(static_cast<Eigen::Index>(i)) - p.row(static_cast<Eigen::Index>(j))).squaredNorm(),
                     static_cast<std::int32_t>(j)});
    std::sort(d.begin(), d.end());
    for (std::size_t k = 0; k < 8; ++k) near[i].push_back(d[k].second);
  }
  std::vector<Tri> expected;
  for (std::int32_t a = 0; a < static_cast<std::int32_t>(n); ++a)
    for (std::int32_t b = a + 1; b < static_cast<std::int32_t>(n); ++b)
      for (std::int32_t c = b + 1; c < static_cast<std::int32_t>(n); ++c) {
        const Eigen::Vector3d pa = p.row(a).transpose();
        const Eigen::Vector3d u = p.row(b).transpose() - pa;
        const Eigen::Vector3d v = p.row(c).transpose() - pa;
        const Eigen::Vector3d w = u.cross(v);
        const Eigen::Vector3d center =
            pa + (u.squaredNorm() * v.cross(w) + v.squaredNorm() * w.cross(u)) / (2.0 * w.squaredNorm());
        const double r2 = (center - pa).squaredNorm();
        bool inside = false;
        for (const std::int32_t q : near[static_cast<std::size_t>(a)])
          if (q != b && q != c && (p.row(q).transpose() - center).squaredNorm() < 0.999 * r2) {
            inside = true;
            break;
          }
        if (!inside && testing::is_gabriel_reference(p, a, b, c)) expected.push_back({a, b, c});
      }
  EXPECT_EQ(r.triangles.size(), expected.size());
  std::vector<Tri> missing, extra;
  std::set_difference(expected.begin(), expected.end(), r.triangles.begin(), r.triangles.end(),
                      std::back_inserter(missing));
  std::set_difference(r.triangles.begin(), r.triangles.end(), expected.begin(), expected.end(),
                      std::back_inserter(extra));
  EXPECT_TRUE(missing.empty()) << missing.size() << " Gabriel triangles missing";
  EXPECT_TRUE(extra.empty()) << extra.size() << " triangles are not Gabriel";
}

/// A densely sampled exact sphere: every vertex ends in one closed fan, no
/// point lacks a fan, no edge is longer than 4 mean spacings (the maximum
/// measured over seeds 1-4 is 3.6).
TEST(DelaunayGraph, DenseSphereHasClosedFansEverywhere) {
  const testing::Shape s = testing::sample_sphere(5000, 3);
  const DelaunayResult r = delaunay_graph(s.cloud.points);
  const std::size_t n = 5000;
  expect_csr_invariants(r.graph, n);
  expect_triangles_match_graph(r, n);
  EXPECT_EQ(r.points_without_fan, 0u);
  EXPECT_EQ(r.duplicates, 0u);
  EXPECT_FALSE(r.planar);
  // A closed surface of genus 0: 2N - 4 triangles.
  EXPECT_EQ(r.triangles.size(), 2 * n - 4);
  const auto link = links(r, n);
  std::size_t closed = 0;
  for (std::size_t v = 0; v < n; ++v) closed += single_closed_fan(link, v);
  EXPECT_EQ(closed, n);
  const double mu = sampling_density(s.cloud.points, r.graph).mean();
  EXPECT_NEAR(mu / s.spacing, 1.1, 0.1);
  EXPECT_LT(max_edge(s.cloud.points, r.graph), 4.0 * mu);
}

/// With noise (5% of the spacing along the normal) the umbrellas of
/// neighbors can disagree; measured: 4902 of 5000 vertices with one closed
/// fan and 41 points without a closed fan.
TEST(DelaunayGraph, NoisySphereIsMostlyManifold) {
  const testing::Shape s = testing::sample_sphere(5000, 3, 0.05);
  const DelaunayResult r = delaunay_graph(s.cloud.points);
  const std::size_t n = 5000;
  expect_csr_invariants(r.graph, n);
  const auto link = links(r, n);
  std::size_t closed = 0;
  for (std::size_t v = 0; v < n; ++v) {
    EXPECT_GE(r.graph.degree(v), 2) << "vertex " << v;
    closed += single_closed_fan(link, v);
  }
  EXPECT_GE(closed, 4850u);
  EXPECT_LE(r.points_without_fan, 100u);
  const double mu = sampling_density(s.cloud.points, r.graph).mean();
  EXPECT_LT(max_edge(s.cloud.points, r.graph), 4.0 * mu);
}

/// The umbrella filter closes the hole of a plane (its rim points need a
/// closed fan); the long-triangle filter opens it again.
TEST(DelaunayGraph, LongTriangleFilterReopensHole) {
  const double hole = 0.5;
  const testing::Shape s = testing::sample_plane_with_hole(3000, 4, 0.0, 2.0, hole);
  const Points& p = s.cloud.points;
  auto min_centroid_radius = [&](const DelaunayResult& r) {
    double m = 1e9;
    for (const Tri& t : r.triangles) m = std::min(m, ((p.row(t[0]) + p.row(t[1]) + p.row(t[2])) / 3.0).norm());
    return m;
  };
  DelaunayOptions no_long;
  no_long.long_triangle_filter = false;
  const DelaunayResult closed = delaunay_graph(p, no_long);
  EXPECT_TRUE(closed.planar);
  EXPECT_LT(min_centroid_radius(closed), hole - 5.0 * s.spacing);
  const DelaunayResult r = delaunay_graph(p);
  expect_csr_invariants(r.graph, 3000);
  expect_triangles_match_graph(r, 3000);
  EXPECT_GT(min_centroid_radius(r), hole - s.spacing);
  for (std::size_t i = 0; i < 3000; ++i) EXPECT_GE(r.graph.degree(i), 2) << "vertex " << i;
}

/// Two parallel square sheets 2 spacings apart: no edge joins them away from
/// their outer border. Within 3 spacings of the border the umbrella of a
/// border point can only close through the other sheet, and those edges (2
/// to 2.5 spacings) are too short for the long-triangle filter: measured 208
/// such edges, all with both end points in the border zone.
TEST(DelaunayGraph, NearbySheetsStaySeparateAwayFromTheirBorder) {
  const testing::Shape a = testing::sample_plane(2000, 5);
  const testing::Shape b = testing::sample_plane(2000, 6);
  const double h = a.spacing;
  Points p(4000, 3);
  p.topRows(2000) = a.cloud.points;
  p.bottomRows(2000) = b.cloud.points;
  p.bottomRows(2000).col(2).array() += 2.0 * h;
  const DelaunayResult r = delaunay_graph(p);
  expect_csr_invariants(r.graph, 4000);
  auto interior = [&](std::int32_t i) { return p.row(i).head<2>().cwiseAbs().maxCoeff() < 1.0 - 3.0 * h; };
  std::size_t cross = 0;
  for (std::int32_t i = 0; i < 4000; ++i)
    for (const std::int32_t* t = r.graph.begin(static_cast<std::size_t>(i));
         t != r.graph.end(static_cast<std::size_t>(i)); ++t)
      if ((i < 2000) != (*t < 2000)) {
        ++cross;
        EXPECT_FALSE(interior(i) || interior(*t)) << "edge " << i << "-" << *t << " joins the sheets";
      }
  EXPECT_LT(cross / 2, 400u);
}

/// Two concentric spheres 2 spacings apart (closed, no border): no edge
/// joins them.
TEST(DelaunayGraph, NestedSpheresStaySeparate) {
  const testing::Shape a = testing::sample_sphere(5000, 3);
  const testing::Shape b = testing::sample_sphere(5000, 4, 0.0, 1.0 + 2.0 * a.spacing);
  Points p(10000, 3);
  p.topRows(5000) = a.cloud.points;
  p.bottomRows(5000) = b.cloud.points;
  const DelaunayResult r = delaunay_graph(p);
  expect_csr_invariants(r.graph, 10000);
  for (std::int32_t i = 0; i < 5000; ++i)
    for (const std::int32_t* t = r.graph.begin(static_cast<std::size_t>(i));
         t != r.graph.end(static_cast<std::size_t>(i)); ++t)
      EXPECT_LT(*t, 5000) << "edge " << i << "-" << *t << " joins the spheres";
}

/// Runs f with stdout and stderr captured and expects both to stay empty.
template <class F>
void expect_silent(F f) {
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  f();
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
}

/// A regular 3D grid: every cube of 8 points is cospherical.
TEST(DelaunayGraph, RegularGridDoesNotCrash) {
  Points grid(6 * 6 * 6, 3);
  Eigen::Index row = 0;
  for (int x = 0; x < 6; ++x)
    for (int y = 0; y < 6; ++y)
      for (int z = 0; z < 6; ++z) grid.row(row++) << 0.25 * x, 0.25 * y, 0.25 * z;
  const std::vector<std::int32_t> perm = testing::random_permutation(216, 5);
  Points p(216, 3);
  for (Eigen::Index i = 0; i < 216; ++i) p.row(i) = grid.row(perm[static_cast<std::size_t>(i)]);
  expect_silent([&] {
    const DelaunayResult r = delaunay_graph(p);
    expect_csr_invariants(r.graph, 216);
    expect_triangles_match_graph(r, 216);
    EXPECT_GT(r.tetrahedra, 0u);
    EXPECT_FALSE(r.planar);
    for (std::size_t i = 0; i < 216; ++i) EXPECT_GE(r.graph.degree(i), 2) << "vertex " << i;
    const DelaunayResult g = delaunay_graph(p, gabriel_only());
    for (const Tri& t : g.triangles) EXPECT_TRUE(testing::is_gabriel_reference(p, t[0], t[1], t[2]));
  });
}

/// A regular 2D grid in a tilted plane: coplanar and cocircular. It is
/// triangulated in its plane; every cell gives two Gabriel triangles and
/// every grid edge is in the graph.
TEST(DelaunayGraph, CoplanarGridIsTriangulatedInItsPlane) {
  const int m = 20;
  const Eigen::Matrix3d rot = testing::random_rotation(3);
  Points p(m * m, 3);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) p.row(i * m + j) = (rot * Eigen::Vector3d(0.1 * i, 0.1 * j, 0.0)).transpose();
  expect_silent([&] {
    const DelaunayResult r = delaunay_graph(p);
    EXPECT_TRUE(r.planar);
    EXPECT_EQ(r.gabriel_triangles, static_cast<std::size_t>(2 * (m - 1) * (m - 1)));
    EXPECT_EQ(r.triangles.size(), r.gabriel_triangles);
    expect_csr_invariants(r.graph, m * m);
    expect_triangles_match_graph(r, m * m);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) {
        const auto v = static_cast<std::size_t>(i * m + j);
        if (i + 1 < m) {
          EXPECT_TRUE(std::binary_search(r.graph.begin(v), r.graph.end(v), (i + 1) * m + j));
        }
        if (j + 1 < m) {
          EXPECT_TRUE(std::binary_search(r.graph.begin(v), r.graph.end(v), i * m + j + 1));
        }
      }
  });
}

/// Exact duplicates join their representative's neighbors; the distinct
/// points give the same triangles as without the copies.
TEST(DelaunayGraph, ExactDuplicatesShareTheirRepresentativesRows) {
  const testing::Shape s = testing::sample_sphere(600, 7, 0.05);
  const Points& base = s.cloud.points;
  // Each point three times, in a shuffled order.
  const std::vector<std::int32_t> perm = testing::random_permutation(1800, 9);
  Points p(1800, 3);
  std::vector<std::int32_t> origin(1800);
  for (std::size_t i = 0; i < 1800; ++i) {
    origin[i] = perm[i] % 600;
    p.row(static_cast<Eigen::Index>(i)) = base.row(origin[i]);
  }
  DelaunayResult r;
  expect_silent([&] { r = delaunay_graph(p); });
  EXPECT_EQ(r.duplicates, 1200u);
  expect_csr_invariants(r.graph, 1800);
  // Representatives: the smallest id of each set of copies.
  std::vector<std::int32_t> rep(600, -1);
  for (std::int32_t i = 0; i < 1800; ++i)
    if (rep[static_cast<std::size_t>(origin[static_cast<std::size_t>(i)])] < 0)
      rep[static_cast<std::size_t>(origin[static_cast<std::size_t>(i)])] = i;
  for (const Tri& t : r.triangles)
    for (const std::int32_t v : t) EXPECT_EQ(rep[static_cast<std::size_t>(origin[static_cast<std::size_t>(v)])], v);
  // Rows as sets of original points: copies agree, and never contain themselves.
  for (std::size_t i = 0; i < 1800; ++i) {
    std::set<std::int32_t> row;
    for (const std::int32_t* t = r.graph.begin(i); t != r.graph.end(i); ++t) {
      EXPECT_NE(origin[static_cast<std::size_t>(*t)], origin[i]) << "copies joined";
      row.insert(origin[static_cast<std::size_t>(*t)]);
    }
    const auto ri = static_cast<std::size_t>(rep[static_cast<std::size_t>(origin[i])]);
    EXPECT_EQ(r.graph.degree(i), r.graph.degree(ri));
    EXPECT_EQ(static_cast<std::size_t>(r.graph.degree(i)), 3 * row.size());
  }
  // The same triangles as the distinct cloud alone.
  const DelaunayResult single = delaunay_graph(base);
  std::set<Tri> a, b;
  for (const Tri& t : r.triangles) a.insert(sorted(origin[t[0]], origin[t[1]], origin[t[2]]));
  for (const Tri& t : single.triangles) b.insert(t);
  EXPECT_EQ(a, b);
}

TEST(DelaunayGraph, SmallAndDegenerateInputs) {
  // A regular tetrahedron: its 4 faces, the complete graph.
  Points tet(4, 3);
  tet << 1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1;
  const DelaunayResult r4 = delaunay_graph(tet);
  EXPECT_EQ(r4.tetrahedra, 1u);
  EXPECT_EQ(r4.triangles.size(), 4u);
  EXPECT_EQ(r4.graph.num_edges(), 6u);
  EXPECT_EQ(r4.points_without_fan, 0u);
  // Three distinct points and a copy: one triangle, the copy shares its rows.
  Points three(4, 3);
  three << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0;
  const DelaunayResult r3 = delaunay_graph(three);
  ASSERT_EQ(r3.triangles.size(), 1u);
  EXPECT_EQ(r3.triangles[0], (Tri{0, 1, 2}));
  EXPECT_EQ(std::vector<std::int32_t>(r3.graph.begin(3), r3.graph.end(3)), (std::vector<std::int32_t>{0, 2}));
  // All points identical, or collinear: no triangles, no edges.
  expect_silent([] {
    const DelaunayResult same = delaunay_graph(Points::Constant(10, 3, 2.5));
    EXPECT_TRUE(same.triangles.empty());
    EXPECT_EQ(same.graph.num_vertices(), 10u);
    EXPECT_EQ(same.graph.num_edges(), 0u);
    EXPECT_EQ(same.duplicates, 9u);
    Points line(10, 3);
    for (Eigen::Index i = 0; i < 10; ++i) line.row(i) << 0.5 * static_cast<double>(i), 1.0, -2.0;
    const DelaunayResult l = delaunay_graph(line);
    EXPECT_TRUE(l.triangles.empty());
    EXPECT_EQ(l.graph.num_vertices(), 10u);
    EXPECT_EQ(l.graph.num_edges(), 0u);
  });
  // Preconditions.
  EXPECT_THROW(delaunay_graph(Points(3, 3)), std::invalid_argument);
  Points bad = random_points(10, 1);
  bad(4, 1) = std::nan("");
  EXPECT_THROW(delaunay_graph(bad), std::invalid_argument);
  DelaunayOptions opt;
  opt.long_edge_factor = 1.0;
  EXPECT_THROW(opt.validate(), std::invalid_argument);
  EXPECT_THROW(delaunay_graph(tet, opt), std::invalid_argument);
  opt = DelaunayOptions{};
  opt.threads = -1;
  EXPECT_THROW(opt.validate(), std::invalid_argument);
  opt = DelaunayOptions{};
  opt.pieces = -1;
  EXPECT_THROW(opt.validate(), std::invalid_argument);
}

/// Tiny and huge coordinates work like unit ones (the points are rescaled
/// before Qhull): scaling by powers of two gives the same result exactly.
TEST(DelaunayGraph, InvariantToScale) {
  const Points p = testing::sample_cube_surface(2000, 4, 0.1).cloud.points;
  const DelaunayResult r = delaunay_graph(p);
  for (const double scale : {std::ldexp(1.0, -900), std::ldexp(1.0, -20), std::ldexp(1.0, 20), std::ldexp(1.0, 900)}) {
    SCOPED_TRACE(scale);
    const Points ps = p * scale;
    const DelaunayResult rs = delaunay_graph(ps);
    EXPECT_EQ(rs.triangles, r.triangles);
  }
}

/// Point order and rigid motions do not change the Gabriel triangles; point
/// order does not change the final triangles either.
TEST(DelaunayGraph, InvariantToOrderAndRigidMotion) {
  const testing::Shape s = testing::sample_cube_surface(3000, 6, 0.1);
  std::vector<std::int32_t> perm;
  const PointCloud shuffled = testing::shuffle_cloud(s.cloud, 8, &perm);
  auto mapped = [&](const DelaunayResult& r) {
    std::vector<Tri> out;
    for (const Tri& t : r.triangles) out.push_back(sorted(perm[t[0]], perm[t[1]], perm[t[2]]));
    std::sort(out.begin(), out.end());
    return out;
  };
  EXPECT_EQ(mapped(delaunay_graph(shuffled.points)), delaunay_graph(s.cloud.points).triangles);
  EXPECT_EQ(mapped(delaunay_graph(shuffled.points, gabriel_only())),
            delaunay_graph(s.cloud.points, gabriel_only()).triangles);
  const testing::Shape moved =
      testing::transform_shape(s, 3.0, testing::random_rotation(11), Eigen::Vector3d(10.0, -4.0, 2.5));
  EXPECT_EQ(delaunay_graph(moved.cloud.points, gabriel_only()).triangles,
            delaunay_graph(s.cloud.points, gabriel_only()).triangles);
}

TEST(DelaunayGraph, IndependentOfThreads) {
  const testing::Shape s = testing::sample_cube_surface(4000, 8, 0.05);
  for (const int pieces : {1, 2}) {
    SCOPED_TRACE(pieces);
    DelaunayOptions one, two;
    one.threads = 1;
    two.threads = 2;
    one.pieces = two.pieces = pieces;
    const DelaunayResult a = delaunay_graph(s.cloud.points, one);
    const DelaunayResult b = delaunay_graph(s.cloud.points, two);
    EXPECT_EQ(a.triangles, b.triangles);
    EXPECT_EQ(a.graph.offsets, b.graph.offsets);
    EXPECT_EQ(a.graph.targets, b.graph.targets);
    EXPECT_EQ(a.tetrahedra, b.tetrahedra);
    EXPECT_EQ(a.gabriel_triangles, b.gabriel_triangles);
    EXPECT_EQ(a.umbrella_triangles, b.umbrella_triangles);
    EXPECT_EQ(a.points_without_fan, b.points_without_fan);
  }
}

/// Split into pieces (each with its own Qhull run), the Gabriel triangles are
/// the same as in one piece.
TEST(DelaunayGraph, PiecesFindTheSameGabrielTriangles) {
  const testing::Shape s = testing::sample_cube_surface(12000, 9, 0.05);
  DelaunayOptions opt = gabriel_only();
  opt.pieces = 1;
  const DelaunayResult one = delaunay_graph(s.cloud.points, opt);
  opt.pieces = 2;
  const DelaunayResult two = delaunay_graph(s.cloud.points, opt);
  EXPECT_EQ(one.triangles, two.triangles);
}

// Whether every edge of exactly two triangles is run both ways.
bool consistent(const Triangles& tris) {
  std::map<std::pair<std::int32_t, std::int32_t>, int> directed, undirected;
  for (const auto& t : tris)
    for (int e = 0; e < 3; ++e) {
      const std::int32_t a = t[static_cast<std::size_t>(e)], b = t[static_cast<std::size_t>((e + 1) % 3)];
      ++directed[{a, b}];
      ++undirected[{std::min(a, b), std::max(a, b)}];
    }
  for (const auto& [e, n] : undirected)
    if (n == 2 && (directed[{e.first, e.second}] != 1 || directed[{e.second, e.first}] != 1)) return false;
  return true;
}

TEST(OrientConsistently, DelaunaySphereTrianglesAgree) {
  const testing::Shape s = testing::sample_sphere(3000, 9, 0.0);
  Triangles tris = delaunay_graph(s.cloud.points).triangles;
  ASSERT_FALSE(consistent(tris));  // ascending ids: not oriented
  const Triangles before = tris;
  orient_consistently(tris);
  EXPECT_TRUE(consistent(tris));
  ASSERT_EQ(tris.size(), before.size());
  for (std::size_t t = 0; t < tris.size(); ++t) {  // the same triangles, at most flipped
    auto a = tris[t], b = before[t];
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b);
  }
  // The first triangle keeps its orientation.
  EXPECT_EQ(tris[0], before[0]);
}

TEST(OrientConsistently, NonManifoldEdgesDoNotConstrain) {
  // Three triangles on the edge 0-1 (a fin), all running it the same way.
  Triangles tris = {{0, 1, 2}, {0, 1, 3}, {0, 1, 4}};
  const Triangles before = tris;
  orient_consistently(tris);
  EXPECT_EQ(tris, before);
  // Two on one edge: the second is flipped.
  Triangles pair = {{0, 1, 2}, {0, 1, 3}};
  orient_consistently(pair);
  EXPECT_EQ(pair[0], (std::array<std::int32_t, 3>{0, 1, 2}));
  EXPECT_EQ(pair[1], (std::array<std::int32_t, 3>{0, 3, 1}));
}

}  // namespace
}  // namespace featline
