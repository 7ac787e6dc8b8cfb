// The advancing front of mesh_surface (Sec. 5.1). The front is a set of
// loops of nodes, each loop oriented with the unmeshed surface on its left
// (seen from outside, along the surface normal). The node with the smallest
// front angle is served first: below 75 degrees its two neighbors are
// joined (an ear); otherwise the edge to its successor grows a triangle, to
// a nearby front vertex when one fits, else to a new vertex projected onto
// a local quadratic patch of the points.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "featline/kdtree.h"
#include "featline/mesher/mesher.h"
#include "featline/recovery/patches.h"
#include "featline/recovery/wedges.h"

namespace featline::mesher {

void MeshOptions::validate() const {
  FEATLINE_CHECK(edge >= 0 && std::isfinite(edge), "edge must be finite and >= 0");
  FEATLINE_CHECK(max_error > 0 && std::isfinite(max_error), "max_error must be positive");
  FEATLINE_CHECK(min_edge > 0 && max_edge >= min_edge && std::isfinite(max_edge),
                 "need 0 < min_edge <= max_edge");
  FEATLINE_CHECK(neighbors >= 10 && neighbors <= 256, "neighbors must lie in [10, 256]");
  FEATLINE_CHECK(max_triangles_per_point > 0, "max_triangles_per_point must be positive");
}

namespace {

using Vec3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;


// The sampled surface: local quadratic patches of the k nearest points.
class Surface {
 public:
  Surface(const Points& points, int k) : points_(points), tree_(points), k_(k) {
    ids_.resize(static_cast<std::size_t>(k));
    d2_.resize(static_cast<std::size_t>(k));
    // Mean spacing: mean distance to the 13 nearest points, over every 16th point.
    std::vector<std::int32_t> ids(14);
    std::vector<double> d2(14);
    double sum = 0;
    std::size_t count = 0;
    for (Eigen::Index i = 0; i < points.rows(); i += 16) {
      const Vec3 x = points.row(i).transpose();
      const std::size_t found = tree_.nearest(x.data(), 14, ids.data(), d2.data());
      for (std::size_t j = 1; j < found; ++j, ++count) sum += std::sqrt(d2[j]);
    }
    mu_ = count > 0 ? sum / static_cast<double>(count) : 0.0;
  }

  double mu() const { return mu_; }
  std::size_t fits() const { return fits_; }

  // Distance from x to the nearest point of the cloud.
  double gap(const Vec3& x) const {
    std::int32_t id = 0;
    double d2 = 0;
    tree_.nearest(x.data(), 1, &id, &d2);
    return std::sqrt(d2);
  }

  // Patch of the points nearest to x, its normal turned along `ref`.
  bool fit(const Vec3& x, const Vec3& ref, QuadraticPatch& patch) {
    const std::size_t found = tree_.nearest(x.data(), static_cast<std::size_t>(k_), ids_.data(), d2_.data());
    ++fits_;
    Plane plane;
    if (!fit_plane(points_, ids_.data(), found, plane)) return false;
    if (plane.normal.dot(ref) < 0) {
      plane.normal = -plane.normal;
      plane.offset = -plane.offset;
    }
    Vec3 dir = plane.normal.unitOrthogonal();
    return fit_quadratic_patch(points_, ids_.data(), found, plane, x, dir, patch);
  }

  // x moved onto the surface (two fit-and-project steps); its normal and
  // its patch's largest absolute curvature.
  bool project(const Vec3& x, const Vec3& ref, Vec3& out, Vec3& normal, double& curvature) {
    Vec3 y = x;
    QuadraticPatch patch;
    for (int step = 0; step < 2; ++step) {
      if (!fit(y, ref, patch)) return false;
      y = patch.project(y);
    }
    if (!y.allFinite()) return false;
    normal = patch.gradient(y).normalized();
    if (normal.dot(ref) < 0) normal = -normal;
    const Eigen::Vector2d k = patch.principal_curvatures();
    curvature = std::max(std::abs(k[0]), std::abs(k[1]));
    out = y;
    return true;
  }

