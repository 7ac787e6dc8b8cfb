#include "detect/delaunay.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <numeric>
#include <parallel/algorithm>
#include <string>
#include <utility>

#include "detail/morton.h"
#include "detail/parallel.h"
#include "geometry/kdtree.h"

extern "C" {
#include <libqhull_r/libqhull_r.h>
}

namespace featline {
namespace {

using Vec3 = Eigen::Vector3d;
using Tri = std::array<std::int32_t, 3>;

// A triangle is degenerate when the sine of its angle at the first vertex is
// below this; its smallest sphere is then undefined.
constexpr double kDegenerateSine = 1e-12;
// "Strictly inside" a sphere: closer to its center than (1 - kInsideTol) r^2,
// so that cospherical points (grids) count as on the sphere despite roundoff.
constexpr double kInsideTol = 1e-10;
// Distinct points thinner than this fraction of their extent are coplanar
// (collinear for the second axis).
constexpr double kFlatTol = 1e-10;
// Qhull's joggle (option QJ) as a fraction of the extent: large enough that
// Qhull does not restart with a larger one on surface samples (each restart
// costs a whole run), far below any sample spacing of interest.
constexpr double kJoggle = 1e-7;
// Automatic split into two pieces from this many distinct points on.
constexpr std::size_t kSplitPoints = 32768;
// Overlap of a piece with each neighboring piece, as a fraction of a piece's
// share of the points, and at least kMinOverlap points.
constexpr double kOverlap = 0.05;
constexpr double kMinOverlap = 4096;
constexpr double kPi = 3.14159265358979323846;
// The long-triangle filter's "average incident edge length" is taken over a
// point's kShortestEdges shortest incident edges, so that the long edges it
// is meant to find (a fan of chords across a hole) do not inflate it.
constexpr std::size_t kShortestEdges = 6;
// Weight of the size term in the umbrella score (measured on noisy spheres,
// the cube and two nested spheres: 0.3 gives the fewest non-manifold fans).
constexpr double kSizeWeight = 0.3;

// The smallest sphere through a, b, c: centered at the triangle's
// circumcenter. False for a degenerate triangle.
bool smallest_sphere(const Vec3& a, const Vec3& b, const Vec3& c, Vec3* center, double* r2) {
  const Vec3 u = b - a;
  const Vec3 v = c - a;
  const Vec3 w = u.cross(v);
  const double uu = u.squaredNorm();
  const double vv = v.squaredNorm();
  const double ww = w.squaredNorm();
  if (!(ww > kDegenerateSine * kDegenerateSine * uu * vv)) return false;
  const Vec3 o = (uu * v.cross(w) + vv * w.cross(u)) / (2.0 * ww);
  *center = a + o;
  *r2 = o.squaredNorm();
  return true;
}

// The vertices of t ordered by position (lexicographically), so that
// quantities computed from them round the same way whatever the point ids.
std::array<Vec3, 3> by_position(const Points& q, const std::array<std::int32_t, 3>& t) {
  std::array<Vec3, 3> v = {q.row(t[0]).transpose(), q.row(t[1]).transpose(), q.row(t[2]).transpose()};
  auto less = [](const Vec3& x, const Vec3& y) {
    return x[0] < y[0] || (x[0] == y[0] && (x[1] < y[1] || (x[1] == y[1] && x[2] < y[2])));
  };
  if (less(v[1], v[0])) std::swap(v[0], v[1]);
  if (less(v[2], v[1])) std::swap(v[1], v[2]);
  if (less(v[1], v[0])) std::swap(v[0], v[1]);
  return v;
}

bool strictly_inside(const Vec3& center, double r2, const Vec3& d) {
  return (d - center).squaredNorm() < r2 * (1.0 - kInsideTol);
}

Tri sorted_tri(std::int32_t a, std::int32_t b, std::int32_t c) {
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  return {a, b, c};
}

// One reentrant Qhull instance whose messages go to a memory buffer, so
// that the library prints nothing.
class QhullRun {
 public:
  QhullRun() : qh_(std::make_unique<qhT>()) {
    err_ = open_memstream(&buf_, &len_);
    if (!err_) err_ = std::fopen("/dev/null", "w");
    qh_zero(qh_.get(), err_);
  }
  ~QhullRun() { release(); }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;

  // Runs Qhull on n points of dimension dim; returns Qhull's exit code.
  int run(int dim, int n, double* coords, const std::string& options) {
    std::string cmd = "qhull " + options;
    started_ = true;
    return qh_new_qhull(qh_.get(), dim, n, coords, False, cmd.data(), nullptr, err_);
  }
  qhT* qh() { return qh_.get(); }

  // Qhull's error line (the first one naming an error), on one line.
  std::string error_line() {
    if (!err_) return "no message";
    std::fflush(err_);
    const std::string text = buf_ ? std::string(buf_, len_) : std::string();
    std::string first;
    std::size_t pos = 0;
    while (pos < text.size()) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string::npos) end = text.size();
      std::string line = text.substr(pos, end - pos);
      pos = end + 1;
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
      if (line.empty()) continue;
      if (first.empty()) first = line;
      if (line.find("error") != std::string::npos) return line;
    }
    return first.empty() ? "no message" : first;
  }

  // Frees Qhull's memory.
  void release() {
    if (started_) {
      int curlong = 0;
      int totlong = 0;
      qh_freeqhull(qh_.get(), !qh_ALL);
      qh_memfreeshort(qh_.get(), &curlong, &totlong);
      started_ = false;
    }
    if (err_) std::fclose(err_);
    err_ = nullptr;
    std::free(buf_);
    buf_ = nullptr;
  }

 private:
  std::unique_ptr<qhT> qh_;
  FILE* err_ = nullptr;
  char* buf_ = nullptr;
  std::size_t len_ = 0;
  bool started_ = false;
};

// Delaunay simplices of one Qhull run, in local point ids.
struct Simplices {
  int dim = 3;
  std::vector<std::int32_t> v;   // (dim + 1) vertex ids per simplex
  std::vector<std::int32_t> nb;  // per vertex slot: the simplex opposite it, -1 on the hull
  std::vector<std::pair<std::int32_t, std::int32_t>> left_out;  // (point, nearby vertex or -1)
  std::size_t size() const { return v.size() / static_cast<std::size_t>(dim + 1); }
};

std::string qhull_options(double extent) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "d Qbb Qc QJ%.3g", std::max(kJoggle * extent, 1e-300));
  return buf;
}

