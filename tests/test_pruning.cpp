/// @file test_pruning.cpp
/// Pruning of short branches (paper Sec. 3.3) on hand-made patterns.
/// All cases use rho = 20: branches shallower than 10 edges are short;
/// the component filter is tested with an explicit factor and the default.

#include "detect/pruning.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <ostream>
#include <stdexcept>
#include <vector>

namespace featline {
/// Readable Edge values in failure messages.
inline void PrintTo(const Edge& e, std::ostream* os) { *os << '(' << e.a << ", " << e.b << ')'; }
}  // namespace featline

namespace featline {
namespace {

constexpr double kRho = 20.0;

/// Builds patterns vertex by vertex.
struct Builder {
  std::vector<Edge> edges;
  std::vector<WeightedEdge> weights;
  int next = 0;

  void edge(int a, int b, float w = 1.0f) {
    const auto lo = static_cast<std::int32_t>(std::min(a, b));
    const auto hi = static_cast<std::int32_t>(std::max(a, b));
    edges.push_back({lo, hi});
    weights.push_back({lo, hi, w});
  }
  /// A path of `len` new edges from vertex `from` (or from a new vertex
  /// when from < 0); returns its last vertex.
  int path(int from, int len, float w = 1.0f) {
    int prev = from < 0 ? next++ : from;
    for (int i = 0; i < len; ++i) {
      const int v = next++;
      edge(prev, v, w);
      prev = v;
    }
    return prev;
  }
  std::size_t n() const { return static_cast<std::size_t>(next); }
};

std::vector<Edge> sorted(std::vector<Edge> e) {
  std::sort(e.begin(), e.end());
  return e;
}

/// Compares edge lists and names the missing and the extra edges.
::testing::AssertionResult same_edges(const std::vector<Edge>& actual, const std::vector<Edge>& expected) {
  std::vector<Edge> a = actual, e = expected, missing, extra;
  std::sort(a.begin(), a.end());
  std::sort(e.begin(), e.end());
  std::set_difference(e.begin(), e.end(), a.begin(), a.end(), std::back_inserter(missing));
  std::set_difference(a.begin(), a.end(), e.begin(), e.end(), std::back_inserter(extra));
  if (missing.empty() && extra.empty() && a.size() == e.size()) return ::testing::AssertionSuccess();
  auto out = ::testing::AssertionFailure();
  out << actual.size() << " edges, expected " << expected.size() << "; missing:";
  for (const Edge& x : missing) out << " (" << x.a << "," << x.b << ")";
  out << "; extra:";
  for (const Edge& x : extra) out << " (" << x.a << "," << x.b << ")";
  return out;
}

std::vector<Edge> prune(const Builder& b, const PruneOptions& opt = {}) {
  const std::vector<Edge> out = prune_pattern(b.n(), b.edges, b.weights, kRho, opt);
  EXPECT_TRUE(std::is_sorted(out.begin(), out.end())) << "result must be sorted by (a, b)";
  return out;
}

TEST(PrunePattern, PathWithShortSpursBecomesThePath) {
  Builder b;
  b.path(-1, 60);  // vertices 0..60
  const std::vector<Edge> path = sorted(b.edges);
  b.path(20, 2);
  b.path(30, 3);
  b.path(40, 1);
  b.path(45, 4);
  EXPECT_TRUE(same_edges(prune(b), path));
}

TEST(PrunePattern, JunctionOfThreeLongBranchesIsKept) {
  Builder b;
  const int center = b.next++;
  b.path(center, 15);
  b.path(center, 18);
  b.path(center, 25);
  EXPECT_TRUE(same_edges(prune(b), sorted(b.edges)));
}

TEST(PrunePattern, JunctionKeepsLongBranchesAndDropsItsSpur) {
  Builder b;
  const int center = b.next++;
  b.path(center, 15);
  b.path(center, 15);
  b.path(center, 15);
  const std::vector<Edge> kept = sorted(b.edges);
  b.path(center, 3);  // a fourth, short branch
  EXPECT_TRUE(same_edges(prune(b), kept));
}

TEST(PrunePattern, SingletonEndWithSmallForkKeepsLongestPath) {
  Builder b;
  const int end = b.path(-1, 30);  // 0 .. 30
  b.path(end, 3);                  // the longer prong
  const std::vector<Edge> kept = sorted(b.edges);
  b.path(end, 2);  // the shorter prong goes
  EXPECT_TRUE(same_edges(prune(b), kept));
}

TEST(PrunePattern, ForkTieGoesToTheLighterProng) {
  for (const bool first_lighter : {true, false}) {
    SCOPED_TRACE(first_lighter);
    Builder b;
    const int end = b.path(-1, 30);
    const std::vector<Edge> stem = b.edges;
    const std::size_t before = b.edges.size();
    b.path(end, 3, first_lighter ? 0.5f : 2.0f);
    const std::vector<Edge> prong1(b.edges.begin() + static_cast<std::ptrdiff_t>(before), b.edges.end());
    const std::size_t mid = b.edges.size();
    b.path(end, 3, first_lighter ? 2.0f : 0.5f);
    const std::vector<Edge> prong2(b.edges.begin() + static_cast<std::ptrdiff_t>(mid), b.edges.end());
    std::vector<Edge> expected = stem;
    const std::vector<Edge>& lighter = first_lighter ? prong1 : prong2;
    expected.insert(expected.end(), lighter.begin(), lighter.end());
    EXPECT_TRUE(same_edges(prune(b), sorted(expected)));
  }
}

TEST(PrunePattern, LoopWithSpursKeepsTheLoop) {
  Builder b;
  const int first = b.next;
  const int last = b.path(-1, 39);
  b.edge(last, first);  // a loop of 40 edges
  const std::vector<Edge> loop = sorted(b.edges);
  b.path(first + 5, 3);
  b.path(first + 25, 2);
  EXPECT_TRUE(same_edges(prune(b), loop));
}

/// A main path plus a component of `small` edges (removed) and one of
/// `large` edges (kept) under `opt`; with min_component_factor 0 all stay.
void expect_component_filter(int small, int large, const PruneOptions& opt) {
  SCOPED_TRACE(::testing::Message() << "small " << small << " large " << large << " factor "
                                    << opt.min_component_factor);
  Builder b;
  b.path(-1, 60);
  const std::size_t before = b.edges.size();
  b.path(-1, small);
  const std::vector<Edge> tiny(b.edges.begin() + static_cast<std::ptrdiff_t>(before), b.edges.end());
  b.path(-1, large);
  const std::vector<Edge> all = sorted(b.edges);
  std::vector<Edge> expected = all;
  expected.erase(std::remove_if(expected.begin(), expected.end(),
                                [&](const Edge& e) { return std::find(tiny.begin(), tiny.end(), e) != tiny.end(); }),
                 expected.end());
  EXPECT_TRUE(same_edges(prune(b, opt), expected));
  PruneOptions keep_all = opt;
  keep_all.min_component_factor = 0.0;
  EXPECT_TRUE(same_edges(prune(b, keep_all), all));
}

TEST(PrunePattern, ShortIsolatedComponents) {
  PruneOptions quarter;
  quarter.min_component_factor = 0.25;  // components below 5 edges go
  expect_component_filter(3, 6, quarter);
  // The default factor, whatever the benchmark chose (paths: edges = longest path).
  const PruneOptions def;
  const double limit = kRho * def.min_component_factor;
  if (limit >= 2.0) {
    expect_component_filter(static_cast<int>(std::ceil(limit)) - 1, static_cast<int>(std::ceil(limit)) + 1, def);
  }
}

TEST(PrunePattern, CleanPatternsAreUnchanged) {
  Builder b;
  b.path(-1, 40);                  // a path
  const int first = b.next;        // a loop
  const int last = b.path(-1, 29);
  b.edge(last, first);
  const int c = b.next++;          // a junction of three long branches
  for (int i = 0; i < 3; ++i) b.path(c, 12);
  EXPECT_TRUE(same_edges(prune(b), sorted(b.edges)));
  EXPECT_TRUE(prune_pattern(10, {}, {}, kRho).empty());
}

TEST(PrunePattern, InvalidOptionsThrow) {
  PruneOptions bad;
  bad.branch_factor = -1.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  PruneOptions bad2;
  bad2.min_component_factor = -0.5;
  EXPECT_THROW(bad2.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace featline
