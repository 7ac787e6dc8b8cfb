/// @file test_mesh_check.cpp
/// The mesher's mesh validity checker.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "featline/mesher/check.h"

namespace featline::mesher {
namespace {

Points make_points(const std::vector<std::array<double, 3>>& p) {
  Points out(static_cast<Eigen::Index>(p.size()), 3);
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int a = 0; a < 3; ++a) out(static_cast<Eigen::Index>(i), a) = p[i][static_cast<std::size_t>(a)];
  return out;
}

// Outward-oriented unit corner tetrahedron shifted by x0 along x.
void add_tetrahedron(std::vector<std::array<double, 3>>& p, Triangles& t, double x0 = 0) {
  const auto b = static_cast<std::int32_t>(p.size());
  p.insert(p.end(), {{x0, 0, 0}, {x0 + 1, 0, 0}, {x0, 1, 0}, {x0, 0, 1}});
  t.insert(t.end(), {{b, b + 2, b + 1}, {b, b + 1, b + 3}, {b, b + 3, b + 2}, {b + 1, b + 2, b + 3}});
}

// Unit icosahedron subdivided `levels` times (20 * 4^levels triangles).
void icosphere(int levels, Points* pos, Triangles* tris) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> v = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                                    {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  for (auto& x : v) x.normalize();
  Triangles t = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<std::int32_t, std::int32_t>, std::int32_t> mid;
    const auto midpoint = [&](std::int32_t a, std::int32_t b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[static_cast<std::size_t>(a)] + v[static_cast<std::size_t>(b)]).normalized());
      const auto id = static_cast<std::int32_t>(v.size() - 1);
      mid.emplace(key, id);
      return id;
    };
    Triangles next;
    next.reserve(4 * t.size());
    for (const auto& f : t) {
      const std::int32_t ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
      next.insert(next.end(), {{f[0], ab, ca}, {f[1], bc, ab}, {f[2], ca, bc}, {ab, bc, ca}});
    }
    t = std::move(next);
  }
  pos->resize(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) pos->row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  *tris = std::move(t);
}

bool has_problem(const MeshCheck& c, const std::string& line) {
  for (const auto& p : c.problems)
    if (p == line) return true;
  return false;
}

std::string problems_of(const MeshCheck& c) {
  std::string s;
  for (const auto& p : c.problems) s += p + "; ";
  return s;
}

TEST(MeshCheck, EmptyMeshIsValid) {
  const MeshCheck c = check_mesh(Points(0, 3), {});
  EXPECT_EQ(c.vertices, 0u);
  EXPECT_EQ(c.triangles, 0u);
  EXPECT_EQ(c.components, 0u);
  EXPECT_EQ(c.euler, 0);
  EXPECT_TRUE(c.problems.empty());
}

TEST(MeshCheck, Tetrahedron) {
  std::vector<std::array<double, 3>> p;
  Triangles t;
  add_tetrahedron(p, t);
  const MeshCheck c = check_mesh(make_points(p), t);
  EXPECT_EQ(c.vertices, 4u);
  EXPECT_EQ(c.unused_vertices, 0u);
  EXPECT_EQ(c.triangles, 4u);
  EXPECT_EQ(c.edges, 6u);
  EXPECT_EQ(c.border_edges, 0u);
  EXPECT_EQ(c.border_loops, 0u);
  EXPECT_EQ(c.components, 1u);
  EXPECT_EQ(c.euler, 2);
  EXPECT_TRUE(c.closed());
  EXPECT_TRUE(c.manifold());
  EXPECT_EQ(c.inconsistent_edges, 0u);
  EXPECT_EQ(c.degenerate, 0u);
  EXPECT_EQ(c.folded, 0u);
  EXPECT_EQ(c.intersecting, 0u);
  EXPECT_EQ(c.min_angle_below_20, 0u);
  EXPECT_NEAR(c.min_angle_deg, 45.0, 1e-9);
  EXPECT_TRUE(c.problems.empty()) << problems_of(c);
}

TEST(MeshCheck, Octahedron) {
  const Points pos = make_points({{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}});
  const Triangles t = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  const MeshCheck c = check_mesh(pos, t);
  EXPECT_EQ(c.vertices, 6u);
  EXPECT_EQ(c.edges, 12u);
  EXPECT_EQ(c.triangles, 8u);
  EXPECT_EQ(c.euler, 2);
  EXPECT_TRUE(c.closed());
  EXPECT_EQ(c.components, 1u);
  EXPECT_NEAR(c.min_angle_deg, 60.0, 1e-9);
  EXPECT_TRUE(c.problems.empty()) << problems_of(c);
}

