// The advancing front's steps (Sec. 5.1): seeding, the feature walks as
// first fronts, ears and grown triangles, the validity test of a new
// triangle, and the tangential relaxation.

#include "front.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace featline::mesher::detail {

double Front::size_for(double k, double rms) const {
  if (opt_.edge > 0) return opt_.edge;
  const double eps = std::max(opt_.max_error * mu_, 2.0 * rms);
  double h = opt_.max_edge * mu_;
  if (k * eps > 1e-12) {
    const double r = 1.0 / k;
    h = 2.0 * std::sqrt(std::max(0.0, 2.0 * r * eps - eps * eps));
  }
  return std::clamp(h, opt_.min_edge * mu_, opt_.max_edge * mu_);
}

std::int32_t Front::add_vertex(const Vec3& x, const Vec3& n, double h, std::int32_t face) {
  V.push_back(x);
  F.push_back(face);
  N.push_back(n);
  H.push_back(h);
  const auto id = static_cast<std::int32_t>(V.size() - 1);
  vgrid_[key(x)].push_back(id);
  return id;
}

void Front::drop_last_vertex() {
  vgrid_[key(V.back())].pop_back();
  V.pop_back();
  F.pop_back();
  N.pop_back();
  H.pop_back();
}

std::int32_t Front::add_node(std::int32_t v, const Vec3& n, std::int32_t face) {
  Node nd;
  nd.v = v;
  nd.n = n;
  nd.face = face;
  nodes_.push_back(nd);
  const auto id = static_cast<std::int32_t>(nodes_.size() - 1);
  grid_[key(V[static_cast<std::size_t>(v)])].push_back(id);
  return id;
}

bool Front::seed(const Vec3& at, const Vec3& outward, std::int32_t face) {
  Vec3 x, n;
  double k, rms = 0;
  if (!s_.project(at, outward, x, n, k, face, 2, &rms)) return false;
  const Vec3 u = n.unitOrthogonal(), w = n.cross(u);
  // The size the curvature allows, halved while the triangle would cover
  // a feature line or the mesh (a small island of points between borders).
  const double h0 = size_for(k, rms);
  for (double h = h0; h == h0 || h >= 0.99 * opt_.min_edge * mu_; h *= 0.5) {
    Vec3 y[3], m[3];
    double hy[3];
    bool placed = true;
    for (int i = 0; i < 3 && placed; ++i) {
      const double a = kPi / 2 + 2 * kPi * i / 3;
      double ky, ry = 0;
      placed = s_.project(x + h / std::sqrt(3.0) * (std::cos(a) * u + std::sin(a) * w), n, y[i], m[i], ky, face, 2, &ry) &&
               (y[i] - x).norm() <= h && m[i].dot(n) >= 0.5;  // not thrown off: a surface of this size
      hy[i] = std::min(size_for(ky, ry), opt_.gradation * h);
    }
    if (!placed) continue;
    std::int32_t tri[3];
    for (int i = 0; i < 3; ++i) tri[i] = add_vertex(y[i], m[i], hy[i], face);
    if (!valid(tri[0], tri[1], tri[2], m[0], m[1], m[2], {})) {
      for (int i = 0; i < 3; ++i) drop_last_vertex();
      continue;
    }
    add_triangle(tri[0], tri[1], tri[2]);  // counterclockwise about n
    // The front runs the other way round: the unmeshed surface on its left.
    const std::int32_t a = add_node(tri[0], m[0], face), b = add_node(tri[2], m[2], face),
                       c = add_node(tri[1], m[1], face);
    link(a, b);
    link(b, c);
    link(c, a);
    for (std::int32_t i : {a, b, c}) push(i);
    return true;
  }
  return false;
}

