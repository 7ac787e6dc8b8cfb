#include "repair.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "geometry/kdtree.h"
#include "holes.h"

namespace featline::mesher::detail {

// Edge flips that raise the smallest angle of the two triangles of an
// interior edge (no feature edge, the two nearly coplanar, consistently
// oriented); sweeps until none is left or `sweeps` ran. Returns the flips.
std::size_t flip_edges(const std::vector<Vec3>& V, Triangles& T, const std::unordered_set<std::uint64_t>& fixed,
                       int sweeps) {
  const auto key = edge_key;
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> by_edge;
  for (std::size_t t = 0; t < T.size(); ++t)
    for (int c = 0; c < 3; ++c) by_edge[key(T[t][c], T[t][(c + 1) % 3])].push_back(static_cast<std::int32_t>(t));
  auto normal = [&](std::int32_t a, std::int32_t b, std::int32_t c) {
    return Vec3((V[static_cast<std::size_t>(b)] - V[static_cast<std::size_t>(a)])
                    .cross(V[static_cast<std::size_t>(c)] - V[static_cast<std::size_t>(a)]));
  };
  auto angle = [&](std::int32_t a, std::int32_t b, std::int32_t c) {
    return smallest_angle(V[static_cast<std::size_t>(a)], V[static_cast<std::size_t>(b)],
                          V[static_cast<std::size_t>(c)]);
  };
  auto erase = [&](std::uint64_t k, std::int32_t t) {
    auto& v = by_edge[k];
    v.erase(std::find(v.begin(), v.end(), t));
  };
  std::size_t flips = 0;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    std::size_t before = flips;
    for (std::size_t t1 = 0; t1 < T.size(); ++t1)
      for (int c0 = 0; c0 < 3; ++c0) {
        const std::int32_t a = T[t1][c0], b = T[t1][(c0 + 1) % 3], c = T[t1][(c0 + 2) % 3];
        const std::uint64_t k = key(a, b);
        if (fixed.count(k)) continue;
        const auto& tris = by_edge[k];
        if (tris.size() != 2) continue;
        const std::int32_t t2 = tris[0] == static_cast<std::int32_t>(t1) ? tris[1] : tris[0];
        auto& f2 = T[static_cast<std::size_t>(t2)];
        int j = 0;
        while (j < 3 && !(f2[j] == b && f2[(j + 1) % 3] == a)) ++j;
        if (j == 3) continue;  // not consistently oriented
        const std::int32_t d = f2[(j + 2) % 3];
        if (c == d || (by_edge.count(key(c, d)) && !by_edge[key(c, d)].empty())) continue;
        const Vec3 n1 = normal(a, b, c), n2 = normal(b, a, d);
        const Vec3 m1 = normal(a, d, c), m2 = normal(d, b, c);
        // A folded pair (normals over 120 degrees apart) flips when the
        // flipped pair is not folded; a flat pair when its smallest angle grows.
        const bool folded = n1.dot(n2) < -0.5 * n1.norm() * n2.norm();
        if (folded) {
          if (m1.dot(m2) < 0.5 * m1.norm() * m2.norm()) continue;
        } else {
          if (n1.dot(n2) < std::cos(20.0 * kPi / 180.0) * n1.norm() * n2.norm()) continue;
          const Vec3 ref = n1.normalized() + n2.normalized();
          if (m1.dot(ref) <= 0.5 * m1.norm() || m2.dot(ref) <= 0.5 * m2.norm()) continue;
          if (std::min(angle(a, d, c), angle(d, b, c)) <= std::min(angle(a, b, c), angle(b, a, d)) + 1e-9) continue;
        }
        const auto t2s = static_cast<std::size_t>(t2);
        const auto t1i = static_cast<std::int32_t>(t1);
        erase(k, t1i);
        erase(k, t2);
        erase(key(c, a), t1i);
        erase(key(b, d), t2);
        T[t1] = {a, d, c};
        T[t2s] = {d, b, c};
        by_edge[key(a, d)].push_back(t1i);
        erase(key(a, d), t2);
        by_edge[key(c, a)].push_back(t1i);
        by_edge[key(d, c)].push_back(t1i);
        by_edge[key(d, c)].push_back(t2);
        by_edge[key(b, d)].push_back(t2);
        erase(key(b, c), t1i);
        by_edge[key(b, c)].push_back(t2);
        ++flips;
        break;  // t1 changed
      }
    if (flips == before) break;
  }
  return flips;
}

