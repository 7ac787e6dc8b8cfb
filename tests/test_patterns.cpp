/// @file test_patterns.cpp
/// Strips and loops of a pattern, and the per-point labels (paper Sec. 3.3).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include "detect/patterns.h"
#include "shapes.h"

namespace featline {
/// Readable Edge values in failure messages.
inline void PrintTo(const Edge& e, std::ostream* os) { *os << '(' << e.a << ", " << e.b << ')'; }
}  // namespace featline

namespace featline {
namespace {

Edge ed(int a, int b) { return {static_cast<std::int32_t>(std::min(a, b)), static_cast<std::int32_t>(std::max(a, b))}; }

std::vector<Edge> path_edges(const std::vector<int>& v, bool closed) {
  std::vector<Edge> e;
  for (std::size_t i = 0; i + 1 < v.size(); ++i) e.push_back(ed(v[i], v[i + 1]));
  if (closed) e.push_back(ed(v.back(), v.front()));
  return e;
}

/// The edges a strip walks (consecutive vertices, plus last-first if closed).
std::vector<Edge> strip_edges(const Strip& s) {
  std::vector<int> v(s.vertices.begin(), s.vertices.end());
  return path_edges(v, s.closed);
}

/// Strip invariants: every pattern edge is walked exactly once; inner
/// vertices have degree 2; open strips end at vertices of degree != 2.
void expect_partition(std::size_t n, const std::vector<Edge>& pattern, const std::vector<Strip>& strips,
                      FeatureKind kind) {
  std::vector<int> deg(n, 0);
  for (const Edge& e : pattern) {
    ++deg[static_cast<std::size_t>(e.a)];
    ++deg[static_cast<std::size_t>(e.b)];
  }
  std::multiset<std::pair<int, int>> walked;
  for (const Strip& s : strips) {
    EXPECT_EQ(s.kind, kind);
    ASSERT_GE(s.vertices.size(), 2u);
    for (const Edge& e : strip_edges(s)) walked.insert({e.a, e.b});
    for (std::size_t i = 1; i + 1 < s.vertices.size(); ++i)
      EXPECT_EQ(deg[static_cast<std::size_t>(s.vertices[i])], 2) << "inner vertex " << s.vertices[i];
    if (!s.closed) {
      EXPECT_NE(deg[static_cast<std::size_t>(s.vertices.front())], 2);
      EXPECT_NE(deg[static_cast<std::size_t>(s.vertices.back())], 2);
    } else {
      // A loop either consists of degree-2 vertices only or starts at the
      // junction it returns to.
      EXPECT_TRUE(deg[static_cast<std::size_t>(s.vertices.front())] >= 2);
    }
  }
  std::multiset<std::pair<int, int>> expected;
  for (const Edge& e : pattern) expected.insert({e.a, e.b});
  EXPECT_EQ(walked, expected) << "every edge must be walked exactly once";
}

/// A strip's vertices up to direction: reversed if the last is smaller.
std::vector<std::int32_t> canonical(const Strip& s) {
  std::vector<std::int32_t> v = s.vertices;
  if (!s.closed && v.back() < v.front()) std::reverse(v.begin(), v.end());
  return v;
}

std::set<std::vector<std::int32_t>> strip_set(const std::vector<Strip>& strips) {
  std::set<std::vector<std::int32_t>> out;
  for (const Strip& s : strips) out.insert(canonical(s));
  return out;
}

TEST(DecomposeStrips, YShapeHasThreeStrips) {
  // Center 0, arms 0-1-2-3, 0-4-5-6, 0-7-8-9.
  std::vector<Edge> y;
  for (const auto& arm : {std::vector<int>{0, 1, 2, 3}, {0, 4, 5, 6}, {0, 7, 8, 9}}) {
    const std::vector<Edge> e = path_edges(arm, false);
    y.insert(y.end(), e.begin(), e.end());
  }
  const std::vector<Strip> strips = decompose_strips(10, y, FeatureKind::Crease);
  ASSERT_EQ(strips.size(), 3u);
  expect_partition(10, y, strips, FeatureKind::Crease);
  for (const Strip& s : strips) EXPECT_FALSE(s.closed);
  EXPECT_EQ(strip_set(strips), (std::set<std::vector<std::int32_t>>{{0, 1, 2, 3}, {0, 4, 5, 6}, {0, 7, 8, 9}}));
}

TEST(DecomposeStrips, SingleLoop) {
  // Loop on 5..9 within 12 vertices; starts at its smallest id toward the
  // smaller neighbor.
  const std::vector<Edge> loop = {ed(5, 6), ed(6, 7), ed(7, 8), ed(8, 9), ed(9, 5)};
  const std::vector<Strip> strips = decompose_strips(12, loop, FeatureKind::Border);
  ASSERT_EQ(strips.size(), 1u);
  EXPECT_TRUE(strips[0].closed);
  EXPECT_EQ(strips[0].kind, FeatureKind::Border);
  EXPECT_EQ(strips[0].vertices, (std::vector<std::int32_t>{5, 6, 7, 8, 9}));
  expect_partition(12, loop, strips, FeatureKind::Border);
}

TEST(DecomposeStrips, FigureEightSplitsAtTheDegreeFourJunction) {
  // Loops 0-1-2-3-0 and 0-4-5-6-0 share vertex 0.
  std::vector<Edge> eight = path_edges({0, 1, 2, 3}, true);
  const std::vector<Edge> second = path_edges({0, 4, 5, 6}, true);
  eight.insert(eight.end(), second.begin(), second.end());
  const std::vector<Strip> strips = decompose_strips(7, eight, FeatureKind::Crease);
  ASSERT_EQ(strips.size(), 2u);
  expect_partition(7, eight, strips, FeatureKind::Crease);
  std::set<std::set<std::int32_t>> sets;
  for (const Strip& s : strips) {
    EXPECT_EQ(s.vertices.front(), 0) << "a strip of the figure 8 starts at the junction";
    sets.insert(std::set<std::int32_t>(s.vertices.begin(), s.vertices.end()));
  }
  EXPECT_EQ(sets, (std::set<std::set<std::int32_t>>{{0, 1, 2, 3}, {0, 4, 5, 6}}));
}

TEST(DecomposeStrips, LollipopAndMixedComponents) {
  // Lollipop: stick 0-1, loop 1-2-3-1. Separate path 4-5-6, single edge 7-8,
  // loop 9-10-11-12.
  std::vector<Edge> p = {ed(0, 1), ed(1, 2), ed(2, 3), ed(3, 1), ed(4, 5), ed(5, 6), ed(7, 8)};
  const std::vector<Edge> loop = path_edges({9, 10, 11, 12}, true);
  p.insert(p.end(), loop.begin(), loop.end());
  const std::vector<Strip> strips = decompose_strips(14, p, FeatureKind::Crease);
  expect_partition(14, p, strips, FeatureKind::Crease);
  ASSERT_EQ(strips.size(), 5u);
  int closed = 0;
  for (const Strip& s : strips) closed += s.closed ? 1 : 0;
  EXPECT_GE(closed, 1);  // the free loop; the lollipop head may count as closed too
  const auto set = strip_set(strips);
  EXPECT_TRUE(set.count({0, 1}));
  EXPECT_TRUE(set.count({4, 5, 6}));
  EXPECT_TRUE(set.count({7, 8}));
  EXPECT_TRUE(set.count({9, 10, 11, 12}));
}

TEST(DecomposeStrips, IndependentOfEdgeOrder) {
  // A grid-like pattern with junctions, ends and a loop.
  std::vector<Edge> p;
  for (int i = 0; i < 30; ++i) p.push_back(ed(i, i + 1));
  for (int i = 31; i < 40; ++i) p.push_back(ed(i, i + 1));
  p.push_back(ed(10, 31));
  p.push_back(ed(20, 40));
  p.push_back(ed(15, 45));
  for (int i = 50; i < 59; ++i) p.push_back(ed(i, i + 1));
  p.push_back(ed(59, 50));
  const std::vector<Strip> a = decompose_strips(60, p, FeatureKind::Crease);
  expect_partition(60, p, a, FeatureKind::Crease);
  const std::vector<std::int32_t> perm = testing::random_permutation(p.size(), 3);
  std::vector<Edge> q;
  for (const std::int32_t i : perm) q.push_back(p[static_cast<std::size_t>(i)]);
  const std::vector<Strip> b = decompose_strips(60, q, FeatureKind::Crease);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].vertices, b[i].vertices) << "strip " << i;
    EXPECT_EQ(a[i].closed, b[i].closed) << "strip " << i;
  }
  // Junctions 10, 15, 20; ends 0, 30, 45: strips 0-10, 10-15, 15-20,
  // 20-30, 15-45, 10-31..40-20, and the loop.
  EXPECT_EQ(a.size(), 7u);
}