void Front::start(const detail::FaceWalks& fw) {
  const std::size_t m = fw.vertices.size();
  std::vector<double> len(m, 0.0);
  std::vector<int> count(m, 0);
  for (const auto& e : fw.edges) {
    const double l = (fw.vertices[static_cast<std::size_t>(e[0])] - fw.vertices[static_cast<std::size_t>(e[1])]).norm();
    for (const std::int32_t v : e) len[static_cast<std::size_t>(v)] += l, ++count[static_cast<std::size_t>(v)];
    feature_edges_.insert(edge_key(e[0], e[1]));
  }
  fedges_ = fw.edges;
  for (std::size_t v = 0; v < m; ++v)
    add_vertex(fw.vertices[v], Vec3::UnitZ(), count[v] > 0 ? len[v] / count[v] : size_for(0.0));
  for (std::size_t f = 0; f < fedges_.size(); ++f) {
    const Vec3 &a = V[static_cast<std::size_t>(fedges_[f][0])], &b = V[static_cast<std::size_t>(fedges_[f][1])];
    std::int64_t cells[3] = {key(a), key(b), key(0.5 * (a + b))};
    std::sort(cells, cells + 3);
    for (int c = 0; c < 3; ++c)
      if (c == 0 || cells[c] != cells[c - 1]) fgrid_[cells[c]].push_back(f);
  }
  std::vector<char> has_normal(m, 0);
  for (std::size_t w = 0; w < fw.walks.size(); ++w) {
    const auto& walk = fw.walks[w];
    std::int32_t first = -1, prev = -1;
    for (const detail::WalkNode& wn : walk) {
      const std::int32_t k = add_node(wn.v, wn.n, fw.walk_face[w]);
      if (!has_normal[static_cast<std::size_t>(wn.v)]) N[static_cast<std::size_t>(wn.v)] = wn.n;
      has_normal[static_cast<std::size_t>(wn.v)] = 1;
      if (prev >= 0) link(prev, k);
      if (first < 0) first = k;
      prev = k;
    }
    link(prev, first);
  }
  for (std::size_t i = 0; i < nodes_.size(); ++i) push(static_cast<std::int32_t>(i));
}

void Front::run(std::size_t max_triangles) {
  while (!queue_.empty()) {
    if (T.size() >= max_triangles) {
      capped = true;
      return;
    }
    const auto [neg_angle, neg_id, version] = queue_.top();
    queue_.pop();
    const std::int32_t i = -neg_id;
    Node& nd = nodes_[static_cast<std::size_t>(i)];
    if (!nd.alive || nd.version != version) continue;
    const std::int32_t p = nd.prev, q = nd.next;
    if (p == q && triangles_on(vert(i), vert(q)) == 2) {  // a loop of two: its edge has triangles on both sides
      kill(i);
      kill(q);
      ++closed_fronts;
      continue;
    }
    if (nodes_[static_cast<std::size_t>(q)].next == p) {  // a loop of three: the last triangle
      if (valid(vert(p), vert(i), vert(q), nn(p), nn(i), nn(q),
                {{vert(p), vert(i)}, {vert(i), vert(q)}, {vert(q), vert(p)}}, true)) {
        add_triangle(vert(p), vert(i), vert(q));
        for (std::int32_t k : {p, i, q}) kill(k);
        ++closed_fronts;
        continue;
      }
    }
    const double angle = -neg_angle;
    if (angle < 75.0 * kPi / 180.0 && try_ear(i)) continue;
    if (try_grow(i)) continue;
    if (++nd.failures < 4) {
      ++nd.version;
      queue_.push({-(angle + 2 * kPi * nd.failures), -i, nd.version});
    }
  }
}

void Front::relax(int sweeps, std::size_t first_free) {
  std::vector<std::vector<std::int32_t>> ring(V.size());
  for (std::size_t t = 0; t < T.size(); ++t)
    for (const std::int32_t v : T[t]) ring[static_cast<std::size_t>(v)].push_back(static_cast<std::int32_t>(t));
  auto min_angle = [&](std::size_t v, const Vec3& at, const Vec3& n) {
    double worst = 1.0;
    for (const std::int32_t t : ring[v]) {
      Vec3 p[3];
      for (int c = 0; c < 3; ++c) {
        const auto id = static_cast<std::size_t>(T[static_cast<std::size_t>(t)][static_cast<std::size_t>(c)]);
        p[c] = id == v ? at : V[id];
      }
      const Vec3 tn = (p[1] - p[0]).cross(p[2] - p[0]);
      if (tn.dot(n) <= 0.3 * tn.norm()) return -1.0;
      for (int c = 0; c < 3; ++c) {
        const Vec3 e1 = (p[(c + 1) % 3] - p[c]).normalized(), e2 = (p[(c + 2) % 3] - p[c]).normalized();
        worst = std::min(worst, std::acos(std::clamp(e1.dot(e2), -1.0, 1.0)));
      }
    }
    return worst;
  };
  // Vertices on the mesh's border stay.
  std::vector<char> border(V.size(), 0);
  for (const auto& [key, count] : edge_count_)
    if (count == 1) {
      border[static_cast<std::size_t>(key >> 32)] = 1;
      border[static_cast<std::size_t>(key & 0xffffffffu)] = 1;
    }
  for (int sweep = 0; sweep < sweeps; ++sweep)
    for (std::size_t v = first_free; v < V.size(); ++v) {
      if (ring[v].empty() || border[v]) continue;
      Vec3 c = Vec3::Zero();
      int count = 0;
      for (const std::int32_t t : ring[v])
        for (const std::int32_t u : T[static_cast<std::size_t>(t)])
          if (static_cast<std::size_t>(u) != v) c += V[static_cast<std::size_t>(u)], ++count;
      c /= count;
      const Vec3& n = N[v];
      const Vec3 move = 0.5 * (c - V[v] - n * n.dot(c - V[v]));
      Vec3 y, m;
      double k;
      if (!s_.project(V[v] + move, n, y, m, k, F[v], 1) || (y - V[v]).norm() > 0.5 * H[v]) continue;
      if (min_angle(v, y, n) >= min_angle(v, V[v], n)) {
        V[v] = y;
        N[v] = m;
      }
    }
}

