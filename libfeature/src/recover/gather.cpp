#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <utility>

#include "detail/parallel.h"
#include "geometry/plane.h"
#include "recover/constants.h"
#include "recover/mixture.h"
#include "recover/steps.h"

namespace featline::recover {

// Each neighbor's nearer plane of the fits around it, by weighted majority
// (the votes of the wedge grouping split about the spline point).
void vote_final_sides(Context& ctx) {
  const Points& points = ctx.points;
  const Eigen::VectorXd& density = ctx.density;
  const std::vector<Strip>& strips = ctx.strips;
  const RecoveryOptions& opt = ctx.opt;
  std::vector<StripWork>& work = ctx.work;
  const std::int64_t S = ctx.S;
#pragma omp parallel num_threads(ctx.threads)
  {
    std::unordered_map<std::int32_t, std::pair<double, double>> votes;
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t s = 0; s < S; ++s) {
      StripWork& w = work[static_cast<std::size_t>(s)];
      if (!w.crease) continue;
      votes.clear();
      const Strip& strip = strips[static_cast<std::size_t>(s)];
      for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
        const CreaseVertex& cv = w.v[i];
        if (!cv.fitted || cv.near_junction) continue;
        const double mu = density[strip.vertices[i]] > 0 ? density[strip.vertices[i]] : 1.0;
        for (std::int32_t q : cv.fit_hood()) {
          const Eigen::Vector3d x = row(points, q);
          const int g = nearest_plane(x, cv.planes.data(), 2, kPlaneMargin * mu);
          if (g < 0) continue;
          const double wt = vote_weight((x - w.recovered[i]).norm(), mu);
          auto& v = votes[q];
          v.first += g == 0 ? wt : -wt;
          v.second += wt;
        }
      }
      w.groups = groups_from_votes(votes, opt.vote_margin);
    }
  }
}

Eigen::Vector3d JunctionPlaces::final_position(const Context& ctx, const StripWork& w, const Strip& strip,
                                               std::size_t i) const {
  const std::vector<std::uint8_t>& labels = ctx.labels;
  const std::int32_t p = strip.vertices[i];
  const auto it = index.find(p);
  if (it != index.end() && (labels[p] & kLabelJunction)) return position[it->second];
  return w.recovered[i];
}

// Gathered in a fixed order, so the result does not depend on the threads.
JunctionPlaces gather_junctions(Context& ctx, RecoveryResult& out) {
  const Points& points = ctx.points;
  const std::vector<Strip>& strips = ctx.strips;
  std::vector<StripWork>& work = ctx.work;
  const std::vector<JunctionWork>& jw = ctx.jw;
  const std::int64_t S = ctx.S;
  const std::size_t n = ctx.n;
  // Sides: the strongest crease vote; points near a junction take its sector.
  std::vector<double> strength(n, -1.0);
  for (std::int64_t s = 0; s < S; ++s)
    for (const auto& [q, g, st] : work[static_cast<std::size_t>(s)].groups)
      if (st > strength[static_cast<std::size_t>(q)]) {
        strength[static_cast<std::size_t>(q)] = st;
        out.side[static_cast<std::size_t>(q)] = static_cast<std::int32_t>(2 * s + g);
      }
  std::int32_t base = static_cast<std::int32_t>(2 * strips.size());
  std::vector<double> junction_dist(n, std::numeric_limits<double>::infinity());
  for (const JunctionWork& jn : jw) {
    out.sector_base.push_back(base);
    out.junctions.push_back(jn.point);
    out.corners.push_back(jn.fitted ? jn.corner : row(points, jn.point));
    out.corner_planes.push_back(jn.fitted ? jn.planes : std::vector<Plane>{});
    out.split_corners.push_back(jn.fitted && jn.split ? std::vector<Eigen::Vector3d>{jn.ends[0], jn.ends[1]}
                                                      : std::vector<Eigen::Vector3d>{});
    out.passing_points.push_back(jn.fitted && jn.pass >= 0 ? std::vector<Eigen::Vector3d>{jn.ends[1]}
                                                           : std::vector<Eigen::Vector3d>{});
    if (jn.fitted) {
      const Eigen::Vector3d pc = row(points, jn.point);
      for (std::size_t q = 0; q < jn.hood.size(); ++q) {
        const auto id = static_cast<std::size_t>(jn.hood[q]);
        const double d = (row(points, jn.hood[q]) - pc).norm();
        if (d < junction_dist[id]) {
          junction_dist[id] = d;
          out.side[id] = jn.sector[q] >= 0 ? base + jn.sector[q] : -1;
        }
      }
    }
    base += static_cast<std::int32_t>(jn.incident.size());
  }
  for (const JunctionWork& jn : jw) {
    if (!jn.fitted || (!jn.split && jn.pass < 0)) continue;
    for (std::size_t i = 0; i < jn.incident.size(); ++i) {
      const auto [s, front] = jn.incident[i];
      StripWork& w = work[static_cast<std::size_t>(s)];
      w.split_end[front ? 0 : 1] = true;
      w.split_corner[front ? 0 : 1] = jn.ends[jn.end_of[i]];
    }
  }
  // Strip vertices near a junction: the nearest junction's planes win. A
  // vertex with a wedge fit of its own besides goes between the
  // two places, weighted by their points: the fit's neighborhood against
  // the junction's two sectors (their variances, with the same noise).
  std::vector<double> vertex_dist(n, std::numeric_limits<double>::infinity());
  std::vector<const JunctionVertex*> placed(n, nullptr);
  for (const JunctionWork& jn : jw) {
    if (!jn.fitted) continue;
    const Eigen::Vector3d pc = row(points, jn.point);
    for (const JunctionVertex& jv : jn.vertices) {
      const auto p = static_cast<std::size_t>(strips[static_cast<std::size_t>(jv.strip)].vertices[jv.index]);
      const double d = (row(points, static_cast<std::int32_t>(p)) - pc).norm();
      if (d < vertex_dist[p]) {
        vertex_dist[p] = d;
        placed[p] = &jv;
      }
    }
  }
  std::size_t beside = 0;
  for (std::size_t p = 0; p < n; ++p) {
    const JunctionVertex* jv = placed[p];
    if (jv == nullptr) continue;
    StripWork& w = work[static_cast<std::size_t>(jv->strip)];
    const CreaseVertex& cv = w.v[jv->index];
    Eigen::Vector3d r = jv->position;
    if (cv.beside_junction && cv.fitted) {
      const auto own = static_cast<double>(cv.fit_hood().size());
      r = (own * w.recovered[jv->index] + jv->points * r) / (own + jv->points);
      ++beside;
    }
    w.recovered[jv->index] = r;
    if (w.bridge.empty()) w.bridge.assign(w.recovered.size(), 0);
    w.bridge[jv->index] = jv->bridge ? 1 : 0;
  }
  out.stats.wedges_beside_junctions = beside;
  JunctionPlaces places;
  for (std::size_t j = 0; j < jw.size(); ++j) places.index[jw[j].point] = j;
  // A junction without a corner fit (two strips of a crease and a spur,
  // say) goes to the mean of its strips' own wedge fits at its point, where
  // they have one; else it stays at its detected point.
  places.position.resize(jw.size());
  for (std::size_t j = 0; j < jw.size(); ++j) {
    const JunctionWork& jn = jw[j];
    places.position[j] = jn.fitted ? jn.corner : row(points, jn.point);
    if (jn.fitted) continue;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (const auto& [s, front] : jn.incident) {
      const StripWork& w = work[static_cast<std::size_t>(s)];
      const std::size_t i = front ? 0 : w.v.size() - 1;
      if (!w.crease || w.v.empty() || !w.v[i].fitted) continue;
      sum += w.recovered[i];
      ++count;
    }
    if (count > 0) places.position[j] = sum / count;
    out.corners[j] = places.position[j];
  }
  return places;
}

