#include "recover/recovery.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <tuple>
#include <unordered_map>

#include "detail/parallel.h"
#include "detect/neighborhoods.h"
#include "recover/corners.h"
#include "recover/line_smoothing.h"
#include "geometry/patches.h"
#include "recover/wedges.h"

namespace featline {
namespace {

constexpr double kTwoPi = 6.283185307179586476925;

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

Eigen::Vector3d row(const Points& p, std::int32_t i) { return p.row(static_cast<Eigen::Index>(i)).transpose(); }

Eigen::Vector3d any_orthogonal(const Eigen::Vector3d& z) {
  const Eigen::Vector3d a = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return (a - z * z.dot(a)).normalized();
}

// Largest number of faces of a mixture fit (the sectors of a junction).
constexpr std::size_t kMaxMixture = 16;
// Mixture terms exp(-x) with x above this are taken as 0.
constexpr double kMaxExponent = 40.0;
// Weights below this are left out of the Ceres refinement's groups.
constexpr double kMinMixtureWeight = 1e-3;
// Floor of a mixture's noise deviation, in mu (exact data: hard groups).
constexpr double kMinMixtureSigma = 1e-6;
// The mixture assumes Gaussian noise along the normal (residual kurtosis 3).
// A junction whose residuals have a kurtosis below this is box-like (1.8
// for noise uniform across a slab, e.g. the paper's cube of points in a
// solid shell: 1.9-2.1 at its junctions, against 2.6 and more for Gaussian
// noise on the cube and fandisk): there the corner cell belongs to every
// face alike, and the hard groups stay (measured: its worst corner 0.055
// with the mixture, 0.042 without; its wedges gain from the mixture).
constexpr double kMinMixtureKurtosis = 2.4;
// A junction of 4 or more strips is refined as one corner when the quadric
// corner lies within this many noise deviations of its planes (RMS).
constexpr double kMergedCornerRms = 1.0;
// At a junction of 4 or more strips a sector may hold two faces, and the
// least-squares plane of its points lies between them: the fit is restarted
// from each sector's consensus plane (points within this many noise
// deviations, the deviation taken as at least 0.1 mu; kConsensusTrials
// samples) and the restart kept where it explains the neighborhood better
// (fandisk at 0.5 mu, seeds 1-8: 0.180 -> 0.177, none worse; band 2-3.5 alike).
constexpr double kConsensusBand = 2.0;
constexpr int kConsensusTrials = 96;
// A junction is split into two corners where that model leaves the strips'
// spline points inside its neighborhood at most this share of the squared
// distance that one corner leaves them (fandisk: 0.03-0.14 at its pairs of
// corners 5-8 mu apart; 1.4 at a corner beside a thin rib, at 1 mu of noise).
constexpr double kSplitGain = 0.5;
// A junction is fitted on the grow_rings neighborhood where no sector's
// RMS residual there exceeds (1 + this) times the narrow fit's. Line RMS,
// fandisk at 0.5 mu: 0.166 -> 0.158 at 100k points (seeds 1-8), 0.146 ->
// 0.133 at 200k (seeds 1-4), 0.241 -> 0.230 at 60k (seeds 1-6, where its
// features are 3 mu apart); the cube at 100k 0.078 -> 0.072. With the
// wedges' 1.0 of the noisy regime: 0.159, 0.140 and 0.247.
constexpr double kJunctionGrowTolerance = 0.3;
// A grown fit grows on to the widest_rings neighborhood where every side's
// RMS residual there stays within (1 + this) times the grown fit's: wedges
// and junctions (noisy regime, 8 -> 12 rings). Line RMS at 0.5 mu, seeds
// 1-8: the cube at 100k 0.072 -> 0.056, fandisk 0.158 -> 0.157; fandisk at
// 200k (seeds 1-4) 0.133 -> 0.127, at 60k (seeds 1-6) 0.230 -> 0.232.
// Junctions with the wedges' 0.2: the cube 0.053, fandisk 0.160.
constexpr double kWidestTolerance = 0.2;
constexpr double kJunctionWidestTolerance = 0.1;
// A wedge's widest fit starts from its grown fit's planes: one regrouping
// and this many rounds of the mixture (1M fandisk points at 0.5 mu: the
// wedge fits 454 -> 325 ms; lines at 100k, seeds 1-8, 0.158 -> 0.157, the
// cube 0.056 -> 0.057, against the grown fit's 2 passes and 3 rounds).
constexpr int kWidestRounds = 1;
// A strip vertex near a junction gets a wedge fit of its own only where at
// least this many points of its neighborhood lie nearest the planes of its
// two sectors.
constexpr std::size_t kJunctionWedgeMinPoints = 12;

// A crease vertex without a fit of its own takes a neighbor's line only
// where that moves it at most this, in mu (fandisk at 0.5 mu, seeds 1-8:
// 0.189 -> 0.186, none worse; with no bound, 0.206 -> 0.228 on one seed,
// where such lines near a corner were another crease's).
constexpr double kBorrowedMove = 1.2;
constexpr std::size_t kBorrowedReach = 4;  // strip vertices (about 1 mu apart)

// Weight of a neighbor's vote, decreasing with its distance from the apex (Sec. 4.1).
double vote_weight(double dist, double mu) {
  const double r = dist / mu;
  return 1.0 / (1.0 + r * r);
}

Eigen::Vector3d project_onto_line(const Eigen::Vector3d& x, const Eigen::Vector3d& point, const Eigen::Vector3d& dir) {
  return point + dir * dir.dot(x - point);
}

// The nearest point to x of a strip's line at a corner: the ray from the
// corner `from` along +-dir (the sign pointing along `away`, into the
// strip), or, given a split junction's two corners `bridge`, of the bridge
// between them where that is nearer (*on_bridge says which).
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

// The plane through the most points of `ids` within `band` (random sample
// consensus, Fischler & Bolles 1981): planes through kConsensusTrials point
// triples drawn by a generator seeded with `seed`, the best refitted twice
// to its points within the band. False for fewer than 3 points or no plane.
bool consensus_plane(const Points& points, const std::vector<std::int32_t>& ids, double band, std::uint64_t seed,
                     Plane& plane) {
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
  for (int trial = 0; trial < kConsensusTrials; ++trial) {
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
// and pulls both planes toward each other (fandisk, noise 0.5: line RMS
// 0.26 mu by the nearer plane, 0.22 by the bisector).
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
// noise (cube at noise 0.5 mu: corners 0.33 mu inside with hard groups,
// 0.02 with these weights).
//
// Fills weights[t][j] for the hood's point j; false when a face has no
// point nearest to its plane (nothing to orient the planes by), or when
// sigma or a distance is out of range (the callers keep the hard fit).
bool mixture_weights(const Points& points, const std::vector<std::int32_t>& hood, const Plane* planes, std::size_t k,
                     double sigma, double outlier, std::vector<std::vector<double>>& weights,
                     const QuadraticPatch* patches = nullptr) {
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

// Per-vertex state of a crease strip.
struct CreaseVertex {
  Eigen::Vector3d smooth = Eigen::Vector3d::Zero();    // p_s
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitZ();  // d_s
  Eigen::Vector3d frame_x = Eigen::Vector3d::UnitX();
  std::vector<std::int32_t> hood;  // `rings` about the point: the votes, the junctions' votes
  std::vector<std::int32_t> wide;  // the grown fit's neighborhood (empty: the fit is on hood)
  const std::vector<std::int32_t>& fit_hood() const { return wide.empty() ? hood : wide; }
  std::array<Plane, 2> planes;
  bool fitted = false;                           // linear two-plane fit succeeded
  bool near_junction = false;                    // inside a junction's neighborhood: the junction decides
  bool beside_junction = false;                  // ... placed by it and by a wedge fit of its own (hood cut)
  double hood_radius = 0;                        // farthest point of hood from smooth (with the mixture)
  double sigma = 0;                              // noise deviation of its mixture fits, length units
  bool own = true;                               // fitted by itself (an anchor, or between anchors that disagree)
  std::size_t prev_anchor = 0, next_anchor = 0;  // the anchors about it (itself for an anchor)
  bool curved = false;                           // moved onto its curved side patches
  std::array<QuadraticPatch, 2> patch;
};

struct StripWork {
  bool crease = false;
  SplineFit fit;
  std::vector<CreaseVertex> v;
  // Final groups of the neighbors: (point, group 0/1, |vote|), sorted by point.
  std::vector<std::tuple<std::int32_t, std::uint8_t, double>> groups;
  std::vector<Eigen::Vector3d> recovered;
  std::vector<char> bridge;  // empty, or per vertex: placed on a split junction's bridge
  // Front and back end at a split junction: the corner the strip ends at.
  bool split_end[2] = {false, false};
  Eigen::Vector3d split_corner[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::size_t grown = 0, widest = 0;  // wedge fits on the wider neighborhoods
  std::size_t restarted = 0;          // wedge fits started again from consensus planes
  std::size_t refined = 0, changed = 0, wedges = 0, failed = 0, curved = 0, interpolated = 0, borrowed = 0;
  double cost0 = 0, cost1 = 0;
};

// Groups from summed votes (point -> (vote, total weight)): the sign of the
// vote where it is at least `margin` of the weight, sorted by point.
std::vector<std::tuple<std::int32_t, std::uint8_t, double>> groups_from_votes(
    const std::unordered_map<std::int32_t, std::pair<double, double>>& votes, double margin) {
  std::vector<std::tuple<std::int32_t, std::uint8_t, double>> groups;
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

// A strip vertex placed by a junction on the line of its two sectors' planes.
struct JunctionVertex {
  std::int32_t strip = 0;
  std::size_t index = 0;  // along the strip
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  bool bridge = false;     // on the bridge between the two corners of a split junction
  std::size_t sector = 0;  // incident strip i lies between sectors i - 1 and i
  double points = 0;       // points of those two sectors in the junction's fit
};

struct JunctionWork {
  std::int32_t point = -1;
  bool fitted = false;
  Eigen::Vector3d corner = Eigen::Vector3d::Zero();
  std::vector<Plane> planes;
  std::vector<std::int32_t> hood;
  double radius = 0;        // largest distance of a hood point from the junction
  std::vector<int> sector;  // per hood point
  // Incident strips, sorted counterclockwise: (strip, the junction is its front end).
  std::vector<std::pair<std::int32_t, bool>> incident;
  // Strip vertices recovered from the junction's planes.
  std::vector<JunctionVertex> vertices;
  // Two corners merged into this junction: their positions, and per incident
  // strip which of them it ends at (corner = their midpoint, on the bridge).
  bool split = false;
  Eigen::Vector3d ends[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::vector<int> end_of;
  // A crease passing by a corner: incident strips `pass` and pass + 1 are
  // one crease (line = the planes of sectors pass - 1 and pass), which
  // misses the corner; they end at ends[1], the nearest point of that line.
  int pass = -1;
  std::vector<std::int32_t> dropped;  // strips found to be no crease at the corner (spurs)
  bool gaussian = false;              // its residuals look Gaussian: fitted with the mixture
  bool grown = false;                 // fitted on the grow_rings neighborhood
  bool widest = false;                // ... and on to the widest_rings one
  int rounds = 0;
  bool refined = false, changed = false;
  double cost0 = 0, cost1 = 0;
};

}  // namespace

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

RecoveryResult recover_features(const Points& points, const NeighborGraph& graph, const Eigen::VectorXd& density,
                                const std::vector<Strip>& strips, const std::vector<std::uint8_t>& labels,
                                const RecoveryOptions& opt) {
  opt.validate();
  const std::size_t n = static_cast<std::size_t>(points.rows());
  FEATLINE_CHECK(graph.num_vertices() == n && static_cast<std::size_t>(density.size()) == n && labels.size() == n,
                 "points, graph, density and labels differ in size");
  for (const Strip& s : strips)
    for (std::int32_t v : s.vertices)
      FEATLINE_CHECK(v >= 0 && static_cast<std::size_t>(v) < n, "strip vertex out of range");
  const int threads = detail::resolve_threads(opt.threads);
  const bool refine = opt.refine == RefineMethod::Ceres;
  const double max_rms = std::max(opt.min_plane_rms, opt.plane_rms_factor * opt.noise);  // in mu
  const bool mixture = opt.mixture_iterations > 0;
  const double min_angle = opt.min_crease_angle * 3.14159265358979323846 / 180.0;

  RecoveryResult out;
  out.positions = points;
  out.side.assign(n, -1);
  const auto S = static_cast<std::int64_t>(strips.size());
  std::vector<StripWork> work(strips.size());

  // --- Splines (Sec. 4.1) ---------------------------------------------------
  auto t0 = Clock::now();
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (std::int64_t s = 0; s < S; ++s) {
    const Strip& strip = strips[static_cast<std::size_t>(s)];
    StripWork& w = work[static_cast<std::size_t>(s)];
    w.crease = strip.kind == FeatureKind::Crease;
    Points verts(static_cast<Eigen::Index>(strip.vertices.size()), 3);
    double mu = 0;
    for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
      verts.row(static_cast<Eigen::Index>(i)) = points.row(strip.vertices[i]);
      mu += density[strip.vertices[i]];
    }
    mu = strip.vertices.empty() ? 1.0 : mu / static_cast<double>(strip.vertices.size());
    w.fit = fit_spline(verts, strip.closed, mu > 0 ? mu : 1.0, opt.spline);
    w.v.resize(strip.vertices.size());
    w.recovered.resize(strip.vertices.size());
    for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
      CreaseVertex& cv = w.v[i];
      cv.smooth = w.fit.spline.position(w.fit.params[i]);
      const Eigen::Vector3d d = w.fit.spline.derivative(w.fit.params[i]);
      if (d.norm() > 0) cv.tangent = d.normalized();
      // Frames carried from vertex to vertex, as close as possible to the previous one.
      const Eigen::Vector3d prev = i == 0 ? any_orthogonal(cv.tangent) : w.v[i - 1].frame_x;
      Eigen::Vector3d x = prev - cv.tangent * cv.tangent.dot(prev);
      cv.frame_x = x.norm() > 1e-6 ? x.normalized() : any_orthogonal(cv.tangent);
      w.recovered[i] = cv.smooth;  // borders keep their spline position; creases improve on it below
    }
  }
  out.timings.push_back({"splines", ms_since(t0)});

  // --- Junctions and their neighborhoods (Sec. 4.2) ---------------------------
  // Found first: strip vertices inside a junction's neighborhood do not vote,
  // their neighbors may lie on a third face.
  t0 = Clock::now();
  std::vector<JunctionWork> jw;
  {
    std::vector<std::tuple<std::int32_t, std::int32_t, bool>> ends;  // (junction point, strip, front end)
    for (std::int64_t s = 0; s < S; ++s) {
      const Strip& strip = strips[static_cast<std::size_t>(s)];
      if (strip.kind != FeatureKind::Crease || strip.closed || strip.vertices.size() < 2) continue;
      const std::int32_t a = strip.vertices.front(), b = strip.vertices.back();
      if (labels[a] & kLabelJunction) ends.emplace_back(a, static_cast<std::int32_t>(s), true);
      if (labels[b] & kLabelJunction) ends.emplace_back(b, static_cast<std::int32_t>(s), false);
    }
    std::sort(ends.begin(), ends.end());
    for (const auto& [p, s, front] : ends) {
      if (jw.empty() || jw.back().point != p) {
        jw.emplace_back();
        jw.back().point = p;
      }
      jw.back().incident.emplace_back(s, front);
    }
  }
  {
    const auto J0 = static_cast<std::int64_t>(jw.size());
#pragma omp parallel num_threads(threads)
    {
      RingCollector rings(n);
#pragma omp for schedule(dynamic, 1)
      for (std::int64_t j = 0; j < J0; ++j) {
        JunctionWork& jn = jw[static_cast<std::size_t>(j)];
        rings.collect(graph, jn.point, opt.junction_rings, jn.hood);
        const Eigen::Vector3d pc = row(points, jn.point);
        for (std::int32_t q : jn.hood) jn.radius = std::max(jn.radius, (row(points, q) - pc).norm());
      }
    }
  }
  const double junction_hood_ms = ms_since(t0);
  // Per strip: the junctions at its ends, as (junction, center, radius).
  std::vector<std::vector<std::tuple<std::size_t, Eigen::Vector3d, double>>> strip_junctions(strips.size());
  for (std::size_t j = 0; j < jw.size(); ++j)
    for (const auto& [s, front] : jw[j].incident)
      strip_junctions[static_cast<std::size_t>(s)].emplace_back(j, row(points, jw[j].point), jw[j].radius);

  // --- Neighborhoods of the strip vertices ------------------------------------
  t0 = Clock::now();
  // A vertex is left to a junction inside its neighborhood. With the mixture
  // fits, whose background term drops a third face's points, only where the
  // point's own neighborhood reaches the junction (fandisk at noise 0.5 mu:
  // 0.27 mu RMS by the junction's radius, 0.21 by this).
  const auto mark_near_junctions = [&](bool fitted_only) {
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
    for (std::int64_t s = 0; s < S; ++s) {
      StripWork& w = work[static_cast<std::size_t>(s)];
      if (!w.crease) continue;
      for (CreaseVertex& cv : w.v) {
        cv.near_junction = false;
        for (const auto& [j, c, radius] : strip_junctions[static_cast<std::size_t>(s)])
          if (!fitted_only || jw[j].fitted)
            cv.near_junction |= (cv.smooth - c).norm() < (mixture ? cv.hood_radius : radius);
      }
    }
  };
#pragma omp parallel num_threads(threads)
  {
    RingCollector rings(n);
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t s = 0; s < S; ++s) {
      StripWork& w = work[static_cast<std::size_t>(s)];
      if (!w.crease) continue;
      const Strip& strip = strips[static_cast<std::size_t>(s)];
      for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
        CreaseVertex& cv = w.v[i];
        rings.collect(graph, strip.vertices[i], opt.rings, cv.hood);
        if (mixture)
          for (std::int32_t q : cv.hood) cv.hood_radius = std::max(cv.hood_radius, (row(points, q) - cv.smooth).norm());
      }
    }
  }
  mark_near_junctions(false);
  const double vertex_hood_ms = ms_since(t0);

  // --- Junctions (Sec. 4.2) ---------------------------------------------------
  t0 = Clock::now();
  const auto J = static_cast<std::int64_t>(jw.size());
#pragma omp parallel num_threads(threads)
  {
    std::vector<Eigen::Vector2d> flat;
    std::vector<std::size_t> members;
    std::vector<std::vector<std::int32_t>> groups;
    const bool grow = opt.grow_rings > opt.junction_rings;
    RingCollector rings(grow ? n : 0);
    std::vector<std::int32_t> wide, widest;
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t j = 0; j < J; ++j) {
      JunctionWork& jn = jw[static_cast<std::size_t>(j)];
      const std::int32_t c = jn.point;
      const Eigen::Vector3d pc = row(points, c);
      const double mu = density[c] > 0 ? density[c] : 1.0;
      // A strip between two sectors of one face is no crease there (a spur
      // off the corner): the corner is fitted again without it (choice 29).
      for (int attempt = 0; attempt < 2; ++attempt) {
        if (attempt > 0 && jn.dropped.empty()) break;  // the first attempt left nothing out
        const std::size_t k = jn.incident.size();
        // Directions into the incident strips, to their points at the edge of
        // the neighborhood (at most half way along): near a merged junction
        // the first few mu of a strip may wander.
        std::vector<Eigen::Vector3d> dirs;
        Eigen::Vector3d sum_dirs = Eigen::Vector3d::Zero();
        for (const auto& [s, front] : jn.incident) {
          const Spline& sp = work[static_cast<std::size_t>(s)].fit.spline;
          const double reach = std::min(jn.radius, 0.5 * (sp.t_end - sp.t_begin));
          const double t = front ? sp.t_begin + reach : sp.t_end - reach;
          Eigen::Vector3d d = sp.position(t) - pc;
          d = d.norm() > 0 ? d.normalized() : Eigen::Vector3d::Zero();
          dirs.push_back(d);
          sum_dirs += d;
        }
        // Axis: from the neighborhood's centroid to the junction, else against the strips.
        Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
        for (std::int32_t q : jn.hood) centroid += row(points, q);
        centroid /= static_cast<double>(jn.hood.size());
        Eigen::Vector3d axis = pc - centroid;
        if (axis.norm() < 0.05 * mu) axis = -sum_dirs;
        if (axis.norm() < 1e-12) continue;
        axis.normalize();
        const Eigen::Vector3d u = any_orthogonal(axis), v = axis.cross(u);
        const auto angle_of = [&](const Eigen::Vector3d& d) {
          const double a = std::atan2(d.dot(v), d.dot(u));
          return a < 0 ? a + kTwoPi : a;
        };
        // Incident strips in counterclockwise order about the axis.
        std::vector<std::size_t> ord(k);
        std::vector<double> theta(k);
        for (std::size_t i = 0; i < k; ++i) {
          ord[i] = i;
          theta[i] = angle_of(dirs[i]);
        }
        std::sort(ord.begin(), ord.end(),
                  [&](std::size_t a, std::size_t b) { return theta[a] < theta[b] || (theta[a] == theta[b] && a < b); });
        {
          std::vector<std::pair<std::int32_t, bool>> inc;
          std::vector<Eigen::Vector3d> d2;
          std::vector<double> th;
          for (std::size_t i : ord) {
            inc.push_back(jn.incident[i]);
            d2.push_back(dirs[i]);
            th.push_back(theta[i]);
          }
          jn.incident = inc;
          dirs = d2;
          theta = th;
        }
        // Initial k-sector grouping: sector t lies between strips t and t + 1.
        jn.sector.assign(jn.hood.size(), -1);
        for (std::size_t q = 0; q < jn.hood.size(); ++q) {
          const Eigen::Vector3d d = row(points, jn.hood[q]) - pc;
          const double a = angle_of(d);
          int t = static_cast<int>(k) - 1;  // wraps past the last strip
          for (std::size_t i = 0; i + 1 < k; ++i)
            if (a >= theta[i] && a < theta[i + 1]) t = static_cast<int>(i);
          jn.sector[q] = t;
        }
        std::unordered_map<std::int32_t, std::size_t> local;
        for (std::size_t q = 0; q < jn.hood.size(); ++q) local[jn.hood[q]] = q;
        const double radius = jn.radius;
        // The vertices of incident strip i inside the neighborhood, from the junction outward.
        const auto near_vertices = [&](std::size_t i) {
          const auto [s, front] = jn.incident[i];
          const Strip& strip = strips[static_cast<std::size_t>(s)];
          const std::size_t len = strip.vertices.size();
          std::vector<std::size_t> near;
          for (std::size_t step = 1; step < len; ++step) {
            const std::size_t vi = front ? step : len - 1 - step;
            if ((work[static_cast<std::size_t>(s)].v[vi].smooth - pc).norm() > radius) break;
            near.push_back(vi);
          }
          return near;
        };
        // Voting rounds: each strip's wedge decides between its two sectors.
        std::vector<double> counter;
        for (jn.rounds = 1; jn.rounds <= opt.junction_rounds; ++jn.rounds) {
          counter.assign(jn.hood.size() * k, 0.0);
          for (std::size_t i = 0; i < k; ++i) {
            const int right = static_cast<int>(i), left = static_cast<int>((i + k - 1) % k);
            const auto [s, front] = jn.incident[i];
            const StripWork& w = work[static_cast<std::size_t>(s)];
            for (const std::size_t vi : near_vertices(i)) {
              const CreaseVertex& cv = w.v[vi];
              const Eigen::Vector3d z = front ? cv.tangent : Eigen::Vector3d(-cv.tangent);
              const Eigen::Vector3d x = any_orthogonal(z), y = z.cross(x);
              flat.clear();
              members.clear();
              for (std::int32_t q : cv.hood) {
                auto it = local.find(q);
                if (it == local.end()) continue;
                const int sec = jn.sector[it->second];
                if (sec != left && sec != right) continue;
                const Eigen::Vector3d d = row(points, q) - cv.smooth;
                flat.emplace_back(d.dot(x), d.dot(y));
                members.push_back(it->second);
              }
              const WedgeSplit split = fit_wedge_2d(flat);
              if (!split.valid) continue;
              // Name the two groups by the sectors most of their points are in now.
              int excess[2] = {0, 0};
              for (std::size_t m = 0; m < members.size(); ++m)
                excess[split.group[m]] += jn.sector[members[m]] == right ? 1 : -1;
              const int right_group = excess[0] >= excess[1] ? 0 : 1;
              for (std::size_t m = 0; m < members.size(); ++m) {
                const double r = flat[m].norm();
                if (r < 0.3 * mu) continue;
                const int sec = split.group[m] == right_group ? right : left;
                counter[members[m] * k + static_cast<std::size_t>(sec)] += vote_weight(r, mu);
              }
            }
          }
          bool changed = false;
          for (std::size_t q = 0; q < jn.hood.size(); ++q) {
            int best = jn.sector[q];
            double best_vote = 0;
            for (std::size_t t = 0; t < k; ++t)
              if (counter[q * k + t] > best_vote) {
                best_vote = counter[q * k + t];
                best = static_cast<int>(t);
              }
            changed |= best != jn.sector[q];
            jn.sector[q] = best;
          }
          if (!changed) break;
        }
        jn.rounds = std::min(jn.rounds, opt.junction_rounds);
        // k planes and the corner by the quadric error metric.
        groups.assign(k, {});
        for (std::size_t q = 0; q < jn.hood.size(); ++q)
          groups[static_cast<std::size_t>(jn.sector[q])].push_back(jn.hood[q]);
        jn.planes.assign(k, Plane{});
        bool ok = true;
        for (std::size_t t = 0; t < k && ok; ++t)
          ok = fit_plane(points, groups[t].data(), groups[t].size(), jn.planes[t]);
        if (!ok) continue;
        // Regrouping passes, then the mixture: planes, groups, the noise
        // deviation and whether the residuals are Gaussian-like.
        const auto settle = [&](const std::vector<std::int32_t>& hood, std::vector<Plane>& pls,
                                std::vector<std::vector<std::int32_t>>& grs, double& sigma, bool& gauss) {
          for (int pass = 0; pass < opt.regroup_passes; ++pass) {
            std::vector<std::vector<std::int32_t>> regrouped(k);
            regroup(points, hood, pls.data(), k, 0.1 * mu, regrouped.data());
            std::vector<Plane> refit = pls;
            bool fine = true;
            for (std::size_t t = 0; t < k && fine; ++t)
              fine = fit_plane(points, regrouped[t].data(), regrouped[t].size(), refit[t]);
            if (!fine) break;
            pls = refit;
            grs = std::move(regrouped);
          }
          sigma = std::max(groups_rms(points, grs.data(), pls.data(), k), kMinMixtureSigma * mu);
          // As for the wedges, the hard fit's residual is the noise deviation;
          // no mixture where the residuals are not Gaussian-like.
          gauss =
              mixture && k <= kMaxMixture && groups_kurtosis(points, grs.data(), pls.data(), k) >= kMinMixtureKurtosis;
          if (gauss && fit_mixture(points, hood, pls.data(), k, sigma, opt.mixture_outlier, opt.mixture_iterations))
            regroup(points, hood, pls.data(), k, 0.1 * mu, grs.data());
        };
        const std::vector<std::vector<std::int32_t>> sectors =
            k >= 4 ? groups : std::vector<std::vector<std::int32_t>>{};
        double jsigma = 0;
        bool gaussian = false;
        settle(jn.hood, jn.planes, groups, jsigma, gaussian);
        if (k >= 4) {
          const double band = kConsensusBand * std::max(opt.noise, 0.1) * mu;
          std::vector<Plane> alt = jn.planes;
          bool restart = false;
          for (std::size_t t = 0; t < k; ++t)
            restart |=
                consensus_plane(points, sectors[t], band, static_cast<std::uint64_t>(c) * kMaxMixture + t, alt[t]);
          std::vector<std::vector<std::int32_t>> alt_groups = sectors;
          double alt_sigma = 0;
          bool alt_gaussian = false;
          if (restart) settle(jn.hood, alt, alt_groups, alt_sigma, alt_gaussian);
          if (restart &&
              truncated_cost(points, jn.hood, alt, band) < truncated_cost(points, jn.hood, jn.planes, band)) {
            jn.planes = std::move(alt);
            groups = std::move(alt_groups);
            jsigma = alt_sigma;
            gaussian = alt_gaussian;
          }
        }
        for (std::size_t t = 0; t < k && ok; ++t) ok = plane_rms(points, groups[t], jn.planes[t]) <= max_rms * mu;
        if (!ok) continue;  // a sector that is no plane: keep the junction point
        // Each incident strip must be a crease between its two sectors.
        const auto sectors_meet = [&](const std::vector<Plane>& pls) {
          for (std::size_t t = 0; t < k; ++t)
            if (line_angle(pls[t].normal, pls[(t + 1) % k].normal) < min_angle) return false;
          return true;
        };
        if (!sectors_meet(jn.planes)) {
          if (opt.drop_spurs && attempt == 0 && k >= 4) {
            std::vector<std::pair<std::int32_t, bool>> kept;
            for (std::size_t i = 0; i < k; ++i)
              if (line_angle(jn.planes[(i + k - 1) % k].normal, jn.planes[i].normal) < min_angle)
                jn.dropped.push_back(jn.incident[i].first);
              else
                kept.push_back(jn.incident[i]);
            if (kept.size() >= 3 && kept.size() < k)
              jn.incident = std::move(kept);
            else
              jn.dropped.clear();
          }
          continue;
        }
        // The junction's fit moves to the grow_rings neighborhood where
        // every sector stays planar (kJunctionGrowTolerance), as the wedges
        // do (this project's addition): the corner's error falls with the
        // number of points. A grown fit tries the widest_rings neighborhood
        // the same way. The strip vertices it places and its sectors stay
        // those of the narrow neighborhood.
        const std::vector<std::int32_t>* fit_hood = &jn.hood;
        for (int stage = 0; stage < 2 && grow; ++stage) {
          const bool first = stage == 0;
          if (!first && (!jn.grown || opt.widest_rings <= opt.grow_rings)) break;
          std::vector<std::int32_t>& into = first ? wide : widest;
          rings.collect(graph, c, first ? opt.grow_rings : opt.widest_rings, into);
          std::vector<Plane> wp = jn.planes;
          std::vector<std::vector<std::int32_t>> wg(k);
          regroup(points, into, wp.data(), k, 0.1 * mu, wg.data());
          bool fine = true;
          for (std::size_t t = 0; t < k && fine; ++t) fine = fit_plane(points, wg[t].data(), wg[t].size(), wp[t]);
          double wsigma = 0;
          bool wgauss = false;
          if (fine) settle(into, wp, wg, wsigma, wgauss);
          const double tol = 1.0 + (first ? kJunctionGrowTolerance : kJunctionWidestTolerance);
          for (std::size_t t = 0; t < k && fine; ++t)
            fine = plane_rms(points, wg[t], wp[t]) <= tol * plane_rms(points, groups[t], jn.planes[t]);
          if (!fine || !sectors_meet(wp)) break;
          jn.planes = std::move(wp);
          groups = std::move(wg);
          jsigma = wsigma;
          gaussian = wgauss;
          fit_hood = &into;
          (first ? jn.grown : jn.widest) = true;
        }
        jn.gaussian = gaussian;
        const CornerFit cf = quadric_corner(jn.planes, pc);
        if (cf.rank < 3) continue;  // the planes meet in a line, not a point
        // A merged junction (patterns.h) may sit a few mu off the corner.
        const double corner_move = std::max(opt.max_move * mu, radius);
        if (!cf.position.allFinite() || (cf.position - pc).norm() > corner_move) continue;
        jn.corner = cf.position;
        jn.fitted = true;
        // How far the strips' spline points inside the neighborhood lie from
        // the lines of a model of the junction: nearest(i, y, point, dir) is
        // strip i's nearest line point to y, given the line (point, dir) of
        // its two sectors' planes.
        const auto strips_cost = [&](const auto& nearest) {
          double sum = 0;
          for (std::size_t i = 0; i < k; ++i) {
            Eigen::Vector3d point, dir;
            if (!intersect_planes(jn.planes[(i + k - 1) % k], jn.planes[i], pc, point, dir, min_angle))
              return std::numeric_limits<double>::infinity();
            const StripWork& w = work[static_cast<std::size_t>(jn.incident[i].first)];
            for (const std::size_t vi : near_vertices(i)) {
              const Eigen::Vector3d& y = w.v[vi].smooth;
              sum += (y - nearest(i, y, point, dir)).squaredNorm();
            }
          }
          return sum;
        };
        // Two corners merged into one junction (patterns.h): where the 4
        // planes miss one point, opposite sectors a and b may share a short
        // crease, the bridge, with sectors a..b meeting in one corner at its
        // one end and b..a in another at its other. Of the two such splits,
        // the one whose lines pass nearest the strips is taken, if much
        // nearer than one corner's lines (kSplitGain).
        if (opt.split_junctions && k == 4 && cf.rms > kMergedCornerRms * jsigma) {
          // Per strip the ray from its corner along its two sectors' planes,
          // or the bridge if nearer.
          const auto model_cost = [&](const Eigen::Vector3d* ends, const std::vector<int>* end_of) {
            return strips_cost(
                [&](std::size_t i, const Eigen::Vector3d& y, const Eigen::Vector3d&, const Eigen::Vector3d& dir) {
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
        // consensus band), so strips t and t + 1 are one crease, running both
        // ways from the junction, and all k planes cannot meet in one point.
        // The corner is then that of the other planes; the two strips are
        // recovered on their common line and end at its point nearest the
        // corner. Taken where the strips' spline points lie nearer to these
        // lines than to one corner's rays (fandisk's rib at 100k points:
        // corner 1.97 -> 0.43 mu, a cost ratio of 0.63).
        if (opt.split_junctions && k >= 5 && !jn.split && cf.rms > kMergedCornerRms * jsigma) {
          const double band = std::max(kConsensusBand * jsigma, 0.5 * mu);
          // A ray from `corner` per strip, or for the strips `t`, t + 1 their whole line.
          const auto lines_cost = [&](std::size_t t, const Eigen::Vector3d& corner) {
            return strips_cost(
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
        // With 4 or more strips the refinement forces the planes through one
        // point: only where the linear planes nearly meet in one (not two
        // corners merged into one junction, patterns.h).
        if (refine && jn.pass < 0 && (k <= 3 || cf.rms <= kMergedCornerRms * jsigma)) {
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
        // Final sectors: the nearest of the final planes (-1 where ambiguous).
        for (std::size_t q = 0; q < jn.hood.size(); ++q)
          jn.sector[q] = nearest_plane(row(points, jn.hood[q]), jn.planes.data(), k, 0.1 * mu);
        // Creases near the junction from their own two sectors' planes.
        for (std::size_t i = 0; i < k; ++i) {
          const Plane& a = jn.planes[(i + k - 1) % k];
          const Plane& b = jn.planes[i];
          const std::int32_t s = jn.incident[i].first;
          const Strip& strip = strips[static_cast<std::size_t>(s)];
          const StripWork& w = work[static_cast<std::size_t>(s)];
          for (const std::size_t vi : near_vertices(i)) {
            const CreaseVertex& cv = w.v[vi];
            if (!cv.near_junction) continue;  // its own wedge fit stays
            Eigen::Vector3d point, dir;
            if (!intersect_planes(a, b, cv.smooth, point, dir, min_angle)) continue;
            const Eigen::Vector3d x = row(points, strip.vertices[vi]);
            Eigen::Vector3d r = project_onto_line(x, point, dir);
            bool bridge = false;
            if (jn.split) r = nearest_on_corner_lines(x, jn.ends[jn.end_of[i]], dir, dirs[i], jn.ends, &bridge);
            if ((r - x).norm() <= opt.max_move * mu)
              jn.vertices.push_back(
                  {s, vi, r, bridge, i, static_cast<double>(groups[(i + k - 1) % k].size() + groups[i].size())});
          }
        }
        break;
      }
    }
  }
  out.timings.push_back({"junctions", junction_hood_ms + ms_since(t0)});
  // The vertices about a junction whose fit was rejected are fitted like
  // any other crease vertex (they keep no junction planes).
  t0 = Clock::now();
  // Nor do the spurs a junction dropped.
  for (std::size_t j = 0; j < jw.size(); ++j)
    for (const std::int32_t s : jw[j].dropped) {
      auto& ends = strip_junctions[static_cast<std::size_t>(s)];
      ends.erase(std::remove_if(ends.begin(), ends.end(), [&](const auto& e) { return std::get<0>(e) == j; }),
                 ends.end());
    }
  mark_near_junctions(true);
  // A vertex a junction places also gets a wedge fit of its own (choice
  // 27), on its neighborhood without the points nearest the planes of the
  // junction's other sectors; the two places are averaged below. Not at
  // junctions that hold two corners or a passing crease, nor at those
  // fitted without the mixture (clean data, residuals not Gaussian-like).
  if (opt.junction_wedges) {
    for (const JunctionWork& jn : jw) {
      if (!jn.fitted || jn.split || jn.pass >= 0 || !jn.gaussian) continue;
      const std::size_t k = jn.planes.size();
      for (const JunctionVertex& jv : jn.vertices) {
        CreaseVertex& cv = work[static_cast<std::size_t>(jv.strip)].v[jv.index];
        if (cv.beside_junction) continue;  // taken by an earlier junction
        const std::size_t a = (jv.sector + k - 1) % k, b = jv.sector;
        std::vector<std::int32_t> own;
        for (const std::int32_t q : cv.hood) {
          const auto nearest = static_cast<std::size_t>(nearest_plane(row(points, q), jn.planes.data(), k, 0.0));
          if (nearest == a || nearest == b) own.push_back(q);
        }
        if (own.size() < kJunctionWedgeMinPoints) continue;
        cv.hood.swap(own);
        cv.near_junction = false;
        cv.beside_junction = true;
      }
    }
  }

  // --- Wedge grouping by votes along each crease strip (Sec. 4.1) ------------
#pragma omp parallel num_threads(threads)
  {
    std::vector<Eigen::Vector2d> flat;
    std::unordered_map<std::int32_t, std::pair<double, double>> votes;  // point -> (vote, total weight)
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t s = 0; s < S; ++s) {
      StripWork& w = work[static_cast<std::size_t>(s)];
      if (!w.crease) continue;
      const Strip& strip = strips[static_cast<std::size_t>(s)];
      votes.clear();
      for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
        CreaseVertex& cv = w.v[i];
        const std::int32_t p = strip.vertices[i];
        const double mu = density[p] > 0 ? density[p] : 1.0;
        if (cv.near_junction) continue;
        const Eigen::Vector3d y = cv.tangent.cross(cv.frame_x);
        flat.clear();
        for (std::int32_t q : cv.hood) {
          const Eigen::Vector3d d = row(points, q) - cv.smooth;
          flat.emplace_back(d.dot(cv.frame_x), d.dot(y));
        }
        const WedgeSplit split = fit_wedge_2d(flat);
        if (!split.valid) continue;
        for (std::size_t j = 0; j < cv.hood.size(); ++j) {
          const double r = flat[j].norm();
          if (r < 0.3 * mu) continue;  // on the apex: no side
          const double wt = vote_weight(r, mu);
          auto& v = votes[cv.hood[j]];
          v.first += split.group[j] == 0 ? wt : -wt;
          v.second += wt;
        }
      }
      w.groups = groups_from_votes(votes, opt.vote_margin);
    }
  }
  out.timings.push_back({"wedge grouping", vertex_hood_ms + ms_since(t0)});

  // --- Two-plane fits and projection onto their intersection (Sec. 4.1) -----
  t0 = Clock::now();
  // The line of a fitted vertex's planes, as the projection of point p
  // onto it; false where the planes give none or p would move too far.
  const auto planes_line_point = [&](const std::array<Plane, 2>& planes, const Eigen::Vector3d& near, std::int32_t p,
                                     Eigen::Vector3d& r, Eigen::Vector3d& dir) {
    const double mu = density[p] > 0 ? density[p] : 1.0;
    Eigen::Vector3d point;
    if (!intersect_planes(planes[0], planes[1], near, point, dir, min_angle)) return false;
    r = project_onto_line(row(points, p), point, dir);
    return r.allFinite() && (r - row(points, p)).norm() <= opt.max_move * mu;
  };
  const auto line_point = [&](const CreaseVertex& cv, std::int32_t p, Eigen::Vector3d& r, Eigen::Vector3d& dir) {
    return cv.fitted && planes_line_point(cv.planes, cv.smooth, p, r, dir);
  };
  // Fits at every fit_stride-th vertex of a strip and at its last one (the
  // anchors); neighborhoods of several rings overlap almost wholly from one
  // vertex to the next. A vertex between two anchors whose lines place it
  // within fit_agreement mu of each other is placed between the two, by its
  // index; elsewhere it gets a fit of its own.
  const auto interpolate = [&](StripWork& w, const Strip& strip, std::size_t i, bool check) {
    CreaseVertex& cv = w.v[i];
    const std::size_t a = cv.prev_anchor, b = cv.next_anchor;
    const std::int32_t p = strip.vertices[i];
    const double mu = density[p] > 0 ? density[p] : 1.0;
    // A wedge fit inside a junction's neighborhood may hold a third face;
    // the junction replaces it, not the vertices outside.
    if (w.v[a].near_junction != cv.near_junction || w.v[b].near_junction != cv.near_junction) return false;
    Eigen::Vector3d ra, rb, da, db;
    if (!line_point(w.v[a], p, ra, da) || !line_point(w.v[b], p, rb, db)) return false;
    if (check && (ra - rb).norm() > opt.fit_agreement * mu) return false;
    const double t = b > a ? static_cast<double>(i - a) / static_cast<double>(b - a) : 0.0;
    const CreaseVertex& near = t <= 0.5 ? w.v[a] : w.v[b];
    cv.planes = near.planes;  // for the final sides' votes
    cv.fitted = true;
    w.recovered[i] = (1.0 - t) * ra + t * rb;
    return true;
  };
  const auto fit_wedges = [&](bool robust) {
#pragma omp parallel num_threads(threads)
    {
      std::array<std::vector<std::int32_t>, 2> side, wide_side;
      std::vector<std::vector<double>> mix, mix_weights;
      std::vector<std::vector<std::int32_t>> mix_groups;
      RingCollector rings(robust || opt.grow_rings <= opt.rings ? 0 : n);
      std::vector<std::int32_t> wide;
      const auto fit_vertex = [&](StripWork& w, const Strip& strip, std::size_t i) {
        CreaseVertex& cv = w.v[i];
        const std::int32_t p = strip.vertices[i];
        const double mu = density[p] > 0 ? density[p] : 1.0;
        if (!robust) {
          // From planes fitted to side[0] and side[1]: the regroupings, the
          // mixture and each side's RMS residual; false where a side is no
          // plane (curved, or a third face).
          double rms0 = 0, rms1 = 0;
          const auto settle = [&](std::array<Plane, 2>& planes, double& sigma) {
            // The votes split about the spline point, which is off the true
            // crease; regroup the neighbors and refit: first by the nearer
            // plane, which finds the two faces even from poor first planes,
            // then by the planes' bisector, which is not biased by noise.
            for (int pass = 0; pass < 2 * opt.regroup_passes; ++pass) {
              if (pass < opt.regroup_passes)
                regroup(points, cv.hood, planes.data(), 2, 0.1 * mu, side.data());
              else
                regroup_wedge(points, cv.hood, planes.data(), side.data());
              std::array<Plane, 2> refit = planes;
              if (fit_plane(points, side[0].data(), side[0].size(), refit[0]) &&
                  fit_plane(points, side[1].data(), side[1].size(), refit[1]))
                planes = refit;
            }
            // The mixture's noise deviation: the hard fit's residual.
            if (mixture) {
              regroup_wedge(points, cv.hood, planes.data(), side.data());
              sigma = std::max(groups_rms(points, side.data(), planes.data(), 2), kMinMixtureSigma * mu);
              fit_mixture(points, cv.hood, planes.data(), 2, sigma, opt.mixture_outlier, opt.mixture_iterations);
            }
            if (opt.regroup_passes > 0) regroup_wedge(points, cv.hood, planes.data(), side.data());
            rms0 = plane_rms(points, side[0], planes[0]);
            rms1 = plane_rms(points, side[1], planes[1]);
            return opt.regroup_passes == 0 || (rms0 <= max_rms * mu && rms1 <= max_rms * mu);
          };
          side[0].clear();
          side[1].clear();
          for (std::int32_t q : cv.hood) {
            const int g = group_of(w, q);
            if (g >= 0) side[static_cast<std::size_t>(g)].push_back(q);
          }
          cv.fitted = fit_plane(points, side[0].data(), side[0].size(), cv.planes[0]) &&
                      fit_plane(points, side[1].data(), side[1].size(), cv.planes[1]) && settle(cv.planes, cv.sigma);
          // Planes that place the point on their line, within max_move.
          const auto gives_line = [&](const std::array<Plane, 2>& planes) {
            Eigen::Vector3d r, dir;
            return planes_line_point(planes, cv.smooth, p, r, dir);
          };
          // Where the votes' groups lead to no line (planes closer than
          // min_angle, a side that is no plane, a line beyond max_move),
          // start again from the neighborhood's consensus plane and a
          // consensus plane of the points off it (choice 28): far off the
          // crease the split about the spline point may hold both faces on
          // each side.
          if (opt.wedge_restarts && opt.regroup_passes > 0 && (!cv.fitted || !gives_line(cv.planes))) {
            const double band = kConsensusBand * std::max(opt.noise, 0.1) * mu;
            const double votes_rms0 = rms0, votes_rms1 = rms1;
            std::array<Plane, 2> planes;
            std::vector<std::int32_t>& rest = wide;
            rest.clear();
            bool ok = consensus_plane(points, cv.hood, band, 2 * static_cast<std::uint64_t>(p), planes[0]);
            if (ok)
              for (std::int32_t q : cv.hood)
                if (std::abs(planes[0].signed_distance(row(points, q))) >= band) rest.push_back(q);
            ok = ok && consensus_plane(points, rest, band, 2 * static_cast<std::uint64_t>(p) + 1, planes[1]);
            if (ok) {
              // Plane 0 on the side of the votes' group 0, as everywhere along the strip.
              int agree = 0;
              for (std::int32_t q : cv.hood) {
                const int g = group_of(w, q);
                const int t = nearest_plane(row(points, q), planes.data(), 2, 0.1 * mu);
                if (g >= 0 && t >= 0) agree += g == t ? 1 : -1;
              }
              if (agree < 0) std::swap(planes[0], planes[1]);
              regroup(points, cv.hood, planes.data(), 2, 0.1 * mu, side.data());
              ok = fit_plane(points, side[0].data(), side[0].size(), planes[0]) &&
                   fit_plane(points, side[1].data(), side[1].size(), planes[1]);
            }
            double sigma = 0;
            if (ok && settle(planes, sigma) && gives_line(planes)) {
              cv.planes = planes;
              cv.sigma = sigma;
              cv.fitted = true;
              ++w.restarted;
            } else {
              rms0 = votes_rms0;
              rms1 = votes_rms1;
            }
          }
          // A wider neighborhood where both sides stay planar: the fits'
          // variance falls with their size, but a curved side or a third
          // face raises the residual, and then the narrow fit stays. A
          // grown fit tries the widest neighborhood the same way.
          double ref0 = rms0, ref1 = rms1;
          for (int stage = 0; stage < 2; ++stage) {
            const bool first = stage == 0;
            const int stage_rings = first ? opt.grow_rings : opt.widest_rings;
            if (!cv.fitted || cv.near_junction || cv.beside_junction || stage_rings <= opt.rings) break;
            if (!first && (cv.wide.empty() || stage_rings <= opt.grow_rings)) break;
            rings.collect(graph, p, stage_rings, wide);
            std::array<Plane, 2> planes = cv.planes;
            bool ok = true;
            // From the grown fit's planes one regrouping and one round of
            // the mixture do (kWidestRounds).
            const int passes = first ? std::max(1, opt.regroup_passes) : 1;
            for (int pass = 0; pass < passes && ok; ++pass) {
              regroup_wedge(points, wide, planes.data(), wide_side.data());
              ok = fit_plane(points, wide_side[0].data(), wide_side[0].size(), planes[0]) &&
                   fit_plane(points, wide_side[1].data(), wide_side[1].size(), planes[1]);
            }
            if (ok && mixture)
              ok = fit_mixture(points, wide, planes.data(), 2, cv.sigma, opt.mixture_outlier,
                               first ? opt.mixture_iterations : std::min(kWidestRounds, opt.mixture_iterations));
            if (!ok) break;
            regroup_wedge(points, wide, planes.data(), wide_side.data());
            const double tol = 1.0 + (first ? opt.grow_tolerance : kWidestTolerance);
            const double r0 = plane_rms(points, wide_side[0], planes[0]);
            const double r1 = plane_rms(points, wide_side[1], planes[1]);
            if (r0 > tol * ref0 || r1 > tol * ref1 || (opt.wedge_restarts && !gives_line(planes))) break;
            cv.planes = planes;
            cv.wide.swap(wide);
            ++(first ? w.grown : w.widest);
            ref0 = r0;
            ref1 = r1;
          }
        } else if (cv.fitted) {
          RefineSummary sum;
          if (mixture &&
              mixture_weights(points, cv.fit_hood(), cv.planes.data(), 2, cv.sigma, opt.mixture_outlier, mix)) {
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
        if (!cv.fitted) return;
        Eigen::Vector3d point, dir;
        if (!intersect_planes(cv.planes[0], cv.planes[1], cv.smooth, point, dir, min_angle)) {
          if (!robust) cv.fitted = false;
          return;
        }
        const Eigen::Vector3d r = project_onto_line(row(points, p), point, dir);
        if ((r - row(points, p)).norm() <= opt.max_move * mu && r.allFinite()) {
          w.recovered[i] = r;
        } else if (!robust) {
          cv.fitted = false;
        }
      };
#pragma omp for schedule(dynamic, 1)
      for (std::int64_t s = 0; s < S; ++s) {
        StripWork& w = work[static_cast<std::size_t>(s)];
        if (!w.crease) continue;
        const Strip& strip = strips[static_cast<std::size_t>(s)];
        const std::size_t m = strip.vertices.size();
        if (!robust) {
          const auto stride = static_cast<std::size_t>(opt.fit_stride);
          for (std::size_t i = 0, last = 0; i < m; ++i) {
            CreaseVertex& cv = w.v[i];
            cv.own = i % stride == 0 || i + 1 == m;
            cv.prev_anchor = cv.own ? i : last;
            if (cv.own) last = i;
          }
          for (std::size_t i = m, next = m; i-- > 0;) {
            if (w.v[i].own) next = i;
            w.v[i].next_anchor = next;
          }
          for (std::size_t i = 0; i < m; ++i)
            if (w.v[i].own) fit_vertex(w, strip, i);
          for (std::size_t i = 0; i < m; ++i) {
            if (w.v[i].own || interpolate(w, strip, i, true)) continue;
            w.v[i].own = true;
            fit_vertex(w, strip, i);
          }
          // A vertex whose own fit failed (a third face, a curved side) takes
          // the line of the nearest vertex within kBorrowedReach that has a
          // fit of its own, where that moves it at most kBorrowedMove mu:
          // farther, near a corner, the line is another crease's.
          for (std::size_t i = 0; i < m; ++i) {
            CreaseVertex& cv = w.v[i];
            if (cv.fitted) continue;
            const auto source = [&](std::size_t j) {
              return w.v[j].fitted && w.v[j].own && w.v[j].near_junction == cv.near_junction;
            };
            std::size_t src = m;
            for (std::size_t d = 1; d <= kBorrowedReach && src == m; ++d) {
              if (i >= d && source(i - d))
                src = i - d;
              else if (i + d < m && source(i + d))
                src = i + d;
            }
            if (src == m) continue;
            const Eigen::Vector3d spline_point = w.recovered[i];
            cv.prev_anchor = cv.next_anchor = src;
            cv.own = false;
            const std::int32_t p = strip.vertices[i];
            const double mu = density[p] > 0 ? density[p] : 1.0;
            if (!interpolate(w, strip, i, false) || (w.recovered[i] - row(points, p)).norm() > kBorrowedMove * mu) {
              w.recovered[i] = spline_point;
              cv.own = true;
              cv.fitted = false;
            }
          }
          w.wedges = 0;
          w.failed = 0;
          w.interpolated = 0;
          w.borrowed = 0;
          for (const CreaseVertex& cv : w.v) {
            ++(cv.fitted ? w.wedges : w.failed);
            if (cv.fitted && !cv.own) ++(cv.prev_anchor == cv.next_anchor ? w.borrowed : w.interpolated);
          }
        } else {
          for (std::size_t i = 0; i < m; ++i)
            if (w.v[i].own) fit_vertex(w, strip, i);
          // Between the refined anchors; where their lines no longer allow
          // it, the linear placement stays.
          for (std::size_t i = 0; i < m; ++i)
            if (!w.v[i].own) interpolate(w, strip, i, false);
        }
      }
    }
  };
  fit_wedges(false);
  out.timings.push_back({"wedge fits", ms_since(t0)});
  if (refine) {
    t0 = Clock::now();
    fit_wedges(true);
    out.timings.push_back({"wedge refinement", ms_since(t0)});
  }

  // Curved sides: quadratic patches over the two planes (recovery/patches.h).
  if (opt.curved) {
    t0 = Clock::now();
#pragma omp parallel num_threads(threads)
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
          CreaseVertex& cv = w.v[i];
          if (!cv.fitted || cv.near_junction || !cv.own) continue;
          const std::int32_t p = strip.vertices[i];
          const double mu = density[p] > 0 ? density[p] : 1.0;
          Eigen::Vector3d point, dir;
          if (!intersect_planes(cv.planes[0], cv.planes[1], cv.smooth, point, dir, min_angle)) continue;
          // Each side's points: the mixture weights of the two planes over
          // the whole neighborhood, else the bisector's groups.
          const bool soft = mixture && mixture_weights(points, cv.fit_hood(), cv.planes.data(), 2, cv.sigma,
                                                       opt.mixture_outlier, mix);
          if (!soft) regroup_wedge(points, cv.fit_hood(), cv.planes.data(), side.data());
          std::array<QuadraticPatch, 2> patch;
          bool curved = false, ok = true;
          if (soft) {
            // One round of the mixture with the patches' residuals: far from
            // the crease a curved side leaves its plane by more than the noise.
            for (std::size_t g = 0; g < 2 && ok; ++g)
              ok = fit_quadratic_patch(points, cv.fit_hood().data(), cv.fit_hood().size(), cv.planes[g], w.recovered[i],
                                       dir, patch[g], mix[g].data());
            ok = ok && mixture_weights(points, cv.fit_hood(), cv.planes.data(), 2, cv.sigma, opt.mixture_outlier, mix,
                                       patch.data());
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
            ++moved;
          }
        }
        // Between two anchors: each anchor's patches (or its line) place the
        // vertex, which goes between the two places as in the wedge fits.
        for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
          const CreaseVertex& cv = w.v[i];
          if (!cv.fitted || cv.near_junction || cv.own) continue;
          const CreaseVertex& va = w.v[cv.prev_anchor];
          const CreaseVertex& vb = w.v[cv.next_anchor];
          if (!va.curved && !vb.curved) continue;
          const std::int32_t p = strip.vertices[i];
          const double mu = density[p] > 0 ? density[p] : 1.0;
          Eigen::Vector3d x[2], dir;
          bool ok = true;
          for (int e = 0; e < 2 && ok; ++e) {
            const CreaseVertex& anchor = e == 0 ? va : vb;
            ok = line_point(anchor, p, x[e], dir);
            Eigen::Vector3d y;
            if (ok && anchor.curved &&
                intersect_patches(anchor.patch[0], anchor.patch[1], x[e], dir, opt.curved_max_move * mu, min_angle, y))
              x[e] = y;
          }
          if (!ok) continue;
          const double t = cv.next_anchor > cv.prev_anchor ? static_cast<double>(i - cv.prev_anchor) /
                                                                 static_cast<double>(cv.next_anchor - cv.prev_anchor)
                                                           : 0.0;
          w.recovered[i] = (1.0 - t) * x[0] + t * x[1];
          ++moved;
        }
        w.curved = moved;
      }
    }
    out.timings.push_back({"curved sides", ms_since(t0)});
  }

  // Final sides: each neighbor's nearer plane of the fits around it, by
  // weighted majority (the votes above split about the spline point).
  t0 = Clock::now();
#pragma omp parallel num_threads(threads)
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
          const int g = nearest_plane(x, cv.planes.data(), 2, 0.1 * mu);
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
  out.timings.push_back({"sides", ms_since(t0)});

  // --- Gather, in a fixed order ---------------------------------------------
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
  // vertex with a wedge fit of its own besides (choice 27) goes between the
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
  std::unordered_map<std::int32_t, std::size_t> junction_index;
  for (std::size_t j = 0; j < jw.size(); ++j) junction_index[jw[j].point] = j;
  // A junction without a corner fit (two strips of a crease and a spur,
  // say) goes to the mean of its strips' own wedge fits at its point, where
  // they have one (choice 29); else it stays at its detected point.
  std::vector<Eigen::Vector3d> junction_position(jw.size());
  for (std::size_t j = 0; j < jw.size(); ++j) {
    const JunctionWork& jn = jw[j];
    junction_position[j] = jn.fitted ? jn.corner : row(points, jn.point);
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
    if (count > 0) junction_position[j] = sum / count;
    out.corners[j] = junction_position[j];
  }
  // A strip vertex's final position: a junction's corner, else its recovered point.
  const auto final_position = [&](const StripWork& w, const Strip& strip, std::size_t i) {
    const std::int32_t p = strip.vertices[i];
    const auto it = junction_index.find(p);
    if (it != junction_index.end() && (labels[p] & kLabelJunction)) return junction_position[it->second];
    return w.recovered[i];
  };

  // --- Line smoothing (this project's addition to Sec. 4.1) -------------------
  // Each crease point comes from a fit of its own (or between two): local
  // regression along the strip averages the fits' scatter; junctions stay
  // at their corners.
  if (opt.line_window > 0) {
    t0 = Clock::now();
#pragma omp parallel num_threads(threads)
    {
      Points line;
      std::vector<char> fixed;
      std::vector<std::size_t> idx;
      std::vector<double> tt;
#pragma omp for schedule(dynamic, 1)
      for (std::int64_t s = 0; s < S; ++s) {
        StripWork& w = work[static_cast<std::size_t>(s)];
        const Strip& strip = strips[static_cast<std::size_t>(s)];
        const std::size_t m = strip.vertices.size();
        if (!w.crease || m < 3) continue;
        // The data: every vertex but those on a split junction's bridge.
        idx.clear();
        for (std::size_t i = 0; i < m; ++i)
          if (w.bridge.empty() || !w.bridge[i]) idx.push_back(i);
        const std::size_t mm = idx.size();
        if (mm < 3) continue;
        const std::vector<double>& t_all = w.fit.params;
        line.resize(static_cast<Eigen::Index>(mm), 3);
        fixed.assign(mm, 0);
        tt.resize(mm);
        double mu = 0;
        for (std::size_t j = 0; j < mm; ++j) {
          const std::size_t i = idx[j];
          line.row(static_cast<Eigen::Index>(j)) = final_position(w, strip, i).transpose();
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
        if (!(mu > 0)) continue;
        const double period =
            t_all.back() + (points.row(strip.vertices.back()) - points.row(strip.vertices.front())).norm();
        if (strip.closed && !(period > t_all.back() - t_all.front())) continue;
        LineSmoothingOptions lo;
        lo.half_width = opt.line_window * mu;
        lo.robust_iterations = opt.line_robust;
        const Points smoothed = smooth_polyline(line, tt, strip.closed, period, fixed, lo);
        for (std::size_t j = 0; j < mm; ++j)
          if (!fixed[j]) w.recovered[idx[j]] = smoothed.row(static_cast<Eigen::Index>(j)).transpose();
      }
    }
    out.timings.push_back({"line smoothing", ms_since(t0)});
  }
  double rms_sum = 0;
  std::size_t rms_count = 0;
  for (std::int64_t s = 0; s < S; ++s) {
    const Strip& strip = strips[static_cast<std::size_t>(s)];
    StripWork& w = work[static_cast<std::size_t>(s)];
    Points line(static_cast<Eigen::Index>(strip.vertices.size()), 3);
    Points smooth(static_cast<Eigen::Index>(strip.vertices.size()), 3);
    for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
      const std::int32_t p = strip.vertices[i];
      const Eigen::Vector3d r = final_position(w, strip, i);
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
  return out;
}

}  // namespace featline