// Delaunay triangulation of the points `ids` of q (dim 2: their coordinates
// in the plane of axes u, v; dim 3: as they are), by Qhull. Returns Qhull's
// exit code; on an error `message` gets Qhull's line.
int qhull_delaunay(const Points& q, const std::vector<std::int32_t>& ids, int dim, const Vec3& u, const Vec3& v,
                   double extent, int threads, Simplices* out, std::string* message) {
  const int n = static_cast<int>(ids.size());
  std::vector<double> coords(ids.size() * static_cast<std::size_t>(dim));
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const Vec3 p = q.row(ids[k]).transpose();
    if (dim == 3) {
      for (int d = 0; d < 3; ++d) coords[3 * k + static_cast<std::size_t>(d)] = p[d];
    } else {
      coords[2 * k] = p.dot(u);
      coords[2 * k + 1] = p.dot(v);
    }
  }
  QhullRun run;
  const int code = run.run(dim, n, coords.data(), qhull_options(extent));
  if (code != qh_ERRnone) {
    *message = run.error_line();
    return code;
  }
  qhT* qh = run.qh();
  const int nv = dim + 1;
  const coordT* first = qh->first_point;
  const std::ptrdiff_t span = static_cast<std::ptrdiff_t>(qh->num_points) * qh->hull_dim;
  auto vertex_id = [&](const vertexT* vx) -> std::int32_t {
    const std::ptrdiff_t off = vx->point - first;
    return off >= 0 && off < span ? ids[static_cast<std::size_t>(off / qh->hull_dim)] : -1;
  };
  // One walk over Qhull's facet list numbers the lower (Delaunay) facets
  // through their visitid (free once Qhull is done) and copies their vertex
  // and neighbor pointers; a second, flat pass resolves them (independent
  // loads instead of a pointer chase per facet).
  const auto snv = static_cast<std::size_t>(nv);
  std::vector<const vertexT*> vp;
  std::vector<const facetT*> fp;
  vp.reserve(static_cast<std::size_t>(qh->num_facets) * snv);
  fp.reserve(static_cast<std::size_t>(qh->num_facets) * snv);
  std::size_t count = 0;
  facetT* facet;
  FORALLfacets {
    if (facet->upperdelaunay) continue;
    if (!facet->simplicial || qh_setsize(qh, facet->vertices) != nv || qh_setsize(qh, facet->neighbors) != nv) {
      *message = "non-simplicial Delaunay facet despite option QJ";
      return qh_ERRqhull;
    }
    facet->visitid = static_cast<unsigned int>(count++);
    for (std::size_t i = 0; i < snv; ++i) {
      vp.push_back(static_cast<const vertexT*>(SETelem_(facet->vertices, i)));
      fp.push_back(static_cast<const facetT*>(SETelem_(facet->neighbors, i)));
    }
  }
  out->dim = dim;
  out->v.resize(count * snv);
  out->nb.resize(count * snv);
  bool inside = true;
  // The k-th neighbor of a simplicial facet is opposite its k-th vertex.
#pragma omp parallel for num_threads(threads) schedule(static) reduction(&& : inside)
  for (std::int64_t j = 0; j < static_cast<std::int64_t>(count * snv); ++j) {
    const auto sj = static_cast<std::size_t>(j);
    const std::int32_t id = vertex_id(vp[sj]);
    inside = inside && id >= 0;
    out->v[sj] = id;
    out->nb[sj] = fp[sj]->upperdelaunay ? -1 : static_cast<std::int32_t>(fp[sj]->visitid);
  }
  if (!inside) {
    *message = "Delaunay facet with a vertex outside the input";
    return qh_ERRqhull;
  }
  // Points Qhull left out (none are expected with QJ): option Qc keeps them
  // with a facet; attach each to the nearest vertex of that facet.
  if (qh->num_vertices < n) {
    std::vector<std::uint8_t> is_vertex(static_cast<std::size_t>(n), 0);
    vertexT* vertex;
    FORALLvertices {
      const std::ptrdiff_t off = vertex->point - first;
      if (off >= 0 && off < span) is_vertex[static_cast<std::size_t>(off / qh->hull_dim)] = 1;
    }
    std::vector<std::uint8_t> done(static_cast<std::size_t>(n), 0);
    FORALLfacets {
      if (!facet->coplanarset) continue;
      for (int k = 0, ks = qh_setsize(qh, facet->coplanarset); k < ks; ++k) {
        const std::ptrdiff_t off = static_cast<pointT*>(SETelem_(facet->coplanarset, k)) - first;
        if (off < 0 || off >= span) continue;
        const auto pk = static_cast<std::size_t>(off / qh->hull_dim);
        if (is_vertex[pk] || done[pk]) continue;
        done[pk] = 1;
        const std::int32_t p = ids[pk];
        std::int32_t best = -1;
        double best_d = std::numeric_limits<double>::infinity();
        for (int i = 0, vs = qh_setsize(qh, facet->vertices); i < vs; ++i) {
          const std::int32_t w = vertex_id(static_cast<vertexT*>(SETelem_(facet->vertices, i)));
          if (w < 0) continue;
          const double d = (q.row(p) - q.row(w)).squaredNorm();
          if (d < best_d || (d == best_d && w < best)) {
            best_d = d;
            best = w;
          }
        }
        out->left_out.push_back({p, best});
      }
    }
    for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k)
      if (!is_vertex[k] && !done[k]) out->left_out.push_back({ids[k], -1});
  }
  return qh_ERRnone;
}

// A slab of space along one axis: a piece owns what lies in [core_lo,
// core_hi) and holds the points in [slab_lo, slab_hi].
struct Region {
  int axis = 0;
  double core_lo = -std::numeric_limits<double>::infinity();
  double core_hi = std::numeric_limits<double>::infinity();
  double slab_lo = -std::numeric_limits<double>::infinity();
  double slab_hi = std::numeric_limits<double>::infinity();
  bool owns(double x) const { return x >= core_lo && x < core_hi; }
};

// Gabriel triangles of one piece and the pole data of its core points.
struct PieceOutput {
  int code = qh_ERRnone;
  std::string message;
  std::size_t simplices = 0;
  std::vector<Tri> certain;    // Gabriel in the whole cloud
  std::vector<Tri> uncertain;  // Gabriel in the piece, their sphere leaves it
  std::vector<std::pair<std::int32_t, std::int32_t>> left_out;
};

// Per point: the direction to its pole (the farthest Voronoi vertex, Amenta
// and Bern), or for a point on the convex hull the sum of the outward normals
// of its hull triangles (its Voronoi cell is unbounded that way).
struct Poles {
  std::vector<Vec3> dir;
  std::vector<std::uint8_t> on_hull;
};

