#include <Eigen/Geometry>
#include <cmath>

#include "recover/refine.h"
#include "recover/mixture.h"
#include "recover/steps.h"

namespace featline::recover {

void refine_junction(const Context& ctx, JunctionWork& jn, const Eigen::Vector3d& pc, double mu, double jsigma,
                     bool gaussian, const std::vector<std::int32_t>& fit_hood_ref,
                     const std::vector<std::vector<std::int32_t>>& groups, double corner_move) {
  const Points& points = ctx.points;
  const RecoveryOptions& opt = ctx.opt;
  const std::size_t k = jn.incident.size();
  const std::vector<std::int32_t>* fit_hood = &fit_hood_ref;
  std::vector<Plane> planes = jn.planes;
  Eigen::Vector3d corner = jn.corner;
  RefineSummary sum;
  std::vector<std::vector<double>> mix, mix_weights;
  std::vector<std::vector<std::int32_t>> mix_groups;
  if (gaussian && mixture_weights(points, *fit_hood, planes.data(), k, jsigma, opt.mixture_outlier, mix)) {
    weighted_groups(*fit_hood, mix, mix_groups, mix_weights);
    sum = refine_corner(points, mix_groups, planes, corner, mu, opt.refine_options, &mix_weights);
  } else {
    sum = refine_corner(points, groups, planes, corner, mu, opt.refine_options);
  }
  if (sum.usable && (corner - pc).norm() <= corner_move) {
    jn.planes = planes;
    jn.corner = corner;
    jn.refined = true;
    jn.changed = sum.changed;
    jn.cost0 = sum.initial_cost;
    jn.cost1 = sum.final_cost;
  }
}

void refine_vertex(const Context& ctx, StripWork& w, CreaseVertex& cv, std::int32_t p, double mu, WedgeScratch& sc) {
  const Points& points = ctx.points;
  const RecoveryOptions& opt = ctx.opt;
  auto& side = sc.side;
  auto& mix = sc.mix;
  auto& mix_weights = sc.mix_weights;
  auto& mix_groups = sc.mix_groups;
  RefineSummary sum;
  if (ctx.mixture && mixture_weights(points, cv.fit_hood(), cv.planes.data(), 2, cv.sigma, opt.mixture_outlier, mix)) {
    weighted_groups(cv.fit_hood(), mix, mix_groups, mix_weights);
    sum = refine_wedge(points, mix_groups[0], mix_groups[1], cv.planes, row(points, p), mu, opt.refine_options,
                       &mix_weights[0], &mix_weights[1]);
  } else {
    regroup_wedge(points, cv.fit_hood(), cv.planes.data(), side.data());
    sum = refine_wedge(points, side[0], side[1], cv.planes, row(points, p), mu, opt.refine_options);
  }
  if (sum.usable) {
    ++w.refined;
    w.changed += sum.changed ? 1 : 0;
    w.cost0 += sum.initial_cost;
    w.cost1 += sum.final_cost;
  }
}

}  // namespace featline::recover
