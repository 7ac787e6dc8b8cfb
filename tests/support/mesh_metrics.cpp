#include "mesh_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "segment_grid.h"

namespace featline::testing {

namespace {

using Vec3 = Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

double segment_distance2(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp(ab.dot(p - a) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).squaredNorm();
}

/// Squared distance to a triangle: the projection when it falls inside,
/// otherwise the nearest of the edges whose outer side p lies on (for a
/// convex polygon the nearest boundary point is on one of those).
double triangle_distance2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  const double nn = n.squaredNorm();
  if (!(nn > 0.0))
    return std::min({segment_distance2(p, a, b), segment_distance2(p, b, c), segment_distance2(p, c, a)});
  const bool out_ab = n.dot((b - a).cross(p - a)) < 0.0;
  const bool out_bc = n.dot((c - b).cross(p - b)) < 0.0;
  const bool out_ca = n.dot((a - c).cross(p - c)) < 0.0;
  if (!out_ab && !out_bc && !out_ca) {
    const double d = n.dot(p - a);
    return d * d / nn;
  }
  double best = kInf;
  if (out_ab) best = std::min(best, segment_distance2(p, a, b));
  if (out_bc) best = std::min(best, segment_distance2(p, b, c));
  if (out_ca) best = std::min(best, segment_distance2(p, c, a));
  return best;
}

double box_distance2(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  const Vec3 d = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  return d.squaredNorm();
}

Vec3 row(const Points& m, Eigen::Index i) { return m.row(i).transpose(); }

/// Adds the triangles (a, b, c), outward for a convex surface around the
/// origin: turned so that the normal points away from the origin.
class MeshBuilder {
 public:
  int vertex(const Vec3& p) {
    v_.push_back(p);
    return static_cast<int>(v_.size() - 1);
  }
  void triangle(int a, int b, int c) {
    const Vec3 n = (v_[b] - v_[a]).cross(v_[c] - v_[a]);
    if (n.dot(v_[a] + v_[b] + v_[c]) < 0.0) std::swap(b, c);
    f_.push_back({a, b, c});
  }
  void quad(int a, int b, int c, int d) {
    triangle(a, b, c);
    triangle(a, c, d);
  }
  TriangleMesh mesh() const {
    TriangleMesh m;
    m.vertices.resize(static_cast<Eigen::Index>(v_.size()), 3);
    for (std::size_t i = 0; i < v_.size(); ++i) m.vertices.row(static_cast<Eigen::Index>(i)) = v_[i].transpose();
    m.faces.resize(static_cast<Eigen::Index>(f_.size()), 3);
    for (std::size_t i = 0; i < f_.size(); ++i)
      for (int j = 0; j < 3; ++j) m.faces(static_cast<Eigen::Index>(i), j) = f_[i][static_cast<std::size_t>(j)];
    return m;
  }