// The 3D part of one piece: Qhull, the Gabriel test of every Delaunay
// triangle owned by the piece, poles of the core points.
void gabriel_piece(const Points& q, const std::vector<std::int32_t>& ids, const Region& region, double extent,
                   int threads, Poles* poles, PieceOutput* out) {
  Simplices s;
  if (ids.size() == 4) {
    // Qhull needs five points in 3D; four are their own tetrahedron.
    s.v = ids;
    s.nb.assign(4, -1);
  } else {
    out->code = qhull_delaunay(q, ids, 3, Vec3::Zero(), Vec3::Zero(), extent, threads, &s, &out->message);
    if (out->code != qh_ERRnone) return;
  }
  out->left_out = std::move(s.left_out);
  const std::size_t nt = s.size();
  auto pos = [&](std::int32_t l) -> Vec3 { return q.row(l).transpose(); };
  // Circumcenter of simplex t; false (and the unit normal of its plane in
  // `center`) when it is flat.
  auto tet_circumcenter = [&](std::size_t t, Vec3* center) {
    const std::int32_t* v = &s.v[4 * t];
    const Vec3 a = pos(v[0]);
    const Vec3 u = pos(v[1]) - a;
    const Vec3 w = pos(v[2]) - a;
    const Vec3 z = pos(v[3]) - a;
    const Vec3 wz = w.cross(z);
    const double det = u.dot(wz);
    if (std::abs(det) > 1e-14 * u.norm() * w.norm() * z.norm()) {
      *center = a + (u.squaredNorm() * wz + w.squaredNorm() * z.cross(u) + z.squaredNorm() * u.cross(w)) / (2.0 * det);
      return true;
    }
    Vec3 normal = u.cross(w);
    for (const Vec3& c : {wz, z.cross(u)})
      if (c.squaredNorm() > normal.squaredNorm()) normal = c;
    *center = normal.squaredNorm() > 0.0 ? normal.normalized() : Vec3::Zero();
    return false;
  };
  auto tet_center = [&](std::size_t t) -> Vec3 {
    const std::int32_t* v = &s.v[4 * t];
    return (pos(v[0]) + pos(v[1]) + pos(v[2]) + pos(v[3])) / 4.0;
  };
  // Pole keys: (squared circumradius as float bits, simplex) maximized per
  // point, so the farthest Voronoi vertex wins whatever the thread order.
  std::vector<std::atomic<std::uint64_t>> key(static_cast<std::size_t>(q.rows()));
  for (const std::int32_t l : ids) key[static_cast<std::size_t>(l)].store(0, std::memory_order_relaxed);
  struct HullFace {
    Tri v;
    Vec3 normal;
  };
  const int nthreads = std::max(1, threads);
  std::vector<std::vector<Tri>> certain(static_cast<std::size_t>(nthreads));
  std::vector<std::vector<Tri>> uncertain(static_cast<std::size_t>(nthreads));
  std::vector<std::vector<HullFace>> hull(static_cast<std::size_t>(nthreads));
  std::vector<std::size_t> owned(static_cast<std::size_t>(nthreads), 0);
  // schedule(static) gives each thread one contiguous range in thread order,
  // so concatenating the per-thread lists keeps the simplex order.
#pragma omp parallel num_threads(nthreads)
  {
    const auto tid = static_cast<std::size_t>(omp_get_thread_num());
#pragma omp for schedule(static)
    for (std::int64_t ti = 0; ti < static_cast<std::int64_t>(nt); ++ti) {
      const auto t = static_cast<std::size_t>(ti);
      const std::int32_t* v = &s.v[4 * t];
      const std::int32_t* nb = &s.nb[4 * t];
      if (region.owns(tet_center(t)[region.axis])) ++owned[tid];
      // Circumcenter for the poles; a flat tetrahedron (coplanar input) has
      // it at infinity, normal to its plane.
      {
        Vec3 center;
        const float r2 = tet_circumcenter(t, &center)
                             ? static_cast<float>(std::min((center - pos(v[0])).squaredNorm(), 1e30))
                             : std::numeric_limits<float>::infinity();
        std::uint32_t bits;
        std::memcpy(&bits, &r2, sizeof(bits));
        const std::uint64_t k = (static_cast<std::uint64_t>(bits) << 32) | static_cast<std::uint64_t>(t);
        for (int i = 0; i < 4; ++i) {
          auto& slot = key[static_cast<std::size_t>(v[i])];
          std::uint64_t cur = slot.load(std::memory_order_relaxed);
          while (cur < k && !slot.compare_exchange_weak(cur, k, std::memory_order_relaxed)) {
          }
        }
      }
      for (int i = 0; i < 4; ++i) {
        const std::int32_t other = nb[i];
        if (other >= 0 && static_cast<std::size_t>(other) < t) continue;  // listed from the other side
        std::int32_t tv[3];
        int m = 0;
        for (int j = 0; j < 4; ++j)
          if (j != i) tv[m++] = v[j];
        std::int32_t opp[2] = {v[i], -1};
        if (other >= 0) {
          const std::int32_t* ov = &s.v[4 * static_cast<std::size_t>(other)];
          for (int j = 0; j < 4; ++j)
            if (ov[j] != tv[0] && ov[j] != tv[1] && ov[j] != tv[2]) opp[1] = ov[j];
        }
        const Vec3 a = pos(tv[0]);
        const Vec3 b = pos(tv[1]);
        const Vec3 c = pos(tv[2]);
        if (other < 0) {
          // Outward: away from the fourth vertex.
          Vec3 normal = (b - a).cross(c - a);
          if (normal.dot(pos(opp[0]) - a) > 0) normal = -normal;
          hull[tid].push_back({{tv[0], tv[1], tv[2]}, normal});
        }
        Vec3 center;
        double r2;
        if (!smallest_sphere(a, b, c, &center, &r2)) continue;
        const double x = center[region.axis];
        if (!region.owns(x)) continue;
        if (strictly_inside(center, r2, pos(opp[0])) || (opp[1] >= 0 && strictly_inside(center, r2, pos(opp[1]))))
          continue;
        const double r = std::sqrt(r2);
        const Tri tri = sorted_tri(tv[0], tv[1], tv[2]);
        if (x - r > region.slab_lo && x + r < region.slab_hi)
          certain[tid].push_back(tri);
        else
          uncertain[tid].push_back(tri);
      }
    }
  }
  out->simplices = std::accumulate(owned.begin(), owned.end(), std::size_t{0});
  for (std::size_t t = 0; t < certain.size(); ++t) {
    out->certain.insert(out->certain.end(), certain[t].begin(), certain[t].end());
    out->uncertain.insert(out->uncertain.end(), uncertain[t].begin(), uncertain[t].end());
  }
  // Poles of the core points: hull normals summed in simplex order, else the
  // farthest circumcenter.
  for (const auto& list : hull)
    for (const HullFace& f : list)
      for (const std::int32_t w : f.v)
        if (region.owns(q(w, region.axis))) {
          auto& d = poles->dir[static_cast<std::size_t>(w)];
          if (!poles->on_hull[static_cast<std::size_t>(w)]) d.setZero();
          poles->on_hull[static_cast<std::size_t>(w)] = 1;
          d += f.normal;
        }
  for (const std::int32_t l : ids) {
    if (!region.owns(q(l, region.axis)) || poles->on_hull[static_cast<std::size_t>(l)]) continue;
    const std::uint64_t k = key[static_cast<std::size_t>(l)].load(std::memory_order_relaxed);
    if (k == 0) continue;
    Vec3 center;
    const bool finite = tet_circumcenter(static_cast<std::size_t>(k & 0xffffffffULL), &center);
    poles->dir[static_cast<std::size_t>(l)] = finite ? Vec3(center - pos(l)) : center;
  }
}




