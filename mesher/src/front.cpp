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
#include <map>
#include <numeric>
#include <queue>
#include <tuple>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "geometry/kdtree.h"
#include "featline/mesher/mesher.h"
#include "geometry/patches.h"
#include "recover/wedges.h"
#include "walks.h"

namespace featline::mesher {

void MeshOptions::validate() const {
  FEATLINE_CHECK(edge >= 0 && std::isfinite(edge), "edge must be finite and >= 0");
  FEATLINE_CHECK(max_error > 0 && std::isfinite(max_error), "max_error must be positive");
  FEATLINE_CHECK(min_edge > 0 && max_edge >= min_edge && std::isfinite(max_edge), "need 0 < min_edge <= max_edge");
  FEATLINE_CHECK(neighbors >= 10 && neighbors <= 256, "neighbors must lie in [10, 256]");
  FEATLINE_CHECK(max_triangles_per_point > 0, "max_triangles_per_point must be positive");
  FEATLINE_CHECK(gradation > 1 && std::isfinite(gradation), "gradation must be finite and > 1");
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

  const KdTree3& tree() const { return tree_; }
  void set_faces(const std::vector<std::int32_t>* faces) { faces_ = faces; }

  // Patch of the points nearest to x (of face `face` only, when the points
  // have faces and face >= 0), its normal turned along `ref`.
  bool fit(const Vec3& x, const Vec3& ref, QuadraticPatch& patch, std::int32_t face = -1) {
    std::size_t found = 0;
    if (faces_ && face >= 0) {
      for (const std::size_t wide : {3, 8}) {
        const std::size_t want = wide * static_cast<std::size_t>(k_);
        wide_ids_.resize(want);
        wide_d2_.resize(want);
        const std::size_t got = tree_.nearest(x.data(), want, wide_ids_.data(), wide_d2_.data());
        found = 0;
        for (std::size_t j = 0; j < got && found < static_cast<std::size_t>(k_); ++j)
          if ((*faces_)[static_cast<std::size_t>(wide_ids_[j])] == face) ids_[found++] = wide_ids_[j];
        if (found >= static_cast<std::size_t>(k_) || got < want) break;
      }
      if (found < 12) return false;
    } else {
      found = tree_.nearest(x.data(), static_cast<std::size_t>(k_), ids_.data(), d2_.data());
    }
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
  bool project(const Vec3& x, const Vec3& ref, Vec3& out, Vec3& normal, double& curvature, std::int32_t face = -1,
               int steps = 2, double* rms = nullptr) {
    Vec3 y = x;
    QuadraticPatch patch;
    for (int step = 0; step < steps; ++step) {
      if (!fit(y, ref, patch, face)) return false;
      y = patch.project(y);
    }
    if (!y.allFinite()) return false;
    normal = patch.gradient(y).normalized();
    if (normal.dot(ref) < 0) normal = -normal;
    const Eigen::Vector2d k = patch.principal_curvatures();
    curvature = std::max(std::abs(k[0]), std::abs(k[1]));
    if (rms) *rms = patch.rms;
    out = y;
    return true;
  }

 private:
  const Points& points_;
  KdTree3 tree_;
  int k_;
  std::vector<std::int32_t> ids_, wide_ids_;
  std::vector<double> d2_, wide_d2_;
  const std::vector<std::int32_t>* faces_ = nullptr;
  double mu_ = 0;
  std::size_t fits_ = 0;
};

// Key of the undirected edge a - b.
std::uint64_t edge_key(std::int32_t a, std::int32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

struct Node {
  std::int32_t v = -1;
  Vec3 n = Vec3::UnitZ();  // normal of the node's face at its vertex
  std::int32_t face = -1;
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
  // Target edge length at curvature k where the points scatter by rms
  // about their patch: the chordal error bound, but never finer than the
  // noise (resolving the noise is no use).
  double size_for(double k, double rms = 0.0) const {
    if (opt_.edge > 0) return opt_.edge;
    const double eps = std::max(opt_.max_error * mu_, 2.0 * rms);
    double h = opt_.max_edge * mu_;
    if (k * eps > 1e-12) {
      const double r = 1.0 / k;
      h = 2.0 * std::sqrt(std::max(0.0, 2.0 * r * eps - eps * eps));
    }
    return std::clamp(h, opt_.min_edge * mu_, opt_.max_edge * mu_);
  }

  std::int32_t add_vertex(const Vec3& x, const Vec3& n, double h, std::int32_t face = -1) {
    V.push_back(x);
    F.push_back(face);
    N.push_back(n);
    H.push_back(h);
    const auto id = static_cast<std::int32_t>(V.size() - 1);
    vgrid_[key(x)].push_back(id);
    return id;
  }

  std::int32_t add_node(std::int32_t v) { return add_node(v, N[static_cast<std::size_t>(v)], -1); }
  std::int32_t add_node(std::int32_t v, const Vec3& n, std::int32_t face) {
    Node nd;
    nd.v = v;
    nd.n = n;
    nd.face = face;
    nodes_.push_back(nd);
    const auto id = static_cast<std::int32_t>(nodes_.size() - 1);
    grid_[key(V[static_cast<std::size_t>(v)])].push_back(id);
    return id;
  }

  bool seed(const Vec3& at, const Vec3& outward) {
    Vec3 x, n;
    double k, rms = 0;
    if (!s_.project(at, outward, x, n, k, -1, 2, &rms)) return false;
    const double h = size_for(k, rms);
    const Vec3 u = n.unitOrthogonal(), w = n.cross(u);
    std::int32_t tri[3];
    for (int i = 0; i < 3; ++i) {
      const double a = kPi / 2 + 2 * kPi * i / 3;
      Vec3 y, m;
      double ky, ry = 0;
      if (!s_.project(x + h / std::sqrt(3.0) * (std::cos(a) * u + std::sin(a) * w), n, y, m, ky, -1, 2, &ry))
        return false;
      tri[i] = add_vertex(y, m, size_for(ky, ry));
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

  // The feature vertices and the walks around the faces as the first
  // fronts (the faces on their left); feature edges only ever join
  // triangles as front edges.
  void start(const detail::FaceWalks& fw) {
    const std::size_t m = fw.vertices.size();
    std::vector<double> len(m, 0.0);
    std::vector<int> count(m, 0);
    for (const auto& e : fw.edges) {
      const double l =
          (fw.vertices[static_cast<std::size_t>(e[0])] - fw.vertices[static_cast<std::size_t>(e[1])]).norm();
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

  // Closes the loops left open with at most `max_nodes` nodes by ears,
  // sharpest valid ear first; returns how many it closed.
  std::size_t fill_holes(int max_nodes) {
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
        const std::int32_t p = nodes_[static_cast<std::size_t>(any)].prev,
                           q = nodes_[static_cast<std::size_t>(any)].next;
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

  // Tangential relaxation (Sec. 5.1): every vertex from `first_free` on
  // moves halfway to the centroid of its ring, within its tangent plane,
  // back onto its face's patch; a move that would make the smallest angle
  // of its triangles smaller or turn one of them is not made.
  void relax(int sweeps, std::size_t first_free) {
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

  const std::unordered_set<std::uint64_t>& feature_edges() const { return feature_edges_; }

  std::vector<Vec3> V, N;
  std::vector<std::int32_t> F;  // face of each vertex (-1: feature vertex or no faces)
  std::vector<double> H;
  Triangles T;
  std::size_t closed_fronts = 0;
  bool capped = false;

 private:
  int triangles_on(std::int32_t a, std::int32_t b) const {
    const auto it = edge_count_.find(edge_key(a, b));
    return it == edge_count_.end() ? 0 : it->second;
  }
  void add_triangle(std::int32_t a, std::int32_t b, std::int32_t c) {
    tgrid_[key((V[static_cast<std::size_t>(a)] + V[static_cast<std::size_t>(b)] + V[static_cast<std::size_t>(c)]) /
               3.0)]
        .push_back(static_cast<std::int32_t>(T.size()));
    T.push_back({a, b, c});
    ++edge_count_[edge_key(a, b)];
    ++edge_count_[edge_key(b, c)];
    ++edge_count_[edge_key(c, a)];
  }

  std::int32_t vert(std::int32_t node) const { return nodes_[static_cast<std::size_t>(node)].v; }
  const Vec3& nn(std::int32_t node) const { return nodes_[static_cast<std::size_t>(node)].n; }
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
    const Vec3& n = nd.n;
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
  bool valid(std::int32_t a, std::int32_t b, std::int32_t c, const Vec3& na, const Vec3& nb, const Vec3& nc,
             std::initializer_list<std::pair<std::int32_t, std::int32_t>> existing, bool last = false) const {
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

  // Feature edges with an end or their midpoint in a cell next to x's.
  std::vector<std::size_t> features_near(const Vec3& x) const {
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

  // Ear at node i: the triangle (prev, i, next); i leaves the front.
  bool try_ear(std::int32_t i) {
    const std::int32_t p = nodes_[static_cast<std::size_t>(i)].prev, q = nodes_[static_cast<std::size_t>(i)].next;
    if (!valid(vert(p), vert(i), vert(q), nn(p), nn(i), nn(q), {{vert(p), vert(i)}, {vert(i), vert(q)}})) return false;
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
    // Beyond the samples (the border of an open surface): no vertex.
    if (s_.gap(x) > std::max(2.0 * mu_, 0.5 * h)) return false;
    for (const std::int32_t k : nodes_near(x, std::min(cell_, 0.45 * h)))
      if (k != i && k != j) return false;  // too close to the front: wait for a connection
    // Nor over the meshed part: no mesh vertex that close either.
    if (vertex_near(x, 0.45 * h, u, w)) return false;
    const std::int32_t v = add_vertex(x, nx, std::min(size_for(kx, rx), opt_.gradation * h), face);
    if (!valid(u, w, v, nn(i), nn(j), nx, {{u, w}})) {
      auto& cell = vgrid_[key(x)];
      cell.pop_back();
      V.pop_back();
      F.pop_back();
      N.pop_back();
      H.pop_back();
      return false;
    }
    add_triangle(u, w, v);
    const std::int32_t k = add_node(v, nx, face);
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
  std::unordered_map<std::uint64_t, int> edge_count_;                  // triangles per mesh edge
  std::unordered_set<std::uint64_t> feature_edges_;                    // edges on the feature lines
  std::vector<std::array<std::int32_t, 2>> fedges_;                    // the feature edges
  std::unordered_map<std::int64_t, std::vector<std::int32_t>> tgrid_;  // triangles by the cell of their centroid
  std::unordered_map<std::int64_t, std::vector<std::size_t>> fgrid_;   // feature edges by cell
  bool filling_ = false;                                               // closing holes: looser shape tests
  std::priority_queue<std::tuple<double, std::int32_t, int>> queue_;
};

// Triangles turned consistently across every manifold edge (breadth
// first from the lowest triangle of each component); a closed component is
// then turned outward (positive signed volume), an open one to agree with
// `normals` at the nearest points when given. Returns whether every closed
// component needed or got that.
bool orient_triangles(const std::vector<Vec3>& V, Triangles& T, const KdTree3* tree, const Points* normals) {
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> by_edge;
  const auto key = edge_key;
  for (std::size_t t = 0; t < T.size(); ++t)
    for (int c = 0; c < 3; ++c) by_edge[key(T[t][c], T[t][(c + 1) % 3])].push_back(static_cast<std::int32_t>(t));
  auto runs = [](const std::array<std::int32_t, 3>& t, std::int32_t a, std::int32_t b) {
    for (int c = 0; c < 3; ++c)
      if (t[c] == a && t[(c + 1) % 3] == b) return true;
    return false;
  };
  std::vector<char> done(T.size(), 0);
  bool outward = true;
  for (std::size_t t0 = 0; t0 < T.size(); ++t0) {
    if (done[t0]) continue;
    std::vector<std::int32_t> comp{static_cast<std::int32_t>(t0)};
    done[t0] = 1;
    bool closed = true;
    for (std::size_t head = 0; head < comp.size(); ++head) {
      const auto& t = T[static_cast<std::size_t>(comp[head])];
      for (int c = 0; c < 3; ++c) {
        const std::int32_t a = t[c], b = t[(c + 1) % 3];
        const auto& tris = by_edge[key(a, b)];
        if (tris.size() != 2) {
          if (tris.size() < 2) closed = false;
          continue;
        }
        const std::int32_t o = tris[0] == comp[head] ? tris[1] : tris[0];
        if (done[static_cast<std::size_t>(o)]) continue;
        done[static_cast<std::size_t>(o)] = 1;
        auto& to = T[static_cast<std::size_t>(o)];
        if (runs(to, a, b)) std::swap(to[1], to[2]);
        comp.push_back(o);
      }
    }
    double score = 0;
    if (closed) {
      for (const std::int32_t t : comp) {
        const auto& f = T[static_cast<std::size_t>(t)];
        score += V[static_cast<std::size_t>(f[0])].dot(
            V[static_cast<std::size_t>(f[1])].cross(V[static_cast<std::size_t>(f[2])]));
      }
    } else if (tree && normals) {
      for (const std::int32_t t : comp) {
        const auto& f = T[static_cast<std::size_t>(t)];
        const Vec3 &a = V[static_cast<std::size_t>(f[0])], &b = V[static_cast<std::size_t>(f[1])],
                   &c = V[static_cast<std::size_t>(f[2])];
        const Vec3 centroid = (a + b + c) / 3.0;
        std::int32_t id = 0;
        double d2 = 0;
        tree->nearest(centroid.data(), 1, &id, &d2);
        score += (b - a).cross(c - a).dot(normals->row(id).transpose());
      }
    } else {
      score = 1;
    }
    if (score < 0)
      for (const std::int32_t t : comp) std::swap(T[static_cast<std::size_t>(t)][1], T[static_cast<std::size_t>(t)][2]);
    if (closed && score == 0) outward = false;
  }
  return outward;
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
  // Loops by edges (each hole edge once), cut where they pass a vertex
  // twice (holes touching at a vertex).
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
  std::size_t closed = 0;
  for (std::vector<std::int32_t>& loop : loops) {
    if (loop.size() < 3 || loop.size() > static_cast<std::size_t>(max_edges)) continue;
    Vec3 n = Vec3::Zero();
    for (const std::int32_t v : loop) {
      const auto it = normal.find(v);
      if (it != normal.end()) n += it->second;
    }
    if (n.norm() == 0) continue;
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
      if (!triangulate_least_area(V, whole, count, fill)) continue;
      for (const auto& t : fill)
        for (int c = 0; c < 3; ++c) ++count[key(t[c], t[(c + 1) % 3])];
      T.insert(T.end(), fill.begin(), fill.end());
      ++closed;
      continue;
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
    ++closed;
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

// What check_mesh finds, repaired locally: the triangles of each problem
// and their neighbors up to `depth` edges away (never across a feature
// edge) are removed and the holes closed by ears. A round is kept only
// when it leaves fewer problem triangles and no more holes; after a failed
// round the region widens, and as a last resort it may cross feature
// edges. Returns the rounds kept.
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
    Triangles trial;
    trial.reserve(T.size());
    for (std::size_t t = 0; t < T.size(); ++t)
      if (!drop[t]) trial.push_back(T[t]);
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
  return kept;
}

// Drops the edge-connected pieces with fewer than `share` of the largest
// piece's triangles: shells the fronts closed off beside the surface (the
// fronts start from the feature lines of one surface). Returns the pieces
// dropped.
std::size_t drop_small_pieces(Triangles& T, double share) {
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
      if (!fresh) parent[find(t)] = find(it->second);
    }
  std::vector<std::size_t> size(T.size(), 0);
  std::size_t largest = 0;
  for (std::size_t t = 0; t < T.size(); ++t) largest = std::max(largest, ++size[find(t)]);
  const auto min_triangles = static_cast<std::size_t>(std::ceil(share * static_cast<double>(largest)));
  std::size_t dropped = 0;
  for (std::size_t t = 0; t < T.size(); ++t)
    if (find(t) == t && size[t] < min_triangles) ++dropped;
  if (dropped == 0) return 0;
  Triangles kept;
  kept.reserve(T.size());
  for (std::size_t t = 0; t < T.size(); ++t)
    if (size[find(t)] >= min_triangles) kept.push_back(T[t]);
  T = std::move(kept);
  return dropped;
}

// The front's mesh as a result: unused vertices dropped, checked.
void finish(Front& front, const Surface& surface, const MeshOptions& opt, const KdTree3* tree, const Points* normals,
            const detail::FaceWalks* fw, MeshResult& res) {
  res.outward = orient_triangles(front.V, front.T, tree, normals);
  std::unordered_set<std::uint64_t> borders;  // the mesh's true border: no hole
  if (fw)
    for (std::size_t e = 0; e < fw->edges.size(); ++e)
      if (fw->kind[e] == FeatureKind::Border) borders.insert(edge_key(fw->edges[e][0], fw->edges[e][1]));
  res.holes_filled += close_small_holes(front.V, front.T, borders, opt.fill_holes, nullptr);
  flip_edges(front.V, front.T, front.feature_edges(), 8);
  res.repaired = repair_problems(front.V, front.T, front.feature_edges(), borders, opt.fill_holes);
  res.pieces_dropped = drop_small_pieces(front.T, 0.05);
  res.open_fronts = count_holes(front.T, borders);
  std::vector<std::int32_t> remap(front.V.size(), -1);
  std::int32_t used = 0;
  for (const auto& t : front.T)
    for (const std::int32_t v : t)
      if (remap[static_cast<std::size_t>(v)] < 0) remap[static_cast<std::size_t>(v)] = used++;
  // Ids in the front's order (feature vertices first).
  used = 0;
  for (std::size_t v = 0; v < front.V.size(); ++v) remap[v] = remap[v] >= 0 ? used++ : -1;
  res.vertices.resize(used, 3);
  for (std::size_t v = 0; v < front.V.size(); ++v)
    if (remap[v] >= 0) res.vertices.row(remap[v]) = front.V[v].transpose();
  res.triangles = std::move(front.T);
  for (auto& t : res.triangles)
    for (std::int32_t& v : t) v = remap[static_cast<std::size_t>(v)];
  if (fw) {
    res.faces = fw->walks.size();
    for (std::size_t e = 0; e < fw->edges.size(); ++e) {
      const std::int32_t a = remap[static_cast<std::size_t>(fw->edges[e][0])],
                         b = remap[static_cast<std::size_t>(fw->edges[e][1])];
      if (a < 0 || b < 0) continue;
      res.feature_edges.push_back({a, b});
      res.feature_kind.push_back(fw->kind[e]);
    }
  }
  res.closed_fronts = front.closed_fronts;
  res.capped = front.capped;
  res.patches = surface.fits();
  res.check = check_mesh(res.vertices, res.triangles, CheckOptions{});
}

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
    res.holes_filled = front.fill_holes(opt.fill_holes);
    front.relax(opt.relax, 0);
  }
  finish(front, surface, opt, nullptr, nullptr, nullptr, res);
  return res;
}

MeshResult mesh_point_cloud(const Points& points, const FeatureResult& features, const MeshOptions& opt) {
  opt.validate();
  FEATLINE_CHECK(features.num_points() == static_cast<std::size_t>(points.rows()),
                 "mesh_point_cloud: the feature result has another number of points");
  if (!opt.features || !features.recovered || features.strips.empty()) return mesh_surface(points, opt);
  FEATLINE_CHECK(points.rows() >= 10, "mesh_point_cloud needs at least 10 points");
  FEATLINE_CHECK(points.allFinite(), "mesh_point_cloud needs finite points");
  Surface surface(points, opt.neighbors);
  MeshResult res;
  res.mu = surface.mu();
  FEATLINE_CHECK(res.mu > 0, "mesh_point_cloud: the points coincide");
  Front front(surface, opt, res.mu);
  const detail::FaceWalks fw = detail::face_walks(points, surface.tree(), features, res.mu,
                                                  [&](double k, double rms) { return front.size_for(k, rms); });
  surface.set_faces(&fw.point_face);
  front.start(fw);
  front.run(static_cast<std::size_t>(opt.max_triangles_per_point * static_cast<double>(points.rows())) + 16);
  res.holes_filled = front.fill_holes(opt.fill_holes);
  front.relax(opt.relax, fw.vertices.size());
  finish(front, surface, opt, &surface.tree(), &features.normals, &fw, res);
  return res;
}

}  // namespace featline::mesher
