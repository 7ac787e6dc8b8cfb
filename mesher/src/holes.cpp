#include "holes.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <unordered_map>
#include <utility>

#include "front.h"

namespace featline::mesher::detail {

std::size_t Front::fill_holes(int max_nodes) {
  filling_ = true;
  std::size_t filled = 0;
  // A loop through one vertex twice (a pinch) is two loops.
  for (bool split = true; split;) {
    split = false;
    std::vector<std::uint8_t> done(nodes_.size(), 0);
    for (std::size_t i0 = 0; i0 < nodes_.size() && !split; ++i0) {
      if (!nodes_[i0].alive || done[i0]) continue;
      std::unordered_map<std::int32_t, std::int32_t> at;  // vertex -> node
      for (std::int32_t k = static_cast<std::int32_t>(i0); !done[static_cast<std::size_t>(k)];
           k = nodes_[static_cast<std::size_t>(k)].next) {
        done[static_cast<std::size_t>(k)] = 1;
        const auto [it, fresh] = at.emplace(vert(k), k);
        if (!fresh) {
          const std::int32_t k1 = it->second, n1 = nodes_[static_cast<std::size_t>(k1)].next,
                             n2 = nodes_[static_cast<std::size_t>(k)].next;
          link(k1, n2);
          link(k, n1);
          split = true;
          break;
        }
      }
    }
  }
  // The normals of the triangles at each vertex, by their winding, and
  // the area of its piece.
  const std::vector<double> piece = piece_areas(V, T);
  std::vector<Vec3> wound(V.size(), Vec3::Zero());
  for (const auto& t : T) {
    const Vec3 n = (V[static_cast<std::size_t>(t[1])] - V[static_cast<std::size_t>(t[0])])
                       .cross(V[static_cast<std::size_t>(t[2])] - V[static_cast<std::size_t>(t[0])]);
    for (const std::int32_t v : t) wound[static_cast<std::size_t>(v)] += n;
  }
  std::vector<std::uint8_t> seen(nodes_.size(), 0);
  for (std::size_t i0 = 0; i0 < nodes_.size(); ++i0) {
    if (!nodes_[i0].alive || seen[i0]) continue;
    std::vector<std::int32_t> loop;
    for (std::int32_t k = static_cast<std::int32_t>(i0); !seen[static_cast<std::size_t>(k)];
         k = nodes_[static_cast<std::size_t>(k)].next) {
      seen[static_cast<std::size_t>(k)] = 1;
      loop.push_back(k);
    }
    if (loop.size() > static_cast<std::size_t>(max_nodes)) continue;
    std::vector<Vec3> pts;
    Vec3 normal = Vec3::Zero();
    for (const std::int32_t k : loop) {
      pts.push_back(pos(k));
      normal += wound[static_cast<std::size_t>(vert(k))];
    }
    if (is_outline(pts, normal, piece[static_cast<std::size_t>(vert(loop.front()))], true)) continue;
    std::int32_t any = loop.front();
    std::size_t left = loop.size();
    while (left > 3) {
      std::int32_t best = -1;
      double best_angle = 1e9;
      for (std::int32_t k = any, step = 0; step < static_cast<std::int32_t>(left);
           ++step, k = nodes_[static_cast<std::size_t>(k)].next) {
        const std::int32_t p = nodes_[static_cast<std::size_t>(k)].prev, q = nodes_[static_cast<std::size_t>(k)].next;
        const double a = angle(k);
        if (a < best_angle &&
            valid(vert(p), vert(k), vert(q), nn(p), nn(k), nn(q), {{vert(p), vert(k)}, {vert(k), vert(q)}}, true))
          best_angle = a, best = k;
      }
      if (best < 0) break;
      const std::int32_t p = nodes_[static_cast<std::size_t>(best)].prev,
                         q = nodes_[static_cast<std::size_t>(best)].next;
      add_triangle(vert(p), vert(best), vert(q));
      kill(best);
      link(p, q);
      any = p;
      --left;
    }
    if (left == 3) {
      const std::int32_t p = nodes_[static_cast<std::size_t>(any)].prev, q = nodes_[static_cast<std::size_t>(any)].next;
      if (valid(vert(p), vert(any), vert(q), nn(p), nn(any), nn(q),
                {{vert(p), vert(any)}, {vert(any), vert(q)}, {vert(q), vert(p)}}, true)) {
        add_triangle(vert(p), vert(any), vert(q));
        for (std::int32_t k : {p, any, q}) kill(k);
        ++filled;
      }
    }
  }
  filling_ = false;
  return filled;
}

// Smallest angle of the triangle (a, b, c), radians.
double smallest_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3* p[3] = {&a, &b, &c};
  double worst = kPi;
  for (int i = 0; i < 3; ++i) {
    const Vec3 e1 = *p[(i + 1) % 3] - *p[i], e2 = *p[(i + 2) % 3] - *p[i];
    const double n1 = e1.norm(), n2 = e2.norm();
    if (n1 <= 0 || n2 <= 0) return 0;
    worst = std::min(worst, std::acos(std::clamp(e1.dot(e2) / (n1 * n2), -1.0, 1.0)));
  }
  return worst;
}