TEST(MeshCheck, OpenSquare) {
  const Points pos = make_points({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
  const MeshCheck c = check_mesh(pos, {{0, 1, 2}, {0, 2, 3}});
  EXPECT_EQ(c.vertices, 4u);
  EXPECT_EQ(c.edges, 5u);
  EXPECT_EQ(c.border_edges, 4u);
  EXPECT_EQ(c.border_loops, 1u);
  EXPECT_EQ(c.components, 1u);
  EXPECT_EQ(c.euler, 1);
  EXPECT_FALSE(c.closed());
  EXPECT_TRUE(c.manifold());
  EXPECT_NEAR(c.min_angle_deg, 45.0, 1e-9);
  EXPECT_TRUE(c.problems.empty()) << problems_of(c);
}

TEST(MeshCheck, SquareWithHole) {
  // 4 x 4 cells, the middle 2 x 2 removed; the center vertex is unused.
  const int n = 4;
  std::vector<std::array<double, 3>> p;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) p.push_back({double(j), double(i), 0});
  Triangles t;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i >= 1 && i <= 2 && j >= 1 && j <= 2) continue;
      const std::int32_t a = i * (n + 1) + j, b = a + 1, d = a + n + 1, e = d + 1;
      t.push_back({a, b, e});
      t.push_back({a, e, d});
    }
  const MeshCheck c = check_mesh(make_points(p), t);
  EXPECT_EQ(c.vertices, 24u);
  EXPECT_EQ(c.unused_vertices, 1u);
  EXPECT_EQ(c.triangles, 24u);
  EXPECT_EQ(c.edges, 48u);
  EXPECT_EQ(c.border_edges, 24u);
  EXPECT_EQ(c.border_loops, 2u);
  EXPECT_EQ(c.components, 1u);
  EXPECT_EQ(c.euler, 0);
  EXPECT_TRUE(c.problems.empty()) << problems_of(c);
}

TEST(MeshCheck, TwoDisjointTetrahedra) {
  std::vector<std::array<double, 3>> p;
  Triangles t;
  add_tetrahedron(p, t);
  add_tetrahedron(p, t, 3.0);
  const MeshCheck c = check_mesh(make_points(p), t);
  EXPECT_EQ(c.vertices, 8u);
  EXPECT_EQ(c.edges, 12u);
  EXPECT_EQ(c.components, 2u);
  EXPECT_EQ(c.euler, 4);
  EXPECT_TRUE(c.closed());
  EXPECT_TRUE(c.problems.empty()) << problems_of(c);
}

TEST(MeshCheck, NonManifoldEdge) {
  const Points pos = make_points({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}});
  const MeshCheck c = check_mesh(pos, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
  EXPECT_EQ(c.edges, 7u);
  EXPECT_EQ(c.border_edges, 6u);
  EXPECT_EQ(c.non_manifold_edges, 1u);
  // Vertices 0 and 1 have three border edges each.
  EXPECT_EQ(c.non_manifold_vertices, 2u);
  EXPECT_EQ(c.components, 1u);
  EXPECT_FALSE(c.manifold());
  EXPECT_TRUE(has_problem(c, "1 non-manifold edge (first: 0-1)")) << problems_of(c);
  EXPECT_TRUE(has_problem(c, "2 non-manifold vertices (first: 0)")) << problems_of(c);
  EXPECT_EQ(c.problems.size(), 2u) << problems_of(c);
}

TEST(MeshCheck, BowTie) {
  const Points pos = make_points({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}});
  const MeshCheck c = check_mesh(pos, {{0, 1, 2}, {0, 3, 4}});
  EXPECT_EQ(c.non_manifold_edges, 0u);
  EXPECT_EQ(c.non_manifold_vertices, 1u);
  EXPECT_EQ(c.border_edges, 6u);
  EXPECT_EQ(c.border_loops, 2u);
  EXPECT_EQ(c.components, 2u);
  EXPECT_EQ(c.euler, 1);
  EXPECT_FALSE(c.manifold());
  ASSERT_EQ(c.problems.size(), 1u) << problems_of(c);
  EXPECT_EQ(c.problems[0], "1 non-manifold vertex (first: 0)");
}

