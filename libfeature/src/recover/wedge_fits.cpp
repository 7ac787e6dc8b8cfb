#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <utility>

#include "detail/parallel.h"
#include "detect/neighborhoods.h"
#include "geometry/plane.h"
#include "recover/constants.h"
#include "recover/mixture.h"
#include "recover/steps.h"
#include "recover/wedges.h"

namespace featline::recover {
namespace {

// Fits at every fit_stride-th vertex of a strip and at its last one (the
// anchors); neighborhoods of several rings overlap almost wholly from one
// vertex to the next. A vertex between two anchors whose lines place it
// within fit_agreement mu of each other is placed between the two, by its
// index; elsewhere it gets a fit of its own.
bool interpolate(const Context& ctx, StripWork& w, const Strip& strip, std::size_t i, bool check) {
  const Eigen::VectorXd& density = ctx.density;
  const RecoveryOptions& opt = ctx.opt;
  CreaseVertex& cv = w.v[i];
  const std::size_t a = cv.prev_anchor, b = cv.next_anchor;
  const std::int32_t p = strip.vertices[i];
  const double mu = density[p] > 0 ? density[p] : 1.0;
  // A wedge fit inside a junction's neighborhood may hold a third face;
  // the junction replaces it, not the vertices outside.
  if (w.v[a].near_junction != cv.near_junction || w.v[b].near_junction != cv.near_junction) return false;
  Eigen::Vector3d ra, rb, da, db;
  if (!line_point(ctx, w.v[a], p, ra, da) || !line_point(ctx, w.v[b], p, rb, db)) return false;
  if (check && (ra - rb).norm() > opt.fit_agreement * mu) return false;
  const double t = b > a ? static_cast<double>(i - a) / static_cast<double>(b - a) : 0.0;
  const CreaseVertex& near = t <= 0.5 ? w.v[a] : w.v[b];
  cv.planes = near.planes;  // for the final sides' votes
  cv.fitted = true;
  w.recovered[i] = (1.0 - t) * ra + t * rb;
  return true;
}

// A wider neighborhood where both sides stay planar: the fits' variance
// falls with their size, but a curved side or a third face raises the
// residual, and then the narrow fit stays. A grown fit tries the widest
// neighborhood the same way. rms0, rms1: the narrow fit's residuals.
void grow_wedge(const Context& ctx, StripWork& w, CreaseVertex& cv, std::int32_t p, WedgeScratch& sc, double rms0,
                double rms1) {
  const Points& points = ctx.points;
  const NeighborGraph& graph = ctx.graph;
  const RecoveryOptions& opt = ctx.opt;
  const bool mixture = ctx.mixture;
  RingCollector& rings = sc.rings;
  std::vector<std::int32_t>& wide = sc.wide;
  auto& wide_side = sc.wide_side;
  double ref0 = rms0, ref1 = rms1;
  for (int stage = 0; stage < 2; ++stage) {
    const bool first = stage == 0;
    const int stage_rings = first ? opt.grow_rings : opt.widest_rings;
    if (!cv.fitted || cv.near_junction || cv.beside_junction || stage_rings <= opt.rings) break;
    if (!first && (cv.wide.empty() || stage_rings <= opt.grow_rings)) break;
    rings.collect(graph, p, stage_rings, wide);
    std::array<Plane, 2> planes = cv.planes;
    bool ok = true;
    // From the grown fit's planes one regrouping and one round of
    // the mixture do (kWidestRounds).
    const int passes = first ? std::max(1, opt.regroup_passes) : 1;
    for (int pass = 0; pass < passes && ok; ++pass) {
      regroup_wedge(points, wide, planes.data(), wide_side.data());
      ok = fit_plane(points, wide_side[0].data(), wide_side[0].size(), planes[0]) &&
           fit_plane(points, wide_side[1].data(), wide_side[1].size(), planes[1]);
    }
    if (ok && mixture)
      ok = fit_mixture(points, wide, planes.data(), 2, cv.sigma, opt.mixture_outlier,
                       first ? opt.mixture_iterations : std::min(kWidestRounds, opt.mixture_iterations));
    if (!ok) break;
    regroup_wedge(points, wide, planes.data(), wide_side.data());
    const double tol = 1.0 + (first ? opt.grow_tolerance : kWidestTolerance);
    const double r0 = plane_rms(points, wide_side[0], planes[0]);
    const double r1 = plane_rms(points, wide_side[1], planes[1]);
    if (r0 > tol * ref0 || r1 > tol * ref1 || (opt.wedge_restarts && !gives_line(ctx, cv, p, planes))) break;
    cv.planes = planes;
    cv.wide.swap(wide);
    ++(first ? w.grown : w.widest);
    ref0 = r0;
    ref1 = r1;
  }
}

// The linear fit of vertex cv: planes from the votes' groups, settled; a
// restart from consensus planes where they give no line; the wider
// neighborhoods.
void fit_vertex_linear(const Context& ctx, StripWork& w, CreaseVertex& cv, std::int32_t p, double mu, WedgeScratch& sc,
                       std::size_t i) {
  const Points& points = ctx.points;
  const RecoveryOptions& opt = ctx.opt;
  auto& side = sc.side;
  double rms0 = 0, rms1 = 0;
  side[0].clear();
  side[1].clear();
  for (std::int32_t q : cv.hood) {
    const int g = group_of(w, q);
    if (g >= 0) side[static_cast<std::size_t>(g)].push_back(q);
  }
  cv.fitted = fit_plane(points, side[0].data(), side[0].size(), cv.planes[0]) &&
              fit_plane(points, side[1].data(), side[1].size(), cv.planes[1]) &&
              settle_wedge(ctx, cv, mu, sc, cv.planes, cv.sigma, rms0, rms1);
  // Where the votes' groups lead to no line (planes closer than
  // min_angle, a side that is no plane, a line beyond max_move), start
  // again from consensus planes.
  if (opt.wedge_restarts && opt.regroup_passes > 0 && (!cv.fitted || !gives_line(ctx, cv, p, cv.planes)))
    restart_wedge(ctx, w, i, p, mu, sc, rms0, rms1);
  grow_wedge(ctx, w, cv, p, sc, rms0, rms1);
}

// The fit of vertex i of strip w and its projection onto the planes' line.
void fit_vertex(const Context& ctx, StripWork& w, const Strip& strip, std::size_t i, bool robust, WedgeScratch& sc) {
  const Points& points = ctx.points;
  const RecoveryOptions& opt = ctx.opt;
  const double min_angle = ctx.min_angle;
  CreaseVertex& cv = w.v[i];
  const std::int32_t p = strip.vertices[i];
  const double mu = ctx.mu_at(p);
  if (!robust)
    fit_vertex_linear(ctx, w, cv, p, mu, sc, i);
  else if (cv.fitted)
    refine_vertex(ctx, w, cv, p, mu, sc);
  if (!cv.fitted) return;
  Eigen::Vector3d point, dir;
  if (!intersect_planes(cv.planes[0], cv.planes[1], cv.smooth, point, dir, min_angle)) {
    if (!robust) cv.fitted = false;
    return;
  }
  const Eigen::Vector3d r = project_onto_line(row(points, p), point, dir);
  if ((r - row(points, p)).norm() <= opt.max_move * mu && r.allFinite()) {
    w.recovered[i] = r;
  } else if (!robust) {
    cv.fitted = false;
  }
}

// The linear fits of a strip: at every fit_stride-th vertex and its last
// one (the anchors), between them where the anchors agree, else of the
// vertex's own; then the vertices whose fit failed borrow a neighbor's line.
void fit_strip_linear(const Context& ctx, StripWork& w, const Strip& strip, WedgeScratch& sc) {
  const Points& points = ctx.points;
  const Eigen::VectorXd& density = ctx.density;
  const RecoveryOptions& opt = ctx.opt;
  const std::size_t m = strip.vertices.size();
  const auto stride = static_cast<std::size_t>(opt.fit_stride);
  for (std::size_t i = 0, last = 0; i < m; ++i) {
    CreaseVertex& cv = w.v[i];
    cv.own = i % stride == 0 || i + 1 == m;
    cv.prev_anchor = cv.own ? i : last;
    if (cv.own) last = i;
  }
  for (std::size_t i = m, next = m; i-- > 0;) {
    if (w.v[i].own) next = i;
    w.v[i].next_anchor = next;
  }
  for (std::size_t i = 0; i < m; ++i)
    if (w.v[i].own) fit_vertex(ctx, w, strip, i, false, sc);
  for (std::size_t i = 0; i < m; ++i) {
    if (w.v[i].own || interpolate(ctx, w, strip, i, true)) continue;
    w.v[i].own = true;
    fit_vertex(ctx, w, strip, i, false, sc);
  }
  // A vertex whose own fit failed (a third face, a curved side) takes
  // the line of the nearest vertex within kBorrowedReach that has a
  // fit of its own, where that moves it at most kBorrowedMove mu:
  // farther, near a corner, the line is another crease's.
  for (std::size_t i = 0; i < m; ++i) {
    CreaseVertex& cv = w.v[i];
    if (cv.fitted) continue;
    const auto source = [&](std::size_t j) {
      return w.v[j].fitted && w.v[j].own && w.v[j].near_junction == cv.near_junction;
    };
    std::size_t src = m;
    for (std::size_t d = 1; d <= kBorrowedReach && src == m; ++d) {
      if (i >= d && source(i - d))
        src = i - d;
      else if (i + d < m && source(i + d))
        src = i + d;
    }
    if (src == m) continue;
    const Eigen::Vector3d spline_point = w.recovered[i];
    cv.prev_anchor = cv.next_anchor = src;
    cv.own = false;
    const std::int32_t p = strip.vertices[i];
    const double mu = density[p] > 0 ? density[p] : 1.0;
    if (!interpolate(ctx, w, strip, i, false) || (w.recovered[i] - row(points, p)).norm() > kBorrowedMove * mu) {
      w.recovered[i] = spline_point;
      cv.own = true;
      cv.fitted = false;
    }
  }
  w.wedges = 0;
  w.failed = 0;
  w.interpolated = 0;
  w.borrowed = 0;
  for (const CreaseVertex& cv : w.v) {
    ++(cv.fitted ? w.wedges : w.failed);
    if (cv.fitted && !cv.own) ++(cv.prev_anchor == cv.next_anchor ? w.borrowed : w.interpolated);
  }
}

}  // namespace

void group_by_votes(Context& ctx) {
  const Points& points = ctx.points;
  const Eigen::VectorXd& density = ctx.density;
  const std::vector<Strip>& strips = ctx.strips;
  const RecoveryOptions& opt = ctx.opt;
  std::vector<StripWork>& work = ctx.work;
  const std::int64_t S = ctx.S;
#pragma omp parallel num_threads(ctx.threads)
  {
    std::vector<Eigen::Vector2d> flat;
    std::unordered_map<std::int32_t, std::pair<double, double>> votes;  // point -> (vote, total weight)
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t s = 0; s < S; ++s) {
      StripWork& w = work[static_cast<std::size_t>(s)];
      if (!w.crease) continue;
      const Strip& strip = strips[static_cast<std::size_t>(s)];
      votes.clear();
      for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
        CreaseVertex& cv = w.v[i];
        const std::int32_t p = strip.vertices[i];
        const double mu = density[p] > 0 ? density[p] : 1.0;
        if (cv.near_junction) continue;
        const Eigen::Vector3d y = cv.tangent.cross(cv.frame_x);
        flat.clear();
        for (std::int32_t q : cv.hood) {
          const Eigen::Vector3d d = row(points, q) - cv.smooth;
          flat.emplace_back(d.dot(cv.frame_x), d.dot(y));
        }
        const WedgeSplit split = fit_wedge_2d(flat);
        if (!split.valid) continue;
        for (std::size_t j = 0; j < cv.hood.size(); ++j) {
          const double r = flat[j].norm();
          if (r < kApexRadius * mu) continue;  // on the apex: no side
          const double wt = vote_weight(r, mu);
          auto& v = votes[cv.hood[j]];
          v.first += split.group[j] == 0 ? wt : -wt;
          v.second += wt;
        }
      }
      w.groups = groups_from_votes(votes, opt.vote_margin);
    }
  }
}