 private:
  std::vector<Vec3> v_;
  std::vector<std::array<int, 3>> f_;
};

TriangleMesh cube_mesh(double edge, bool top) {
  if (!(edge > 0.0)) throw std::invalid_argument("true_surface_cube: edge must be positive");
  MeshBuilder b;
  const double h = edge / 2.0;
  for (int i = 0; i < 8; ++i) b.vertex(Vec3((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? h : -h));
  b.quad(0, 2, 6, 4);  // x = -h
  b.quad(1, 3, 7, 5);  // x = +h
  b.quad(0, 1, 5, 4);  // y = -h
  b.quad(2, 3, 7, 6);  // y = +h
  b.quad(0, 1, 3, 2);  // z = -h
  if (top) b.quad(4, 5, 7, 6);
  return b.mesh();
}

using grid::cell_key;
using grid::cell_of;
using grid::SegmentGrid;

/// Sum and max of f(i) over i in [0, n), in parallel over fixed blocks
/// combined in order (the same result for any thread count).
template <class F>
void sum_max(std::size_t n, const F& f, double& sum, double& max) {
  constexpr std::size_t kBlock = 4096;
  const auto blocks = static_cast<std::int64_t>((n + kBlock - 1) / kBlock);
  std::vector<double> bs(static_cast<std::size_t>(blocks), 0.0), bm(static_cast<std::size_t>(blocks), 0.0);
#pragma omp parallel for schedule(dynamic, 1)
  for (std::int64_t b = 0; b < blocks; ++b) {
    const std::size_t lo = static_cast<std::size_t>(b) * kBlock, hi = std::min(n, lo + kBlock);
    double s = 0.0, m = 0.0;
    for (std::size_t i = lo; i < hi; ++i) {
      const double d = f(i);
      s += d;
      m = std::max(m, d);
    }
    bs[static_cast<std::size_t>(b)] = s;
    bm[static_cast<std::size_t>(b)] = m;
  }
  sum = 0.0;
  max = 0.0;
  for (std::size_t b = 0; b < bs.size(); ++b) {
    sum += bs[b];
    max = std::max(max, bm[b]);
  }
}

void check_ids(const Points& vertices, const mesher::Triangles& tris, const char* what) {
  const auto nv = static_cast<std::int64_t>(vertices.rows());
  for (const auto& t : tris)
    for (const std::int32_t v : t)
      if (v < 0 || v >= nv) throw std::invalid_argument(std::string(what) + ": vertex id out of range");
}

}  // namespace

TriangleMesh true_surface_cube(double edge) { return cube_mesh(edge, true); }

TriangleMesh true_surface_open_box(double edge) { return cube_mesh(edge, false); }

TriangleMesh true_surface_closed_cylinder(double radius, double height, int segments) {
  if (!(radius > 0.0 && height > 0.0) || segments < 3)
    throw std::invalid_argument("true_surface_closed_cylinder: need radius, height > 0 and segments >= 3");
  const double chord = 2.0 * kPi * radius / segments;
  const int rows = std::max(1, static_cast<int>(std::lround(height / chord)));
  MeshBuilder b;
  auto ring_vertex = [&](int r, int i) { return r * segments + i % segments; };
  for (int r = 0; r <= rows; ++r) {
    const double z = -height / 2.0 + height * r / rows;
    for (int i = 0; i < segments; ++i) {
      const double a = 2.0 * kPi * i / segments;
      b.vertex(Vec3(radius * std::cos(a), radius * std::sin(a), z));
    }
  }
  for (int r = 0; r < rows; ++r)
    for (int i = 0; i < segments; ++i)
      b.quad(ring_vertex(r, i), ring_vertex(r, i + 1), ring_vertex(r + 1, i + 1), ring_vertex(r + 1, i));
  const int bottom = b.vertex(Vec3(0, 0, -height / 2.0));
  const int top = b.vertex(Vec3(0, 0, height / 2.0));
  for (int i = 0; i < segments; ++i) {
    b.triangle(bottom, ring_vertex(0, i), ring_vertex(0, i + 1));
    b.triangle(top, ring_vertex(rows, i), ring_vertex(rows, i + 1));
  }
  return b.mesh();
}

TriangleMesh true_surface_sphere(double radius, int subdivisions) {
  if (!(radius > 0.0) || subdivisions < 0 || subdivisions > 10)
    throw std::invalid_argument("true_surface_sphere: need radius > 0 and 0 <= subdivisions <= 10");
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                         {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  for (Vec3& p : v) p.normalize();
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const std::pair<int, int> key(std::min(a, b), std::max(a, b));
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[static_cast<std::size_t>(a)] + v[static_cast<std::size_t>(b)]).normalized());
      const int id = static_cast<int>(v.size() - 1);
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::array<int, 3>> next;
    next.reserve(4 * f.size());
    for (const auto& t : f) {
      const int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      next.push_back({t[0], a, c});
      next.push_back({t[1], b, a});
      next.push_back({t[2], c, b});
      next.push_back({a, b, c});
    }
    f = std::move(next);
  }
  MeshBuilder b;
  for (const Vec3& p : v) b.vertex(radius * p);
  for (const auto& t : f) b.triangle(t[0], t[1], t[2]);
  return b.mesh();
}