// Symmetric CSR graph of the edges of `tris` on m vertices.
NeighborGraph triangle_graph(std::size_t m, const std::vector<Tri>& tris, int threads) {
  std::vector<std::int64_t> start(m + 1, 0);
  for (const Tri& t : tris)
    for (const std::int32_t v : t) start[static_cast<std::size_t>(v) + 1] += 2;
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::int32_t> raw(static_cast<std::size_t>(start[m]));
  {
    std::vector<std::int64_t> fill(start.begin(), start.end() - 1);
    for (const Tri& t : tris)
      for (int k = 0; k < 3; ++k) {
        const auto v = static_cast<std::size_t>(t[static_cast<std::size_t>(k)]);
        raw[static_cast<std::size_t>(fill[v]++)] = t[static_cast<std::size_t>((k + 1) % 3)];
        raw[static_cast<std::size_t>(fill[v]++)] = t[static_cast<std::size_t>((k + 2) % 3)];
      }
  }
  NeighborGraph g;
  g.offsets.assign(m + 1, 0);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1024)
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(m); ++i) {
    auto first = raw.begin() + start[static_cast<std::size_t>(i)];
    auto last = raw.begin() + start[static_cast<std::size_t>(i) + 1];
    std::sort(first, last);
    g.offsets[static_cast<std::size_t>(i) + 1] = std::unique(first, last) - first;
  }
  std::partial_sum(g.offsets.begin(), g.offsets.end(), g.offsets.begin());
  g.targets.resize(static_cast<std::size_t>(g.offsets[m]));
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(m); ++i)
    std::copy_n(raw.begin() + start[static_cast<std::size_t>(i)], g.degree(static_cast<std::size_t>(i)),
                g.targets.begin() + g.offsets[static_cast<std::size_t>(i)]);
  return g;
}

// Per vertex, the ids of its incident triangles, ascending (CSR).
void incidence(std::size_t m, const std::vector<Tri>& tris, std::vector<std::int64_t>* start,
               std::vector<std::int32_t>* ids) {
  start->assign(m + 1, 0);
  for (const Tri& t : tris)
    for (const std::int32_t v : t) ++(*start)[static_cast<std::size_t>(v) + 1];
  std::partial_sum(start->begin(), start->end(), start->begin());
  ids->resize(static_cast<std::size_t>(start->back()));
  std::vector<std::int64_t> fill(start->begin(), start->end() - 1);
  for (std::size_t t = 0; t < tris.size(); ++t)
    for (const std::int32_t v : tris[t])
      (*ids)[static_cast<std::size_t>(fill[static_cast<std::size_t>(v)]++)] = static_cast<std::int32_t>(t);
}

// Scratch of the umbrella search at one point, reused across points.
struct FanScratch {
  std::vector<std::pair<double, std::int32_t>> order;  // (score, triangle)
  std::vector<std::int32_t> nb;                        // neighbor ids, ascending
  std::vector<std::int32_t> parent;                    // disjoint-set over nb
  std::vector<std::array<std::int32_t, 3>> link;       // taken link edges (q, r local) and their triangle
  std::vector<std::int32_t> via;                       // BFS: link edge reaching each neighbor
  std::vector<std::int32_t> queue;
  std::vector<std::int32_t> cycle;  // link vertices of the closed fan, in order
  std::vector<std::int32_t> fan;    // its triangles

  std::int32_t find(std::int32_t x) {
    while (parent[static_cast<std::size_t>(x)] != x) {
      auto& p = parent[static_cast<std::size_t>(x)];
      p = parent[static_cast<std::size_t>(p)];
      x = p;
    }
    return x;
  }
};

// Inputs of the umbrella search shared by all points.
struct FanContext {
  const Points& q;
  const std::vector<Tri>& tris;
  const std::vector<double>& score;
  const std::vector<std::int64_t>& start;  // point -> incident triangles (CSR)
  const std::vector<std::int32_t>& inc;
  const std::vector<Vec3>& normal;  // per point unit normal, or zero
};