 private:
  const Points& points_;
  KdTree3 tree_;
  int k_;
  std::vector<std::int32_t> ids_;
  std::vector<double> d2_;
  double mu_ = 0;
  std::size_t fits_ = 0;
};

struct Node {
  std::int32_t v = -1;
  std::int32_t prev = -1, next = -1;
  int version = 0;
  int failures = 0;
  bool alive = true;
};

class Front {
 public:
  Front(Surface& surface, const MeshOptions& opt, double mu) : s_(surface), opt_(opt), mu_(mu) {
    cell_ = 2.0 * (opt.edge > 0 ? opt.edge : opt.max_edge * mu);
  }

  // Target edge length at curvature k (chordal error bound).
  double size_for(double k) const {
    if (opt_.edge > 0) return opt_.edge;
    const double eps = opt_.max_error * mu_;
    double h = opt_.max_edge * mu_;
    if (k * eps > 1e-12) {
      const double r = 1.0 / k;
      h = 2.0 * std::sqrt(std::max(0.0, 2.0 * r * eps - eps * eps));
    }
    return std::clamp(h, opt_.min_edge * mu_, opt_.max_edge * mu_);
  }

  std::int32_t add_vertex(const Vec3& x, const Vec3& n, double h) {
    V.push_back(x);
    N.push_back(n);
    H.push_back(h);
    const auto id = static_cast<std::int32_t>(V.size() - 1);
    vgrid_[key(x)].push_back(id);
    return id;
  }

  std::int32_t add_node(std::int32_t v) {
    nodes_.push_back(Node{v});
    const auto id = static_cast<std::int32_t>(nodes_.size() - 1);
    grid_[key(V[static_cast<std::size_t>(v)])].push_back(id);
    return id;
  }

  bool seed(const Vec3& at, const Vec3& outward) {
    Vec3 x, n;
    double k;
    if (!s_.project(at, outward, x, n, k)) return false;
    const double h = size_for(k);
    const Vec3 u = n.unitOrthogonal(), w = n.cross(u);
    std::int32_t tri[3];
    for (int i = 0; i < 3; ++i) {
      const double a = kPi / 2 + 2 * kPi * i / 3;
      Vec3 y, m;
      double ky;
      if (!s_.project(x + h / std::sqrt(3.0) * (std::cos(a) * u + std::sin(a) * w), n, y, m, ky)) return false;
      tri[i] = add_vertex(y, m, size_for(ky));
    }
    add_triangle(tri[0], tri[1], tri[2]);  // counterclockwise about n
    // The front runs the other way round: the unmeshed surface on its left.
    const std::int32_t a = add_node(tri[0]), b = add_node(tri[2]), c = add_node(tri[1]);
    link(a, b);
    link(b, c);
    link(c, a);
    for (std::int32_t i : {a, b, c}) push(i);
    return true;
  }

