#include <Eigen/Geometry>
#include <vector>

#include "detail/parallel.h"
#include "recover/line_smoothing.h"
#include "recover/steps.h"

namespace featline::recover {
namespace {

// Smooths the recovered points of strip w with line_window mu (the mean
// density along it) as the kernel's half width.
void smooth_strip(const Context& ctx, const JunctionPlaces& places, StripWork& w, const Strip& strip, Points& line,
                  std::vector<char>& fixed, std::vector<std::size_t>& idx, std::vector<double>& tt) {
  const Points& points = ctx.points;
  const Eigen::VectorXd& density = ctx.density;
  const std::vector<std::uint8_t>& labels = ctx.labels;
  const RecoveryOptions& opt = ctx.opt;
  const std::size_t m = strip.vertices.size();
  if (!w.crease || m < 3) return;
  // The data: every vertex but those on a split junction's bridge.
  idx.clear();
  for (std::size_t i = 0; i < m; ++i)
    if (w.bridge.empty() || !w.bridge[i]) idx.push_back(i);
  const std::size_t mm = idx.size();
  if (mm < 3) return;
  const std::vector<double>& t_all = w.fit.params;
  line.resize(static_cast<Eigen::Index>(mm), 3);
  fixed.assign(mm, 0);
  tt.resize(mm);
  double mu = 0;
  for (std::size_t j = 0; j < mm; ++j) {
    const std::size_t i = idx[j];
    line.row(static_cast<Eigen::Index>(j)) = places.final_position(ctx, w, strip, i).transpose();
    fixed[j] = (labels[strip.vertices[i]] & kLabelJunction) ? 1 : 0;
    tt[j] = t_all[i];
    mu += density[strip.vertices[i]];
  }
  // An end at a split junction counts at its own corner, where its
  // bridge vertices end.
  for (int end = 0; end < 2; ++end) {
    if (!w.split_end[end]) continue;
    std::size_t i = end == 0 ? 0 : m - 1;
    for (std::size_t next = end == 0 ? 1 : m - 2; next < m && !w.bridge.empty() && w.bridge[next];
         next = end == 0 ? next + 1 : next - 1)
      i = next;
    const std::size_t j = end == 0 ? 0 : mm - 1;
    line.row(static_cast<Eigen::Index>(j)) = w.split_corner[end].transpose();
    tt[j] = t_all[i];
  }
  mu /= static_cast<double>(mm);
  if (!(mu > 0)) return;
  const double period = t_all.back() + (points.row(strip.vertices.back()) - points.row(strip.vertices.front())).norm();
  if (strip.closed && !(period > t_all.back() - t_all.front())) return;
  LineSmoothingOptions lo;
  lo.half_width = opt.line_window * mu;
  lo.robust_iterations = opt.line_robust;
  const Points smoothed = smooth_polyline(line, tt, strip.closed, period, fixed, lo);
  for (std::size_t j = 0; j < mm; ++j)
    if (!fixed[j]) w.recovered[idx[j]] = smoothed.row(static_cast<Eigen::Index>(j)).transpose();
}

}  // namespace

// Line smoothing (this project's addition to Sec. 4.1): each crease point
// comes from a fit of its own (or between two); local regression along the
// strip averages the fits' scatter. Junctions stay at their corners.
void smooth_lines(Context& ctx, const JunctionPlaces& places) {
  const std::vector<Strip>& strips = ctx.strips;
  std::vector<StripWork>& work = ctx.work;
  const std::int64_t S = ctx.S;
#pragma omp parallel num_threads(ctx.threads)
  {
    Points line;
    std::vector<char> fixed;
    std::vector<std::size_t> idx;
    std::vector<double> tt;
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t s = 0; s < S; ++s)
      smooth_strip(ctx, places, work[static_cast<std::size_t>(s)], strips[static_cast<std::size_t>(s)], line, fixed,
                   idx, tt);
  }
}

}  // namespace featline::recover