TriangleMesh to_triangle_mesh(const Points& vertices, const mesher::Triangles& tris) {
  check_ids(vertices, tris, "to_triangle_mesh");
  TriangleMesh m;
  m.vertices = vertices;
  m.faces.resize(static_cast<Eigen::Index>(tris.size()), 3);
  for (std::size_t i = 0; i < tris.size(); ++i)
    for (int j = 0; j < 3; ++j) m.faces(static_cast<Eigen::Index>(i), j) = tris[i][static_cast<std::size_t>(j)];
  return m;
}

double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return std::sqrt(triangle_distance2(p, a, b, c));
}

SurfaceDistance::SurfaceDistance(const TriangleMesh& mesh) {
  const Eigen::Index nf = mesh.faces.rows(), nv = mesh.vertices.rows();
  if (nf > std::numeric_limits<std::int32_t>::max() / 2)
    throw std::invalid_argument("SurfaceDistance: too many triangles");
  tris_.reserve(static_cast<std::size_t>(nf));
  std::vector<Vec3> centers;
  centers.reserve(static_cast<std::size_t>(nf));
  for (Eigen::Index f = 0; f < nf; ++f) {
    std::array<Vec3, 3> t;
    for (int j = 0; j < 3; ++j) {
      const int id = mesh.faces(f, j);
      if (id < 0 || id >= nv) throw std::invalid_argument("SurfaceDistance: face id out of range");
      t[static_cast<std::size_t>(j)] = row(mesh.vertices, id);
    }
    centers.push_back((t[0] + t[1] + t[2]) / 3.0);
    tris_.push_back(t);
  }
  if (!tris_.empty()) build(0, static_cast<std::int32_t>(tris_.size()), centers);
}

SurfaceDistance::SurfaceDistance(Function distance) : function_(std::move(distance)) {
  if (!function_) throw std::invalid_argument("SurfaceDistance: empty function");
}

/// Builds the subtree of tris_[begin, end) (reordered in place with
/// `centers`); returns its node index.
std::int32_t SurfaceDistance::build(std::int32_t begin, std::int32_t end, std::vector<Vec3>& centers) {
  const auto me = static_cast<std::int32_t>(nodes_.size());
  nodes_.emplace_back();
  Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
  Vec3 clo = lo, chi = hi;
  for (std::int32_t i = begin; i < end; ++i) {
    for (const Vec3& p : tris_[static_cast<std::size_t>(i)]) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    clo = clo.cwiseMin(centers[static_cast<std::size_t>(i)]);
    chi = chi.cwiseMax(centers[static_cast<std::size_t>(i)]);
  }
  nodes_[static_cast<std::size_t>(me)].lo = lo;
  nodes_[static_cast<std::size_t>(me)].hi = hi;
  if (end - begin <= 4) {
    nodes_[static_cast<std::size_t>(me)].first = begin;
    nodes_[static_cast<std::size_t>(me)].count = end - begin;
    return me;
  }
  Eigen::Index axis = 0;
  (chi - clo).maxCoeff(&axis);
  const std::int32_t mid = begin + (end - begin) / 2;
  // Sort a permutation, then apply it to both arrays.
  std::vector<std::int32_t> order(static_cast<std::size_t>(end - begin));
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = begin + static_cast<std::int32_t>(k);
  std::nth_element(order.begin(), order.begin() + (mid - begin), order.end(), [&](std::int32_t a, std::int32_t b) {
    return centers[static_cast<std::size_t>(a)][axis] < centers[static_cast<std::size_t>(b)][axis];
  });
  std::vector<std::array<Vec3, 3>> t(order.size());
  std::vector<Vec3> c(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    t[k] = tris_[static_cast<std::size_t>(order[k])];
    c[k] = centers[static_cast<std::size_t>(order[k])];
  }
  std::copy(t.begin(), t.end(), tris_.begin() + begin);
  std::copy(c.begin(), c.end(), centers.begin() + begin);
  build(begin, mid, centers);  // the first child: me + 1
  const std::int32_t right = build(mid, end, centers);
  nodes_[static_cast<std::size_t>(me)].first = right;
  return me;
}