// The umbrella of point p (Sec. 1.3): its incident triangles by ascending
// score, each adding the link edge of its two other vertices to a
// disjoint-set over p's neighbors, until a link edge closes a cycle whose fan
// winds once around p's normal. Fills w.fan with the fan's triangles and
// returns true, or with every incident triangle and returns false.
bool umbrella_of(const FanContext& ctx, std::int32_t p, FanScratch& w) {
  const auto first = static_cast<std::size_t>(ctx.start[static_cast<std::size_t>(p)]);
  const auto last = static_cast<std::size_t>(ctx.start[static_cast<std::size_t>(p) + 1]);
  w.order.clear();
  w.nb.clear();
  for (std::size_t k = first; k < last; ++k) {
    const std::int32_t t = ctx.inc[k];
    w.order.push_back({ctx.score[static_cast<std::size_t>(t)], t});
    for (const std::int32_t v : ctx.tris[static_cast<std::size_t>(t)])
      if (v != p) w.nb.push_back(v);
  }
  std::sort(w.order.begin(), w.order.end());
  std::sort(w.nb.begin(), w.nb.end());
  w.nb.erase(std::unique(w.nb.begin(), w.nb.end()), w.nb.end());
  auto local = [&](std::int32_t v) {
    return static_cast<std::int32_t>(std::lower_bound(w.nb.begin(), w.nb.end(), v) - w.nb.begin());
  };
  const Vec3 pp = ctx.q.row(p).transpose();
  const Vec3& np = ctx.normal[static_cast<std::size_t>(p)];
  const bool has_normal = np.squaredNorm() > 0.0;
  w.parent.resize(w.nb.size());
  std::iota(w.parent.begin(), w.parent.end(), std::int32_t{0});
  w.link.clear();
  for (const auto& entry : w.order) {
    const std::int32_t t = entry.second;
    std::int32_t qr[2];
    int k = 0;
    for (const std::int32_t v : ctx.tris[static_cast<std::size_t>(t)])
      if (v != p) qr[k++] = local(v);
    const std::int32_t rq = w.find(qr[0]);
    const std::int32_t rr = w.find(qr[1]);
    if (rq != rr) {
      w.parent[static_cast<std::size_t>(rq)] = rr;
      w.link.push_back({qr[0], qr[1], t});
      continue;
    }
    // The link edge closes a cycle: the path from r to q in the link forest
    // (breadth-first search from r) plus this triangle.
    w.via.assign(w.nb.size(), -1);
    w.queue.assign(1, qr[1]);
    w.via[static_cast<std::size_t>(qr[1])] = static_cast<std::int32_t>(w.link.size());  // root mark
    for (std::size_t head = 0; head < w.queue.size() && w.via[static_cast<std::size_t>(qr[0])] < 0; ++head) {
      const std::int32_t x = w.queue[head];
      for (std::size_t e = 0; e < w.link.size(); ++e) {
        const std::int32_t y = w.link[e][0] == x ? w.link[e][1] : (w.link[e][1] == x ? w.link[e][0] : -1);
        if (y < 0 || w.via[static_cast<std::size_t>(y)] >= 0) continue;
        w.via[static_cast<std::size_t>(y)] = static_cast<std::int32_t>(e);
        w.queue.push_back(y);
      }
    }
    w.cycle.clear();
    w.fan.assign(1, t);
    for (std::int32_t y = qr[0]; y != qr[1];) {
      w.cycle.push_back(y);
      const auto& e = w.link[static_cast<std::size_t>(w.via[static_cast<std::size_t>(y)])];
      w.fan.push_back(e[2]);
      y = e[0] == y ? e[1] : e[0];
    }
    w.cycle.push_back(qr[1]);
    // A closed fan must wind once around p in its tangent plane; a fan
    // folded onto itself (three faces of a flat tetrahedron) winds zero
    // times, and its closing triangle is skipped.
    if (has_normal) {
      double winding = 0.0;
      for (std::size_t j = 0; j < w.cycle.size(); ++j) {
        const Vec3 a = ctx.q.row(w.nb[static_cast<std::size_t>(w.cycle[j])]).transpose() - pp;
        const Vec3 b = ctx.q.row(w.nb[static_cast<std::size_t>(w.cycle[(j + 1) % w.cycle.size()])]).transpose() - pp;
        winding += std::atan2(np.dot(a.cross(b)), a.dot(b) - a.dot(np) * b.dot(np));
      }
      if (std::abs(winding) < kPi) continue;
    }
    return true;
  }
  w.fan.clear();
  for (const auto& entry : w.order) w.fan.push_back(entry.second);
  return false;
}

// The simplified umbrella filter (Sec. 1.3): keep[t] = 1 for every triangle
// in the umbrellas of at least two of its vertices (a point without a closed
// fan votes for all its triangles); a point left without any kept triangle
// then keeps its own umbrella. Returns the number of points with triangles
// but no closed fan.
std::size_t umbrella_filter(const Points& q, const std::vector<Tri>& tris, const Poles& poles, int threads,
                            std::vector<std::uint8_t>* keep) {
  const auto m = static_cast<std::size_t>(q.rows());
  std::vector<std::int64_t> start;
  std::vector<std::int32_t> inc;
  incidence(m, tris, &start, &inc);
  std::vector<Vec3> normal(m);
  for (std::size_t i = 0; i < m; ++i)
    normal[i] = poles.dir[i].squaredNorm() > 0.0 ? Vec3(poles.dir[i].normalized()) : Vec3::Zero();
  // Squared circumradius and unit normal of every triangle; per point the
  // median squared circumradius of its triangles (the local size).
  std::vector<double> r2(tris.size());
  std::vector<Vec3> tnormal(tris.size());
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::int64_t ti = 0; ti < static_cast<std::int64_t>(tris.size()); ++ti) {
    const auto t = static_cast<std::size_t>(ti);
    const auto [a, b, c] = by_position(q, tris[t]);
    Vec3 center;
    double rr = std::numeric_limits<double>::infinity();
    smallest_sphere(a, b, c, &center, &rr);
    r2[t] = rr;
    tnormal[t] = (b - a).cross(c - a).normalized();
  }
  std::vector<double> size(m, 0.0);
#pragma omp parallel num_threads(threads)
  {
    std::vector<double> rr;
#pragma omp for schedule(dynamic, 1024)
    for (std::int64_t pi = 0; pi < static_cast<std::int64_t>(m); ++pi) {
      const auto p = static_cast<std::size_t>(pi);
      rr.clear();
      for (auto k = start[p]; k < start[p + 1]; ++k)
        rr.push_back(r2[static_cast<std::size_t>(inc[static_cast<std::size_t>(k)])]);
      if (rr.empty()) continue;
      auto mid = rr.begin() + static_cast<std::ptrdiff_t>(rr.size() / 2);
      std::nth_element(rr.begin(), mid, rr.end());
      size[p] = *mid;
    }
  }
  // Score of a triangle, the same seen from each of its vertices: sin^2 of
  // its angle to the tangent plane (the mean of its vertices' normals) plus
  // kSizeWeight times its squared circumradius over the mean local size.
  std::vector<double> score(tris.size());
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::int64_t ti = 0; ti < static_cast<std::int64_t>(tris.size()); ++ti) {
    const auto t = static_cast<std::size_t>(ti);
    // The vertices' terms in the order of their normals, not of their ids.
    std::array<std::int32_t, 3> v = tris[t];
    auto less = [&](std::int32_t x, std::int32_t y) {
      const Vec3& nx = normal[static_cast<std::size_t>(x)];
      const Vec3& ny = normal[static_cast<std::size_t>(y)];
      return std::lexicographical_compare(nx.data(), nx.data() + 3, ny.data(), ny.data() + 3) ||
             (nx == ny && size[static_cast<std::size_t>(x)] < size[static_cast<std::size_t>(y)]);
    };
    std::sort(v.begin(), v.end(), less);
    Vec3 nsum = Vec3::Zero();
    double ref = 0.0;
    for (const std::int32_t w : v) {
      const Vec3& d = normal[static_cast<std::size_t>(w)];
      nsum += nsum.dot(d) < 0.0 ? Vec3(-d) : d;
      ref += size[static_cast<std::size_t>(w)] / 3.0;
    }
    const double c = nsum.squaredNorm() > 0.0 ? tnormal[t].dot(nsum.normalized()) : 1.0;
    const double rel = ref > 0.0 && std::isfinite(r2[t]) ? r2[t] / ref : (std::isfinite(r2[t]) ? 0.0 : 1e300);
    score[t] = (1.0 - c * c) + kSizeWeight * rel;
  }
  const FanContext ctx{q, tris, score, start, inc, normal};
  std::vector<std::atomic<std::uint8_t>> votes(tris.size());
  for (auto& v : votes) v.store(0, std::memory_order_relaxed);
  std::size_t without_fan = 0;
