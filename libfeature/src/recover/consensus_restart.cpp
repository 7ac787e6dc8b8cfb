#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <utility>

#include "geometry/consensus.h"
#include "geometry/plane.h"
#include "recover/constants.h"
#include "recover/mixture.h"
#include "recover/steps.h"

namespace featline::recover {

// At a junction of 4 or more strips a sector may hold two faces, and the
// least-squares plane of its points lies between them: the fit is
// restarted from each sector's consensus plane (points within
// kConsensusBand noise deviations) and the restart kept where it explains
// the neighborhood better (truncated_cost).
void restart_junction(const Context& ctx, JunctionWork& jn, double mu,
                      const std::vector<std::vector<std::int32_t>>& sectors,
                      std::vector<std::vector<std::int32_t>>& groups, double& jsigma, bool& gaussian) {
  const Points& points = ctx.points;
  const RecoveryOptions& opt = ctx.opt;
  const std::size_t k = jn.incident.size();
  const std::int32_t c = jn.point;
  const double band = kConsensusBand * std::max(opt.noise, kMinBandNoise) * mu;
  std::vector<Plane> alt = jn.planes;
  bool restart = false;
  for (std::size_t t = 0; t < k; ++t)
    restart |= consensus_plane(points, sectors[t], band, kConsensusTrials,
                               static_cast<std::uint64_t>(c) * kMaxMixture + t, alt[t]);
  std::vector<std::vector<std::int32_t>> alt_groups = sectors;
  double alt_sigma = 0;
  bool alt_gaussian = false;
  if (restart) settle_junction(ctx, jn.hood, k, mu, alt, alt_groups, alt_sigma, alt_gaussian);
  if (restart && truncated_cost(points, jn.hood, alt, band) < truncated_cost(points, jn.hood, jn.planes, band)) {
    jn.planes = std::move(alt);
    groups = std::move(alt_groups);
    jsigma = alt_sigma;
    gaussian = alt_gaussian;
  }
}

// Where the votes' groups of a wedge lead to no line (planes closer than
// min_angle, a side that is no plane, a line beyond max_move), the fit
// starts again from the neighborhood's consensus plane and a consensus
// plane of the points off it: far off the crease the split about the
// spline point may hold both faces on each side. Kept where it gives a
// line; else rms0, rms1 stay the votes' fit's.
void restart_wedge(const Context& ctx, StripWork& w, std::size_t i, std::int32_t p, double mu, WedgeScratch& sc,
                   double& rms0, double& rms1) {
  const Points& points = ctx.points;
  const RecoveryOptions& opt = ctx.opt;
  CreaseVertex& cv = w.v[i];
  std::vector<std::int32_t>& wide = sc.wide;
  auto& side = sc.side;
  const double band = kConsensusBand * std::max(opt.noise, kMinBandNoise) * mu;
  const double votes_rms0 = rms0, votes_rms1 = rms1;
  std::array<Plane, 2> planes;
  std::vector<std::int32_t>& rest = wide;
  rest.clear();
  bool ok = consensus_plane(points, cv.hood, band, kConsensusTrials, 2 * static_cast<std::uint64_t>(p), planes[0]);
  if (ok)
    for (std::int32_t q : cv.hood)
      if (std::abs(planes[0].signed_distance(row(points, q))) >= band) rest.push_back(q);
  ok = ok && consensus_plane(points, rest, band, kConsensusTrials, 2 * static_cast<std::uint64_t>(p) + 1, planes[1]);
  if (ok) {
    // Plane 0 on the side of the votes' group 0, as everywhere along the strip.
    int agree = 0;
    for (std::int32_t q : cv.hood) {
      const int g = group_of(w, q);
      const int t = nearest_plane(row(points, q), planes.data(), 2, kPlaneMargin * mu);
      if (g >= 0 && t >= 0) agree += g == t ? 1 : -1;
    }
    if (agree < 0) std::swap(planes[0], planes[1]);
    regroup(points, cv.hood, planes.data(), 2, kPlaneMargin * mu, side.data());
    ok = fit_plane(points, side[0].data(), side[0].size(), planes[0]) &&
         fit_plane(points, side[1].data(), side[1].size(), planes[1]);
  }
  double sigma = 0;
  if (ok && settle_wedge(ctx, cv, mu, sc, planes, sigma, rms0, rms1) && gives_line(ctx, cv, p, planes)) {
    cv.planes = planes;
    cv.sigma = sigma;
    cv.fitted = true;
    ++w.restarted;
  } else {
    rms0 = votes_rms0;
    rms1 = votes_rms1;
  }
}

}  // namespace featline::recover
