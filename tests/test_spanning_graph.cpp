/// @file test_spanning_graph.cpp
/// The Kruskal-like minimum spanning graph with the long-cycle allowance
/// rho (paper Sec. 3.2) on hand-made graphs and against a reference.

#include "detect/neighbor_graph.h"
#include "detect/spanning_graph.h"
#include "shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <ostream>
#include <deque>
#include <set>
#include <utility>
#include <vector>

namespace featline {
/// Readable Edge values in failure messages.
inline void PrintTo(const Edge& e, std::ostream* os) { *os << '(' << e.a << ", " << e.b << ')'; }
}  // namespace featline

namespace featline {
namespace {

WeightedEdge we(int a, int b, float w) {
  return {static_cast<std::int32_t>(std::min(a, b)), static_cast<std::int32_t>(std::max(a, b)), w};
}

Edge ed(int a, int b) {
  return {static_cast<std::int32_t>(std::min(a, b)), static_cast<std::int32_t>(std::max(a, b))};
}

/// A ring 0-1-...-(n-1)-0 whose closing edge (0, n-1) is the heaviest.
std::vector<WeightedEdge> ring(int n) {
  std::vector<WeightedEdge> e;
  for (int i = 0; i + 1 < n; ++i) e.push_back(we(i, i + 1, 0.1f + 0.01f * static_cast<float>(i)));
  e.push_back(we(0, n - 1, 10.0f));
  return e;
}

TEST(MinimumSpanningGraph, ShortCycleRejectsClosingEdge) {
  const std::vector<WeightedEdge> square = {we(0, 1, 0.1f), we(1, 2, 0.2f), we(2, 3, 0.3f), we(0, 3, 0.4f)};
  const std::vector<Edge> out = minimum_spanning_graph(4, square, 10);
  EXPECT_EQ(out, (std::vector<Edge>{ed(0, 1), ed(1, 2), ed(2, 3)}));
}

TEST(MinimumSpanningGraph, LongCycleKeepsClosingEdge) {
  const std::vector<Edge> out = minimum_spanning_graph(30, ring(30), 10);
  ASSERT_EQ(out.size(), 30u);
  EXPECT_EQ(out.back(), ed(0, 29));
}

/// The allowance is on the path the pattern already holds between the end
/// points: a ring of n vertices offers a path of n - 1 edges, so its
/// closing edge is kept exactly when n - 1 > rho.
TEST(MinimumSpanningGraph, RhoBoundaryIsThePathLength) {
  EXPECT_EQ(minimum_spanning_graph(11, ring(11), 10).size(), 10u);  // path of 10 = rho: rejected
  EXPECT_EQ(minimum_spanning_graph(12, ring(12), 10).size(), 12u);  // path of 11 > rho: kept
  EXPECT_EQ(minimum_spanning_graph(3, ring(3), 1).size(), 3u);      // triangle, rho 1: path 2 > 1
  EXPECT_EQ(minimum_spanning_graph(3, ring(3), 2).size(), 2u);
}

TEST(MinimumSpanningGraph, TreeInputIsKeptWhole) {
  // Two trees on 0..6 and 7..9 (a forest); vertex 10 is isolated.
  const std::vector<WeightedEdge> forest = {we(0, 1, 0.1f), we(7, 8, 0.15f), we(1, 2, 0.2f), we(1, 3, 0.3f),
                                            we(8, 9, 0.35f), we(3, 4, 0.4f), we(4, 5, 0.5f), we(4, 6, 0.6f)};
  const std::vector<Edge> out = minimum_spanning_graph(11, forest, 3);
  std::vector<Edge> expected;
  for (const WeightedEdge& e : forest) expected.push_back({e.a, e.b});
  EXPECT_EQ(out, expected);  // in the order added
}

TEST(MinimumSpanningGraph, TakesEdgesInTheGivenOrder) {
  // Triangle: whichever edge comes last closes the short cycle and is dropped.
  EXPECT_EQ(minimum_spanning_graph(3, {we(0, 1, 0.1f), we(1, 2, 0.2f), we(0, 2, 0.3f)}, 5),
            (std::vector<Edge>{ed(0, 1), ed(1, 2)}));
  EXPECT_EQ(minimum_spanning_graph(3, {we(0, 2, 0.1f), we(0, 1, 0.2f), we(1, 2, 0.3f)}, 5),
            (std::vector<Edge>{ed(0, 2), ed(0, 1)}));
  // A repeated edge closes a cycle of length 2.
  EXPECT_EQ(minimum_spanning_graph(2, {we(0, 1, 0.1f), we(0, 1, 0.2f)}, 5), (std::vector<Edge>{ed(0, 1)}));
}

TEST(MinimumSpanningGraph, CubeEdgeGraphKeepsLongFaceCycles) {
  // The 12 edges of a cube, each subdivided into m pieces: face cycles have
  // 4 m edges. With rho < 4 m - 1 all of them close; with a larger rho the
  // result is a spanning tree.
  const int m = 10;
  std::vector<WeightedEdge> edges;
  int next = 8;
  float w = 0.0f;
  for (int i = 0; i < 8; ++i)
    for (int bit = 1; bit < 8; bit <<= 1) {
      if (i & bit) continue;
      int prev = i;
      for (int j = 1; j < m; ++j) {
        edges.push_back(we(prev, next, w += 0.001f));
        prev = next++;
      }
      edges.push_back(we(prev, i | bit, w += 0.001f));
    }
  const auto n = static_cast<std::size_t>(next);
  EXPECT_EQ(minimum_spanning_graph(n, edges, 20).size(), edges.size());
  EXPECT_EQ(minimum_spanning_graph(n, edges, 1000).size(), n - 1);
}

/// Straightforward reference: BFS for a path of at most rho edges.
std::vector<Edge> reference_msg(std::size_t n, const std::vector<WeightedEdge>& edges, int rho) {
  std::vector<std::vector<std::int32_t>> adj(n);
  std::vector<Edge> out;
  for (const WeightedEdge& e : edges) {
    std::vector<int> dist(n, -1);
    std::deque<std::int32_t> queue{e.a};
    dist[static_cast<std::size_t>(e.a)] = 0;
    bool near = false;
    while (!queue.empty() && !near) {
      const std::int32_t v = queue.front();
      queue.pop_front();
      if (dist[static_cast<std::size_t>(v)] >= rho) continue;
      for (const std::int32_t x : adj[static_cast<std::size_t>(v)]) {
        if (dist[static_cast<std::size_t>(x)] >= 0) continue;
        dist[static_cast<std::size_t>(x)] = dist[static_cast<std::size_t>(v)] + 1;
        if (x == e.b) near = true;
        queue.push_back(x);
      }
    }
    if (near) continue;
    adj[static_cast<std::size_t>(e.a)].push_back(e.b);
    adj[static_cast<std::size_t>(e.b)].push_back(e.a);
    out.push_back({e.a, e.b});
  }
  return out;
}

TEST(MinimumSpanningGraph, RandomGraphsMatchReference) {
  for (const int rho : {1, 3, 8, 25}) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      SCOPED_TRACE(::testing::Message() << "rho " << rho << " seed " << seed);
      testing::Rng rng(seed * 31 + static_cast<std::uint64_t>(rho));
      const std::size_t n = 300;
      std::set<std::pair<int, int>> seen;
      std::vector<WeightedEdge> edges;
      // Near-planar random graph: ring plus chords of limited span.
      while (edges.size() < 900) {
        const int a = static_cast<int>(rng.index(n));
        const int b = (a + 1 + static_cast<int>(rng.index(12))) % static_cast<int>(n);
        if (!seen.insert({std::min(a, b), std::max(a, b)}).second) continue;
        edges.push_back(we(a, b, static_cast<float>(rng.uniform())));
      }
      std::sort(edges.begin(), edges.end(),
                [](const WeightedEdge& x, const WeightedEdge& y) { return x.weight < y.weight; });
      EXPECT_EQ(minimum_spanning_graph(n, edges, rho), reference_msg(n, edges, rho));
    }
  }
}

