#include "recover/mixture.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "geometry/plane.h"
#include "recover/constants.h"

namespace featline::recover {

// RMS distance of the points `ids` to `plane` (infinity for none).
double plane_rms(const Points& points, const std::vector<std::int32_t>& ids, const Plane& plane) {
  if (ids.empty()) return std::numeric_limits<double>::infinity();
  double sum = 0;
  for (std::int32_t q : ids) {
    const double d = plane.signed_distance(row(points, q));
    sum += d * d;
  }
  return std::sqrt(sum / static_cast<double>(ids.size()));
}

// Sum over `hood` of the squared distance to the nearest plane, each term
// capped at cap^2: how well a set of planes explains a neighborhood.
double truncated_cost(const Points& points, const std::vector<std::int32_t>& hood, const std::vector<Plane>& planes,
                      double cap) {
  double sum = 0;
  for (std::int32_t q : hood) {
    double best = cap * cap;
    for (const Plane& pl : planes) {
      const double d = pl.signed_distance(row(points, q));
      best = std::min(best, d * d);
    }
    sum += best;
  }
  return sum;
}

// Assigns each point of `hood` to the nearest of `k` planes (k-plane
// regrouping); points within `margin` of being equally near two planes
// stay out. groups[0..k) are cleared and refilled.
void regroup(const Points& points, const std::vector<std::int32_t>& hood, const Plane* planes, std::size_t k,
             double margin, std::vector<std::int32_t>* groups) {
  for (std::size_t t = 0; t < k; ++t) groups[t].clear();
  for (std::int32_t q : hood) {
    const int g = nearest_plane(row(points, q), planes, k, margin);
    if (g >= 0) groups[g].push_back(q);
  }
}

// Regroups the neighbors of a wedge by the side of its two planes'
// bisector (Sec. 4.1). With each normal turned away from the other plane's
// nearer points, a point of side 0 has d0 - d1 > 0 for convex and concave
// creases alike, and noise along the surface normal moves d0 and d1 alike.
// By the nearer plane instead, the noise sorts the points about the line
// and pulls both planes toward each other.
void regroup_wedge(const Points& points, const std::vector<std::int32_t>& hood, const Plane* fitted,
                   std::vector<std::int32_t>* groups) {
  regroup(points, hood, fitted, 2, 0.0, groups);
  std::array<Plane, 2> pl = {fitted[0], fitted[1]};
  for (std::size_t t = 0; t < 2; ++t) {
    const std::vector<std::int32_t>& other = groups[1 - t];
    if (other.empty()) return;  // nothing to orient by: the nearer-plane groups
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (std::int32_t q : other) c += row(points, q);
    c /= static_cast<double>(other.size());
    if (pl[t].signed_distance(c) > 0) {
      pl[t].normal = -pl[t].normal;
      pl[t].offset = -pl[t].offset;
    }
  }
  groups[0].clear();
  groups[1].clear();
  for (std::int32_t q : hood) {
    const Eigen::Vector3d x = row(points, q);
    const double s = pl[0].signed_distance(x) - pl[1].signed_distance(x);
    if (s > 0)
      groups[0].push_back(q);
    else if (s < 0)
      groups[1].push_back(q);
  }
}

// Soft grouping by a mixture model (this project's addition to Sec. 4.1 and
// 4.2): each point of a neighborhood belongs to face t with a probability
// proportional to exp(-d_t^2 / (2 sigma^2)), where d_t is its distance to
// plane t, provided its foot on plane t lies on face t's side of the crease
// lines with the neighboring faces t - 1 and t + 1 (a wedge: k = 2, one
// line); a background term at `outlier` sigma takes the points of no face
// (a third face, a nearby feature). Unlike any hard split of the points,
// which the noise carries across the crease and which pulls the planes
// toward each other, the weighted fits of this model are not biased by the
// noise.
//
// Fills weights[t][j] for the hood's point j; false when a face has no
// point nearest to its plane (nothing to orient the planes by), or when
// sigma or a distance is out of range (the callers keep the hard fit).
bool mixture_weights(const Points& points, const std::vector<std::int32_t>& hood, const Plane* planes, std::size_t k,
                     double sigma, double outlier, std::vector<std::vector<double>>& weights,
                     const QuadraticPatch* patches) {
  // Orient plane s away from face t, from the centroids of the nearest-plane groups.
  std::array<Eigen::Vector3d, kMaxMixture> centroid;
  std::array<int, kMaxMixture> count{};
  for (std::size_t t = 0; t < k; ++t) centroid[t].setZero();
  for (std::int32_t q : hood) {
    const Eigen::Vector3d x = row(points, q);
    const int g = nearest_plane(x, planes, k, 0.0);
    if (g < 0) continue;
    centroid[static_cast<std::size_t>(g)] += x;
    ++count[static_cast<std::size_t>(g)];
  }
  for (std::size_t t = 0; t < k; ++t) {
    if (count[t] == 0) return false;
    centroid[t] /= count[t];
  }
  // The neighbors of face t (one for a wedge) and their orientation signs.
  const std::size_t sides = k == 2 ? 1 : 2;
  std::array<std::array<std::size_t, 2>, kMaxMixture> nb;
  std::array<std::array<double, 2>, kMaxMixture> sign;
  for (std::size_t t = 0; t < k; ++t) {
    nb[t] = {(t + 1) % k, (t + k - 1) % k};
    for (std::size_t i = 0; i < sides; ++i) sign[t][i] = planes[nb[t][i]].signed_distance(centroid[t]) > 0 ? -1.0 : 1.0;
  }
  const double inv = 1.0 / (2.0 * sigma * sigma);
  const double bg = outlier * outlier * sigma * sigma;
  if (!std::isfinite(inv) || !std::isfinite(bg)) return false;  // sigma out of range
  weights.resize(k);
  for (std::size_t t = 0; t < k; ++t) weights[t].assign(hood.size(), 0.0);
  std::array<double, kMaxMixture> d, e;
  std::array<bool, kMaxMixture> on;
  for (std::size_t j = 0; j < hood.size(); ++j) {
    const Eigen::Vector3d x = row(points, hood[j]);
    for (std::size_t t = 0; t < k; ++t) d[t] = planes[t].signed_distance(x);
    double dmin = bg;  // exponents relative to the largest term, for range
    for (std::size_t t = 0; t < k; ++t) {
      // The foot x - d_t n_t is on face t's side of plane s: sign * d_s(foot) < 0.
      on[t] = true;
      for (std::size_t i = 0; i < sides && on[t]; ++i) {
        const Plane& ps = planes[nb[t][i]];
        on[t] = sign[t][i] * (d[nb[t][i]] - d[t] * ps.normal.dot(planes[t].normal)) < 0;
      }
    }
    if (patches != nullptr)
      for (std::size_t t = 0; t < k; ++t)
        if (on[t]) d[t] = patches[t].value(x);
    for (std::size_t t = 0; t < k; ++t)
      if (on[t]) dmin = std::min(dmin, d[t] * d[t]);
    // exp(-x) below exp(-kMaxExponent) is dropped: negligible against the
    // largest term, which is 1.
    const auto term = [&](double excess) { return excess * inv < kMaxExponent ? std::exp(-excess * inv) : 0.0; };
    double total = term(bg - dmin);
    for (std::size_t t = 0; t < k; ++t) {
      e[t] = on[t] ? term(d[t] * d[t] - dmin) : 0.0;
      total += e[t];
    }
    // At least the largest term is 1; not so only with non-finite distances.
    if (!(total >= 1.0) || !std::isfinite(total)) return false;
    for (std::size_t t = 0; t < k; ++t) weights[t][j] = e[t] / total;
  }
  return true;
}

// Expectation-maximization of the mixture above: `iterations` rounds of
// weights and weighted plane fits. `planes` is left unchanged on failure.
bool fit_mixture(const Points& points, const std::vector<std::int32_t>& hood, Plane* planes, std::size_t k,
                 double sigma, double outlier, int iterations) {
  thread_local std::vector<std::vector<double>> weights;
  std::array<Plane, kMaxMixture> next;
  for (std::size_t t = 0; t < k; ++t) next[t] = planes[t];
  for (int it = 0; it < iterations; ++it) {
    if (!mixture_weights(points, hood, next.data(), k, sigma, outlier, weights)) return false;
    for (std::size_t t = 0; t < k; ++t)
      if (!fit_plane(points, hood.data(), hood.size(), next[t], nullptr, weights[t].data())) return false;
  }
  for (std::size_t t = 0; t < k; ++t) planes[t] = next[t];
  return true;
}

// The points of `hood` with weight above kMinMixtureWeight for each face,
// and their weights: the weighted groups of the Ceres refinement.
void weighted_groups(const std::vector<std::int32_t>& hood, const std::vector<std::vector<double>>& weights,
                     std::vector<std::vector<std::int32_t>>& groups, std::vector<std::vector<double>>& group_weights) {
  groups.resize(weights.size());
  group_weights.resize(weights.size());
  for (std::size_t t = 0; t < weights.size(); ++t) {
    groups[t].clear();
    group_weights[t].clear();
  }
  for (std::size_t t = 0; t < weights.size(); ++t)
    for (std::size_t j = 0; j < hood.size(); ++j)
      if (weights[t][j] > kMinMixtureWeight) {
        groups[t].push_back(hood[j]);
        group_weights[t].push_back(weights[t][j]);
      }
}

// RMS distance of the points of groups[0 .. k) to their planes (0 for none).
double groups_rms(const Points& points, const std::vector<std::int32_t>* groups, const Plane* planes, std::size_t k) {
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t t = 0; t < k; ++t)
    for (std::int32_t q : groups[t]) {
      const double d = planes[t].signed_distance(row(points, q));
      sum += d * d;
      ++count;
    }
  return count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
}

