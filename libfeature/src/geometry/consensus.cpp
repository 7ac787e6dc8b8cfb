#include "geometry/consensus.h"

#include <Eigen/Geometry>
#include <cmath>

#include "geometry/plane.h"

namespace featline {
namespace {

Eigen::Vector3d row(const Points& p, std::int32_t i) { return p.row(static_cast<Eigen::Index>(i)).transpose(); }

}  // namespace

bool consensus_plane(const Points& points, const std::vector<std::int32_t>& ids, double band, int trials,
                     std::uint64_t seed, Plane& plane) {
  const std::size_t m = ids.size();
  if (m < 3) return false;
  std::uint64_t state = seed;
  const auto next = [&state]() {  // splitmix64
    state += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  };
  std::size_t best = 0;
  Plane best_plane;
  for (int trial = 0; trial < trials; ++trial) {
    const std::size_t a = next() % m, b = next() % m, c = next() % m;
    if (a == b || b == c || a == c) continue;
    const Eigen::Vector3d pa = row(points, ids[a]);
    const Eigen::Vector3d normal = (row(points, ids[b]) - pa).cross(row(points, ids[c]) - pa);
    if (!(normal.norm() > 0)) continue;
    Plane pl;
    pl.normal = normal.normalized();
    pl.offset = pl.normal.dot(pa);
    std::size_t support = 0;
    for (std::int32_t q : ids) support += std::abs(pl.signed_distance(row(points, q))) < band ? 1 : 0;
    if (support > best) {
      best = support;
      best_plane = pl;
    }
  }
  if (best < 3) return false;
  std::vector<std::int32_t> inliers;
  for (int round = 0; round < 2; ++round) {
    inliers.clear();
    for (std::int32_t q : ids)
      if (std::abs(best_plane.signed_distance(row(points, q))) < band) inliers.push_back(q);
    if (!fit_plane(points, inliers.data(), inliers.size(), best_plane)) break;
  }
  plane = best_plane;
  return true;
}

}  // namespace featline