bool planes_line_point(const Context& ctx, const std::array<Plane, 2>& planes, const Eigen::Vector3d& near,
                       std::int32_t p, Eigen::Vector3d& r, Eigen::Vector3d& dir) {
  const Points& points = ctx.points;
  const double mu = ctx.mu_at(p);
  Eigen::Vector3d point;
  if (!intersect_planes(planes[0], planes[1], near, point, dir, ctx.min_angle)) return false;
  r = project_onto_line(row(points, p), point, dir);
  return r.allFinite() && (r - row(points, p)).norm() <= ctx.opt.max_move * mu;
}

bool gives_line(const Context& ctx, const CreaseVertex& cv, std::int32_t p, const std::array<Plane, 2>& planes) {
  Eigen::Vector3d r, dir;
  return planes_line_point(ctx, planes, cv.smooth, p, r, dir);
}

bool line_point(const Context& ctx, const CreaseVertex& cv, std::int32_t p, Eigen::Vector3d& r, Eigen::Vector3d& dir) {
  return cv.fitted && planes_line_point(ctx, cv.planes, cv.smooth, p, r, dir);
}

bool settle_wedge(const Context& ctx, const CreaseVertex& cv, double mu, WedgeScratch& sc, std::array<Plane, 2>& planes,
                  double& sigma, double& rms0, double& rms1) {
  const Points& points = ctx.points;
  const RecoveryOptions& opt = ctx.opt;
  const bool mixture = ctx.mixture;
  const double max_rms = ctx.max_rms;
  auto& side = sc.side;
  // The votes split about the spline point, which is off the true
  // crease; regroup the neighbors and refit: first by the nearer
  // plane, which finds the two faces even from poor first planes,
  // then by the planes' bisector, which is not biased by noise.
  for (int pass = 0; pass < 2 * opt.regroup_passes; ++pass) {
    if (pass < opt.regroup_passes)
      regroup(points, cv.hood, planes.data(), 2, kPlaneMargin * mu, side.data());
    else
      regroup_wedge(points, cv.hood, planes.data(), side.data());
    std::array<Plane, 2> refit = planes;
    if (fit_plane(points, side[0].data(), side[0].size(), refit[0]) &&
        fit_plane(points, side[1].data(), side[1].size(), refit[1]))
      planes = refit;
  }
  // The mixture's noise deviation: the hard fit's residual.
  if (mixture) {
    regroup_wedge(points, cv.hood, planes.data(), side.data());
    sigma = std::max(groups_rms(points, side.data(), planes.data(), 2), kMinMixtureSigma * mu);
    fit_mixture(points, cv.hood, planes.data(), 2, sigma, opt.mixture_outlier, opt.mixture_iterations);
  }
  if (opt.regroup_passes > 0) regroup_wedge(points, cv.hood, planes.data(), side.data());
  rms0 = plane_rms(points, side[0], planes[0]);
  rms1 = plane_rms(points, side[1], planes[1]);
  return opt.regroup_passes == 0 || (rms0 <= max_rms * mu && rms1 <= max_rms * mu);
}

void fit_wedges(Context& ctx, bool robust) {
  const std::vector<Strip>& strips = ctx.strips;
  const RecoveryOptions& opt = ctx.opt;
  std::vector<StripWork>& work = ctx.work;
  const std::int64_t S = ctx.S;
#pragma omp parallel num_threads(ctx.threads)
  {
    WedgeScratch sc(robust || opt.grow_rings <= opt.rings ? 0 : ctx.n);
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t s = 0; s < S; ++s) {
      StripWork& w = work[static_cast<std::size_t>(s)];
      if (!w.crease) continue;
      const Strip& strip = strips[static_cast<std::size_t>(s)];
      const std::size_t m = strip.vertices.size();
      if (!robust) {
        fit_strip_linear(ctx, w, strip, sc);
        continue;
      }
      for (std::size_t i = 0; i < m; ++i)
        if (w.v[i].own) fit_vertex(ctx, w, strip, i, true, sc);
      // Between the refined anchors; where their lines no longer allow
      // it, the linear placement stays.
      for (std::size_t i = 0; i < m; ++i)
        if (!w.v[i].own) interpolate(ctx, w, strip, i, false);
    }
  }
}

}  // namespace featline::recover
