#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "recover/constants.h"
#include "recover/steps.h"

namespace featline::recover {
namespace {

// Distance of x to the line through a and b (to a where they coincide).
double line_distance(const Eigen::Vector3d& x, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double len = d.norm();
  if (!(len > 0)) return (x - a).norm();
  return (x - a).cross(d / len).norm();
}

// The robust local line of a strip vertex's neighbors along the strip: of
// the lines through two of them (at least two strip vertices apart), the one
// whose median distance to all of them is least (least median of squares:
// fewer than half of them thrown off do not bend it).
struct LocalLine {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double spread = 0;  // the median distance of the neighbors to it
  bool valid = false;
};

LocalLine local_line(const std::vector<Eigen::Vector3d>& line, bool closed, const std::vector<std::size_t>& nb,
                     std::vector<double>& dist) {
  LocalLine best;
  best.spread = std::numeric_limits<double>::infinity();
  for (std::size_t u = 0; u < nb.size(); ++u)
    for (std::size_t v = u + 1; v < nb.size(); ++v) {
      std::size_t gap = nb[u] > nb[v] ? nb[u] - nb[v] : nb[v] - nb[u];
      if (closed) gap = std::min(gap, line.size() - gap);
      if (gap < 2) continue;
      const Eigen::Vector3d& a = line[nb[u]];
      const Eigen::Vector3d& b = line[nb[v]];
      dist.clear();
      for (std::size_t q : nb) dist.push_back(line_distance(line[q], a, b));
      const auto mid = dist.begin() + static_cast<std::ptrdiff_t>(dist.size() / 2);
      std::nth_element(dist.begin(), mid, dist.end());
      if (*mid < best.spread) {
        best.a = a;
        best.b = b;
        best.spread = *mid;
        best.valid = true;
      }
    }
  return best;
}

}  // namespace

// The final guard of the recovery. Paper Sec. 4 recovers a crease point by
// moving it onto the line of its two planes, a corner by the quadric of its
// sectors' planes; every fit is local, so one that goes wrong (a third face
// in a wedge, a curved side patch, a corner's planes meeting elsewhere, the
// line smoothing pulled by such a point) throws its point off the crease
// while its neighbors along the strip, fitted independently, stay on it.
// A strip vertex is rejected where it lies far off the robust line of its
// neighbors (they agree on the crease, it does not); a far move from its
// detected point alone is no sign, since detected points lie up to a few
// spacings off the crease and the recovery brings them back, so the
// distance to the detected point (beyond max_move, the wedge fits' own
// bound) judges only a vertex without such neighbors. A corner is rejected
// beyond its fit's own bound plus a margin. A rejected vertex falls back
// to its spline position where that passes, else to its detected point; a
// corner to its detected junction point, a split or passing junction
// becoming a plain one. Corners are judged first, so the strip vertices
// are judged against the lines' final ends.
void guard_positions(Context& ctx, JunctionPlaces& places, RecoveryResult& out) {
  const Points& points = ctx.points;
  const std::vector<Strip>& strips = ctx.strips;
  const std::vector<std::uint8_t>& labels = ctx.labels;
  std::vector<StripWork>& work = ctx.work;
  const double noise_band = kGuardNoiseDeviations * ctx.opt.noise;  // in mu
  const double move_bound = ctx.opt.max_move + noise_band;          // in mu
  std::size_t corners_rejected = 0;
  for (std::size_t j = 0; j < ctx.jw.size(); ++j) {
    JunctionWork& jn = ctx.jw[j];
    if (!jn.fitted) continue;
    const Eigen::Vector3d pc = row(points, jn.point);
    const double mu = ctx.mu_at(jn.point);
    const double bound = std::max(ctx.opt.max_move * mu, jn.radius) + (kGuardCornerMove + noise_band) * mu;
    bool far = (places.position[j] - pc).norm() > bound;
    if (jn.split || jn.pass >= 0) far = far || (jn.ends[0] - pc).norm() > bound || (jn.ends[1] - pc).norm() > bound;
    if (!far) continue;
    ++corners_rejected;
    places.position[j] = pc;
    out.corners[j] = pc;
    out.split_corners[j].clear();
    out.passing_points[j].clear();
    if (jn.split || jn.pass >= 0)
      for (const auto& [s, front] : jn.incident) work[static_cast<std::size_t>(s)].split_end[front ? 0 : 1] = false;
    jn.split = false;
    jn.pass = -1;
  }
  out.stats.corners_rejected = corners_rejected;

  std::vector<Eigen::Vector3d> line;
  std::vector<Eigen::Vector3d> fallback;
  std::vector<std::size_t> nb;
  std::vector<double> dist;
  const auto reach = static_cast<std::ptrdiff_t>(kGuardReach);
  for (std::size_t s = 0; s < strips.size(); ++s) {
    StripWork& w = work[s];
    const Strip& strip = strips[s];
    const std::size_t m = strip.vertices.size();
    if (!w.crease || m == 0) continue;
    line.resize(m);
    for (std::size_t i = 0; i < m; ++i) line[i] = places.final_position(ctx, w, strip, i);
    // Whether position x of vertex i passes: not far off its neighbors'
    // line where they agree on one (then a far move is theirs too: the
    // detected point was off the crease), else near its detected point.
    auto passes = [&](std::size_t i, const Eigen::Vector3d& x, const LocalLine& ll) {
      const std::int32_t p = strip.vertices[i];
      const double mu = ctx.mu_at(p);
      if (!x.allFinite()) return false;
      if (ll.valid)
        return line_distance(x, ll.a, ll.b) <= std::max(kGuardSpread * ll.spread, (kGuardOffLine + noise_band) * mu);
      return (x - row(points, p)).norm() <= move_bound * mu;
    };
    fallback.assign(m, Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
    for (std::size_t i = 0; i < m; ++i) {
      if (labels[strip.vertices[i]] & kLabelJunction) continue;  // a corner, guarded above
      nb.clear();
      for (std::ptrdiff_t o = -reach; o <= reach; ++o) {
        if (o == 0) continue;
        std::ptrdiff_t k = static_cast<std::ptrdiff_t>(i) + o;
        const auto mm = static_cast<std::ptrdiff_t>(m);
        if (strip.closed) k = ((k % mm) + mm) % mm;
        else if (k < 0 || k >= mm) continue;
        const auto q = static_cast<std::size_t>(k);
        if (q != i && std::find(nb.begin(), nb.end(), q) == nb.end()) nb.push_back(q);
      }
      LocalLine ll;
      if (nb.size() >= 3) ll = local_line(line, strip.closed, nb, dist);
      if (passes(i, line[i], ll)) continue;
      fallback[i] = passes(i, w.v[i].smooth, ll) ? w.v[i].smooth : row(points, strip.vertices[i]);
    }
    // Replaced after all are judged, so that the verdicts do not depend on
    // the order along the strip.
    for (std::size_t i = 0; i < m; ++i) {
      if (!fallback[i].allFinite()) continue;
      w.recovered[i] = fallback[i];
      ++w.rejected;
    }
  }
}

}  // namespace featline::recover
