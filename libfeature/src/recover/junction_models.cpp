#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/plane.h"
#include "recover/constants.h"
#include "recover/corners.h"
#include "recover/steps.h"

namespace featline::recover {
namespace {

// How far the strips' spline points inside the neighborhood lie from the
// lines of a model of the junction: nearest(i, y, point, dir) is strip i's
// nearest line point to y, given the line (point, dir) of its two sectors'
// planes.
template <class Nearest>
double strips_cost(const Context& ctx, const JunctionWork& jn, const Eigen::Vector3d& pc, const Nearest& nearest) {
  const std::vector<StripWork>& work = ctx.work;
  const double min_angle = ctx.min_angle;
  const std::size_t k = jn.incident.size();
  double sum = 0;
  for (std::size_t i = 0; i < k; ++i) {
    Eigen::Vector3d point, dir;
    if (!intersect_planes(jn.planes[(i + k - 1) % k], jn.planes[i], pc, point, dir, min_angle))
      return std::numeric_limits<double>::infinity();
    const StripWork& w = work[static_cast<std::size_t>(jn.incident[i].first)];
    for (const std::size_t vi : near_vertices(ctx, jn, pc, i)) {
      const Eigen::Vector3d& y = w.v[vi].smooth;
      sum += (y - nearest(i, y, point, dir)).squaredNorm();
    }
  }
  return sum;
}

}  // namespace

Eigen::Vector3d nearest_on_corner_lines(const Eigen::Vector3d& x, const Eigen::Vector3d& from,
                                        const Eigen::Vector3d& dir, const Eigen::Vector3d& away,
                                        const Eigen::Vector3d* bridge, bool* on_bridge) {
  const Eigen::Vector3d out = dir.dot(away) >= 0 ? dir : Eigen::Vector3d(-dir);
  const Eigen::Vector3d on_ray = from + out * std::max(0.0, out.dot(x - from));
  if (on_bridge != nullptr) *on_bridge = false;
  if (bridge == nullptr) return on_ray;
  const Eigen::Vector3d pq = bridge[1] - bridge[0];
  const double along = pq.squaredNorm() > 0 ? std::clamp(pq.dot(x - bridge[0]) / pq.squaredNorm(), 0.0, 1.0) : 0.0;
  const Eigen::Vector3d on_segment = bridge[0] + along * pq;
  if (!((on_segment - x).norm() < (on_ray - x).norm())) return on_ray;
  if (on_bridge != nullptr) *on_bridge = true;
  return on_segment;
}

// Two corners merged into one junction (patterns.h): where the 4 planes
// miss one point, opposite sectors a and b may share a short crease, the
// bridge, with sectors a..b meeting in one corner at its one end and b..a
// in another at its other. Of the two such splits, the one whose lines
// pass nearest the strips is taken, if much nearer than one corner's lines
// (kSplitGain).
void split_junction(const Context& ctx, JunctionWork& jn, const Eigen::Vector3d& pc, double corner_move,
                    const std::vector<Eigen::Vector3d>& dirs) {
  const std::size_t k = jn.incident.size();
  // Per strip the ray from its corner along its two sectors' planes,
  // or the bridge if nearer.
  const auto model_cost = [&](const Eigen::Vector3d* ends, const std::vector<int>* end_of) {
    return strips_cost(
        ctx, jn, pc, [&](std::size_t i, const Eigen::Vector3d& y, const Eigen::Vector3d&, const Eigen::Vector3d& dir) {
          const Eigen::Vector3d e = end_of != nullptr ? ends[(*end_of)[i]] : jn.corner;
          return nearest_on_corner_lines(y, e, dir, dirs[i], end_of != nullptr ? ends : nullptr, nullptr);
        });
  };
  const double one = model_cost(nullptr, nullptr);
  double best = kSplitGain * one;
  for (std::size_t a = 0; a + 2 < k; ++a)
    for (std::size_t b = a + 2; b < k && k - (b - a) >= 2; ++b) {
      std::vector<Plane> first(jn.planes.begin() + static_cast<std::ptrdiff_t>(a),
                               jn.planes.begin() + static_cast<std::ptrdiff_t>(b) + 1);
      std::vector<Plane> second;
      for (std::size_t t = b; t != a; t = (t + 1) % k) second.push_back(jn.planes[t]);
      second.push_back(jn.planes[a]);
      const CornerFit c1 = quadric_corner(first, pc), c2 = quadric_corner(second, pc);
      if (c1.rank < 3 || c2.rank < 3 || !c1.position.allFinite() || !c2.position.allFinite()) continue;
      if ((c1.position - pc).norm() > corner_move || (c2.position - pc).norm() > corner_move) continue;
      const Eigen::Vector3d ends[2] = {c1.position, c2.position};
      // Strip i lies between sectors i - 1 and i.
      std::vector<int> end_of(k, 1);
      for (std::size_t i = a + 1; i <= b; ++i) end_of[i] = 0;
      const double cost = model_cost(ends, &end_of);
      if (cost >= best) continue;
      best = cost;
      jn.split = true;
      jn.ends[0] = ends[0];
      jn.ends[1] = ends[1];
      jn.end_of = end_of;
    }
  if (jn.split) jn.corner = 0.5 * (jn.ends[0] + jn.ends[1]);
}

// A crease passing by a corner, merged with it into one junction
// (patterns.h): sector t, between strips t and t + 1, is a face whose
// neighbors t - 1 and t + 1 are one face (parallel planes within the
// consensus band), so strips t and t + 1 are one crease, running both ways
// from the junction, and all k planes cannot meet in one point. The corner
// is then that of the other planes; the two strips are recovered on their
// common line and end at its point nearest the corner. Taken where the
// strips' spline points lie nearer to these lines than to one corner's rays.
void find_passing_crease(const Context& ctx, JunctionWork& jn, const Eigen::Vector3d& pc, double mu, double jsigma,
                         double corner_move, const std::vector<Eigen::Vector3d>& dirs) {
  const double min_angle = ctx.min_angle;
  const std::size_t k = jn.incident.size();
  const double band = std::max(kConsensusBand * jsigma, kMinPassingBand * mu);
  // A ray from `corner` per strip, or for the strips `t`, t + 1 their whole line.
  const auto lines_cost = [&](std::size_t t, const Eigen::Vector3d& corner) {
    return strips_cost(
        ctx, jn, pc,
        [&](std::size_t i, const Eigen::Vector3d& y, const Eigen::Vector3d& point, const Eigen::Vector3d& dir) {
          const bool passing = t < k && (i == t || i == (t + 1) % k);
          return passing ? project_onto_line(y, point, dir)
                         : nearest_on_corner_lines(y, corner, dir, dirs[i], nullptr, nullptr);
        });
  };
  double best = lines_cost(k, jn.corner);
  for (std::size_t t = 0; t < k; ++t) {
    const Plane& before = jn.planes[(t + k - 1) % k];
    const Plane& after = jn.planes[(t + 1) % k];
    if (line_angle(before.normal, after.normal) >= min_angle) continue;
    if (std::abs(after.signed_distance(pc - before.normal * before.signed_distance(pc))) > band) continue;
    Eigen::Vector3d point, dir;
    if (!intersect_planes(before, jn.planes[t], pc, point, dir, min_angle)) continue;
    if (dirs[t].dot(dir) * dirs[(t + 1) % k].dot(dir) >= 0) continue;  // both one way: two creases
    std::vector<Plane> rest;
    for (std::size_t i = 0; i < k; ++i)
      if (i != t) rest.push_back(jn.planes[i]);
    const CornerFit c1 = quadric_corner(rest, pc);
    if (c1.rank < 3 || !c1.position.allFinite() || (c1.position - pc).norm() > corner_move) continue;
    const double cost = lines_cost(t, c1.position);
    if (!(cost < best)) continue;
    best = cost;
    jn.pass = static_cast<int>(t);
    jn.ends[0] = c1.position;
    jn.ends[1] = project_onto_line(c1.position, point, dir);
  }
  if (jn.pass >= 0) {
    jn.corner = jn.ends[0];
    jn.end_of.assign(k, 0);
    jn.end_of[static_cast<std::size_t>(jn.pass)] = 1;
    jn.end_of[(static_cast<std::size_t>(jn.pass) + 1) % k] = 1;
  }
}

}  // namespace featline::recover