TEST(MeshCheck, TwoConesTouchingAtATip) {
  // Two closed tetrahedra sharing vertex 0: two closed fans around it.
  std::vector<std::array<double, 3>> p;
  Triangles t;
  add_tetrahedron(p, t);
  p.insert(p.end(), {{-1, 0, 0}, {0, -1, 0}, {0, 0, -1}});  // 1, 2, 3 mirrored through 0
  const auto mirror = [](std::int32_t v) { return v == 0 ? 0 : v + 3; };
  for (std::size_t f = 0; f < 4; ++f) t.push_back({mirror(t[f][0]), mirror(t[f][2]), mirror(t[f][1])});
  const MeshCheck c = check_mesh(make_points(p), t);
  EXPECT_EQ(c.vertices, 7u);
  EXPECT_EQ(c.edges, 12u);
  EXPECT_TRUE(c.closed());
  EXPECT_EQ(c.components, 2u);
  EXPECT_EQ(c.euler, 3);
  EXPECT_EQ(c.non_manifold_edges, 0u);
  EXPECT_EQ(c.non_manifold_vertices, 1u);
  EXPECT_EQ(c.inconsistent_edges, 0u);
  EXPECT_EQ(c.intersecting, 0u);
  ASSERT_EQ(c.problems.size(), 1u) << problems_of(c);
  EXPECT_EQ(c.problems[0], "1 non-manifold vertex (first: 0)");
}

TEST(MeshCheck, FlippedTriangle) {
  std::vector<std::array<double, 3>> p;
  Triangles t;
  add_tetrahedron(p, t);
  std::swap(t[3][1], t[3][2]);  // (1, 3, 2)
  const MeshCheck c = check_mesh(make_points(p), t);
  EXPECT_EQ(c.inconsistent_edges, 3u);
  EXPECT_EQ(c.folded, 0u);  // inconsistent edges are not tested for folds
  EXPECT_TRUE(c.closed());
  EXPECT_TRUE(c.manifold());
  EXPECT_EQ(c.euler, 2);
  ASSERT_EQ(c.problems.size(), 1u) << problems_of(c);
  EXPECT_EQ(c.problems[0], "3 inconsistently oriented edges (first: 1-2)");
}

TEST(MeshCheck, CollinearTriangleIsDegenerate) {
  const Points pos = make_points({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}});
  const MeshCheck c = check_mesh(pos, {{0, 1, 3}, {0, 2, 1}});
  EXPECT_EQ(c.degenerate, 1u);
  EXPECT_NEAR(c.min_angle_deg, 45.0, 1e-9);  // of the other triangle
  EXPECT_EQ(c.edges, 5u);
  EXPECT_EQ(c.intersecting, 0u);
  ASSERT_EQ(c.problems.size(), 1u) << problems_of(c);
  EXPECT_EQ(c.problems[0], "1 degenerate triangle (first: 1)");
}

TEST(MeshCheck, RepeatedIdsAreDegenerate) {
  const Points pos = make_points({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}});
  const MeshCheck c = check_mesh(pos, {{0, 1, 2}, {2, 2, 3}, {1, 1, 1}});
  EXPECT_EQ(c.triangles, 3u);
  EXPECT_EQ(c.vertices, 4u);
  EXPECT_EQ(c.degenerate, 2u);
  EXPECT_EQ(c.edges, 3u);  // repeated-id triangles add no edges
  EXPECT_EQ(c.border_edges, 3u);
  EXPECT_EQ(c.border_loops, 1u);
  EXPECT_EQ(c.non_manifold_vertices, 0u);
  ASSERT_EQ(c.problems.size(), 1u) << problems_of(c);
  EXPECT_EQ(c.problems[0], "2 degenerate triangles (first: 1)");
}

TEST(MeshCheck, SmallAngle) {
  const Points pos = make_points({{0, 0, 0}, {1, 0, 0}, {0.5, 0.001, 0}});
  const double angle = std::atan(0.002) * 180.0 / std::acos(-1.0);  // ~0.115 degrees
  const MeshCheck c = check_mesh(pos, {{0, 1, 2}});
  EXPECT_EQ(c.degenerate, 1u);
  EXPECT_EQ(c.min_angle_deg, 0.0);  // no non-degenerate triangle
  CheckOptions opt;
  opt.min_angle_deg = 0.1;
  const MeshCheck d = check_mesh(pos, {{0, 1, 2}}, opt);
  EXPECT_EQ(d.degenerate, 0u);
  EXPECT_EQ(d.min_angle_below_20, 1u);
  EXPECT_NEAR(d.min_angle_deg, angle, 1e-9);
  EXPECT_TRUE(d.problems.empty()) << problems_of(d);
}

