/// @file delaunay_filters.cpp
/// The filters of the Gabriel triangles in delaunay_graph: the simplified
/// umbrella filter (Sec. 1.3) and the long-triangle filter (Sec. 1.4).

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include "detect/delaunay_internal.h"

namespace featline::detect {
namespace {

constexpr double kPi = 3.14159265358979323846;
// The long-triangle filter's "average incident edge length" is taken over a
// point's kShortestEdges shortest incident edges, so that the long edges it
// is meant to find (a fan of chords across a hole) do not inflate it.
constexpr std::size_t kShortestEdges = 6;
// Weight of the size term in the umbrella score: the value that left the
// fewest non-manifold fans on noisy closed surfaces.
constexpr double kSizeWeight = 0.3;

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

}  // namespace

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

std::vector<Tri> long_triangle_filter(const Points& q, const std::vector<Tri>& tris, double factor, int threads) {
  const auto m = static_cast<std::size_t>(q.rows());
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
          k > 0
              ? std::accumulate(len.begin(), len.begin() + static_cast<std::ptrdiff_t>(k), 0.0) / static_cast<double>(k)
              : 0.0;
    }
  }
  const double f = factor;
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
  return keep_if(tris, [&](std::size_t t) { return keep[t] != 0; });
}

}  // namespace featline::detect