#pragma omp parallel num_threads(threads) reduction(+ : without_fan)
  {
    FanScratch w;
#pragma omp for schedule(dynamic, 256)
    for (std::int64_t pi = 0; pi < static_cast<std::int64_t>(m); ++pi) {
      const auto p = static_cast<std::int32_t>(pi);
      if (start[static_cast<std::size_t>(p)] == start[static_cast<std::size_t>(p) + 1]) continue;
      if (!umbrella_of(ctx, p, w)) ++without_fan;
      for (const std::int32_t t : w.fan) votes[static_cast<std::size_t>(t)].fetch_add(1, std::memory_order_relaxed);
    }
  }
  keep->assign(tris.size(), 0);
  for (std::size_t t = 0; t < tris.size(); ++t) (*keep)[t] = votes[t].load(std::memory_order_relaxed) >= 2;
  // Points left bare keep their own umbrella.
  std::vector<std::int32_t> bare;
  for (std::size_t p = 0; p < m; ++p) {
    bool any = false;
    for (auto k = start[p]; k < start[p + 1] && !any; ++k)
      any = (*keep)[static_cast<std::size_t>(inc[static_cast<std::size_t>(k)])];
    if (!any && start[p] < start[p + 1]) bare.push_back(static_cast<std::int32_t>(p));
  }
  FanScratch w;
  std::vector<std::int32_t> rescued;
  for (const std::int32_t p : bare) {
    umbrella_of(ctx, p, w);
    rescued.insert(rescued.end(), w.fan.begin(), w.fan.end());
  }
  for (const std::int32_t t : rescued) (*keep)[static_cast<std::size_t>(t)] = 1;
  return without_fan;
}

template <class Pred>
std::vector<Tri> keep_if(const std::vector<Tri>& tris, Pred keep) {
  std::vector<Tri> out;
  out.reserve(tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t)
    if (keep(t)) out.push_back(tris[t]);
  return out;
}

[[noreturn]] void throw_qhull(int code, const std::string& message) {
  throw DelaunayError("delaunay_graph: Qhull failed (exit code " + std::to_string(code) + "): " + message);
}

}  // namespace

void DelaunayOptions::validate() const {
  FEATLINE_CHECK(std::isfinite(long_edge_factor) && long_edge_factor > 1.0, "long_edge_factor must be finite and > 1");
  FEATLINE_CHECK(threads >= 0, "threads must be >= 0");
  FEATLINE_CHECK(pieces >= 0 && pieces <= 64, "pieces must lie in [0, 64]");
}