  void run(std::size_t max_triangles) {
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
      if (p == q) {  // a loop of two: its edge has triangles on both sides
        kill(i);
        kill(q);
        ++closed_fronts;
        continue;
      }
      if (nodes_[static_cast<std::size_t>(q)].next == p) {  // a loop of three: the last triangle
        if (valid(vert(p), vert(i), vert(q), {{vert(p), vert(i)}, {vert(i), vert(q)}, {vert(q), vert(p)}}, true)) {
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

  // Loops left open: returns their count.
  std::size_t open_loops() const {
    std::vector<std::uint8_t> seen(nodes_.size(), 0);
    std::size_t loops = 0;
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      if (!nodes_[i].alive || seen[i]) continue;
      ++loops;
      for (std::int32_t k = static_cast<std::int32_t>(i); !seen[static_cast<std::size_t>(k)];
           k = nodes_[static_cast<std::size_t>(k)].next)
        seen[static_cast<std::size_t>(k)] = 1;
    }
    return loops;
  }

  std::vector<Vec3> V, N;
  std::vector<double> H;
  Triangles T;
  std::size_t closed_fronts = 0;
  bool capped = false;

 private:
  static std::uint64_t edge_key(std::int32_t a, std::int32_t b) {
    if (a > b) std::swap(a, b);
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
  }
  int triangles_on(std::int32_t a, std::int32_t b) const {
    const auto it = edge_count_.find(edge_key(a, b));
    return it == edge_count_.end() ? 0 : it->second;
  }
  void add_triangle(std::int32_t a, std::int32_t b, std::int32_t c) {
    T.push_back({a, b, c});
    ++edge_count_[edge_key(a, b)];
    ++edge_count_[edge_key(b, c)];
    ++edge_count_[edge_key(c, a)];
  }

  std::int32_t vert(std::int32_t node) const { return nodes_[static_cast<std::size_t>(node)].v; }
  const Vec3& pos(std::int32_t node) const { return V[static_cast<std::size_t>(vert(node))]; }

  void link(std::int32_t a, std::int32_t b) {
    nodes_[static_cast<std::size_t>(a)].next = b;
    nodes_[static_cast<std::size_t>(b)].prev = a;
  }

  void kill(std::int32_t a) {
    Node& nd = nodes_[static_cast<std::size_t>(a)];
    if (!nd.alive) return;
    nd.alive = false;
    ++nd.version;
    auto& cell = grid_[key(V[static_cast<std::size_t>(nd.v)])];
    cell.erase(std::find(cell.begin(), cell.end(), a));
  }

  std::int64_t key(const Vec3& x) const {
    const auto c = [&](double t) { return static_cast<std::int64_t>(std::floor(t / cell_)) & 0x1fffff; };
    return (c(x.x()) << 42) | (c(x.y()) << 21) | c(x.z());
  }

  // Live nodes whose vertex lies within r of x (r <= cell), in id order.
  std::vector<std::int32_t> nodes_near(const Vec3& x, double r) const {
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

  // Is a mesh vertex other than a and b within r of x?
  bool vertex_near(const Vec3& x, double r, std::int32_t a, std::int32_t b) const {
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

  // Front angle at node i, on its unmeshed side, in [0, 2 pi).
  double angle(std::int32_t i) const {
    const Node& nd = nodes_[static_cast<std::size_t>(i)];
    const Vec3& n = N[static_cast<std::size_t>(nd.v)];
    const Vec3 v = pos(i);
    Vec3 e1 = pos(nd.next) - v, e2 = pos(nd.prev) - v;
    e1 -= n * n.dot(e1);
    e2 -= n * n.dot(e2);
    double a = std::atan2(e1.cross(e2).dot(n), e1.dot(e2));
    return a < 0 ? a + 2 * kPi : a;
  }

  void push(std::int32_t i) {
    Node& nd = nodes_[static_cast<std::size_t>(i)];
    ++nd.version;
    nd.failures = 0;
    queue_.push({-angle(i), -i, nd.version});
  }

  // May the triangle (a, b, c) (vertex ids, counterclockwise about the
  // surface) join the mesh? Its edges must not cross a front edge and no
  // front vertex may lie inside it, in its own plane; `existing` lists the
  // edges that are front edges already (not tested).
  bool valid(std::int32_t a, std::int32_t b, std::int32_t c,
             std::initializer_list<std::pair<std::int32_t, std::int32_t>> existing, bool last = false) const {
    if (a == b || b == c || a == c) return false;
    // Topology: a front edge the triangle closes has one triangle already,
    // every other edge none (else the mesh would stop being a manifold).
    auto listed = [&](std::int32_t x, std::int32_t y) {
      for (const auto& e : existing)
        if ((e.first == x && e.second == y) || (e.first == y && e.second == x)) return true;
      return false;
    };
    for (const auto& [x, y] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
      const int t = triangles_on(x, y);
      if (listed(x, y) ? t != 1 : t != 0) return false;
    }
    const Vec3 &pa = V[static_cast<std::size_t>(a)], &pb = V[static_cast<std::size_t>(b)],
               &pc = V[static_cast<std::size_t>(c)];
    Vec3 tn = (pb - pa).cross(pc - pa);
    const double area2 = tn.norm();
    if (!(area2 > 0)) return false;
    tn /= area2;
    const Vec3 n = (N[static_cast<std::size_t>(a)] + N[static_cast<std::size_t>(b)] + N[static_cast<std::size_t>(c)])
                       .normalized();
    if (tn.dot(n) < (last ? 0.0 : 0.3)) return false;
    for (const std::int32_t k : {a, b, c})
      if (tn.dot(N[static_cast<std::size_t>(k)]) < (last ? -0.2 : 0.1)) return false;
    // Smallest angle.
    const double la = (pb - pc).norm(), lb = (pc - pa).norm(), lc = (pa - pb).norm();
    const double longest = std::max({la, lb, lc});
    if (area2 / (longest * longest) < (last ? 0.02 : 0.12)) return false;  // about 7 degrees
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
    auto is_existing = [&](std::int32_t x, std::int32_t y) {
      for (const auto& e : existing)
        if ((e.first == x && e.second == y) || (e.first == y && e.second == x)) return true;
      return false;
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
        if (cross2(B - A, X - A) > 0 && cross2(C - B, X - B) > 0 && cross2(A - C, X - C) > 0) return false;
      }
      // The front edge k -> next.
      const std::int32_t m = nodes_[static_cast<std::size_t>(nd.next)].v;
      const Eigen::Vector2d Y = flat(V[static_cast<std::size_t>(m)]);
      for (int e = 0; e < 3; ++e) {
        const auto [p, q] = edges[e];
        if (is_existing(p, q)) continue;
        if (nd.v == p || nd.v == q || m == p || m == q) continue;
        if (crosses(*ends[e][0], *ends[e][1], X, Y)) return false;
      }
    }
    return true;
  }

  // Ear at node i: the triangle (prev, i, next); i leaves the front.
  bool try_ear(std::int32_t i) {
    const std::int32_t p = nodes_[static_cast<std::size_t>(i)].prev, q = nodes_[static_cast<std::size_t>(i)].next;
    if (!valid(vert(p), vert(i), vert(q), {{vert(p), vert(i)}, {vert(i), vert(q)}})) return false;
    add_triangle(vert(p), vert(i), vert(q));
    kill(i);
    link(p, q);
    push(p);
    push(q);
    return true;
  }

  // The front edge i -> next grows a triangle.
  bool try_grow(std::int32_t i) {
    const std::int32_t j = nodes_[static_cast<std::size_t>(i)].next;
    const std::int32_t u = vert(i), w = vert(j);
    const Vec3 &pu = V[static_cast<std::size_t>(u)], &pw = V[static_cast<std::size_t>(w)];
    const Vec3 n = (N[static_cast<std::size_t>(u)] + N[static_cast<std::size_t>(w)]).normalized();
    const double h = 0.5 * (H[static_cast<std::size_t>(u)] + H[static_cast<std::size_t>(w)]);
    const Vec3 e = pw - pu;
    const Vec3 left = n.cross(e).normalized();
    const double len = e.norm();
    const double height = std::sqrt(std::max(0.0, h * h - 0.25 * len * len));
    const Vec3 ideal = 0.5 * (pu + pw) + left * std::max(height, 0.5 * len);
    // An existing front vertex near the ideal point, nearest first.
    std::vector<std::pair<double, std::int32_t>> near;
    for (const std::int32_t k : nodes_near(ideal, std::min(cell_, 0.8 * h))) {
      if (k == i || k == j) continue;
      near.push_back({(pos(k) - ideal).norm(), k});
    }
    std::sort(near.begin(), near.end());
    for (const auto& [d, k] : near) {
      if ((pos(k) - pu).dot(left) <= 0) continue;  // behind the edge
      const std::int32_t x = vert(k);
      if (k == nodes_[static_cast<std::size_t>(j)].next) {  // ear at j
        if (valid(u, w, x, {{u, w}, {w, x}})) {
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
        if (valid(u, w, x, {{u, w}, {x, u}})) {
          add_triangle(u, w, x);
          kill(i);
          link(k, j);
          push(k);
          push(j);
          return true;
        }
        continue;
      }
      if (!valid(u, w, x, {{u, w}})) continue;
      // Split (one loop) or merge (two loops) at x.
      add_triangle(u, w, x);
      const std::int32_t kp = nodes_[static_cast<std::size_t>(k)].prev;
      const std::int32_t k2 = add_node(x);
      link(i, k);
      link(kp, k2);
      link(k2, j);
      for (std::int32_t m : {i, j, k, k2}) push(m);
      return true;
    }
    // A new vertex on the surface.
    Vec3 x, nx;
    double kx;
    if (!s_.project(ideal, n, x, nx, kx)) return false;
    // A patch that throws the point far off (across a crease, a thin
    // part) or turns its normal over is not this surface.
    if ((x - ideal).norm() > 0.5 * h || nx.dot(n) < 0.5) return false;
    // Beyond the samples (the border of an open surface): no vertex.
    if (s_.gap(x) > std::max(2.0 * mu_, 0.5 * h)) return false;
    for (const std::int32_t k : nodes_near(x, std::min(cell_, 0.45 * h)))
      if (k != i && k != j) return false;  // too close to the front: wait for a connection
    // Nor over the meshed part: no mesh vertex that close either.
    if (vertex_near(x, 0.45 * h, u, w)) return false;
    const std::int32_t v = add_vertex(x, nx, size_for(kx));
    if (!valid(u, w, v, {{u, w}})) {
      auto& cell = vgrid_[key(x)];
      cell.pop_back();
      V.pop_back();
      N.pop_back();
      H.pop_back();
      return false;
    }
    add_triangle(u, w, v);
    const std::int32_t k = add_node(v);
    link(i, k);
    link(k, j);
    for (std::int32_t m : {i, k, j}) push(m);
    return true;
  }

  Surface& s_;
  const MeshOptions& opt_;
  double mu_;
  double cell_;
  std::vector<Node> nodes_;
  std::unordered_map<std::int64_t, std::vector<std::int32_t>> grid_;   // live front nodes by cell
  std::unordered_map<std::int64_t, std::vector<std::int32_t>> vgrid_;  // all mesh vertices by cell
  std::unordered_map<std::uint64_t, int> edge_count_;                   // triangles per mesh edge
  std::priority_queue<std::tuple<double, std::int32_t, int>> queue_;
};

}  // namespace

MeshResult mesh_surface(const Points& points, const MeshOptions& opt) {
  opt.validate();
  FEATLINE_CHECK(points.rows() >= 10, "mesh_surface needs at least 10 points");
  FEATLINE_CHECK(points.allFinite(), "mesh_surface needs finite points");
  Surface surface(points, opt.neighbors);
  MeshResult res;
  res.mu = surface.mu();
  FEATLINE_CHECK(res.mu > 0, "mesh_surface: the points coincide");
  const Vec3 centroid = points.colwise().mean().transpose();
  Eigen::Index start = 0;
  (points.rowwise() - centroid.transpose()).rowwise().squaredNorm().minCoeff(&start);
  // Outward: away from the centroid of the whole cloud, for closed surfaces.
  const Vec3 at = points.row(start).transpose();
  Vec3 outward = at - centroid;
  {
    QuadraticPatch patch;
    Vec3 ref = outward.norm() > 0 ? outward.normalized() : Vec3::UnitZ();
    if (surface.fit(at, ref, patch)) outward = patch.n;
  }
  Front front(surface, opt, res.mu);
  if (front.seed(at, outward.normalized())) {
    front.run(static_cast<std::size_t>(opt.max_triangles_per_point * static_cast<double>(points.rows())) + 16);
  }
  res.vertices.resize(static_cast<Eigen::Index>(front.V.size()), 3);
  for (std::size_t i = 0; i < front.V.size(); ++i) res.vertices.row(static_cast<Eigen::Index>(i)) = front.V[i];
  res.triangles = std::move(front.T);
  res.closed_fronts = front.closed_fronts;
  res.open_fronts = front.open_loops();
  res.capped = front.capped;
  res.patches = surface.fits();
  CheckOptions copt;
  res.check = check_mesh(res.vertices, res.triangles, copt);
  return res;
}

}  // namespace featline::mesher
