#include <cmath>

#include "detail/parallel.h"
#include "recover/recovery.h"
#include "recover/context.h"
#include "recover/steps.h"

namespace featline {

void RecoveryOptions::validate() const {
  spline.validate();
  refine_options.validate();
  FEATLINE_CHECK(rings >= 1 && rings <= 16, "recovery rings must lie in [1, 16]");
  FEATLINE_CHECK(junction_rings >= 1 && junction_rings <= 16, "junction rings must lie in [1, 16]");
  FEATLINE_CHECK(vote_margin >= 0 && vote_margin < 1, "vote_margin must lie in [0, 1)");
  FEATLINE_CHECK(junction_rounds >= 1 && junction_rounds <= 100, "junction_rounds must lie in [1, 100]");
  FEATLINE_CHECK(mixture_iterations >= 0 && mixture_iterations <= 100, "mixture_iterations must lie in [0, 100]");
  FEATLINE_CHECK(mixture_outlier > 0 && std::isfinite(mixture_outlier), "mixture_outlier must be positive and finite");
  FEATLINE_CHECK(grow_rings >= 0 && grow_rings <= 16, "grow_rings must lie in [0, 16]");
  FEATLINE_CHECK(widest_rings >= 0 && widest_rings <= 24, "widest_rings must lie in [0, 24]");
  FEATLINE_CHECK(grow_tolerance >= 0 && std::isfinite(grow_tolerance), "grow_tolerance must be finite and >= 0");
  FEATLINE_CHECK(line_window >= 0 && std::isfinite(line_window), "line_window must be finite and >= 0");
  FEATLINE_CHECK(line_robust >= 0 && line_robust <= 100, "line_robust must lie in [0, 100]");
  FEATLINE_CHECK(fit_stride >= 1 && fit_stride <= 64, "fit_stride must lie in [1, 64]");
  FEATLINE_CHECK(fit_agreement >= 0 && std::isfinite(fit_agreement), "fit_agreement must be finite and >= 0");
  FEATLINE_CHECK(regroup_passes >= 0 && regroup_passes <= 100, "regroup_passes must lie in [0, 100]");
  FEATLINE_CHECK(max_move > 0 && std::isfinite(max_move), "max_move must be positive");
  FEATLINE_CHECK(threads >= 0, "threads must be >= 0");
  FEATLINE_CHECK(noise >= 0 && std::isfinite(noise), "noise must be finite and >= 0");
  FEATLINE_CHECK(min_crease_angle > 0 && min_crease_angle < 90, "min_crease_angle must lie in (0, 90) degrees");
  FEATLINE_CHECK(min_plane_rms > 0 && plane_rms_factor > 0, "min_plane_rms and plane_rms_factor must be positive");
  FEATLINE_CHECK(curved_max_move > 0 && std::isfinite(curved_max_move), "curved_max_move must be positive");
  FEATLINE_CHECK(curved_f >= 0 && std::isfinite(curved_f), "curved_f must be finite and >= 0");
}

// The feature recovery of paper Sec. 4, step by step (recover/steps.h):
// the strips' splines; the junctions, found before the wedge fits because
// strip vertices inside a junction's neighborhood do not vote (their
// neighbors may lie on a third face); the junctions' corner fits (Sec.
// 4.2); the wedge fits along the creases (Sec. 4.1); their Ceres
// refinement; the curved sides; the final sides; the gathering of the
// junctions; the line smoothing; the final guard; the gathering of the
// lines.
RecoveryResult recover_features(const Points& points, const NeighborGraph& graph, const Eigen::VectorXd& density,
                                const std::vector<Strip>& strips, const std::vector<std::uint8_t>& labels,
                                const RecoveryOptions& opt) {
  using namespace recover;
  opt.validate();
  const std::size_t n = static_cast<std::size_t>(points.rows());
  FEATLINE_CHECK(graph.num_vertices() == n && static_cast<std::size_t>(density.size()) == n && labels.size() == n,
                 "points, graph, density and labels differ in size");
  for (const Strip& s : strips)
    for (std::int32_t v : s.vertices)
      FEATLINE_CHECK(v >= 0 && static_cast<std::size_t>(v) < n, "strip vertex out of range");
  Context ctx(points, graph, density, strips, labels, opt, detail::resolve_threads(opt.threads));
  RecoveryResult out;
  out.positions = points;
  out.side.assign(n, -1);

  auto t0 = Clock::now();
  fit_strip_splines(ctx);
  out.timings.push_back({"splines", ms_since(t0)});

  t0 = Clock::now();
  find_junctions(ctx);
  const double junction_hood_ms = ms_since(t0);
  index_strip_junctions(ctx);
  t0 = Clock::now();
  collect_vertex_hoods(ctx);
  mark_near_junctions(ctx, false);
  const double vertex_hood_ms = ms_since(t0);

  t0 = Clock::now();
  fit_junctions(ctx);
  out.timings.push_back({"junctions", junction_hood_ms + ms_since(t0)});

  t0 = Clock::now();
  release_junction_vertices(ctx);
  group_by_votes(ctx);
  out.timings.push_back({"wedge grouping", vertex_hood_ms + ms_since(t0)});

  t0 = Clock::now();
  fit_wedges(ctx, false);
  out.timings.push_back({"wedge fits", ms_since(t0)});
  if (ctx.refine) {
    t0 = Clock::now();
    fit_wedges(ctx, true);
    out.timings.push_back({"wedge refinement", ms_since(t0)});
  }

  if (opt.curved) {
    t0 = Clock::now();
    fit_curved_sides(ctx);
    out.timings.push_back({"curved sides", ms_since(t0)});
  }

  t0 = Clock::now();
  vote_final_sides(ctx);
  out.timings.push_back({"sides", ms_since(t0)});

  JunctionPlaces places = gather_junctions(ctx, out);
  if (opt.line_window > 0) {
    t0 = Clock::now();
    smooth_lines(ctx, places);
    out.timings.push_back({"line smoothing", ms_since(t0)});
  }
  if (opt.guard) {
    t0 = Clock::now();
    guard_positions(ctx, places, out);
    out.timings.push_back({"guard", ms_since(t0)});
  }
  gather_lines(ctx, places, out);
  return out;
}

}  // namespace featline
