#include "detect/neighborhoods.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <tuple>

#include "detail/parallel.h"
#include "geometry/plane.h"
#include "recover/constants.h"
#include "recover/steps.h"

namespace featline::recover {

// The strips' smoothing splines (Sec. 4.1) and, per vertex, the spline
// point, its tangent and a normal frame carried along the strip.
void fit_strip_splines(Context& ctx) {
  const Points& points = ctx.points;
  const Eigen::VectorXd& density = ctx.density;
  const std::vector<Strip>& strips = ctx.strips;
  const RecoveryOptions& opt = ctx.opt;
  std::vector<StripWork>& work = ctx.work;
  const std::int64_t S = ctx.S;
#pragma omp parallel for num_threads(ctx.threads) schedule(dynamic, 1)
  for (std::int64_t s = 0; s < S; ++s) {
    const Strip& strip = strips[static_cast<std::size_t>(s)];
    StripWork& w = work[static_cast<std::size_t>(s)];
    w.crease = strip.kind == FeatureKind::Crease;
    Points verts(static_cast<Eigen::Index>(strip.vertices.size()), 3);
    double mu = 0;
    for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
      verts.row(static_cast<Eigen::Index>(i)) = points.row(strip.vertices[i]);
      mu += density[strip.vertices[i]];
    }
    mu = strip.vertices.empty() ? 1.0 : mu / static_cast<double>(strip.vertices.size());
    w.fit = fit_spline(verts, strip.closed, mu > 0 ? mu : 1.0, opt.spline);
    w.v.resize(strip.vertices.size());
    w.recovered.resize(strip.vertices.size());
    for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
      CreaseVertex& cv = w.v[i];
      cv.smooth = w.fit.spline.position(w.fit.params[i]);
      const Eigen::Vector3d d = w.fit.spline.derivative(w.fit.params[i]);
      if (d.norm() > 0) cv.tangent = d.normalized();
      // Frames carried from vertex to vertex, as close as possible to the previous one.
      const Eigen::Vector3d prev = i == 0 ? any_orthogonal(cv.tangent) : w.v[i - 1].frame_x;
      Eigen::Vector3d x = prev - cv.tangent * cv.tangent.dot(prev);
      cv.frame_x = x.norm() > 1e-6 ? x.normalized() : any_orthogonal(cv.tangent);
      w.recovered[i] = cv.smooth;  // borders keep their spline position; creases improve on it below
    }
  }
}

// The junctions, from the strips' ends labeled so (Sec. 4.2), with their
// junction_rings neighborhoods.
void find_junctions(Context& ctx) {
  const Points& points = ctx.points;
  const NeighborGraph& graph = ctx.graph;
  const std::vector<Strip>& strips = ctx.strips;
  const std::vector<std::uint8_t>& labels = ctx.labels;
  const RecoveryOptions& opt = ctx.opt;
  const std::int64_t S = ctx.S;
  const std::size_t n = ctx.n;
  std::vector<JunctionWork>& jw = ctx.jw;
  {
    std::vector<std::tuple<std::int32_t, std::int32_t, bool>> ends;  // (junction point, strip, front end)
    for (std::int64_t s = 0; s < S; ++s) {
      const Strip& strip = strips[static_cast<std::size_t>(s)];
      if (strip.kind != FeatureKind::Crease || strip.closed || strip.vertices.size() < 2) continue;
      const std::int32_t a = strip.vertices.front(), b = strip.vertices.back();
      if (labels[a] & kLabelJunction) ends.emplace_back(a, static_cast<std::int32_t>(s), true);
      if (labels[b] & kLabelJunction) ends.emplace_back(b, static_cast<std::int32_t>(s), false);
    }
    std::sort(ends.begin(), ends.end());
    for (const auto& [p, s, front] : ends) {
      if (jw.empty() || jw.back().point != p) {
        jw.emplace_back();
        jw.back().point = p;
      }
      jw.back().incident.emplace_back(s, front);
    }
  }
  {
    const auto J0 = static_cast<std::int64_t>(jw.size());
#pragma omp parallel num_threads(ctx.threads)
    {
      RingCollector rings(n);
#pragma omp for schedule(dynamic, 1)
      for (std::int64_t j = 0; j < J0; ++j) {
        JunctionWork& jn = jw[static_cast<std::size_t>(j)];
        rings.collect(graph, jn.point, opt.junction_rings, jn.hood);
        const Eigen::Vector3d pc = row(points, jn.point);
        for (std::int32_t q : jn.hood) jn.radius = std::max(jn.radius, (row(points, q) - pc).norm());
      }
    }
  }
}