void Front::add_triangle(std::int32_t a, std::int32_t b, std::int32_t c) {
  tgrid_[key((V[static_cast<std::size_t>(a)] + V[static_cast<std::size_t>(b)] + V[static_cast<std::size_t>(c)]) / 3.0)]
      .push_back(static_cast<std::int32_t>(T.size()));
  T.push_back({a, b, c});
  ++edge_count_[edge_key(a, b)];
  ++edge_count_[edge_key(b, c)];
  ++edge_count_[edge_key(c, a)];
}

void Front::kill(std::int32_t a) {
  Node& nd = nodes_[static_cast<std::size_t>(a)];
  if (!nd.alive) return;
  nd.alive = false;
  ++nd.version;
  auto& cell = grid_[key(V[static_cast<std::size_t>(nd.v)])];
  cell.erase(std::find(cell.begin(), cell.end(), a));
}

std::vector<std::int32_t> Front::nodes_near(const Vec3& x, double r) const {
  std::vector<std::int32_t> out;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const auto it = grid_.find(key(x + cell_ * Vec3(dx, dy, dz)));
        if (it == grid_.end()) continue;
        for (std::int32_t k : it->second)
          if (nodes_[static_cast<std::size_t>(k)].alive && (pos(k) - x).norm() <= r) out.push_back(k);
      }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool Front::vertex_near(const Vec3& x, double r, std::int32_t a, std::int32_t b) const {
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const auto it = vgrid_.find(key(x + cell_ * Vec3(dx, dy, dz)));
        if (it == vgrid_.end()) continue;
        for (std::int32_t k : it->second)
          if (k != a && k != b && (V[static_cast<std::size_t>(k)] - x).norm() <= r) return true;
      }
  return false;
}

double Front::angle(std::int32_t i) const {
  const Node& nd = nodes_[static_cast<std::size_t>(i)];
  const Vec3& n = nd.n;
  const Vec3 v = pos(i);
  Vec3 e1 = pos(nd.next) - v, e2 = pos(nd.prev) - v;
  e1 -= n * n.dot(e1);
  e2 -= n * n.dot(e2);
  double a = std::atan2(e1.cross(e2).dot(n), e1.dot(e2));
  return a < 0 ? a + 2 * kPi : a;
}

void Front::push(std::int32_t i) {
  Node& nd = nodes_[static_cast<std::size_t>(i)];
  ++nd.version;
  nd.failures = 0;
  queue_.push({-angle(i), -i, nd.version});
}