TEST(MeshCheck, FoldedPair) {
  // The second triangle is folded back over the first (about 177 degrees).
  const Points folded = make_points({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, 0.9, 0.05}});
  const Triangles t = {{0, 1, 2}, {1, 0, 3}};
  const MeshCheck c = check_mesh(folded, t);
  EXPECT_EQ(c.folded, 1u);
  EXPECT_EQ(c.inconsistent_edges, 0u);
  ASSERT_EQ(c.problems.size(), 1u) << problems_of(c);
  EXPECT_EQ(c.problems[0], "1 folded edge (first: 0-1)");

  CheckOptions opt;
  opt.fold_angle_deg = 179.0;
  EXPECT_EQ(check_mesh(folded, t, opt).folded, 0u);

  const Points open = make_points({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -0.9, 0.05}});
  const MeshCheck d = check_mesh(open, t);
  EXPECT_EQ(d.folded, 0u);
  EXPECT_TRUE(d.problems.empty()) << problems_of(d);
}

// Triangle 0 in the plane z = 0, triangle 1 given, no shared vertex.
MeshCheck check_pair(const std::array<double, 3>& a, const std::array<double, 3>& b, const std::array<double, 3>& c,
                     const CheckOptions& opt = {}) {
  return check_mesh(make_points({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, a, b, c}), {{0, 1, 2}, {3, 4, 5}}, opt);
}

TEST(MeshCheck, IntersectingPair) {
  const MeshCheck c = check_pair({0.5, 0.2, -1}, {0.5, 0.2, 1}, {0.5, 1.0, 0});
  EXPECT_EQ(c.intersecting, 1u);
  EXPECT_EQ(c.components, 2u);
  ASSERT_EQ(c.problems.size(), 1u) << problems_of(c);
  EXPECT_EQ(c.problems[0], "1 intersecting triangle pair (first: 0 and 1)");

  CheckOptions off;
  off.self_intersections = false;
  const MeshCheck d = check_pair({0.5, 0.2, -1}, {0.5, 0.2, 1}, {0.5, 1.0, 0}, off);
  EXPECT_EQ(d.intersecting, 0u);
  EXPECT_TRUE(d.problems.empty()) << problems_of(d);
}

TEST(MeshCheck, NearMissPair) {
  // Crosses the plane of triangle 0 about 7e-7 beyond its hypotenuse x + y = 2.
  const MeshCheck c = check_pair({1.4, 0.600001, -1}, {1.4, 0.600001, 1}, {1.4, 1.0, 0});
  EXPECT_EQ(c.intersecting, 0u);
  EXPECT_TRUE(c.problems.empty()) << problems_of(c);
}

TEST(MeshCheck, TouchingPairsCountAsIntersecting) {
  // An edge through a point of the hypotenuse.
  EXPECT_EQ(check_pair({1.5, 0.5, -1}, {1.5, 0.5, 1}, {1.5, 1.0, 0}).intersecting, 1u);
  // A vertex on the face.
  EXPECT_EQ(check_pair({0.5, 0.5, 0}, {1, 0.5, 1}, {0.5, 1, 1}).intersecting, 1u);
}

TEST(MeshCheck, CoplanarPairs) {
  EXPECT_EQ(check_pair({0.5, 0.5, 0}, {3, 0.5, 0}, {0.5, 3, 0}).intersecting, 1u);      // overlapping
  EXPECT_EQ(check_pair({0.2, 0.2, 0}, {0.6, 0.2, 0}, {0.2, 0.6, 0}).intersecting, 1u);  // inside
  EXPECT_EQ(check_pair({3, 3, 0}, {4, 3, 0}, {3, 4, 0}).intersecting, 0u);              // apart
  EXPECT_EQ(check_pair({1.1, 1.1, 0}, {3, 1.1, 0}, {1.1, 3, 0}).intersecting, 0u);      // beyond the hypotenuse
}

