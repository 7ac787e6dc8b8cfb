#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "detail/parallel.h"
#include "geometry/plane.h"
#include "geometry/quadratic_patch.h"
#include "recover/mixture.h"
#include "recover/steps.h"

namespace featline::recover {
namespace {

// Moves anchor vertex i onto the line where its two sides' quadratic
// patches meet, where a side is significantly curved (an F test of the
// patch's three quadratic terms against the plane). True where it moved.
bool fit_curved_anchor(const Context& ctx, StripWork& w, const Strip& strip, std::size_t i,
                       std::array<std::vector<std::int32_t>, 2>& side, std::vector<std::vector<double>>& mix) {
  const Points& points = ctx.points;
  const Eigen::VectorXd& density = ctx.density;
  const RecoveryOptions& opt = ctx.opt;
  const bool mixture = ctx.mixture;
  const double min_angle = ctx.min_angle;
  CreaseVertex& cv = w.v[i];
  const std::int32_t p = strip.vertices[i];
  const double mu = density[p] > 0 ? density[p] : 1.0;
  Eigen::Vector3d point, dir;
  if (!intersect_planes(cv.planes[0], cv.planes[1], cv.smooth, point, dir, min_angle)) return false;
  // Each side's points: the mixture weights of the two planes over
  // the whole neighborhood, else the bisector's groups.
  const bool soft =
      mixture && mixture_weights(points, cv.fit_hood(), cv.planes.data(), 2, cv.sigma, opt.mixture_outlier, mix);
  if (!soft) regroup_wedge(points, cv.fit_hood(), cv.planes.data(), side.data());
  std::array<QuadraticPatch, 2> patch;
  bool curved = false, ok = true;
  if (soft) {
    // One round of the mixture with the patches' residuals: far from
    // the crease a curved side leaves its plane by more than the noise.
    for (std::size_t g = 0; g < 2 && ok; ++g)
      ok = fit_quadratic_patch(points, cv.fit_hood().data(), cv.fit_hood().size(), cv.planes[g], w.recovered[i], dir,
                               patch[g], mix[g].data());
    ok = ok &&
         mixture_weights(points, cv.fit_hood(), cv.planes.data(), 2, cv.sigma, opt.mixture_outlier, mix, patch.data());
  }
  for (std::size_t g = 0; g < 2 && ok; ++g) {
    const std::vector<std::int32_t>& ids = soft ? cv.fit_hood() : side[g];
    const double* wt = soft ? mix[g].data() : nullptr;
    ok = fit_quadratic_patch(points, ids.data(), ids.size(), cv.planes[g], w.recovered[i], dir, patch[g], wt);
    if (!ok) break;
    // Keep the side's plane unless the patch explains significantly
    // more: the F statistic of the three quadratic terms.
    // The patch's residual is its (weighted) RMS; the plane's here.
    double k = 0, ss_plane = 0;
    for (std::size_t j = 0; j < ids.size(); ++j) {
      const double wj = wt != nullptr ? wt[j] : 1.0;
      if (wj == 0.0) continue;
      const double dp = cv.planes[g].signed_distance(row(points, ids[j]));
      k += wj;
      ss_plane += wj * dp * dp;
    }
    const double ss_patch = patch[g].rms * patch[g].rms * k;
    const double f = (ss_plane - ss_patch) / 3.0 / std::max(ss_patch / std::max(k - 6.0, 1.0), 1e-300);
    if (f > opt.curved_f) {
      curved = true;
    } else {
      patch[g].c.setZero();  // the plane itself, in the patch's frame
    }
  }
  Eigen::Vector3d x;
  if (ok && curved &&
      intersect_patches(patch[0], patch[1], w.recovered[i], dir, opt.curved_max_move * mu, min_angle, x)) {
    w.recovered[i] = x;
    cv.curved = true;
    cv.patch = patch;
    return true;
  }
  return false;
}

// Between two anchors: each anchor's patches (or its line) place vertex i,
// which goes between the two places as in the wedge fits. True where it moved.
bool place_between_curved(const Context& ctx, StripWork& w, const Strip& strip, std::size_t i) {
  const Eigen::VectorXd& density = ctx.density;
  const RecoveryOptions& opt = ctx.opt;
  const double min_angle = ctx.min_angle;
  const CreaseVertex& cv = w.v[i];
  const CreaseVertex& va = w.v[cv.prev_anchor];
  const CreaseVertex& vb = w.v[cv.next_anchor];
  const std::int32_t p = strip.vertices[i];
  const double mu = density[p] > 0 ? density[p] : 1.0;
  Eigen::Vector3d x[2], dir;
  bool ok = true;
  for (int e = 0; e < 2 && ok; ++e) {
    const CreaseVertex& anchor = e == 0 ? va : vb;
    ok = line_point(ctx, anchor, p, x[e], dir);
    Eigen::Vector3d y;
    if (ok && anchor.curved &&
        intersect_patches(anchor.patch[0], anchor.patch[1], x[e], dir, opt.curved_max_move * mu, min_angle, y))
      x[e] = y;
  }
  if (!ok) return false;
  const double t = cv.next_anchor > cv.prev_anchor
                       ? static_cast<double>(i - cv.prev_anchor) / static_cast<double>(cv.next_anchor - cv.prev_anchor)
                       : 0.0;
  w.recovered[i] = (1.0 - t) * x[0] + t * x[1];
  return true;
}

}  // namespace

// Curved sides (this project's addition to Sec. 4.1): quadratic patches
// over the two planes (geometry/quadratic_patch.h), at the anchors, then
// between them.
void fit_curved_sides(Context& ctx) {
  const std::vector<Strip>& strips = ctx.strips;
  std::vector<StripWork>& work = ctx.work;
  const std::int64_t S = ctx.S;
#pragma omp parallel num_threads(ctx.threads)
  {
    std::array<std::vector<std::int32_t>, 2> side;
    std::vector<std::vector<double>> mix;
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t s = 0; s < S; ++s) {
      StripWork& w = work[static_cast<std::size_t>(s)];
      if (!w.crease) continue;
      const Strip& strip = strips[static_cast<std::size_t>(s)];
      std::size_t moved = 0;
      for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
        const CreaseVertex& cv = w.v[i];
        if (!cv.fitted || cv.near_junction || !cv.own) continue;
        if (fit_curved_anchor(ctx, w, strip, i, side, mix)) ++moved;
      }
      for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
        const CreaseVertex& cv = w.v[i];
        if (!cv.fitted || cv.near_junction || cv.own) continue;
        const CreaseVertex& va = w.v[cv.prev_anchor];
        const CreaseVertex& vb = w.v[cv.next_anchor];
        if (!va.curved && !vb.curved) continue;
        if (place_between_curved(ctx, w, strip, i)) ++moved;
      }
      w.curved = moved;
    }
  }
}

}  // namespace featline::recover