bool Front::valid(std::int32_t a, std::int32_t b, std::int32_t c, const Vec3& na, const Vec3& nb, const Vec3& nc,
                  std::initializer_list<std::pair<std::int32_t, std::int32_t>> existing, bool last) const {
  if (a == b || b == c || a == c) return false;
  // Topology: a front edge the triangle closes has at most one triangle
  // already, every other edge none and is no feature edge (else the mesh
  // would stop being a manifold or a triangle would span a feature).
  auto listed = [&](std::int32_t x, std::int32_t y) {
    for (const auto& e : existing)
      if ((e.first == x && e.second == y) || (e.first == y && e.second == x)) return true;
    return false;
  };
  for (const auto& [x, y] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
    const int t = triangles_on(x, y);
    if (listed(x, y) ? t > 1 : (t != 0 || feature_edges_.count(edge_key(x, y)) > 0)) return false;
  }
  const Vec3 &pa = V[static_cast<std::size_t>(a)], &pb = V[static_cast<std::size_t>(b)],
             &pc = V[static_cast<std::size_t>(c)];
  Vec3 tn = (pb - pa).cross(pc - pa);
  const double area2 = tn.norm();
  if (!(area2 > 0)) return false;
  tn /= area2;
  const Vec3 n = (na + nb + nc).normalized();
  if (tn.dot(n) < (filling_ ? -0.3 : last ? 0.0 : 0.3)) return false;
  for (const Vec3* nk : {&na, &nb, &nc})
    if (tn.dot(*nk) < (filling_ ? -0.5 : last ? -0.2 : 0.1)) return false;
  // Smallest angle.
  const double la = (pb - pc).norm(), lb = (pc - pa).norm(), lc = (pa - pb).norm();
  const double longest = std::max({la, lb, lc});
  if (area2 / (longest * longest) < (filling_ ? 1e-4 : last ? 0.02 : 0.12)) return false;  // about 7 degrees
  // The last triangle of a hole: the loop it closes is all there is to it.
  if (filling_ && existing.size() == 3) return true;
  const Vec3 centroid = (pa + pb + pc) / 3.0;
  const double r = std::min(cell_, 1.5 * longest + 1e-12);
  const Vec3 u = tn.unitOrthogonal(), w = tn.cross(u);
  auto flat = [&](const Vec3& x) { return Eigen::Vector2d((x - centroid).dot(u), (x - centroid).dot(w)); };
  const Eigen::Vector2d A = flat(pa), B = flat(pb), C = flat(pc);
  auto cross2 = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) { return p.x() * q.y() - p.y() * q.x(); };
  auto crosses = [&](const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& q0,
                     const Eigen::Vector2d& q1) {
    const double d1 = cross2(p1 - p0, q0 - p0), d2 = cross2(p1 - p0, q1 - p0);
    const double d3 = cross2(q1 - q0, p0 - q0), d4 = cross2(q1 - q0, p1 - q0);
    return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
  };
  // X inside the triangle or within m of it.
  const double margin = filling_ ? 0.0 : 0.05 * longest;
  const double lab = (B - A).norm(), lbc = (C - B).norm(), lca = (A - C).norm();
  auto covers = [&](const Eigen::Vector2d& X, double m) {
    return cross2(B - A, X - A) > -m * lab && cross2(C - B, X - B) > -m * lbc && cross2(A - C, X - C) > -m * lca;
  };
  const std::pair<std::int32_t, std::int32_t> edges[3] = {{a, b}, {b, c}, {c, a}};
  const Eigen::Vector2d* ends[3][2] = {{&A, &B}, {&B, &C}, {&C, &A}};
  for (const std::int32_t k : nodes_near(centroid, r)) {
    const Node& nd = nodes_[static_cast<std::size_t>(k)];
    const Vec3& x = V[static_cast<std::size_t>(nd.v)];
    // Only the front near the triangle's plane counts (not the other side of a thin part).
    if (std::abs((x - centroid).dot(tn)) > 0.5 * longest) continue;
    const Eigen::Vector2d X = flat(x);
    if (nd.v != a && nd.v != b && nd.v != c) {
      if (covers(X, 0.0)) return false;
    }
    // The front edge k -> next.
    const std::int32_t m = nodes_[static_cast<std::size_t>(nd.next)].v;
    const Eigen::Vector2d Y = flat(V[static_cast<std::size_t>(m)]);
    for (int e = 0; e < 3; ++e) {
      const auto [p, q] = edges[e];
      if (listed(p, q)) continue;
      if (nd.v == p || nd.v == q || m == p || m == q) continue;
      if (crosses(*ends[e][0], *ends[e][1], X, Y)) return false;
    }
  }
  // Nor over the mesh: no overlap with a triangle of the same sheet (its
  // normal within 60 degrees, its centroid near the plane).
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const auto it = tgrid_.find(key(centroid + cell_ * Vec3(dx, dy, dz)));
        if (it == tgrid_.end()) continue;
        for (const std::int32_t t : it->second) {
          const auto& f = T[static_cast<std::size_t>(t)];
          const Vec3 &q0 = V[static_cast<std::size_t>(f[0])], &q1 = V[static_cast<std::size_t>(f[1])],
                     &q2 = V[static_cast<std::size_t>(f[2])];
          const Vec3 qc = (q0 + q1 + q2) / 3.0;
          if ((qc - centroid).norm() > 2.0 * longest || std::abs((qc - centroid).dot(tn)) > 0.5 * longest) continue;
          const Vec3 qn = (q1 - q0).cross(q2 - q0);
          if (qn.dot(tn) < 0.5 * qn.norm()) continue;
          const Eigen::Vector2d Q[3] = {flat(q0), flat(q1), flat(q2)};
          const Eigen::Vector2d* mine[3] = {&A, &B, &C};
          const std::int32_t ids[3] = {a, b, c};
          for (int i = 0; i < 3; ++i) {
            // A vertex of one strictly inside the other.
            if (f[i] != a && f[i] != b && f[i] != c && covers(Q[i], -1e-3)) return false;
            bool shared = false;
            for (int j = 0; j < 3; ++j) shared = shared || f[j] == ids[i];
            if (!shared) {
              const Eigen::Vector2d& X = *mine[i];
              if (cross2(Q[1] - Q[0], X - Q[0]) > 0 && cross2(Q[2] - Q[1], X - Q[1]) > 0 &&
                  cross2(Q[0] - Q[2], X - Q[2]) > 0)
                return false;
            }
            // Edges crossing.
            for (int j = 0; j < 3; ++j) {
              const std::int32_t p0 = f[j], p1 = f[(j + 1) % 3];
              const auto [x, y] = edges[i];
              if (p0 == x || p0 == y || p1 == x || p1 == y) continue;
              if (crosses(*ends[i][0], *ends[i][1], Q[j], Q[(j + 1) % 3])) return false;
            }
          }
        }
      }
  // The feature lines are barriers for good: no triangle crosses one or
  // covers a feature vertex, also where the line is no front any more.
  for (const std::size_t f : features_near(centroid)) {
    const auto [p, q] = fedges_[f];
    const Vec3 &xp = V[static_cast<std::size_t>(p)], &xq = V[static_cast<std::size_t>(q)];
    if (std::abs((xp - centroid).dot(tn)) > 0.5 * longest && std::abs((xq - centroid).dot(tn)) > 0.5 * longest)
      continue;
    const Eigen::Vector2d P = flat(xp), Q = flat(xq);
    for (const auto& [id, X] : {std::pair{p, P}, std::pair{q, Q}})
      if (id != a && id != b && id != c &&
          std::abs((V[static_cast<std::size_t>(id)] - centroid).dot(tn)) <= 0.5 * longest && covers(X, margin))
        return false;
    for (int e = 0; e < 3; ++e) {
      const auto [x, y] = edges[e];
      if (x == p || x == q || y == p || y == q) continue;
      if (crosses(*ends[e][0], *ends[e][1], P, Q)) return false;
    }
  }
  return true;
}