TEST(MeshCheck, AdjacentTrianglesAreNotTested) {
  // Two triangles through each other that share vertex 0 are not counted.
  const Points pos = make_points({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {1, 0.5, -1}, {1, 0.5, 1}});
  const MeshCheck c = check_mesh(pos, {{0, 1, 2}, {0, 3, 4}});
  EXPECT_EQ(c.intersecting, 0u);
}

TEST(MeshCheck, LargeSphere) {
  Points pos;
  Triangles t;
  icosphere(5, &pos, &t);
  const MeshCheck c = check_mesh(pos, t);
  EXPECT_EQ(c.triangles, 20480u);
  EXPECT_EQ(c.vertices, 10242u);
  EXPECT_EQ(c.edges, 30720u);
  EXPECT_EQ(c.euler, 2);
  EXPECT_TRUE(c.closed());
  EXPECT_TRUE(c.manifold());
  EXPECT_EQ(c.components, 1u);
  EXPECT_EQ(c.intersecting, 0u);
  EXPECT_EQ(c.min_angle_below_20, 0u);
  EXPECT_GT(c.min_angle_deg, 50.0);
  EXPECT_TRUE(c.problems.empty()) << problems_of(c);

  // Vertex 0 pushed through the sphere: its fan crosses the far side.
  pos.row(0) *= -1.2;
  const MeshCheck d = check_mesh(pos, t);
  EXPECT_GT(d.intersecting, 0u);
  EXPECT_EQ(d.euler, 2);
  ASSERT_FALSE(d.problems.empty());
  EXPECT_NE(d.problems.back().find("intersecting triangle pair"), std::string::npos) << problems_of(d);
}

// list_problems names the triangles of each problem, and only those.
TEST(MeshCheck, ListsTheProblemTriangles) {
  CheckOptions list;
  list.list_problems = true;
  {  // a valid tetrahedron beside a degenerate triangle
    std::vector<std::array<double, 3>> p;
    Triangles t;
    add_tetrahedron(p, t);
    p.insert(p.end(), {{5, 0, 0}, {6, 0, 0}, {7, 0, 0}});
    t.push_back({4, 5, 6});
    EXPECT_EQ(check_mesh(make_points(p), t, list).problem_triangles, (std::vector<std::int32_t>{4}));
    EXPECT_TRUE(check_mesh(make_points(p), t).problem_triangles.empty());  // not asked for
  }
  {  // the three triangles of a non-manifold edge (and of its end points)
    const Points pos = make_points({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}});
    EXPECT_EQ(check_mesh(pos, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}, list).problem_triangles,
              (std::vector<std::int32_t>{0, 1, 2}));
  }
  {  // an intersecting pair beside a tetrahedron far away
    std::vector<std::array<double, 3>> p = {{0, 0, 0},      {1, 0, 0},     {0, 1, 0},
                                            {0.5, 0.2, -1}, {0.5, 0.2, 1}, {0.5, 1.0, 0}};
    Triangles t = {{0, 1, 2}, {3, 4, 5}};
    add_tetrahedron(p, t, 10);
    EXPECT_EQ(check_mesh(make_points(p), t, list).problem_triangles, (std::vector<std::int32_t>{0, 1}));
  }
  {  // a valid sphere: none
    Points pos;
    Triangles t;
    icosphere(2, &pos, &t);
    EXPECT_TRUE(check_mesh(pos, t, list).problem_triangles.empty());
  }
}

TEST(MeshCheck, InvalidInputThrows) {
  std::vector<std::array<double, 3>> p;
  Triangles t;
  add_tetrahedron(p, t);
  const Points pos = make_points(p);
  Triangles bad = t;
  bad[3][1] = 99;
  try {
    check_mesh(pos, bad);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("triangle 3: vertex id 99 out of range [0, 4)"), std::string::npos)
        << e.what();
  }
  bad[3][1] = -1;
  EXPECT_THROW(check_mesh(pos, bad), std::invalid_argument);

  Points nan = pos;
  nan(2, 1) = std::numeric_limits<double>::quiet_NaN();
  try {
    check_mesh(nan, t);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("triangle 0: vertex 2 has a non-finite position"), std::string::npos)
        << e.what();
  }
  Points unused(5, 3);
  unused.topRows(4) = pos;
  unused.row(4).setConstant(std::numeric_limits<double>::infinity());
  EXPECT_THROW(check_mesh(unused, t), std::invalid_argument);
}

}  // namespace
}  // namespace featline::mesher