double SurfaceDistance::distance(const Vec3& p) const {
  if (function_) return function_(p);
  if (nodes_.empty()) return kInf;
  struct Item {
    std::int32_t node;
    double d2;
  };
  Item stack[128];  // balanced tree: depth <= 31
  int top = 0;
  double best = kInf;
  stack[top++] = {0, box_distance2(p, nodes_[0].lo, nodes_[0].hi)};
  while (top > 0) {
    const Item it = stack[--top];
    if (it.d2 >= best) continue;
    const Node& n = nodes_[static_cast<std::size_t>(it.node)];
    if (n.count > 0) {
      for (std::int32_t i = n.first; i < n.first + n.count; ++i) {
        const auto& t = tris_[static_cast<std::size_t>(i)];
        best = std::min(best, triangle_distance2(p, t[0], t[1], t[2]));
      }
      continue;
    }
    Item a{it.node + 1, 0.0}, b{n.first, 0.0};
    a.d2 = box_distance2(p, nodes_[static_cast<std::size_t>(a.node)].lo, nodes_[static_cast<std::size_t>(a.node)].hi);
    b.d2 = box_distance2(p, nodes_[static_cast<std::size_t>(b.node)].lo, nodes_[static_cast<std::size_t>(b.node)].hi);
    if (a.d2 < b.d2) std::swap(a, b);  // the nearer child is popped first
    if (a.d2 < best) stack[top++] = a;
    if (b.d2 < best) stack[top++] = b;
  }
  return std::sqrt(best);
}

SurfaceDistance::Function sphere_distance(double radius) {
  return [radius](const Vec3& p) { return std::abs(p.norm() - radius); };
}

SurfaceDistance::Function closed_cylinder_distance(double radius, double height) {
  const double h = height / 2.0;
  return [radius, h](const Vec3& p) {
    const double rho = std::hypot(p.x(), p.y());
    const double az = std::abs(p.z());
    const double side = std::hypot(rho - radius, std::max(az - h, 0.0));
    const double cap = std::hypot(std::max(rho - radius, 0.0), az - h);
    return std::min(side, cap);
  };
}

std::vector<Vec3> as_vectors(const Points& points) {
  std::vector<Vec3> out(static_cast<std::size_t>(points.rows()));
  for (Eigen::Index i = 0; i < points.rows(); ++i) out[static_cast<std::size_t>(i)] = row(points, i);
  return out;
}

namespace {

// Share of the length of `truth` whose pieces (length <= tol / 4) have their
// midpoint within tol of a segment of `grid`.
double covered_share(const std::vector<Segment>& truth, const SegmentGrid& grid, double tol) {
  double covered = 0.0, total = 0.0;
  for (const Segment& s : truth) {
    const Vec3 d = s.b - s.a;
    const double len = d.norm();
    total += len;
    const auto pieces = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(len / (0.25 * tol))));
    std::size_t near = 0;
    for (std::size_t k = 0; k < pieces; ++k)
      near += grid.near(s.a + (static_cast<double>(k) + 0.5) / static_cast<double>(pieces) * d, tol);
    covered += len * static_cast<double>(near) / static_cast<double>(pieces);
  }
  return total > 0.0 ? covered / total : 1.0;
}

}  // namespace