void index_strip_junctions(Context& ctx) {
  const Points& points = ctx.points;
  const std::vector<JunctionWork>& jw = ctx.jw;
  auto& strip_junctions = ctx.strip_junctions;
  for (std::size_t j = 0; j < jw.size(); ++j)
    for (const auto& [s, front] : jw[j].incident)
      strip_junctions[static_cast<std::size_t>(s)].emplace_back(j, row(points, jw[j].point), jw[j].radius);
}

void mark_near_junctions(Context& ctx, bool fitted_only) {
  std::vector<StripWork>& work = ctx.work;
  const std::vector<JunctionWork>& jw = ctx.jw;
  const auto& strip_junctions = ctx.strip_junctions;
  const bool mixture = ctx.mixture;
  const std::int64_t S = ctx.S;
#pragma omp parallel for num_threads(ctx.threads) schedule(dynamic, 1)
  for (std::int64_t s = 0; s < S; ++s) {
    StripWork& w = work[static_cast<std::size_t>(s)];
    if (!w.crease) continue;
    for (CreaseVertex& cv : w.v) {
      cv.near_junction = false;
      for (const auto& [j, c, radius] : strip_junctions[static_cast<std::size_t>(s)])
        if (!fitted_only || jw[j].fitted)
          cv.near_junction |= (cv.smooth - c).norm() < (mixture ? cv.hood_radius : radius);
    }
  }
}

void collect_vertex_hoods(Context& ctx) {
  const Points& points = ctx.points;
  const NeighborGraph& graph = ctx.graph;
  const std::vector<Strip>& strips = ctx.strips;
  const RecoveryOptions& opt = ctx.opt;
  std::vector<StripWork>& work = ctx.work;
  const std::int64_t S = ctx.S;
  const std::size_t n = ctx.n;
  const bool mixture = ctx.mixture;
#pragma omp parallel num_threads(ctx.threads)
  {
    RingCollector rings(n);
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t s = 0; s < S; ++s) {
      StripWork& w = work[static_cast<std::size_t>(s)];
      if (!w.crease) continue;
      const Strip& strip = strips[static_cast<std::size_t>(s)];
      for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
        CreaseVertex& cv = w.v[i];
        rings.collect(graph, strip.vertices[i], opt.rings, cv.hood);
        if (mixture)
          for (std::int32_t q : cv.hood) cv.hood_radius = std::max(cv.hood_radius, (row(points, q) - cv.smooth).norm());
      }
    }
  }
}

void release_junction_vertices(Context& ctx) {
  const Points& points = ctx.points;
  const RecoveryOptions& opt = ctx.opt;
  std::vector<StripWork>& work = ctx.work;
  const std::vector<JunctionWork>& jw = ctx.jw;
  auto& strip_junctions = ctx.strip_junctions;
  for (std::size_t j = 0; j < jw.size(); ++j)
    for (const std::int32_t s : jw[j].dropped) {
      auto& ends = strip_junctions[static_cast<std::size_t>(s)];
      ends.erase(std::remove_if(ends.begin(), ends.end(), [&](const auto& e) { return std::get<0>(e) == j; }),
                 ends.end());
    }
  mark_near_junctions(ctx, true);
  // A vertex a junction places also gets a wedge fit of its own, on its
  // neighborhood without the points nearest the planes of the
  // junction's other sectors; the two places are averaged below. Not at
  // junctions that hold two corners or a passing crease, nor at those
  // fitted without the mixture (clean data, residuals not Gaussian-like).
  if (opt.junction_wedges) {
    for (const JunctionWork& jn : jw) {
      if (!jn.fitted || jn.split || jn.pass >= 0 || !jn.gaussian) continue;
      const std::size_t k = jn.planes.size();
      for (const JunctionVertex& jv : jn.vertices) {
        CreaseVertex& cv = work[static_cast<std::size_t>(jv.strip)].v[jv.index];
        if (cv.beside_junction) continue;  // taken by an earlier junction
        const std::size_t a = (jv.sector + k - 1) % k, b = jv.sector;
        std::vector<std::int32_t> own;
        for (const std::int32_t q : cv.hood) {
          const auto nearest = static_cast<std::size_t>(nearest_plane(row(points, q), jn.planes.data(), k, 0.0));
          if (nearest == a || nearest == b) own.push_back(q);
        }
        if (own.size() < kJunctionWedgeMinPoints) continue;
        cv.hood.swap(own);
        cv.near_junction = false;
        cv.beside_junction = true;
      }
    }
  }
}

}  // namespace featline::recover