std::vector<std::size_t> Front::features_near(const Vec3& x) const {
  std::vector<std::size_t> out;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const auto it = fgrid_.find(key(x + cell_ * Vec3(dx, dy, dz)));
        if (it != fgrid_.end()) out.insert(out.end(), it->second.begin(), it->second.end());
      }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool Front::try_ear(std::int32_t i) {
  const std::int32_t p = nodes_[static_cast<std::size_t>(i)].prev, q = nodes_[static_cast<std::size_t>(i)].next;
  if (!valid(vert(p), vert(i), vert(q), nn(p), nn(i), nn(q), {{vert(p), vert(i)}, {vert(i), vert(q)}})) return false;
  add_triangle(vert(p), vert(i), vert(q));
  kill(i);
  link(p, q);
  push(p);
  push(q);
  return true;
}

bool Front::try_grow(std::int32_t i) {
  const std::int32_t j = nodes_[static_cast<std::size_t>(i)].next;
  const std::int32_t u = vert(i), w = vert(j);
  const Vec3 &pu = V[static_cast<std::size_t>(u)], &pw = V[static_cast<std::size_t>(w)];
  const Vec3 n = (nn(i) + nn(j)).normalized();
  const std::int32_t face = nodes_[static_cast<std::size_t>(i)].face;
  const double h = 0.5 * (H[static_cast<std::size_t>(u)] + H[static_cast<std::size_t>(w)]);
  const Vec3 e = pw - pu;
  const Vec3 left = n.cross(e).normalized();
  const double len = e.norm();
  const double height = std::sqrt(std::max(0.0, h * h - 0.25 * len * len));
  const Vec3 ideal = 0.5 * (pu + pw) + left * std::max(height, 0.5 * len);
  // An existing front vertex near the ideal point, nearest first.
  std::vector<std::pair<double, std::int32_t>> near;
  for (const std::int32_t k : nodes_near(ideal, std::min(cell_, 0.8 * h))) {
    if (k == i || k == j || nodes_[static_cast<std::size_t>(k)].face != face) continue;
    near.push_back({(pos(k) - ideal).norm(), k});
  }
  std::sort(near.begin(), near.end());
  for (const auto& [d, k] : near) {
    if ((pos(k) - pu).dot(left) <= 0) continue;  // behind the edge
    const std::int32_t x = vert(k);
    if (k == nodes_[static_cast<std::size_t>(j)].next) {  // ear at j
      if (valid(u, w, x, nn(i), nn(j), nn(k), {{u, w}, {w, x}})) {
        add_triangle(u, w, x);
        kill(j);
        link(i, k);
        push(i);
        push(k);
        return true;
      }
      continue;
    }
    if (k == nodes_[static_cast<std::size_t>(i)].prev) {  // ear at i
      if (valid(u, w, x, nn(i), nn(j), nn(k), {{u, w}, {x, u}})) {
        add_triangle(u, w, x);
        kill(i);
        link(k, j);
        push(k);
        push(j);
        return true;
      }
      continue;
    }
    if (!valid(u, w, x, nn(i), nn(j), nn(k), {{u, w}})) continue;
    // Split (one loop) or merge (two loops) at x.
    add_triangle(u, w, x);
    const std::int32_t kp = nodes_[static_cast<std::size_t>(k)].prev;
    const std::int32_t k2 = add_node(x, nn(k), nodes_[static_cast<std::size_t>(k)].face);
    link(i, k);
    link(kp, k2);
    link(k2, j);
    for (std::int32_t m : {i, j, k, k2}) push(m);
    return true;
  }
  // A new vertex on the surface.
  Vec3 x, nx;
  double kx, rx = 0;
  if (!s_.project(ideal, n, x, nx, kx, face, 2, &rx)) return false;
  // A patch that throws the point far off (across a crease, a thin
  // part) or turns its normal over is not this surface.
  if ((x - ideal).norm() > 0.5 * h || nx.dot(n) < 0.5) return false;
  // Beyond the samples (the border of an open surface): no vertex. Near
  // the border a flatter triangle (its apex at half, then a quarter of the
  // height, never under 0.3 of the edge) still reaches the last samples,
  // so the mesh ends at the scan's border, not up to an edge short of it.
  if (s_.gap(x) > std::max(2.0 * mu_, 0.5 * h)) {
    bool reached = false;
    for (double t = 0.5 * std::max(height, 0.5 * len); !reached && t >= 0.3 * len; t *= 0.5) {
      const Vec3 apex = 0.5 * (pu + pw) + left * t;
      const double side = std::sqrt(t * t + 0.25 * len * len);
      if (!s_.project(apex, n, x, nx, kx, face, 2, &rx)) return false;
      if ((x - apex).norm() > 0.5 * side || nx.dot(n) < 0.5) return false;
      reached = s_.gap(x) <= std::max(mu_, 0.5 * side);
    }
    if (!reached) return false;
  }
  for (const std::int32_t k : nodes_near(x, std::min(cell_, 0.45 * h)))
    if (k != i && k != j) return false;  // too close to the front: wait for a connection
  // Nor over the meshed part: no mesh vertex that close either.
  if (vertex_near(x, 0.45 * h, u, w)) return false;
  const std::int32_t v = add_vertex(x, nx, std::min(size_for(kx, rx), opt_.gradation * h), face);
  if (!valid(u, w, v, nn(i), nn(j), nx, {{u, w}})) {
    drop_last_vertex();
    return false;
  }
  add_triangle(u, w, v);
  const std::int32_t k = add_node(v, nx, face);
  link(i, k);
  link(k, j);
  for (std::int32_t m : {i, k, j}) push(m);
  return true;
}

}  // namespace featline::mesher::detail
