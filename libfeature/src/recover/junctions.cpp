#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "detail/parallel.h"
#include "detect/neighborhoods.h"
#include "geometry/plane.h"
#include "recover/constants.h"
#include "recover/corners.h"
#include "recover/mixture.h"
#include "recover/steps.h"
#include "recover/wedges.h"

namespace featline::recover {
namespace {

// Per-thread buffers of the junction fits.
struct JunctionScratch {
  explicit JunctionScratch(std::size_t num_vertices) : rings(num_vertices) {}
  std::vector<Eigen::Vector2d> flat;
  std::vector<std::size_t> members;
  std::vector<std::vector<std::int32_t>> groups;
  RingCollector rings;
  std::vector<std::int32_t> wide, widest;
};

// Orders the incident strips counterclockwise about the junction's axis,
// with `dirs` their directions from the junction, and gives each
// neighborhood point its first sector (the angle between two strips).
// False where the axis is undetermined.
bool orient_junction(const Context& ctx, JunctionWork& jn, const Eigen::Vector3d& pc, double mu,
                     std::vector<Eigen::Vector3d>& dirs) {
  const Points& points = ctx.points;
  const std::vector<StripWork>& work = ctx.work;
  const std::size_t k = jn.incident.size();
  // Directions into the incident strips, to their points at the edge of
  // the neighborhood (at most half way along): near a merged junction
  // the first few mu of a strip may wander.
  dirs.clear();
  Eigen::Vector3d sum_dirs = Eigen::Vector3d::Zero();
  for (const auto& [s, front] : jn.incident) {
    const Spline& sp = work[static_cast<std::size_t>(s)].fit.spline;
    const double reach = std::min(jn.radius, 0.5 * (sp.t_end - sp.t_begin));
    const double t = front ? sp.t_begin + reach : sp.t_end - reach;
    Eigen::Vector3d d = sp.position(t) - pc;
    d = d.norm() > 0 ? d.normalized() : Eigen::Vector3d::Zero();
    dirs.push_back(d);
    sum_dirs += d;
  }
  // Axis: from the neighborhood's centroid to the junction, else against the strips.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::int32_t q : jn.hood) centroid += row(points, q);
  centroid /= static_cast<double>(jn.hood.size());
  Eigen::Vector3d axis = pc - centroid;
  if (axis.norm() < kMinAxis * mu) axis = -sum_dirs;
  if (axis.norm() < 1e-12) return false;
  axis.normalize();
  const Eigen::Vector3d u = any_orthogonal(axis), v = axis.cross(u);
  const auto angle_of = [&](const Eigen::Vector3d& d) {
    const double a = std::atan2(d.dot(v), d.dot(u));
    return a < 0 ? a + kTwoPi : a;
  };
  // Incident strips in counterclockwise order about the axis.
  std::vector<std::size_t> ord(k);
  std::vector<double> theta(k);
  for (std::size_t i = 0; i < k; ++i) {
    ord[i] = i;
    theta[i] = angle_of(dirs[i]);
  }
  std::sort(ord.begin(), ord.end(),
            [&](std::size_t a, std::size_t b) { return theta[a] < theta[b] || (theta[a] == theta[b] && a < b); });
  {
    std::vector<std::pair<std::int32_t, bool>> inc;
    std::vector<Eigen::Vector3d> d2;
    std::vector<double> th;
    for (std::size_t i : ord) {
      inc.push_back(jn.incident[i]);
      d2.push_back(dirs[i]);
      th.push_back(theta[i]);
    }
    jn.incident = inc;
    dirs = d2;
    theta = th;
  }
  // Initial k-sector grouping: sector t lies between strips t and t + 1.
  jn.sector.assign(jn.hood.size(), -1);
  for (std::size_t q = 0; q < jn.hood.size(); ++q) {
    const Eigen::Vector3d d = row(points, jn.hood[q]) - pc;
    const double a = angle_of(d);
    int t = static_cast<int>(k) - 1;  // wraps past the last strip
    for (std::size_t i = 0; i + 1 < k; ++i)
      if (a >= theta[i] && a < theta[i + 1]) t = static_cast<int>(i);
    jn.sector[q] = t;
  }
  return true;
}

// Voting rounds: each strip's wedge decides between its two sectors, until
// no point changes sector (at most junction_rounds).
void vote_sectors(const Context& ctx, JunctionWork& jn, const Eigen::Vector3d& pc, double mu,
                  const std::unordered_map<std::int32_t, std::size_t>& local, JunctionScratch& sc) {
  const Points& points = ctx.points;
  const RecoveryOptions& opt = ctx.opt;
  const std::vector<StripWork>& work = ctx.work;
  const std::size_t k = jn.incident.size();
  std::vector<Eigen::Vector2d>& flat = sc.flat;
  std::vector<std::size_t>& members = sc.members;
  std::vector<double> counter;
  for (jn.rounds = 1; jn.rounds <= opt.junction_rounds; ++jn.rounds) {
    counter.assign(jn.hood.size() * k, 0.0);
    for (std::size_t i = 0; i < k; ++i) {
      const int right = static_cast<int>(i), left = static_cast<int>((i + k - 1) % k);
      const auto [s, front] = jn.incident[i];
      const StripWork& w = work[static_cast<std::size_t>(s)];
      for (const std::size_t vi : near_vertices(ctx, jn, pc, i)) {
        const CreaseVertex& cv = w.v[vi];
        const Eigen::Vector3d z = front ? cv.tangent : Eigen::Vector3d(-cv.tangent);
        const Eigen::Vector3d x = any_orthogonal(z), y = z.cross(x);
        flat.clear();
        members.clear();
        for (std::int32_t q : cv.hood) {
          auto it = local.find(q);
          if (it == local.end()) continue;
          const int sec = jn.sector[it->second];
          if (sec != left && sec != right) continue;
          const Eigen::Vector3d d = row(points, q) - cv.smooth;
          flat.emplace_back(d.dot(x), d.dot(y));
          members.push_back(it->second);
        }
        const WedgeSplit split = fit_wedge_2d(flat);
        if (!split.valid) continue;
        // Name the two groups by the sectors most of their points are in now.
        int excess[2] = {0, 0};
        for (std::size_t m = 0; m < members.size(); ++m)
          excess[split.group[m]] += jn.sector[members[m]] == right ? 1 : -1;
        const int right_group = excess[0] >= excess[1] ? 0 : 1;
        for (std::size_t m = 0; m < members.size(); ++m) {
          const double r = flat[m].norm();
          if (r < kApexRadius * mu) continue;
          const int sec = split.group[m] == right_group ? right : left;
          counter[members[m] * k + static_cast<std::size_t>(sec)] += vote_weight(r, mu);
        }
      }
    }
    bool changed = false;
    for (std::size_t q = 0; q < jn.hood.size(); ++q) {
      int best = jn.sector[q];
      double best_vote = 0;
      for (std::size_t t = 0; t < k; ++t)
        if (counter[q * k + t] > best_vote) {
          best_vote = counter[q * k + t];
          best = static_cast<int>(t);
        }
      changed |= best != jn.sector[q];
      jn.sector[q] = best;
    }
    if (!changed) break;
  }
  jn.rounds = std::min(jn.rounds, opt.junction_rounds);
}

// The junction's fit moves to the grow_rings neighborhood where every
// sector stays planar (kJunctionGrowTolerance), as the wedges do (this
// project's addition): the corner's error falls with the number of points.
// A grown fit tries the widest_rings neighborhood the same way. The strip
// vertices it places and its sectors stay those of the narrow
// neighborhood. Returns the neighborhood of the fit.
const std::vector<std::int32_t>* grow_junction(const Context& ctx, JunctionWork& jn, double mu, JunctionScratch& sc,
                                               std::vector<std::vector<std::int32_t>>& groups, double& jsigma,
                                               bool& gaussian) {
  const Points& points = ctx.points;
  const NeighborGraph& graph = ctx.graph;
  const RecoveryOptions& opt = ctx.opt;
  const std::size_t k = jn.incident.size();
  const std::int32_t c = jn.point;
  const bool grow = opt.grow_rings > opt.junction_rings;
  RingCollector& rings = sc.rings;
  std::vector<std::int32_t>& wide = sc.wide;
  std::vector<std::int32_t>& widest = sc.widest;
  const std::vector<std::int32_t>* fit_hood = &jn.hood;
  for (int stage = 0; stage < 2 && grow; ++stage) {
    const bool first = stage == 0;
    if (!first && (!jn.grown || opt.widest_rings <= opt.grow_rings)) break;
    std::vector<std::int32_t>& into = first ? wide : widest;
    rings.collect(graph, c, first ? opt.grow_rings : opt.widest_rings, into);
    std::vector<Plane> wp = jn.planes;
    std::vector<std::vector<std::int32_t>> wg(k);
    regroup(points, into, wp.data(), k, kPlaneMargin * mu, wg.data());
    bool fine = true;
    for (std::size_t t = 0; t < k && fine; ++t) fine = fit_plane(points, wg[t].data(), wg[t].size(), wp[t]);
    double wsigma = 0;
    bool wgauss = false;
    if (fine) settle_junction(ctx, into, k, mu, wp, wg, wsigma, wgauss);
    const double tol = 1.0 + (first ? kJunctionGrowTolerance : kJunctionWidestTolerance);
    for (std::size_t t = 0; t < k && fine; ++t)
      fine = plane_rms(points, wg[t], wp[t]) <= tol * plane_rms(points, groups[t], jn.planes[t]);
    if (!fine || !sectors_meet(ctx, wp)) break;
    jn.planes = std::move(wp);
    groups = std::move(wg);
    jsigma = wsigma;
    gaussian = wgauss;
    fit_hood = &into;
    (first ? jn.grown : jn.widest) = true;
  }
  return fit_hood;
}

// Final sectors, and the strip vertices near the junction placed on the
// line of their own two sectors' planes.
void place_junction_vertices(const Context& ctx, JunctionWork& jn, const Eigen::Vector3d& pc, double mu,
                             const std::vector<Eigen::Vector3d>& dirs,
                             const std::vector<std::vector<std::int32_t>>& groups) {
  const Points& points = ctx.points;
  const std::vector<Strip>& strips = ctx.strips;
  const RecoveryOptions& opt = ctx.opt;
  const std::vector<StripWork>& work = ctx.work;
  const double min_angle = ctx.min_angle;
  const std::size_t k = jn.incident.size();
  for (std::size_t q = 0; q < jn.hood.size(); ++q)
    jn.sector[q] = nearest_plane(row(points, jn.hood[q]), jn.planes.data(), k, kPlaneMargin * mu);
  // Creases near the junction from their own two sectors' planes.
  for (std::size_t i = 0; i < k; ++i) {
    const Plane& a = jn.planes[(i + k - 1) % k];
    const Plane& b = jn.planes[i];
    const std::int32_t s = jn.incident[i].first;
    const Strip& strip = strips[static_cast<std::size_t>(s)];
    const StripWork& w = work[static_cast<std::size_t>(s)];
    for (const std::size_t vi : near_vertices(ctx, jn, pc, i)) {
      const CreaseVertex& cv = w.v[vi];
      if (!cv.near_junction) continue;  // its own wedge fit stays
      Eigen::Vector3d point, dir;
      if (!intersect_planes(a, b, cv.smooth, point, dir, min_angle)) continue;
      const Eigen::Vector3d x = row(points, strip.vertices[vi]);
      Eigen::Vector3d r = project_onto_line(x, point, dir);
      bool bridge = false;
      if (jn.split) r = nearest_on_corner_lines(x, jn.ends[jn.end_of[i]], dir, dirs[i], jn.ends, &bridge);
      if ((r - x).norm() <= opt.max_move * mu)
        jn.vertices.push_back(
            {s, vi, r, bridge, i, static_cast<double>(groups[(i + k - 1) % k].size() + groups[i].size())});
    }
  }
}

// One fit of junction jn (Sec. 4.2): sectors by votes, k planes, the corner
// by the quadric error metric, the models of two corners or a passing
// crease, the refinement, the strip vertices. False where the junction
// keeps its point (attempt 0 may have left spurs out for a second one).
bool fit_junction_once(const Context& ctx, JunctionWork& jn, int attempt, JunctionScratch& sc) {
  const Points& points = ctx.points;
  const RecoveryOptions& opt = ctx.opt;
  const std::int32_t c = jn.point;
  const Eigen::Vector3d pc = row(points, c);
  const double mu = ctx.mu_at(c);
  const double min_angle = ctx.min_angle;
  const std::size_t k = jn.incident.size();
  std::vector<Eigen::Vector3d> dirs;
  if (!orient_junction(ctx, jn, pc, mu, dirs)) return false;
  std::unordered_map<std::int32_t, std::size_t> local;
  for (std::size_t q = 0; q < jn.hood.size(); ++q) local[jn.hood[q]] = q;
  const double radius = jn.radius;
  vote_sectors(ctx, jn, pc, mu, local, sc);
  // k planes and the corner by the quadric error metric.
  std::vector<std::vector<std::int32_t>>& groups = sc.groups;
  groups.assign(k, {});
  for (std::size_t q = 0; q < jn.hood.size(); ++q) groups[static_cast<std::size_t>(jn.sector[q])].push_back(jn.hood[q]);
  jn.planes.assign(k, Plane{});
  bool ok = true;
  for (std::size_t t = 0; t < k && ok; ++t) ok = fit_plane(points, groups[t].data(), groups[t].size(), jn.planes[t]);
  if (!ok) return false;
  const std::vector<std::vector<std::int32_t>> sectors = k >= 4 ? groups : std::vector<std::vector<std::int32_t>>{};
  double jsigma = 0;
  bool gaussian = false;
  settle_junction(ctx, jn.hood, k, mu, jn.planes, groups, jsigma, gaussian);
  if (k >= 4) restart_junction(ctx, jn, mu, sectors, groups, jsigma, gaussian);
  for (std::size_t t = 0; t < k && ok; ++t) ok = plane_rms(points, groups[t], jn.planes[t]) <= ctx.max_rms * mu;
  if (!ok) return false;  // a sector that is no plane: keep the junction point
  if (!sectors_meet(ctx, jn.planes)) {
    // A strip between two sectors of one face is no crease there (a spur
    // off the corner): the corner is fitted again without it.
    if (opt.drop_spurs && attempt == 0 && k >= 4) {
      std::vector<std::pair<std::int32_t, bool>> kept;
      for (std::size_t i = 0; i < k; ++i)
        if (line_angle(jn.planes[(i + k - 1) % k].normal, jn.planes[i].normal) < min_angle)
          jn.dropped.push_back(jn.incident[i].first);
        else
          kept.push_back(jn.incident[i]);
      if (kept.size() >= 3 && kept.size() < k)
        jn.incident = std::move(kept);
      else
        jn.dropped.clear();
    }
    return false;
  }
  const std::vector<std::int32_t>* fit_hood = grow_junction(ctx, jn, mu, sc, groups, jsigma, gaussian);
  jn.gaussian = gaussian;
  const CornerFit cf = quadric_corner(jn.planes, pc);
  if (cf.rank < 3) return false;  // the planes meet in a line, not a point
  // A merged junction (patterns.h) may sit a few mu off the corner.
  const double corner_move = std::max(opt.max_move * mu, radius);
  if (!cf.position.allFinite() || (cf.position - pc).norm() > corner_move) return false;
  jn.corner = cf.position;
  jn.fitted = true;
  if (opt.split_junctions && k == 4 && cf.rms > kMergedCornerRms * jsigma)
    split_junction(ctx, jn, pc, corner_move, dirs);
  if (opt.split_junctions && k >= 5 && !jn.split && cf.rms > kMergedCornerRms * jsigma)
    find_passing_crease(ctx, jn, pc, mu, jsigma, corner_move, dirs);
  // With 4 or more strips the refinement forces the planes through one
  // point: only where the linear planes nearly meet in one (not two
  // corners merged into one junction, patterns.h).
  if (ctx.refine && jn.pass < 0 && (k <= 3 || cf.rms <= kMergedCornerRms * jsigma))
    refine_junction(ctx, jn, pc, mu, jsigma, gaussian, *fit_hood, groups, corner_move);
  place_junction_vertices(ctx, jn, pc, mu, dirs, groups);
  return true;
}

}  // namespace

std::vector<std::size_t> near_vertices(const Context& ctx, const JunctionWork& jn, const Eigen::Vector3d& pc,
                                       std::size_t i) {
  const std::vector<Strip>& strips = ctx.strips;
  const std::vector<StripWork>& work = ctx.work;
  const double radius = jn.radius;
  const auto [s, front] = jn.incident[i];
  const Strip& strip = strips[static_cast<std::size_t>(s)];
  const std::size_t len = strip.vertices.size();
  std::vector<std::size_t> near;
  for (std::size_t step = 1; step < len; ++step) {
    const std::size_t vi = front ? step : len - 1 - step;
    if ((work[static_cast<std::size_t>(s)].v[vi].smooth - pc).norm() > radius) break;
    near.push_back(vi);
  }
  return near;
}

void settle_junction(const Context& ctx, const std::vector<std::int32_t>& hood, std::size_t k, double mu,
                     std::vector<Plane>& pls, std::vector<std::vector<std::int32_t>>& grs, double& sigma, bool& gauss) {
  const Points& points = ctx.points;
  const RecoveryOptions& opt = ctx.opt;
  const bool mixture = ctx.mixture;
  for (int pass = 0; pass < opt.regroup_passes; ++pass) {
    std::vector<std::vector<std::int32_t>> regrouped(k);
    regroup(points, hood, pls.data(), k, kPlaneMargin * mu, regrouped.data());
    std::vector<Plane> refit = pls;
    bool fine = true;
    for (std::size_t t = 0; t < k && fine; ++t)
      fine = fit_plane(points, regrouped[t].data(), regrouped[t].size(), refit[t]);
    if (!fine) break;
    pls = refit;
    grs = std::move(regrouped);
  }
  sigma = std::max(groups_rms(points, grs.data(), pls.data(), k), kMinMixtureSigma * mu);
  // As for the wedges, the hard fit's residual is the noise deviation;
  // no mixture where the residuals are not Gaussian-like.
  gauss = mixture && k <= kMaxMixture && groups_kurtosis(points, grs.data(), pls.data(), k) >= kMinMixtureKurtosis;
  if (gauss && fit_mixture(points, hood, pls.data(), k, sigma, opt.mixture_outlier, opt.mixture_iterations))
    regroup(points, hood, pls.data(), k, kPlaneMargin * mu, grs.data());
}

bool sectors_meet(const Context& ctx, const std::vector<Plane>& pls) {
  const std::size_t k = pls.size();
  for (std::size_t t = 0; t < k; ++t)
    if (line_angle(pls[t].normal, pls[(t + 1) % k].normal) < ctx.min_angle) return false;
  return true;
}

void fit_junctions(Context& ctx) {
  const RecoveryOptions& opt = ctx.opt;
  std::vector<JunctionWork>& jw = ctx.jw;
  const auto J = static_cast<std::int64_t>(jw.size());
#pragma omp parallel num_threads(ctx.threads)
  {
    const bool grow = opt.grow_rings > opt.junction_rings;
    JunctionScratch sc(grow ? ctx.n : 0);
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t j = 0; j < J; ++j) {
      JunctionWork& jn = jw[static_cast<std::size_t>(j)];
      // A second attempt only where the first left spurs out.
      for (int attempt = 0; attempt < 2; ++attempt) {
        if (attempt > 0 && jn.dropped.empty()) break;
        if (fit_junction_once(ctx, jn, attempt, sc)) break;
      }
    }
  }
}

}  // namespace featline::recover