// Kurtosis m4 / m2^2 of the distances of groups[0 .. k) to their planes:
// 3 for Gaussian noise, 1.8 for noise uniform across a slab.
double groups_kurtosis(const Points& points, const std::vector<std::int32_t>* groups, const Plane* planes,
                       std::size_t k) {
  double m2 = 0, m4 = 0;
  std::size_t count = 0;
  for (std::size_t t = 0; t < k; ++t)
    for (std::int32_t q : groups[t]) {
      const double d = planes[t].signed_distance(row(points, q));
      const double d2 = d * d;
      m2 += d2;
      m4 += d2 * d2;
      ++count;
    }
  if (count == 0 || !(m2 > 0)) return 0.0;
  m2 /= static_cast<double>(count);
  m4 /= static_cast<double>(count);
  return m4 / (m2 * m2);
}

// Groups from summed votes (point -> (vote, total weight)): the sign of the
// vote where it is at least `margin` of the weight, sorted by point.
SideGroups groups_from_votes(const std::unordered_map<std::int32_t, std::pair<double, double>>& votes, double margin) {
  SideGroups groups;
  for (const auto& [q, v] : votes) {
    if (std::abs(v.first) < margin * v.second || v.second <= 0) continue;
    groups.emplace_back(q, v.first > 0 ? 0 : 1, std::abs(v.first) / v.second);
  }
  std::sort(groups.begin(), groups.end());
  return groups;
}

// Which group (0/1) a point got from strip work `w`, or -1.
int group_of(const StripWork& w, std::int32_t q) {
  auto it = std::lower_bound(w.groups.begin(), w.groups.end(), q,
                             [](const auto& g, std::int32_t id) { return std::get<0>(g) < id; });
  return it != w.groups.end() && std::get<0>(*it) == q ? std::get<1>(*it) : -1;
}

}  // namespace featline::recover