TEST(MinimumSpanningGraph, EmptyInputs) {
  EXPECT_TRUE(minimum_spanning_graph(0, {}, 10).empty());
  EXPECT_TRUE(minimum_spanning_graph(5, {}, 10).empty());
}


// Points on the x axis, one every 1.0, with two pattern lines along it:
// 0-1-...-9 and 12-13-...-30, leaving 10 and 11 off the pattern.
struct GapLine {
  Points points;
  NeighborGraph graph;
  std::vector<Edge> pattern;
};

GapLine gap_line() {
  GapLine g;
  g.points = Points::Zero(31, 3);
  for (int i = 0; i < 31; ++i) g.points(i, 0) = i;
  g.graph = knn_graph(g.points, KnnOptions{2, 1});
  for (int i = 0; i + 1 < 10; ++i) g.pattern.push_back(ed(i, i + 1));
  for (int i = 12; i + 1 < 31; ++i) g.pattern.push_back(ed(i, i + 1));
  return g;
}

TEST(BridgeGaps, JoinsTwoPiecesAcrossAGap) {
  const GapLine g = gap_line();
  std::vector<Edge> out = bridge_gaps(g.graph, g.points, g.pattern, 5, 3);
  std::sort(out.begin(), out.end());
  std::vector<Edge> want = g.pattern;
  for (const Edge& e : {ed(9, 10), ed(10, 11), ed(11, 12)}) want.push_back(e);
  std::sort(want.begin(), want.end());
  EXPECT_EQ(out, want);
}

TEST(BridgeGaps, GapWiderThanTheHopLimitStays) {
  const GapLine g = gap_line();
  EXPECT_EQ(bridge_gaps(g.graph, g.points, g.pattern, 5, 2).size(), g.pattern.size());
  EXPECT_EQ(bridge_gaps(g.graph, g.points, g.pattern, 5, 0).size(), g.pattern.size());
}

TEST(BridgeGaps, NeverClosesAShortCycle) {
  // The edge 0-30 joins the two pieces into one open ring: the ends 9 and
  // 12 are 27 pattern edges apart, so the bridge closes a cycle of 30.
  GapLine g = gap_line();
  g.pattern.push_back(ed(0, 30));
  EXPECT_EQ(bridge_gaps(g.graph, g.points, g.pattern, 40, 3).size(), g.pattern.size())
      << "the pieces are within rho = 40 pattern edges of each other";
  EXPECT_EQ(bridge_gaps(g.graph, g.points, g.pattern, 20, 3).size(), g.pattern.size() + 3)
      << "27 pattern edges apart is more than rho = 20: the long cycle may close";
}

}  // namespace
}  // namespace featline