namespace {

// T without the triangles `bad` and their neighbors up to `depth` edges
// away, never across an edge of `pinned`.
Triangles without(const Triangles& T, const std::vector<std::int32_t>& bad, int depth,
                  const std::unordered_set<std::uint64_t>& pinned) {
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> by_edge;
  for (std::size_t t = 0; t < T.size(); ++t)
    for (int c = 0; c < 3; ++c) by_edge[edge_key(T[t][c], T[t][(c + 1) % 3])].push_back(static_cast<std::int32_t>(t));
  std::vector<char> drop(T.size(), 0);
  std::vector<std::int32_t> layer = bad, next;
  for (const std::int32_t t : bad) drop[static_cast<std::size_t>(t)] = 1;
  for (int d = 0; d < depth; ++d) {
    next.clear();
    for (const std::int32_t t : layer)
      for (int c = 0; c < 3; ++c) {
        const auto& tri = T[static_cast<std::size_t>(t)];
        const std::uint64_t k = edge_key(tri[c], tri[(c + 1) % 3]);
        if (pinned.count(k)) continue;
        for (const std::int32_t u : by_edge[k])
          if (!drop[static_cast<std::size_t>(u)]) {
            drop[static_cast<std::size_t>(u)] = 1;
            next.push_back(u);
          }
      }
    layer.swap(next);
  }
  Triangles out;
  out.reserve(T.size());
  for (std::size_t t = 0; t < T.size(); ++t)
    if (!drop[t]) out.push_back(T[t]);
  return out;
}

}  // namespace

// What check_mesh finds, repaired locally: the triangles of each problem
// and their neighbors up to `depth` edges away (never across a feature
// edge) are removed and the holes closed by ears. A round is kept only
// when it leaves fewer problem triangles and no more holes; after a failed
// round the region widens, and as a last resort it may cross feature
// edges. What is still broken then is cut out and its holes left open
// where closing them adds a problem. Returns the rounds kept.
std::size_t repair_problems(const std::vector<Vec3>& V, Triangles& T, const std::unordered_set<std::uint64_t>& features,
                            const std::unordered_set<std::uint64_t>& borders, int max_hole) {
  Points P(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t v = 0; v < V.size(); ++v) P.row(static_cast<Eigen::Index>(v)) = V[v].transpose();
  CheckOptions copt;
  copt.list_problems = true;
  std::vector<std::int32_t> bad = check_mesh(P, T, copt).problem_triangles;
  std::size_t holes = count_holes(T, borders), kept = 0;
  int depth = 0;
  bool keep_features = true;
  const std::unordered_set<std::uint64_t> none;
  for (int attempt = 0; attempt < 24 && !bad.empty(); ++attempt) {
    if (depth > 6) {
      if (!keep_features) break;
      // What the feature edges pin down cannot be repaired: a spot may
      // lose a piece of its feature line rather than keep a broken mesh.
      keep_features = false;
      depth = 0;
    }
    const std::unordered_set<std::uint64_t>& pinned = keep_features ? features : none;
    Triangles trial = without(T, bad, depth, pinned);
    close_small_holes(V, trial, borders, max_hole, &pinned);
    std::vector<std::int32_t> trial_bad = check_mesh(P, trial, copt).problem_triangles;
    const std::size_t trial_holes = count_holes(trial, borders);
    if (trial_holes <= holes && trial_bad.size() < bad.size()) {
      T = std::move(trial);
      bad = std::move(trial_bad);
      holes = trial_holes;
      ++kept;
      depth = 0;
    } else {
      ++depth;
    }
  }
  // Last resort: a mesh with a hole is valid, one with a broken spot is
  // not. The spots left are cut out with their rings, again while the cut
  // leaves new ones (a vertex where two fans now touch), and the holes
  // closed where that adds no problem, else left open.
  Triangles cut = T;
  for (int round = 0; round < 8 && !bad.empty(); ++round) {
    cut = without(cut, bad, 1, none);
    Triangles closed = cut;
    close_small_holes(V, closed, borders, max_hole, nullptr);
    if (check_mesh(P, closed, copt).problem_triangles.empty()) {
      T = std::move(closed);
      bad.clear();
      ++kept;
      break;
    }
    bad = check_mesh(P, cut, copt).problem_triangles;
    if (bad.empty()) {
      T = std::move(cut);
      ++kept;
      break;
    }
  }
  return kept;
}

// Drops the edge-connected pieces with fewer than `share` of the largest
// piece's triangles: shells the fronts closed off beside the surface (the
// fronts start from the feature lines of one surface). Returns the pieces
// dropped.
namespace {

// Distance from p to the triangle (a, b, c): the nearest point by the
// region of the triangle's plane p projects into (vertex, edge or face).
double triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  const double sum = va + vb + vc;
  if (!(sum > 0)) return std::min({ap.norm(), bp.norm(), cp.norm()});  // degenerate
  return (p - (a + ab * (vb / sum) + ac * (vc / sum))).norm();
}

}  // namespace