TEST(DecomposeStrips, EmptyPatternAndBadEdges) {
  EXPECT_TRUE(decompose_strips(5, {}, FeatureKind::Crease).empty());
  EXPECT_THROW(decompose_strips(5, {ed(1, 7)}, FeatureKind::Crease), std::invalid_argument);
}

TEST(ClassifyPoints, LabelBits) {
  // Crease: Y with center 0 (arms to 3, 6, 9) plus a strip 10-11-12.
  // Border: loop 12-13-14-15 (12 is on both patterns). 16, 17 are untouched.
  std::vector<Edge> crease;
  for (const auto& arm : {std::vector<int>{0, 1, 2, 3}, {0, 4, 5, 6}, {0, 7, 8, 9}, {10, 11, 12}}) {
    const std::vector<Edge> e = path_edges(arm, false);
    crease.insert(crease.end(), e.begin(), e.end());
  }
  const std::vector<Edge> border = path_edges({12, 13, 14, 15}, true);
  const std::vector<std::uint8_t> l = classify_points(18, crease, border);
  ASSERT_EQ(l.size(), 18u);
  const auto C = kLabelCrease, B = kLabelBorder, J = kLabelJunction, E = kLabelEnd;
  EXPECT_EQ(l[0], C | J);
  for (const int v : {1, 2, 4, 5, 7, 8, 11}) EXPECT_EQ(l[static_cast<std::size_t>(v)], C) << v;
  for (const int v : {3, 6, 9, 10}) EXPECT_EQ(l[static_cast<std::size_t>(v)], C | E) << v;
  EXPECT_EQ(l[12], C | E | B);
  for (const int v : {13, 14, 15}) EXPECT_EQ(l[static_cast<std::size_t>(v)], B) << v;
  EXPECT_EQ(l[16], 0);
  EXPECT_EQ(l[17], 0);
  // Border degree never makes a junction or an end.
  const std::vector<Edge> star = {ed(0, 1), ed(0, 2), ed(0, 3)};
  const std::vector<std::uint8_t> m = classify_points(4, {}, star);
  for (const std::uint8_t v : m) EXPECT_EQ(v, B);
}

}  // namespace
}  // namespace featline