std::vector<Segment> sharp_mesh_edges(const Points& vertices, const mesher::Triangles& tris, double dihedral_deg) {
  check_ids(vertices, tris, "sharp_mesh_edges");
  auto pos = [&](std::int32_t v) { return row(vertices, v); };
  // Sharp edges: edges of exactly two triangles; the second normal is turned
  // when both triangles run the edge the same way.
  struct Use {
    std::uint64_t key;
    std::int32_t tri;
    bool forward;  ///< runs the edge from its smaller id to its larger one
  };
  std::vector<Use> uses;
  uses.reserve(3 * tris.size());
  std::vector<Vec3> normal(tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t) {
    const auto& f = tris[t];
    normal[t] = (pos(f[1]) - pos(f[0])).cross(pos(f[2]) - pos(f[0]));
    if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0]) continue;
    for (int j = 0; j < 3; ++j) {
      const std::int32_t a = f[static_cast<std::size_t>(j)], b = f[static_cast<std::size_t>((j + 1) % 3)];
      const auto lo = static_cast<std::uint64_t>(std::min(a, b)), hi = static_cast<std::uint64_t>(std::max(a, b));
      uses.push_back({lo << 32 | hi, static_cast<std::int32_t>(t), a < b});
    }
  }
  std::sort(uses.begin(), uses.end(),
            [](const Use& x, const Use& y) { return x.key < y.key || (x.key == y.key && x.tri < y.tri); });
  const double cos_limit = std::cos(dihedral_deg * kPi / 180.0);
  std::vector<Segment> sharp;
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].key == uses[i].key) ++j;
    if (j - i == 2) {
      const Vec3& n0 = normal[static_cast<std::size_t>(uses[i].tri)];
      Vec3 n1 = normal[static_cast<std::size_t>(uses[i + 1].tri)];
      if (uses[i].forward == uses[i + 1].forward) n1 = -n1;
      const double len = n0.norm() * n1.norm();
      if (len > 0.0 && n0.dot(n1) < cos_limit * len) {
        const auto a = static_cast<std::int32_t>(uses[i].key >> 32);
        const auto b = static_cast<std::int32_t>(uses[i].key & 0xffffffffull);
        sharp.push_back({pos(a), pos(b)});
      }
    }
    i = j;
  }
  return sharp;
}

double sharp_edge_share(const Points& vertices, const mesher::Triangles& tris, const std::vector<Segment>& sharp_truth,
                        double mu, double dihedral_deg, double tol_mu) {
  if (!(mu > 0.0) || !(tol_mu > 0.0)) throw std::invalid_argument("sharp_edge_share: mu and tol_mu must be positive");
  const double tol = tol_mu * mu;
  if (sharp_truth.empty()) return 1.0;
  // The sharp edges that run along the truth: both ends and the midpoint within tol.
  std::vector<Segment> along;
  {
    const SegmentGrid truth(sharp_truth, tol);
    for (const Segment& e : sharp_mesh_edges(vertices, tris, dihedral_deg))
      if (truth.near(e.a, tol) && truth.near(e.b, tol) && truth.near(0.5 * (e.a + e.b), tol)) along.push_back(e);
  }
  return covered_share(sharp_truth, SegmentGrid(along, tol), tol);
}