std::size_t drop_small_pieces(const std::vector<Vec3>& V, Triangles& T, double share, const Points& points,
                              const KdTree3& cloud, double near, std::size_t min_points) {
  const std::vector<std::size_t> piece = triangle_pieces(T);  // the lowest triangle of each one
  std::vector<std::size_t> size(T.size(), 0);
  std::size_t largest = 0;
  for (std::size_t t = 0; t < T.size(); ++t) largest = std::max(largest, ++size[piece[t]]);
  const auto min_triangles = static_cast<std::size_t>(std::ceil(share * static_cast<double>(largest)));
  bool any_small = false;
  for (std::size_t t = 0; t < T.size(); ++t) any_small = any_small || size[piece[t]] < min_triangles;
  if (!any_small) return 0;
  // The triangles at each vertex of the pieces that stay in any case.
  std::vector<std::vector<std::int32_t>> ring(V.size());
  for (std::size_t t = 0; t < T.size(); ++t)
    if (size[piece[t]] >= min_triangles)
      for (const std::int32_t v : T[t]) ring[static_cast<std::size_t>(v)].push_back(static_cast<std::int32_t>(t));
  std::vector<std::int32_t> ids;
  for (std::size_t v = 0; v < V.size(); ++v)
    if (!ring[v].empty()) ids.push_back(static_cast<std::int32_t>(v));
  Points P(static_cast<Eigen::Index>(ids.size()), 3);
  for (std::size_t r = 0; r < ids.size(); ++r)
    P.row(static_cast<Eigen::Index>(r)) = V[static_cast<std::size_t>(ids[r])].transpose();
  const KdTree3 big(P);
  // Distance of x to the big pieces: to the triangles at its nearest vertices.
  constexpr std::size_t kNearest = 8;
  std::int32_t nb[kNearest];
  double d2[kNearest];
  const auto to_big = [&](const Vec3& x) {
    double best = std::numeric_limits<double>::infinity();
    const std::size_t got = ids.empty() ? 0 : big.nearest(x.data(), kNearest, nb, d2);
    for (std::size_t j = 0; j < got; ++j)
      for (const std::int32_t t : ring[static_cast<std::size_t>(ids[static_cast<std::size_t>(nb[j])])]) {
        const auto& f = T[static_cast<std::size_t>(t)];
        best = std::min(best, triangle_distance(x, V[static_cast<std::size_t>(f[0])], V[static_cast<std::size_t>(f[1])],
                                                V[static_cast<std::size_t>(f[2])]));
      }
    return best;
  };
  // Per small piece, the points of the cloud it alone covers (within
  // `near` of it, farther from the big pieces).
  std::unordered_map<std::size_t, std::size_t> own;  // root -> points
  std::vector<std::size_t> owner(static_cast<std::size_t>(points.rows()), T.size());
  std::vector<std::pair<std::int32_t, double>> found;
  for (std::size_t t = 0; t < T.size(); ++t) {
    const std::size_t r = piece[t];
    if (size[r] >= min_triangles) continue;
    own.emplace(r, 0);
    const Vec3 &a = V[static_cast<std::size_t>(T[t][0])], &b = V[static_cast<std::size_t>(T[t][1])],
               &c = V[static_cast<std::size_t>(T[t][2])];
    const Vec3 m = (a + b + c) / 3.0;
    const double reach = std::max({(a - m).norm(), (b - m).norm(), (c - m).norm()}) + near;
    cloud.within(m.data(), reach * reach, found);
    std::sort(found.begin(), found.end());
    for (const auto& [i, unused] : found) {
      auto& o = owner[static_cast<std::size_t>(i)];
      if (o == r) continue;
      const Vec3 x = points.row(i).transpose();
      if (triangle_distance(x, a, b, c) > near || to_big(x) <= 1.5 * near) continue;
      o = r;
      ++own[r];
    }
  }
  std::size_t dropped = 0;
  std::vector<char> drop(T.size(), 0);
  for (const auto& [r, count] : own)
    if (count < min_points) drop[r] = 1, ++dropped;
  if (dropped == 0) return 0;
  Triangles kept;
  kept.reserve(T.size());
  for (std::size_t t = 0; t < T.size(); ++t)
    if (!drop[piece[t]]) kept.push_back(T[t]);
  T = std::move(kept);
  return dropped;
}

}  // namespace featline::mesher::detail