// ---------------------------------------------------------------- merge_junctions

namespace featline {
namespace {

/// Points 0..m-1 along `dir` from `from`, spacing 1, appended to `pts`;
/// returns their ids.
std::vector<int> arm(std::vector<Eigen::Vector3d>& pts, Eigen::Vector3d from, const Eigen::Vector3d& dir, int m) {
  std::vector<int> ids;
  for (int i = 1; i <= m; ++i) {
    ids.push_back(static_cast<int>(pts.size()));
    pts.push_back(from + static_cast<double>(i) * dir);
  }
  return ids;
}

Points to_points(const std::vector<Eigen::Vector3d>& v) {
  Points p(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) p.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  return p;
}

std::vector<int> chain(int head, const std::vector<int>& rest) {
  std::vector<int> v{head};
  v.insert(v.end(), rest.begin(), rest.end());
  return v;
}

TEST(MergeJunctions, TwoJunctionsJoinedByAShortStripBecomeOne) {
  // A corner whose three arms meet in two junctions one unit apart:
  // 0 at the origin (arms x and y), 1 at z = 1 (arm z).
  std::vector<Eigen::Vector3d> pts = {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1)};
  const std::vector<int> ax = arm(pts, pts[0], Eigen::Vector3d::UnitX(), 10);
  const std::vector<int> ay = arm(pts, pts[0], Eigen::Vector3d::UnitY(), 10);
  const std::vector<int> az = arm(pts, pts[1], Eigen::Vector3d::UnitZ(), 10);
  const std::vector<int> ax2 = arm(pts, pts[1], Eigen::Vector3d(-1, -1, 0).normalized(), 10);
  std::vector<Edge> pattern = {ed(0, 1)};
  for (const auto& a : {chain(0, ax), chain(0, ay), chain(1, az), chain(1, ax2)})
    for (const Edge& e : path_edges(a, false)) pattern.push_back(e);
  std::sort(pattern.begin(), pattern.end());
  const Points p = to_points(pts);
  Eigen::VectorXd corner = Eigen::VectorXd::Ones(p.rows());
  corner[1] = 0.1;  // point 1 looks more like a corner: it represents the cluster
  const std::vector<Edge> merged = merge_junctions(p, pattern, corner, 2.0);
  const std::vector<std::uint8_t> labels = classify_points(pts.size(), merged, {});
  EXPECT_FALSE(labels[0] & kLabelCrease);  // the other member left the pattern
  EXPECT_TRUE(labels[1] & kLabelJunction);
  EXPECT_EQ(decompose_strips(pts.size(), merged, FeatureKind::Crease).size(), 4u);
  // The arms that ended at 0 now end at 1.
  EXPECT_TRUE(std::binary_search(merged.begin(), merged.end(), ed(1, ax.front())));
  EXPECT_TRUE(std::binary_search(merged.begin(), merged.end(), ed(1, ay.front())));
  // A shorter allowance leaves the pattern alone.
  EXPECT_EQ(merge_junctions(p, pattern, corner, 0.5), pattern);
}

TEST(MergeJunctions, DoubledStrandLosesItsLongerCopy) {
  // Junctions 0 and 1 ten units apart, joined by a straight strip and by a
  // bent copy beside it; each has one more arm.
  std::vector<Eigen::Vector3d> pts = {Eigen::Vector3d::Zero(), Eigen::Vector3d(10, 0, 0)};
  const std::vector<int> straight = arm(pts, pts[0], Eigen::Vector3d::UnitX(), 9);
  std::vector<int> bent;
  for (int i = 1; i <= 9; ++i) {
    bent.push_back(static_cast<int>(pts.size()));
    pts.push_back(Eigen::Vector3d(i, i <= 5 ? 0.1 * i : 0.1 * (10 - i), 0));
  }
  const std::vector<int> left = arm(pts, pts[0], -Eigen::Vector3d::UnitX(), 5);
  const std::vector<int> right = arm(pts, pts[1], Eigen::Vector3d::UnitX(), 5);
  std::vector<Edge> pattern;
  std::vector<int> s1 = chain(0, straight), s2 = chain(0, bent);
  s1.push_back(1);
  s2.push_back(1);
  for (const auto& a : {s1, s2, chain(0, left), chain(1, right)})
    for (const Edge& e : path_edges(a, false)) pattern.push_back(e);
  std::sort(pattern.begin(), pattern.end());
  const Points p = to_points(pts);
  const Eigen::VectorXd corner = Eigen::VectorXd::Ones(p.rows());
  const std::vector<Edge> merged = merge_junctions(p, pattern, corner, 1.0);
  const std::vector<Strip> strips = decompose_strips(pts.size(), merged, FeatureKind::Crease);
  ASSERT_EQ(strips.size(), 1u);  // left arm, straight copy, right arm
  EXPECT_EQ(strips[0].vertices.size(), 2u + 9u + 5u + 5u);
  for (int v : bent) EXPECT_EQ(std::count(strips[0].vertices.begin(), strips[0].vertices.end(), v), 0);
  // Too far apart to be one strand: both stay.
  EXPECT_EQ(merge_junctions(p, pattern, corner, 0.2), pattern);
}


// Two parallel lines 3 units apart (y = 0 and y = 3, x from -10 to 10),
// joined at x = 0 by a bent strip of 4 edges: a rung. Both lines run on
// straight through its ends, so it goes and each line is one strip again.
TEST(RemoveRungs, ShortStripBetweenTwoStraightLinesGoes) {
  std::vector<Eigen::Vector3d> pts = {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 3, 0)};
  const std::vector<int> a_left = arm(pts, pts[0], -Eigen::Vector3d::UnitX(), 10);
  const std::vector<int> a_right = arm(pts, pts[0], Eigen::Vector3d::UnitX(), 10);
  const std::vector<int> b_left = arm(pts, pts[1], -Eigen::Vector3d::UnitX(), 10);
  const std::vector<int> b_right = arm(pts, pts[1], Eigen::Vector3d::UnitX(), 10);
  std::vector<int> rung{0};
  for (const Eigen::Vector3d& q : {Eigen::Vector3d(0.5, 0.8, 0), Eigen::Vector3d(-0.4, 1.5, 0), Eigen::Vector3d(0.3, 2.2, 0)}) {
    rung.push_back(static_cast<int>(pts.size()));
    pts.push_back(q);
  }
  rung.push_back(1);
  std::vector<Edge> lines;
  for (const auto& a : {chain(0, a_left), chain(0, a_right), chain(1, b_left), chain(1, b_right)})
    for (const Edge& e : path_edges(a, false)) lines.push_back(e);
  std::vector<Edge> pattern = lines;
  for (const Edge& e : path_edges(rung, false)) pattern.push_back(e);
  std::sort(pattern.begin(), pattern.end());
  std::sort(lines.begin(), lines.end());
  const Points p = to_points(pts);
  // The rung is about 3.6 units long.
  EXPECT_EQ(remove_rungs(p, pattern, 5.0), lines);
  EXPECT_EQ(decompose_strips(pts.size(), remove_rungs(p, pattern, 5.0), FeatureKind::Crease).size(), 2u);
  // Longer than the allowance, or off: it stays.
  EXPECT_EQ(remove_rungs(p, pattern, 3.0), pattern);
  EXPECT_EQ(remove_rungs(p, pattern, 0.0), pattern);
}