DelaunayResult delaunay_graph(const Points& points, const DelaunayOptions& opt) {
  opt.validate();
  const auto n = static_cast<std::size_t>(points.rows());
  FEATLINE_CHECK(n >= 4, "delaunay_graph needs at least 4 points");
  FEATLINE_CHECK(n < static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()),
                 "delaunay_graph supports fewer than 2^31 points");
  FEATLINE_CHECK(points.allFinite(), "delaunay_graph needs finite coordinates");
  const int threads = detail::resolve_threads(opt.threads);
  DelaunayResult res;

  // Exact duplicates: sort by coordinates, ties by id, so the representative
  // of each set of equal points is its smallest id.
  std::vector<std::int32_t> by_pos(n);
  std::iota(by_pos.begin(), by_pos.end(), std::int32_t{0});
  __gnu_parallel::sort(
      by_pos.begin(), by_pos.end(),
      [&](std::int32_t a, std::int32_t b) {
        for (int d = 0; d < 3; ++d) {
          if (points(a, d) < points(b, d)) return true;
          if (points(b, d) < points(a, d)) return false;
        }
        return a < b;
      },
      __gnu_parallel::default_parallel_tag(static_cast<__gnu_parallel::_ThreadIndex>(threads)));
  std::vector<std::int32_t> rep(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t i = by_pos[k];
    rep[static_cast<std::size_t>(i)] =
        (k > 0 && points.row(i) == points.row(by_pos[k - 1])) ? rep[static_cast<std::size_t>(by_pos[k - 1])] : i;
  }
  // Local ids: distinct points in ascending order of their representative.
  std::vector<std::int32_t> distinct;  // local -> global representative
  std::vector<std::int32_t> local(n);  // global -> local
  for (std::size_t i = 0; i < n; ++i) {
    if (rep[i] == static_cast<std::int32_t>(i)) {
      local[i] = static_cast<std::int32_t>(distinct.size());
      distinct.push_back(static_cast<std::int32_t>(i));
    } else {
      local[i] = local[static_cast<std::size_t>(rep[i])];
    }
  }
  const std::size_t m = distinct.size();
  res.duplicates = n - m;

  // Distinct points centered at their bounding box and scaled to unit
  // extent (the output is combinatorial, so this is free and keeps Qhull's
  // numbers in range at any scale), and their principal axes.
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (const std::int32_t i : distinct) {
    lo = lo.cwiseMin(points.row(i).transpose());
    hi = hi.cwiseMax(points.row(i).transpose());
  }
  const Vec3 center = 0.5 * lo + 0.5 * hi;
  double extent = 0.0;
  for (const std::int32_t i : distinct)
    extent = std::max(extent, (points.row(i).transpose() - center).cwiseAbs().maxCoeff());
  const double scale = extent > 0.0 ? 1.0 / extent : 1.0;
  Points q(static_cast<Eigen::Index>(m), 3);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t l = 0; l < m; ++l) {
    const Vec3 d = (points.row(distinct[l]).transpose() - center) * scale;
    q.row(static_cast<Eigen::Index>(l)) = d.transpose();
    cov += d * d.transpose();
  }
  extent = 1.0;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Matrix3d axes = eig.eigenvectors();  // columns, ascending eigenvalues
  double thickness[2] = {0.0, 0.0};                 // along the normal and the middle axis
  for (std::size_t l = 0; l < m; ++l) {
    const Vec3 d = q.row(static_cast<Eigen::Index>(l)).transpose();
    thickness[0] = std::max(thickness[0], std::abs(d.dot(axes.col(0))));
    thickness[1] = std::max(thickness[1], std::abs(d.dot(axes.col(1))));
  }

  // Gabriel triangles in local ids; host[l] is l, or for a point Qhull left
  // out, the vertex it is attached to (-1: none).
  std::vector<Tri> tris;
  std::vector<std::int32_t> host(m);
  std::iota(host.begin(), host.end(), std::int32_t{0});
  Poles poles;
  poles.dir.assign(m, Vec3::Zero());
  poles.on_hull.assign(m, 0);
  auto apply_left_out = [&](const std::vector<std::pair<std::int32_t, std::int32_t>>& list) {
    for (const auto& e : list) host[static_cast<std::size_t>(e.first)] = e.second;
  };
  const bool collinear = m < 3 || thickness[1] <= kFlatTol * extent;
  if (!collinear && m == 3) {
    tris.push_back({0, 1, 2});
    res.planar = true;
  } else if (!collinear) {
    // Qhull sees the points along a Morton curve, for memory locality.
    const std::vector<std::int32_t> order = detail::morton_order(q, threads);
    bool flat = thickness[0] <= kFlatTol * extent;
    if (!flat) {
      // Pieces: slabs along the longest axis of the bounding box, cut at
      // quantiles of the points, each holding kOverlap of its neighbors'
      // share as well; each runs Qhull and keeps the triangles whose
      // smallest sphere is centered in its core.
      std::size_t k = opt.pieces > 0 ? static_cast<std::size_t>(opt.pieces) : (m >= kSplitPoints ? 2 : 1);
      for (;;) {
        k = std::max<std::size_t>(1, std::min(k, m / 64));
        int axis = 0;
        (hi - lo).maxCoeff(&axis);
        std::vector<double> coord(m);
        for (std::size_t l = 0; l < m; ++l) coord[l] = q(static_cast<Eigen::Index>(l), axis);
        std::vector<double> sorted = coord;
        std::sort(sorted.begin(), sorted.end());
        auto quantile = [&](double f) {
          const double x = std::clamp(f, 0.0, 1.0) * static_cast<double>(m);
          return sorted[std::min(m - 1, static_cast<std::size_t>(x))];
        };
        std::vector<Region> regions(k);
        std::vector<std::vector<std::int32_t>> ids(k);
        for (std::size_t i = 0; i < k; ++i) {
          Region& r = regions[i];
          r.axis = axis;
          const double share = 1.0 / static_cast<double>(k);
          const double overlap = std::max(kOverlap, kMinOverlap / (share * static_cast<double>(m)));
          if (i > 0) {
            r.core_lo = quantile(static_cast<double>(i) * share);
            r.slab_lo = quantile((static_cast<double>(i) - overlap) * share);
          }
          if (i + 1 < k) {
            r.core_hi = quantile(static_cast<double>(i + 1) * share);
            r.slab_hi = quantile((static_cast<double>(i + 1) + overlap) * share);
          }
          for (const std::int32_t l : order)
            if (coord[static_cast<std::size_t>(l)] >= r.slab_lo && coord[static_cast<std::size_t>(l)] <= r.slab_hi)
              ids[i].push_back(l);
        }
        std::vector<PieceOutput> out(k);
        const int outer = static_cast<int>(std::min<std::size_t>(k, static_cast<std::size_t>(threads)));
        const int inner = std::max(1, threads / outer);
#pragma omp parallel for num_threads(outer) schedule(dynamic, 1)
        for (std::int64_t i = 0; i < static_cast<std::int64_t>(k); ++i)
          gabriel_piece(q, ids[static_cast<std::size_t>(i)], regions[static_cast<std::size_t>(i)], extent, inner,
                        &poles, &out[static_cast<std::size_t>(i)]);
        for (const PieceOutput& o : out)
          if (o.code != qh_ERRnone && o.code != qh_ERRsingular) throw_qhull(o.code, o.message);
        const bool singular =
            std::any_of(out.begin(), out.end(), [](const PieceOutput& o) { return o.code == qh_ERRsingular; });
        if (singular && k > 1) {
          // A flat piece of a cloud that is not flat: once more in one piece.
          poles.dir.assign(m, Vec3::Zero());
          poles.on_hull.assign(m, 0);
          k = 1;
          continue;
        }
        flat = singular;
        if (!flat) {
          std::vector<Tri> uncertain;
          for (PieceOutput& o : out) {
            res.tetrahedra += o.simplices;
            tris.insert(tris.end(), o.certain.begin(), o.certain.end());
            uncertain.insert(uncertain.end(), o.uncertain.begin(), o.uncertain.end());
            apply_left_out(o.left_out);
          }
          if (!uncertain.empty()) {
            // Test the rest against every point, with a kd-tree.
            const KdTree3 tree(q);
            std::vector<std::uint8_t> ok(uncertain.size());
#pragma omp parallel for num_threads(threads) schedule(dynamic, 64)
            for (std::int64_t t = 0; t < static_cast<std::int64_t>(uncertain.size()); ++t) {
              const Tri& v = uncertain[static_cast<std::size_t>(t)];
              Vec3 c = Vec3::Zero();
              double r2 = 0.0;
              const auto [a, b, cc] = by_position(q, v);
              smallest_sphere(a, b, cc, &c, &r2);
              ok[static_cast<std::size_t>(t)] = !tree.any_closer(c.data(), r2 * (1.0 - kInsideTol));
            }
            for (std::size_t t = 0; t < uncertain.size(); ++t)
              if (ok[t]) tris.push_back(uncertain[t]);
          }
        }
        break;
      }
    }
    if (flat) {
      // Coplanar: 2D Delaunay in the plane of the two major axes; there
      // every Delaunay triangle is Gabriel.
      res.planar = true;
      tris.clear();
      std::iota(host.begin(), host.end(), std::int32_t{0});
      Simplices s;
      std::string message;
      const int code = qhull_delaunay(q, order, 2, axes.col(2), axes.col(1), extent, threads, &s, &message);
      if (code != qh_ERRnone) throw_qhull(code, message);
      apply_left_out(s.left_out);
      res.tetrahedra = s.size();
      for (std::size_t t = 0; t < s.size(); ++t) {
        const std::int32_t* v = &s.v[3 * t];
        Vec3 c;
        double r2;
        if (smallest_sphere(q.row(v[0]).transpose(), q.row(v[1]).transpose(), q.row(v[2]).transpose(), &c, &r2))
          tris.push_back(sorted_tri(v[0], v[1], v[2]));
      }
      const Vec3 normal = axes.col(0);
      for (std::size_t l = 0; l < m; ++l) poles.dir[l] = normal;
    }
    __gnu_parallel::sort(tris.begin(), tris.end(),
                         __gnu_parallel::default_parallel_tag(static_cast<__gnu_parallel::_ThreadIndex>(threads)));
    tris.erase(std::unique(tris.begin(), tris.end()), tris.end());
  }
  for (std::size_t l = 0; l < m; ++l)
    if (host[l] != static_cast<std::int32_t>(l)) ++res.points_left_out;
  res.gabriel_triangles = tris.size();

  // Umbrella filter.
  if (opt.umbrella && !tris.empty()) {
    std::vector<std::uint8_t> keep;
    res.points_without_fan = umbrella_filter(q, tris, poles, threads, &keep);
    tris = keep_if(tris, [&](std::size_t t) { return keep[t] != 0; });
  }
  res.umbrella_triangles = tris.size();

  // Long-triangle filter.
  if (opt.long_triangle_filter && !tris.empty()) {
    const NeighborGraph g = triangle_graph(m, tris, threads);
    std::vector<double> mean_len(m, 0.0);
#pragma omp parallel num_threads(threads)
    {
      std::vector<double> len;
#pragma omp for schedule(static)
      for (std::int64_t i = 0; i < static_cast<std::int64_t>(m); ++i) {
        len.clear();
        for (const std::int32_t* t = g.begin(static_cast<std::size_t>(i)); t != g.end(static_cast<std::size_t>(i)); ++t)
          len.push_back((q.row(i) - q.row(*t)).norm());
        const std::size_t k = std::min<std::size_t>(len.size(), kShortestEdges);
        std::partial_sort(len.begin(), len.begin() + static_cast<std::ptrdiff_t>(k), len.end());
        mean_len[static_cast<std::size_t>(i)] =
            k > 0 ? std::accumulate(len.begin(), len.begin() + static_cast<std::ptrdiff_t>(k), 0.0) /
                        static_cast<double>(k)
                  : 0.0;
      }
    }
    const double f = opt.long_edge_factor;
    std::vector<std::uint8_t> keep(tris.size());
#pragma omp parallel for num_threads(threads) schedule(static)
    for (std::int64_t t = 0; t < static_cast<std::int64_t>(tris.size()); ++t) {
      const Tri& v = tris[static_cast<std::size_t>(t)];
      bool ok = true;
      for (int k = 0; k < 3 && ok; ++k) {
        const std::int32_t a = v[static_cast<std::size_t>(k)];
        const std::int32_t b = v[static_cast<std::size_t>((k + 1) % 3)];
        const double len = (q.row(a) - q.row(b)).norm();
        if (len > f * mean_len[static_cast<std::size_t>(a)] && len > f * mean_len[static_cast<std::size_t>(b)])
          ok = false;
      }
      keep[static_cast<std::size_t>(t)] = ok;
    }
    tris = keep_if(tris, [&](std::size_t t) { return keep[t] != 0; });
  }

  // Back to input ids; local order follows the representatives' ids, so the
  // sorted order is kept.
  res.triangles.resize(tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t)
    for (std::size_t k = 0; k < 3; ++k) res.triangles[t][k] = distinct[static_cast<std::size_t>(tris[t][k])];
  NeighborGraph lg = triangle_graph(m, tris, threads);
  if (m == n && res.points_left_out == 0) {
    res.graph = std::move(lg);
    return res;
  }
  // Duplicates and left-out points: every member of a group (the points
  // whose local id is hosted by one vertex) gets the host's row, expanded to
  // all members of each neighbor group.
  std::vector<std::int32_t> group(n);
  for (std::size_t i = 0; i < n; ++i) group[i] = host[static_cast<std::size_t>(local[i])];
  std::vector<std::int64_t> mstart(m + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (group[i] >= 0) ++mstart[static_cast<std::size_t>(group[i]) + 1];
  std::partial_sum(mstart.begin(), mstart.end(), mstart.begin());
  std::vector<std::int32_t> members(static_cast<std::size_t>(mstart[m]));
  {
    std::vector<std::int64_t> fill(mstart.begin(), mstart.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      if (group[i] >= 0)
        members[static_cast<std::size_t>(fill[static_cast<std::size_t>(group[i])]++)] = static_cast<std::int32_t>(i);
  }
  auto group_size = [&](std::int32_t l) {
    return mstart[static_cast<std::size_t>(l) + 1] - mstart[static_cast<std::size_t>(l)];
  };
  res.graph.offsets.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (group[i] < 0) continue;
    const auto l = static_cast<std::size_t>(group[i]);
    std::int64_t d = 0;
    for (const std::int32_t* t = lg.begin(l); t != lg.end(l); ++t) d += group_size(*t);
    res.graph.offsets[i + 1] = d;
  }
  std::partial_sum(res.graph.offsets.begin(), res.graph.offsets.end(), res.graph.offsets.begin());
  res.graph.targets.resize(static_cast<std::size_t>(res.graph.offsets[n]));
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1024)
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i) {
    if (group[static_cast<std::size_t>(i)] < 0) continue;
    const auto l = static_cast<std::size_t>(group[static_cast<std::size_t>(i)]);
    auto out = res.graph.targets.begin() + res.graph.offsets[static_cast<std::size_t>(i)];
    auto first = out;
    for (const std::int32_t* t = lg.begin(l); t != lg.end(l); ++t)
      out = std::copy(members.begin() + mstart[static_cast<std::size_t>(*t)],
                      members.begin() + mstart[static_cast<std::size_t>(*t) + 1], out);
    std::sort(first, out);
  }
  return res;
}

bool is_gabriel_brute_force(const Points& points, std::int32_t a, std::int32_t b, std::int32_t c) {
  const Eigen::Index n = points.rows();
  FEATLINE_CHECK(a >= 0 && b >= 0 && c >= 0 && a < n && b < n && c < n, "triangle ids out of range");
  FEATLINE_CHECK(a != b && b != c && a != c, "triangle ids must be distinct");
  Vec3 center;
  double r2;
  if (!smallest_sphere(points.row(a).transpose(), points.row(b).transpose(), points.row(c).transpose(), &center, &r2))
    return false;
  for (Eigen::Index i = 0; i < n; ++i)
    if (i != a && i != b && i != c && strictly_inside(center, r2, points.row(i).transpose())) return false;
  return true;
}

}  // namespace featline