void gather_lines(Context& ctx, const JunctionPlaces& places, RecoveryResult& out) {
  const std::vector<Strip>& strips = ctx.strips;
  std::vector<StripWork>& work = ctx.work;
  const std::vector<JunctionWork>& jw = ctx.jw;
  const std::int64_t S = ctx.S;
  double rms_sum = 0;
  std::size_t rms_count = 0;
  for (std::int64_t s = 0; s < S; ++s) {
    const Strip& strip = strips[static_cast<std::size_t>(s)];
    StripWork& w = work[static_cast<std::size_t>(s)];
    Points line(static_cast<Eigen::Index>(strip.vertices.size()), 3);
    Points smooth(static_cast<Eigen::Index>(strip.vertices.size()), 3);
    for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
      const std::int32_t p = strip.vertices[i];
      const Eigen::Vector3d r = places.final_position(ctx, w, strip, i);
      line.row(static_cast<Eigen::Index>(i)) = r.transpose();
      smooth.row(static_cast<Eigen::Index>(i)) = w.v[i].smooth.transpose();
      out.positions.row(p) = r.transpose();
    }
    out.lines.push_back(std::move(line));
    out.smoothed.push_back(std::move(smooth));
    out.splines.push_back(w.fit.spline);
    rms_sum += w.fit.rms * w.fit.rms * static_cast<double>(strip.vertices.size());
    rms_count += strip.vertices.size();
    ++out.stats.splines;
    out.stats.wedges += w.wedges;
    out.stats.wedges_failed += w.failed;
    out.stats.wedges_grown += w.grown;
    out.stats.wedges_widest += w.widest;
    out.stats.wedges_interpolated += w.interpolated;
    out.stats.wedges_borrowed += w.borrowed;
    out.stats.wedges_curved += w.curved;
    out.stats.wedges_restarted += w.restarted;
    out.stats.rejected += w.rejected;
    out.stats.refined += w.refined;
    out.stats.refine_changed += w.changed;
    out.stats.refine_initial_cost += w.cost0;
    out.stats.refine_final_cost += w.cost1;
  }
  out.stats.spline_rms = rms_count > 0 ? std::sqrt(rms_sum / static_cast<double>(rms_count)) : 0.0;
  for (const JunctionWork& jn : jw) {
    ++(jn.fitted ? out.stats.corners : out.stats.corners_failed);
    out.stats.corners_split += jn.fitted && jn.split ? 1 : 0;
    out.stats.corners_passing += jn.fitted && jn.pass >= 0 ? 1 : 0;
    out.stats.corners_spurs += jn.fitted && !jn.dropped.empty() ? 1 : 0;
    out.stats.corners_grown += jn.fitted && jn.grown ? 1 : 0;
    out.stats.corners_widest += jn.fitted && jn.widest ? 1 : 0;
    out.stats.refined += jn.refined ? 1 : 0;
    out.stats.refine_changed += jn.changed ? 1 : 0;
    out.stats.refine_initial_cost += jn.cost0;
    out.stats.refine_final_cost += jn.cost1;
    out.stats.junction_rounds_max = std::max(out.stats.junction_rounds_max, jn.rounds);
  }
}

}  // namespace featline::recover