// The same short strip where a line turns at one of its ends (an L there:
// a corner), or ends there (a T's stem): no rung, it stays.
TEST(RemoveRungs, CornersAndLineEndsKeepTheirStrips) {
  for (const bool turn : {true, false}) {
    SCOPED_TRACE(turn);
    std::vector<Eigen::Vector3d> pts = {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 3, 0)};
    const std::vector<int> a_left = arm(pts, pts[0], -Eigen::Vector3d::UnitX(), 10);
    const std::vector<int> a_right = arm(pts, pts[0], Eigen::Vector3d::UnitX(), 10);
    // At 1 the second line turns by 90 degrees (left arm along +y), or has one arm only.
    const std::vector<int> b_one = arm(pts, pts[1], -Eigen::Vector3d::UnitX(), 10);
    const std::vector<int> b_two = turn ? arm(pts, pts[1], Eigen::Vector3d::UnitY(), 10) : std::vector<int>{};
    std::vector<Edge> pattern = {ed(0, 1)};
    for (const auto& a : {chain(0, a_left), chain(0, a_right), chain(1, b_one)})
      for (const Edge& e : path_edges(a, false)) pattern.push_back(e);
    if (turn)
      for (const Edge& e : path_edges(chain(1, b_two), false)) pattern.push_back(e);
    std::sort(pattern.begin(), pattern.end());
    EXPECT_EQ(remove_rungs(to_points(pts), pattern, 5.0), pattern);
  }
}