MeshQuality mesh_quality(const Points& vertices, const mesher::Triangles& tris, const SurfaceDistance& truth,
                         const std::vector<Vec3>& truth_samples, const std::vector<Segment>& sharp_truth, double mu,
                         double dihedral_deg, double tol_mu) {
  if (!(mu > 0.0) || !(tol_mu > 0.0)) throw std::invalid_argument("mesh_quality: mu and tol_mu must be positive");
  check_ids(vertices, tris, "mesh_quality");
  MeshQuality q;
  q.triangles = tris.size();
  const double tol = tol_mu * mu;
  for (const Segment& s : sharp_truth) q.true_sharp_length += (s.b - s.a).norm();
  q.true_sharp_length /= mu;
  auto pos = [&](std::int32_t v) { return row(vertices, v); };

  if (tris.empty()) {
    q.hausdorff_mu = q.mean_mu = kInf;
    q.mesh_to_truth_mean_mu = q.mesh_to_truth_max_mu = kInf;
    q.truth_to_mesh_mean_mu = q.truth_to_mesh_max_mu = kInf;
    q.sharp_recall = sharp_truth.empty() ? 1.0 : 0.0;
    return q;
  }

  // Mesh to truth: the used vertices, then 4 points a triangle.
  std::vector<std::int32_t> used;
  {
    std::vector<char> flag(static_cast<std::size_t>(vertices.rows()), 0);
    for (const auto& t : tris)
      for (const std::int32_t v : t) flag[static_cast<std::size_t>(v)] = 1;
    for (std::size_t v = 0; v < flag.size(); ++v)
      if (flag[v]) used.push_back(static_cast<std::int32_t>(v));
  }
  static const double kBary[4][3] = {{1.0 / 3, 1.0 / 3, 1.0 / 3},
                                     {4.0 / 6, 1.0 / 6, 1.0 / 6},
                                     {1.0 / 6, 4.0 / 6, 1.0 / 6},
                                     {1.0 / 6, 1.0 / 6, 4.0 / 6}};
  const std::size_t m2t = used.size() + 4 * tris.size();
  double sum = 0.0, max = 0.0;
  sum_max(
      m2t,
      [&](std::size_t i) {
        if (i < used.size()) return truth.distance(pos(used[i]));
        const std::size_t k = i - used.size();
        const auto& t = tris[k / 4];
        const double* w = kBary[k % 4];
        return truth.distance(w[0] * pos(t[0]) + w[1] * pos(t[1]) + w[2] * pos(t[2]));
      },
      sum, max);
  q.mesh_to_truth_mean_mu = sum / static_cast<double>(m2t) / mu;
  q.mesh_to_truth_max_mu = max / mu;

  // Truth to mesh.
  {
    const SurfaceDistance mesh(to_triangle_mesh(vertices, tris));
    sum_max(
        truth_samples.size(), [&](std::size_t i) { return mesh.distance(truth_samples[i]); }, sum, max);
    const double n = static_cast<double>(std::max<std::size_t>(1, truth_samples.size()));
    q.truth_to_mesh_mean_mu = sum / n / mu;
    q.truth_to_mesh_max_mu = max / mu;
  }
  q.hausdorff_mu = std::max(q.mesh_to_truth_max_mu, q.truth_to_mesh_max_mu);
  q.mean_mu = 0.5 * (q.mesh_to_truth_mean_mu + q.truth_to_mesh_mean_mu);

  const std::vector<Segment> sharp = sharp_mesh_edges(vertices, tris, dihedral_deg);
  q.sharp_edges = sharp.size();
  for (const Segment& s : sharp) q.sharp_length += (s.b - s.a).norm();
  q.sharp_length /= mu;

  // Recall: pieces of the true segments near a sharp edge.
  if (!sharp_truth.empty()) q.sharp_recall = covered_share(sharp_truth, SegmentGrid(sharp, tol), tol);
  // False sharp length: sharp edges whose midpoint is far from every true one.
  {
    const SegmentGrid grid(sharp_truth, 2.0 * tol);
    double length = 0.0;
    for (const Segment& s : sharp)
      if (!grid.near(0.5 * (s.a + s.b), 2.0 * tol)) length += (s.b - s.a).norm();
    q.false_sharp_length = length / mu;
  }

  // Angles.
  double min_angle = 180.0;
  std::size_t below = 0;
  for (const auto& t : tris) {
    double smallest = 180.0;
    for (int j = 0; j < 3; ++j) {
      const Vec3 o = pos(t[static_cast<std::size_t>(j)]);
      const Vec3 u = pos(t[static_cast<std::size_t>((j + 1) % 3)]) - o;
      const Vec3 v = pos(t[static_cast<std::size_t>((j + 2) % 3)]) - o;
      const double a = (u.squaredNorm() > 0.0 && v.squaredNorm() > 0.0)
                           ? std::atan2(u.cross(v).norm(), u.dot(v)) * 180.0 / kPi
                           : 0.0;
      smallest = std::min(smallest, a);
    }
    min_angle = std::min(min_angle, smallest);
    if (smallest < 20.0) ++below;
  }
  q.min_angle_deg = min_angle;
  q.below20_share = static_cast<double>(below) / static_cast<double>(tris.size());
  return q;
}

}  // namespace featline::testing