std::vector<std::size_t> triangle_pieces(const Triangles& T) {
  std::vector<std::size_t> parent(T.size());
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  const auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::unordered_map<std::uint64_t, std::size_t> first;  // edge -> a triangle on it
  for (std::size_t t = 0; t < T.size(); ++t)
    for (int c = 0; c < 3; ++c) {
      const auto [it, fresh] = first.emplace(edge_key(T[t][c], T[t][(c + 1) % 3]), t);
      if (!fresh) {
        const std::size_t x = find(t), y = find(it->second);
        parent[std::max(x, y)] = std::min(x, y);
      }
    }
  for (std::size_t t = 0; t < T.size(); ++t) parent[t] = find(t);
  return parent;
}

std::vector<double> piece_areas(const std::vector<Vec3>& V, const Triangles& T, std::vector<std::int64_t>* piece) {
  const std::vector<std::size_t> root = triangle_pieces(T);
  std::vector<double> area(T.size(), 0.0);
  for (std::size_t t = 0; t < T.size(); ++t) {
    const Vec3 &a = V[static_cast<std::size_t>(T[t][0])], &b = V[static_cast<std::size_t>(T[t][1])],
               &c = V[static_cast<std::size_t>(T[t][2])];
    area[root[t]] += 0.5 * (b - a).cross(c - a).norm();
  }
  std::vector<double> out(V.size(), 0.0);
  if (piece) piece->assign(V.size(), -1);
  for (std::size_t t = 0; t < T.size(); ++t)
    for (const std::int32_t v : T[t]) {
      out[static_cast<std::size_t>(v)] = area[root[t]];
      if (piece) (*piece)[static_cast<std::size_t>(v)] = static_cast<std::int64_t>(root[t]);
    }
  return out;
}

bool is_outline(const std::vector<Vec3>& pts, const Vec3& n, double piece_area, bool whole_border) {
  Vec3 twice = Vec3::Zero();  // twice the loop's vector area
  for (std::size_t i = 0; i < pts.size(); ++i) twice += pts[i].cross(pts[(i + 1) % pts.size()]);
  const double area = 0.5 * twice.norm();
  if (!(twice.dot(n) < -0.5 * twice.norm() * n.norm())) return false;
  return (whole_border && area > 0.25 * piece_area) || area > piece_area;
}