// A line of 2 x 20 edges along x with a dead-end arm of 6 edges along y
// from its middle: the arm comes off the junction (the edge at it goes)
// and stays as a line of its own; an arm at least max_edges long stays on.
TEST(DetachShortBranches, ShortArmOfALineBecomesALineOfItsOwn) {
  std::vector<Eigen::Vector3d> pts = {Eigen::Vector3d::Zero()};
  const std::vector<int> left = arm(pts, pts[0], -Eigen::Vector3d::UnitX(), 20);
  const std::vector<int> right = arm(pts, pts[0], Eigen::Vector3d::UnitX(), 20);
  const std::vector<int> spur = arm(pts, pts[0], Eigen::Vector3d::UnitY(), 6);
  std::vector<Edge> pattern;
  for (const auto& a : {chain(0, left), chain(0, right), chain(0, spur)})
    for (const Edge& e : path_edges(a, false)) pattern.push_back(e);
  std::vector<Edge> want;
  for (const Edge& e : pattern)
    if (!(e == ed(0, spur[0]))) want.push_back(e);
  EXPECT_EQ(detach_short_branches(pts.size(), pattern, 10.0), want);
  const std::vector<Strip> strips = decompose_strips(pts.size(), want, FeatureKind::Crease);
  EXPECT_EQ(strips.size(), 2u);  // the line through 0, and the arm
  EXPECT_EQ(detach_short_branches(pts.size(), pattern, 6.0), pattern);
  EXPECT_EQ(detach_short_branches(pts.size(), pattern, 0.0), pattern);
}

