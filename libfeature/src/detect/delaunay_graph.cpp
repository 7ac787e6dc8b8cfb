/// @file delaunay_graph.cpp
/// delaunay_graph (delaunay.h, paper Sec. 2.1): the distinct points in a
/// unit frame, their Gabriel triangles (delaunay_gabriel.cpp), the filters
/// (delaunay_filters.cpp) and the edge graph of the kept triangles on all
/// input points.

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <parallel/algorithm>
#include <utility>
#include <vector>

#include "detail/parallel.h"
#include "detect/delaunay_internal.h"
#include "detect/delaunay.h"

namespace featline {
namespace detect {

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

namespace {

// The distinct points: local ids in ascending order of their representative.
struct Distinct {
  std::vector<std::int32_t> ids;    // local -> global representative
  std::vector<std::int32_t> local;  // global -> local
};

// Exact duplicates: sort by coordinates, ties by id, so the representative
// of each set of equal points is its smallest id.
Distinct distinct_points(const Points& points, int threads) {
  const auto n = static_cast<std::size_t>(points.rows());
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
  Distinct d;
  d.local.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (rep[i] == static_cast<std::int32_t>(i)) {
      d.local[i] = static_cast<std::int32_t>(d.ids.size());
      d.ids.push_back(static_cast<std::int32_t>(i));
    } else {
      d.local[i] = d.local[static_cast<std::size_t>(rep[i])];
    }
  }
  return d;
}

// Distinct points centered at their bounding box and scaled to unit extent
// (the output is combinatorial, so this is free and keeps Qhull's numbers in
// range at any scale), and their principal axes.
Frame make_frame(const Points& points, const std::vector<std::int32_t>& distinct) {
  const std::size_t m = distinct.size();
  Frame f;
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
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  f.axes = eig.eigenvectors();
  for (std::size_t l = 0; l < m; ++l) {
    const Vec3 d = q.row(static_cast<Eigen::Index>(l)).transpose();
    f.thickness[0] = std::max(f.thickness[0], std::abs(d.dot(f.axes.col(0))));
    f.thickness[1] = std::max(f.thickness[1], std::abs(d.dot(f.axes.col(1))));
  }
  f.q = std::move(q);
  f.lo = lo;
  f.hi = hi;
  f.extent = 1.0;
  return f;
}

// Duplicates and left-out points: every member of a group (the points whose
// local id is hosted by one vertex) gets the host's row of `lg`, expanded to
// all members of each neighbor group.
NeighborGraph expand_to_input(const NeighborGraph& lg, const std::vector<std::int32_t>& host,
                              const std::vector<std::int32_t>& local, int threads) {
  const std::size_t n = local.size();
  const std::size_t m = host.size();
  NeighborGraph g;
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
  g.offsets.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (group[i] < 0) continue;
    const auto l = static_cast<std::size_t>(group[i]);
    std::int64_t d = 0;
    for (const std::int32_t* t = lg.begin(l); t != lg.end(l); ++t) d += group_size(*t);
    g.offsets[i + 1] = d;
  }
  std::partial_sum(g.offsets.begin(), g.offsets.end(), g.offsets.begin());
  g.targets.resize(static_cast<std::size_t>(g.offsets[n]));
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1024)
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i) {
    if (group[static_cast<std::size_t>(i)] < 0) continue;
    const auto l = static_cast<std::size_t>(group[static_cast<std::size_t>(i)]);
    auto out = g.targets.begin() + g.offsets[static_cast<std::size_t>(i)];
    auto first = out;
    for (const std::int32_t* t = lg.begin(l); t != lg.end(l); ++t)
      out = std::copy(members.begin() + mstart[static_cast<std::size_t>(*t)],
                      members.begin() + mstart[static_cast<std::size_t>(*t) + 1], out);
    std::sort(first, out);
  }
  return g;
}

}  // namespace
}  // namespace detect

void DelaunayOptions::validate() const {
  FEATLINE_CHECK(std::isfinite(long_edge_factor) && long_edge_factor > 1.0, "long_edge_factor must be finite and > 1");
  FEATLINE_CHECK(threads >= 0, "threads must be >= 0");
  FEATLINE_CHECK(pieces >= 0 && pieces <= 64, "pieces must lie in [0, 64]");
}

DelaunayResult delaunay_graph(const Points& points, const DelaunayOptions& opt) {
  using namespace detect;
  opt.validate();
  const auto n = static_cast<std::size_t>(points.rows());
  FEATLINE_CHECK(n >= 4, "delaunay_graph needs at least 4 points");
  FEATLINE_CHECK(n < static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()),
                 "delaunay_graph supports fewer than 2^31 points");
  FEATLINE_CHECK(points.allFinite(), "delaunay_graph needs finite coordinates");
  const int threads = detail::resolve_threads(opt.threads);
  DelaunayResult res;

  const Distinct distinct = distinct_points(points, threads);
  const std::size_t m = distinct.ids.size();
  res.duplicates = n - m;
  const Frame frame = make_frame(points, distinct.ids);
  const Points& q = frame.q;

  // Gabriel triangles in local ids (Sec. 1.2).
  Gabriel gabriel = gabriel_triangles(frame, opt.pieces, threads);
  std::vector<Tri>& tris = gabriel.tris;
  res.planar = gabriel.planar;
  res.tetrahedra = gabriel.simplices;
  for (std::size_t l = 0; l < m; ++l)
    if (gabriel.host[l] != static_cast<std::int32_t>(l)) ++res.points_left_out;
  res.gabriel_triangles = tris.size();

  // Umbrella filter (Sec. 1.3).
  if (opt.umbrella && !tris.empty()) {
    std::vector<std::uint8_t> keep;
    res.points_without_fan = umbrella_filter(q, tris, gabriel.poles, threads, &keep);
    tris = keep_if(tris, [&](std::size_t t) { return keep[t] != 0; });
  }
  res.umbrella_triangles = tris.size();

  // Long-triangle filter (Sec. 1.4).
  if (opt.long_triangle_filter && !tris.empty()) tris = long_triangle_filter(q, tris, opt.long_edge_factor, threads);

  // Back to input ids; local order follows the representatives' ids, so the
  // sorted order is kept.
  res.triangles.resize(tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t)
    for (std::size_t k = 0; k < 3; ++k) res.triangles[t][k] = distinct.ids[static_cast<std::size_t>(tris[t][k])];
  NeighborGraph lg = triangle_graph(m, tris, threads);
  if (m == n && res.points_left_out == 0) {
    res.graph = std::move(lg);
    return res;
  }
  res.graph = expand_to_input(lg, gabriel.host, distinct.local, threads);
  return res;
}

bool is_gabriel_brute_force(const Points& points, std::int32_t a, std::int32_t b, std::int32_t c) {
  using detect::Vec3;
  const Eigen::Index n = points.rows();
  FEATLINE_CHECK(a >= 0 && b >= 0 && c >= 0 && a < n && b < n && c < n, "triangle ids out of range");
  FEATLINE_CHECK(a != b && b != c && a != c, "triangle ids must be distinct");
  Vec3 center;
  double r2;
  if (!detect::smallest_sphere(points.row(a).transpose(), points.row(b).transpose(), points.row(c).transpose(), &center,
                               &r2))
    return false;
  for (Eigen::Index i = 0; i < n; ++i)
    if (i != a && i != b && i != c && detect::strictly_inside(center, r2, points.row(i).transpose())) return false;
  return true;
}

}  // namespace featline