namespace {

// The triangulation of a hole's loop with the fewest slivers and then the
// least total area whose diagonals are all new edges (dynamic programming
// over sub-polygons, O(m^3)); the triangles follow the loop's order. False
// when no such triangulation exists.
bool triangulate_least_area(const std::vector<Vec3>& V, const std::vector<std::int32_t>& loop,
                            const std::unordered_map<std::uint64_t, int>& count, Triangles& out) {
  const std::size_t m = loop.size();
  if (m < 3) return false;
  const double inf = std::numeric_limits<double>::infinity();
  const auto has = [&](std::size_t a, std::size_t b) {
    if (b == a + 1 || (a == 0 && b == m - 1)) return false;  // a loop edge
    const auto it = count.find(edge_key(loop[a], loop[b]));
    return it != count.end() && it->second > 0;
  };
  // Area, and a sliver (smallest angle under 5 degrees) costs more than
  // any triangulation without one: least area alone favors slivers.
  double perimeter = 0;
  for (std::size_t i = 0; i < m; ++i)
    perimeter += (V[static_cast<std::size_t>(loop[(i + 1) % m])] - V[static_cast<std::size_t>(loop[i])]).norm();
  const double sliver_cost = perimeter * perimeter;
  const auto area = [&](std::size_t a, std::size_t b, std::size_t c) {
    const Vec3& p = V[static_cast<std::size_t>(loop[a])];
    const Vec3& q = V[static_cast<std::size_t>(loop[b])];
    const Vec3& r = V[static_cast<std::size_t>(loop[c])];
    const double sliver = smallest_angle(p, q, r) < 5.0 * kPi / 180.0 ? sliver_cost : 0.0;
    return 0.5 * (q - p).cross(r - p).norm() + sliver;
  };
  std::vector<double> cost(m * m, inf);
  std::vector<std::size_t> split(m * m, 0);
  for (std::size_t a = 0; a + 1 < m; ++a) cost[a * m + a + 1] = 0;
  for (std::size_t len = 2; len < m; ++len)
    for (std::size_t a = 0; a + len < m; ++a) {
      const std::size_t b = a + len;
      if (has(a, b)) continue;
      for (std::size_t k = a + 1; k < b; ++k) {
        const double c = cost[a * m + k] + cost[k * m + b] + area(a, k, b);
        if (c < cost[a * m + b]) {
          cost[a * m + b] = c;
          split[a * m + b] = k;
        }
      }
    }
  if (!std::isfinite(cost[m - 1])) return false;
  std::vector<std::pair<std::size_t, std::size_t>> spans{{0, m - 1}};  // sub-polygons still to emit
  while (!spans.empty()) {
    const auto [a, b] = spans.back();
    spans.pop_back();
    if (b < a + 2) continue;
    const std::size_t k = split[a * m + b];
    out.push_back({loop[a], loop[k], loop[b]});
    spans.push_back({a, k});
    spans.push_back({k, b});
  }
  return true;
}

// The hole edges of T: each border edge not in `borders`, run against its
// triangle, as next[b] containing a for a -> b; per hole vertex the sum of
// its hole triangles' normals (length: twice the area).
struct HoleEdges {
  std::map<std::int32_t, std::vector<std::int32_t>> next;
  std::map<std::int32_t, Vec3> normal;
};

HoleEdges hole_edges(const std::vector<Vec3>& V, const Triangles& T, std::unordered_map<std::uint64_t, int>& count,
                     const std::unordered_set<std::uint64_t>& borders,
                     const std::unordered_set<std::uint64_t>* features) {
  const auto key = edge_key;
  // The hole runs each border edge against its triangle: b -> a for a -> b.
  std::map<std::int32_t, std::vector<std::int32_t>> next;
  std::map<std::int32_t, Vec3> normal;
  for (const auto& t : T)
    for (int c = 0; c < 3; ++c) {
      const std::int32_t a = t[c], b = t[(c + 1) % 3];
      if (count[key(a, b)] != 1 || borders.count(key(a, b))) continue;
      next[b].push_back(a);
      const Vec3 n = (V[static_cast<std::size_t>(t[1])] - V[static_cast<std::size_t>(t[0])])
                         .cross(V[static_cast<std::size_t>(t[2])] - V[static_cast<std::size_t>(t[0])]);
      for (const std::int32_t v : {a, b}) {
        const auto [it, fresh] = normal.emplace(v, Vec3::Zero());  // Eigen does not zero a new vector
        it->second += n;
      }
    }
  // A feature edge inside a hole is a border of the holes on both of its
  // sides, so that it comes back with a triangle on each.
  if (features) {
    std::vector<std::uint64_t> bare;  // in key order: the walks must not depend on the set's
    for (const std::uint64_t k : *features)
      if (!count.count(k)) bare.push_back(k);
    std::sort(bare.begin(), bare.end());
    for (const std::uint64_t k : bare) {
      const auto a = static_cast<std::int32_t>(k >> 32), b = static_cast<std::int32_t>(k & 0xffffffffu);
      next[a].push_back(b);
      next[b].push_back(a);
    }
  }
  return {std::move(next), std::move(normal)};
}

// The hole loops along `next` (each hole edge once), cut where they pass a
// vertex twice (holes touching at a vertex); a walk longer than
// 4 max_edges + 8 stops the search.
std::vector<std::vector<std::int32_t>> hole_loops(const std::map<std::int32_t, std::vector<std::int32_t>>& next,
                                                  int max_edges) {
  std::vector<std::vector<std::int32_t>> loops;
  std::map<std::int32_t, std::size_t> taken;  // outs used per vertex
  for (const auto& [start, outs] : next) {
    while (taken[start] < outs.size()) {
      std::vector<std::int32_t> walk{start};
      std::int32_t v = start;
      bool ok = true;
      for (;;) {
        auto& t = taken[v];
        const auto found = next.find(v);
        if (found == next.end() || t >= found->second.size()) {
          ok = false;
          break;
        }
        v = found->second[t++];
        if (v == start) break;
        walk.push_back(v);
        if (walk.size() > 4 * static_cast<std::size_t>(max_edges) + 8) {
          ok = false;
          break;
        }
      }
      if (!ok) break;
      // Split at repeated vertices.
      std::vector<std::int32_t> stack;
      std::map<std::int32_t, std::size_t> at;
      for (const std::int32_t x : walk) {
        const auto it = at.find(x);
        if (it != at.end()) {
          const std::size_t from = it->second;
          loops.emplace_back(stack.begin() + static_cast<long>(from), stack.end());
          for (std::size_t k = from; k < stack.size(); ++k) at.erase(stack[k]);
          stack.resize(from);
        }
        at[x] = stack.size();
        stack.push_back(x);
      }
      loops.push_back(stack);
    }
  }
  return loops;
}

// Closes the hole `loop` (T's edge counts in `count`) by ears, sharpest first
// in the hole's plane, or by the least-area triangulation when the ears fail
// or leave more slivers; false when neither closes it.
bool close_loop(const std::vector<Vec3>& V, std::vector<std::int32_t>& loop, const std::map<std::int32_t, Vec3>& normal,
                std::unordered_map<std::uint64_t, int>& count, Triangles& T) {
  const auto key = edge_key;
  Vec3 n = Vec3::Zero();
  for (const std::int32_t v : loop) {
    const auto it = normal.find(v);
    if (it != normal.end()) n += it->second;
  }
  if (n.norm() == 0) return false;
  n.normalize();
  const std::vector<std::int32_t> whole = loop;
  std::vector<Triangles::value_type> added;
  // Ears by quality: convex, no other hole vertex inside (in the hole's
  // plane), the largest smallest angle first.
  const Vec3 u = n.unitOrthogonal(), w = n.cross(u);
  auto flat = [&](std::int32_t v) {
    const Vec3& x = V[static_cast<std::size_t>(v)];
    return Eigen::Vector2d(x.dot(u), x.dot(w));
  };
  auto cross2 = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) { return p.x() * q.y() - p.y() * q.x(); };
  while (loop.size() > 3) {
    std::size_t best = loop.size();
    double best_angle = -1;
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const std::int32_t p = loop[(i + loop.size() - 1) % loop.size()], q = loop[(i + 1) % loop.size()];
      if (count.count(key(p, q))) continue;
      const Eigen::Vector2d P = flat(p), X = flat(loop[i]), Q = flat(q);
      if (cross2(X - P, Q - X) <= 0) continue;  // reflex
      bool empty = true;
      for (const std::int32_t o : loop) {
        if (o == p || o == q || o == loop[i]) continue;
        const Eigen::Vector2d O = flat(o);
        if (cross2(X - P, O - P) > 0 && cross2(Q - X, O - X) > 0 && cross2(P - Q, O - Q) > 0) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      const double a = smallest_angle(V[static_cast<std::size_t>(p)], V[static_cast<std::size_t>(loop[i])],
                                      V[static_cast<std::size_t>(q)]);
      if (a > best_angle) best_angle = a, best = i;
    }
    if (best == loop.size()) break;
    const std::int32_t p = loop[(best + loop.size() - 1) % loop.size()], q = loop[(best + 1) % loop.size()];
    added.push_back({p, loop[best], q});
    ++count[key(p, q)];
    loop.erase(loop.begin() + static_cast<long>(best));
  }
  if (loop.size() != 3) {
    // No ear left: the least-area triangulation of the whole loop.
    for (const auto& t : added) --count[key(t[0], t[2])];
    Triangles fill;
    if (!triangulate_least_area(V, whole, count, fill)) return false;
    for (const auto& t : fill)
      for (int c = 0; c < 3; ++c) ++count[key(t[c], t[(c + 1) % 3])];
    T.insert(T.end(), fill.begin(), fill.end());
    return true;
  }
  added.push_back({loop[0], loop[1], loop[2]});
  // Greedy ears can leave a sliver last: then the least-area
  // triangulation, when it has fewer.
  const auto slivers = [&](const Triangles& tris) {
    std::size_t k = 0;
    for (const auto& t : tris)
      k += smallest_angle(V[static_cast<std::size_t>(t[0])], V[static_cast<std::size_t>(t[1])],
                          V[static_cast<std::size_t>(t[2])]) < 5.0 * kPi / 180.0;
    return k;
  };
  if (slivers(added) > 0) {
    for (std::size_t i = 0; i + 1 < added.size(); ++i) --count[key(added[i][0], added[i][2])];
    Triangles fill;
    if (triangulate_least_area(V, whole, count, fill) && slivers(fill) < slivers(added)) {
      for (const auto& t : fill)
        for (int c = 0; c < 3; ++c) ++count[key(t[c], t[(c + 1) % 3])];
      added = std::move(fill);
    } else {
      for (std::size_t i = 0; i + 1 < added.size(); ++i) ++count[key(added[i][0], added[i][2])];
    }
  }
  T.insert(T.end(), added.begin(), added.end());
  return true;
}

}  // namespace