// A line ending in a fork (one long branch, two short ones): the longer
// short one continues the line, the other comes off. A Y of short arms
// hanging off a line comes off, over two rounds. A loop through a
// junction carries the line both ways, so a spur off it comes off.
TEST(DetachShortBranches, ForksKeepOneWayOnAndTreesComeOffWhole) {
  {
    std::vector<Eigen::Vector3d> pts = {Eigen::Vector3d::Zero()};
    const std::vector<int> stem = arm(pts, pts[0], -Eigen::Vector3d::UnitX(), 20);
    const std::vector<int> a = arm(pts, pts[0], Eigen::Vector3d(1, 1, 0).normalized(), 7);
    const std::vector<int> b = arm(pts, pts[0], Eigen::Vector3d(1, -1, 0).normalized(), 5);
    std::vector<Edge> pattern;
    for (const auto& c : {chain(0, stem), chain(0, a), chain(0, b)})
      for (const Edge& e : path_edges(c, false)) pattern.push_back(e);
    std::vector<Edge> want;
    for (const Edge& e : pattern)
      if (!(e == ed(0, b[0]))) want.push_back(e);
    EXPECT_EQ(detach_short_branches(pts.size(), pattern, 10.0), want);
  }
  {
    std::vector<Eigen::Vector3d> pts = {Eigen::Vector3d::Zero()};
    const std::vector<int> left = arm(pts, pts[0], -Eigen::Vector3d::UnitX(), 20);
    const std::vector<int> right = arm(pts, pts[0], Eigen::Vector3d::UnitX(), 20);
    const std::vector<int> stem = arm(pts, pts[0], Eigen::Vector3d::UnitY(), 3);
    const int fork = stem.back();
    const std::vector<int> a = arm(pts, pts[static_cast<std::size_t>(fork)], Eigen::Vector3d(1, 1, 0).normalized(), 4);
    const std::vector<int> b = arm(pts, pts[static_cast<std::size_t>(fork)], Eigen::Vector3d(-1, 1, 0).normalized(), 3);
    std::vector<Edge> pattern;
    for (const auto& c : {chain(0, left), chain(0, right), chain(0, stem), chain(fork, a), chain(fork, b)})
      for (const Edge& e : path_edges(c, false)) pattern.push_back(e);
    const std::vector<Edge> out = detach_short_branches(pts.size(), pattern, 10.0);
    // At the fork the stem carries on and the longer arm with it, the
    // shorter one comes off; then stem and arm (7 edges) come off at 0.
    EXPECT_EQ(out.size(), pattern.size() - 2);
    EXPECT_EQ(std::count(out.begin(), out.end(), ed(0, stem[0])), 0);
    EXPECT_EQ(std::count(out.begin(), out.end(), ed(fork, b[0])), 0);
    EXPECT_EQ(decompose_strips(pts.size(), out, FeatureKind::Crease).size(), 3u);
  }
  {
    // A closed loop of 40 edges through 0 and a spur of 5 from 0.
    std::vector<Eigen::Vector3d> pts;
    std::vector<int> loop;
    for (int i = 0; i < 40; ++i) {
      const double t = 2 * 3.14159265358979323846 * i / 40.0;
      loop.push_back(static_cast<int>(pts.size()));
      pts.push_back(Eigen::Vector3d(6.4 * std::cos(t), 6.4 * std::sin(t), 0));
    }
    const std::vector<int> spur = arm(pts, pts[0], Eigen::Vector3d::UnitX(), 5);
    std::vector<Edge> pattern = path_edges(loop, true);
    for (const Edge& e : path_edges(chain(0, spur), false)) pattern.push_back(e);
    const std::vector<Edge> out = detach_short_branches(pts.size(), pattern, 10.0);
    EXPECT_EQ(out.size(), pattern.size() - 1);
    EXPECT_EQ(std::count(out.begin(), out.end(), ed(0, spur[0])), 0);
  }
}

