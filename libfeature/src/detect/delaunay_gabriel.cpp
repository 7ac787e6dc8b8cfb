/// @file delaunay_gabriel.cpp
/// The Gabriel triangles of delaunay_graph (Sec. 1.2): the Delaunay
/// triangles whose smallest sphere holds no other point, found per piece of
/// the cloud (one Qhull run each, in parallel), with the poles the umbrella
/// filter orients its fans by.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <parallel/algorithm>
#include <string>
#include <utility>
#include <vector>

#include "detail/parallel.h"
#include "detect/delaunay_internal.h"
#include "geometry/kdtree.h"
#include "geometry/morton.h"

extern "C" {
#include <libqhull_r/libqhull_r.h>
}

namespace featline::detect {
namespace {

// Automatic split into two pieces from this many distinct points on.
constexpr std::size_t kSplitPoints = 32768;
// Overlap of a piece with each neighboring piece, as a fraction of a piece's
// share of the points, and at least kMinOverlap points.
constexpr double kOverlap = 0.05;
constexpr double kMinOverlap = 4096;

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

// Host of each point Qhull left out (see Gabriel::host).
void apply_left_out(const std::vector<std::pair<std::int32_t, std::int32_t>>& list, std::vector<std::int32_t>* host) {
  for (const auto& e : list) (*host)[static_cast<std::size_t>(e.first)] = e.second;
}

// Pieces: slabs along the longest axis of the bounding box, cut at quantiles
// of the points, each holding kOverlap of its neighbors' share as well; each
// runs Qhull and keeps the triangles whose smallest sphere is centered in its
// core. Returns true (and adds nothing) when the points are coplanar after
// all.
bool gabriel_in_pieces(const Frame& f, const std::vector<std::int32_t>& order, int pieces, int threads, Gabriel* g) {
  const Points& q = f.q;
  const auto m = static_cast<std::size_t>(q.rows());
  const double extent = f.extent;
  std::size_t k = pieces > 0 ? static_cast<std::size_t>(pieces) : (m >= kSplitPoints ? 2 : 1);
  for (;;) {
    k = std::max<std::size_t>(1, std::min(k, m / 64));
    int axis = 0;
    (f.hi - f.lo).maxCoeff(&axis);
    std::vector<double> coord(m);
    for (std::size_t l = 0; l < m; ++l) coord[l] = q(static_cast<Eigen::Index>(l), axis);
    std::vector<double> sorted = coord;
    std::sort(sorted.begin(), sorted.end());
    auto quantile = [&](double x01) {
      const double x = std::clamp(x01, 0.0, 1.0) * static_cast<double>(m);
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
      gabriel_piece(q, ids[static_cast<std::size_t>(i)], regions[static_cast<std::size_t>(i)], extent, inner, &g->poles,
                    &out[static_cast<std::size_t>(i)]);
    for (const PieceOutput& o : out)
      if (o.code != qh_ERRnone && o.code != qh_ERRsingular) throw_qhull(o.code, o.message);
    const bool singular =
        std::any_of(out.begin(), out.end(), [](const PieceOutput& o) { return o.code == qh_ERRsingular; });
    if (singular && k > 1) {
      // A flat piece of a cloud that is not flat: once more in one piece.
      g->poles.dir.assign(m, Vec3::Zero());
      g->poles.on_hull.assign(m, 0);
      k = 1;
      continue;
    }
    if (singular) return true;
    std::vector<Tri> uncertain;
    for (PieceOutput& o : out) {
      g->simplices += o.simplices;
      g->tris.insert(g->tris.end(), o.certain.begin(), o.certain.end());
      uncertain.insert(uncertain.end(), o.uncertain.begin(), o.uncertain.end());
      apply_left_out(o.left_out, &g->host);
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
        if (ok[t]) g->tris.push_back(uncertain[t]);
    }
    return false;
  }
}

// Coplanar points: 2D Delaunay in the plane of the two major axes; there
// every Delaunay triangle is Gabriel.
void gabriel_in_plane(const Frame& f, const std::vector<std::int32_t>& order, int threads, Gabriel* g) {
  const Points& q = f.q;
  const auto m = static_cast<std::size_t>(q.rows());
  g->planar = true;
  g->tris.clear();
  std::iota(g->host.begin(), g->host.end(), std::int32_t{0});
  Simplices s;
  std::string message;
  const int code = qhull_delaunay(q, order, 2, f.axes.col(2), f.axes.col(1), f.extent, threads, &s, &message);
  if (code != qh_ERRnone) throw_qhull(code, message);
  apply_left_out(s.left_out, &g->host);
  g->simplices = s.size();
  for (std::size_t t = 0; t < s.size(); ++t) {
    const std::int32_t* v = &s.v[3 * t];
    Vec3 c;
    double r2;
    if (smallest_sphere(q.row(v[0]).transpose(), q.row(v[1]).transpose(), q.row(v[2]).transpose(), &c, &r2))
      g->tris.push_back(sorted_tri(v[0], v[1], v[2]));
  }
  const Vec3 normal = f.axes.col(0);
  for (std::size_t l = 0; l < m; ++l) g->poles.dir[l] = normal;
}

}  // namespace

Gabriel gabriel_triangles(const Frame& f, int pieces, int threads) {
  const Points& q = f.q;
  const auto m = static_cast<std::size_t>(q.rows());
  Gabriel g;
  g.host.resize(m);
  std::iota(g.host.begin(), g.host.end(), std::int32_t{0});
  g.poles.dir.assign(m, Vec3::Zero());
  g.poles.on_hull.assign(m, 0);
  const bool collinear = m < 3 || f.thickness[1] <= kFlatTol * f.extent;
  if (!collinear && m == 3) {
    g.tris.push_back({0, 1, 2});
    g.planar = true;
  } else if (!collinear) {
    // Qhull sees the points along a Morton curve, for memory locality.
    const std::vector<std::int32_t> order = detail::morton_order(q, threads);
    bool flat = f.thickness[0] <= kFlatTol * f.extent;
    if (!flat) flat = gabriel_in_pieces(f, order, pieces, threads, &g);
    if (flat) gabriel_in_plane(f, order, threads, &g);
    __gnu_parallel::sort(g.tris.begin(), g.tris.end(),
                         __gnu_parallel::default_parallel_tag(static_cast<__gnu_parallel::_ThreadIndex>(threads)));
    g.tris.erase(std::unique(g.tris.begin(), g.tris.end()), g.tris.end());
  }
  return g;
}

}  // namespace featline::detect