// Holes of the oriented mesh with at most `max_edges` edges, none of them
// in `borders`, closed by ears, sharpest first (in the plane of the
// hole's triangles), never adding an edge the mesh has. Returns the holes
// closed.
std::size_t close_small_holes(const std::vector<Vec3>& V, Triangles& T,
                              const std::unordered_set<std::uint64_t>& borders, int max_edges,
                              const std::unordered_set<std::uint64_t>* features) {
  const auto key = edge_key;
  std::unordered_map<std::uint64_t, int> count;
  for (const auto& t : T)
    for (int c = 0; c < 3; ++c) ++count[key(t[c], t[(c + 1) % 3])];
  HoleEdges holes = hole_edges(V, T, count, borders, features);
  std::vector<std::vector<std::int32_t>> loops = hole_loops(holes.next, max_edges);
  std::vector<std::int64_t> piece_of;
  const std::vector<double> piece = piece_areas(V, T, &piece_of);
  std::unordered_map<std::int64_t, std::size_t> border_edges;  // per piece
  for (const auto& [v, outs] : holes.next) border_edges[piece_of[static_cast<std::size_t>(v)]] += outs.size();
  std::size_t closed = 0;
  for (std::vector<std::int32_t>& loop : loops) {
    if (loop.size() < 3 || loop.size() > static_cast<std::size_t>(max_edges)) continue;
    std::vector<Vec3> pts;
    Vec3 n = Vec3::Zero();
    for (const std::int32_t v : loop) {
      pts.push_back(V[static_cast<std::size_t>(v)]);
      const auto it = holes.normal.find(v);
      if (it != holes.normal.end()) n += it->second;
    }
    const std::size_t v0 = static_cast<std::size_t>(loop.front());
    if (is_outline(pts, n, piece[v0], border_edges[piece_of[v0]] == loop.size())) continue;
    if (close_loop(V, loop, holes.normal, count, T)) ++closed;
  }
  return closed;
}

// Holes left: connected sets of edges of one triangle, borders aside.
std::size_t count_holes(const Triangles& T, const std::unordered_set<std::uint64_t>& borders) {
  std::unordered_map<std::uint64_t, int> count;
  const auto key = edge_key;
  for (const auto& t : T)
    for (int c = 0; c < 3; ++c) ++count[key(t[c], t[(c + 1) % 3])];
  std::unordered_map<std::int32_t, std::int32_t> parent;
  auto find = [&](std::int32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& [k, c] : count) {
    if (c != 1 || borders.count(k)) continue;
    const auto a = static_cast<std::int32_t>(k >> 32), b = static_cast<std::int32_t>(k & 0xffffffffu);
    if (!parent.count(a)) parent[a] = a;
    if (!parent.count(b)) parent[b] = b;
    parent[find(a)] = find(b);
  }
  std::size_t holes = 0;
  for (const auto& [v, p] : parent)
    if (find(v) == v) ++holes;
  return holes;
}

}  // namespace featline::mesher::detail