// Short components stay on evidence of their own: a piece far from the
// line whose points jump all along stays; one whose lower quarter does not
// jump goes; one lying all along beside the line goes; the long line
// stays whatever its jumps.
TEST(KeepEvidentPieces, ShortPiecesNeedJumpsAndToBeApartFromTheLines) {
  std::vector<Eigen::Vector3d> pts = {Eigen::Vector3d::Zero()};
  const std::vector<int> line = arm(pts, pts[0], Eigen::Vector3d::UnitX(), 40);
  const int far_start = static_cast<int>(pts.size());
  pts.push_back(Eigen::Vector3d(0, 10, 0));
  const std::vector<int> far_piece = arm(pts, pts.back(), Eigen::Vector3d::UnitX(), 8);
  const int near_start = static_cast<int>(pts.size());
  pts.push_back(Eigen::Vector3d(20, 1, 0));
  const std::vector<int> near_piece = arm(pts, pts.back(), Eigen::Vector3d::UnitX(), 8);
  std::vector<Edge> pattern;
  for (const auto& c : {chain(0, line), chain(far_start, far_piece), chain(near_start, near_piece)})
    for (const Edge& e : path_edges(c, false)) pattern.push_back(e);
  const Points p = to_points(pts);
  Eigen::VectorXd jump = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(pts.size()), 0.8);
  for (int v : chain(0, line)) jump[v] = 0.0;  // the long line needs no evidence
  std::vector<Edge> without_near;
  for (const Edge& e : pattern)
    if (e.a < near_start) without_near.push_back(e);
  EXPECT_EQ(keep_evident_pieces(p, pattern, 20.0, jump, 0.5, 2.0), without_near);
  // Beside is off: the near piece has its jumps, so it stays.
  EXPECT_EQ(keep_evident_pieces(p, pattern, 20.0, jump, 0.5, 0.0), pattern);
  // A third of the far piece's points without a jump: it goes too.
  for (int k = 0; k < 3; ++k) jump[far_piece[static_cast<std::size_t>(k)]] = 0.1;
  std::vector<Edge> line_only;
  for (const Edge& e : pattern)
    if (e.a < far_start) line_only.push_back(e);
  EXPECT_EQ(keep_evident_pieces(p, pattern, 20.0, jump, 0.5, 2.0), line_only);
  // Pieces at least min_edges long are left alone.
  EXPECT_EQ(keep_evident_pieces(p, pattern, 8.0, jump, 0.5, 2.0), pattern);
}

}  // namespace
}  // namespace featline
