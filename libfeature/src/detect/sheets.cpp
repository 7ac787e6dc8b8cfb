#include "detect/sheets.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include "detail/parallel.h"
#include "detect/neighborhoods.h"
#include "detect/penalties.h"

namespace featline {

void SheetOptions::validate() const {
  FEATLINE_CHECK(plane_neighbors >= 3 && plane_neighbors <= 64, "sheet plane_neighbors must lie in [3, 64]");
  FEATLINE_CHECK(sheet_neighbors >= 6 && sheet_neighbors <= 256, "sheet sheet_neighbors must lie in [6, 256]");
  FEATLINE_CHECK(quick_neighbors >= 3 && quick_neighbors <= 64, "sheet quick_neighbors must lie in [3, 64]");
  FEATLINE_CHECK(parallel_deg > 0 && parallel_deg < 90, "sheet parallel_deg must lie in (0, 90)");
  FEATLINE_CHECK(offset_mu >= 0 && std::isfinite(offset_mu), "sheet offset_mu must be finite and >= 0");
  FEATLINE_CHECK(noise_factor >= 0 && std::isfinite(noise_factor), "sheet noise_factor must be finite and >= 0");
  FEATLINE_CHECK(separation > 0 && std::isfinite(separation), "sheet separation must be finite and > 0");
  FEATLINE_CHECK(min_slope >= 0 && min_slope < 1, "sheet min_slope must lie in [0, 1)");
  FEATLINE_CHECK(normal_agreement > 0 && normal_agreement <= 1, "sheet normal_agreement must lie in (0, 1]");
  FEATLINE_CHECK(threads >= 0, "threads must be >= 0");
}

namespace {

// The squared distance from v to each of its graph neighbors, with the
// neighbor's id (the pairs order by distance, ties by id).
void neighbor_distances(const Points& points, const NeighborGraph& graph, std::size_t v,
                        std::vector<std::pair<double, std::int32_t>>& near) {
  near.clear();
  const Eigen::RowVector3d p = points.row(static_cast<Eigen::Index>(v));
  for (const std::int32_t* j = graph.begin(v); j != graph.end(v); ++j)
    near.emplace_back((points.row(*j) - p).squaredNorm(), *j);
}

// The buffers of one thread's plane fits.
struct Scratch {
  explicit Scratch(std::size_t num_vertices) : rings(num_vertices) {}
  RingCollector rings;
  std::vector<std::int32_t> ring;
  std::vector<std::pair<double, std::int32_t>> near;
  std::vector<Eigen::Vector3d> rel;
  std::vector<double> off, sorted, dev;
};

// The signed offset of the other side of a sheet among offsets `off` along
// a candidate normal: the sign of the larger set of offsets beyond the band,
// at their mean (0: none beyond the band).
double other_side(const std::vector<double>& off, double band) {
  double pos = 0, neg = 0, np = 0, nn = 0;  // branch-free: the offsets are noisy
  for (double x : off) {
    const double up = x > band ? 1.0 : 0.0, down = x < -band ? 1.0 : 0.0;
    pos += up * x, np += up;
    neg += down * x, nn += down;
  }
  if (np == 0 && nn == 0) return 0;
  return np >= nn ? pos / np : neg / nn;
}

// The best split of sorted values into a lower and an upper run, each of
// at least `min_size` values (1D 2-means: the least within-run sum of
// squares, exact over every cut), with each run's mean and deviation.
struct TwoRuns {
  bool found = false;
  double cut = 0;  ///< between the two runs
  double lo_mean = 0, hi_mean = 0, lo_sd = 0, hi_sd = 0;
  double lo_median = 0, hi_median = 0, lo_mad = 0, hi_mad = 0;  ///< robust: median, 1.4826 x median absolute deviation
};

TwoRuns two_runs(const std::vector<double>& sorted, std::size_t min_size, std::vector<double>& dev) {
  TwoRuns best;
  const std::size_t n = sorted.size();
  if (n < 2 * min_size) return best;
  double total = 0, total2 = 0;
  for (double x : sorted) total += x, total2 += x * x;
  double sum = 0, sum2 = 0, best_ss = std::numeric_limits<double>::infinity();
  std::size_t best_k = 0;
  for (std::size_t k = 1; k + min_size <= n; ++k) {
    sum += sorted[k - 1], sum2 += sorted[k - 1] * sorted[k - 1];
    if (k < min_size) continue;
    const double lo = static_cast<double>(k), hi = static_cast<double>(n - k);
    const double ss = (sum2 - sum * sum / lo) + ((total2 - sum2) - (total - sum) * (total - sum) / hi);
    if (ss < best_ss) best_ss = ss, best_k = k;
  }
  if (best_k == 0) return best;
  auto stats = [&](std::size_t b, std::size_t e, double& mean, double& sd) {
    double s = 0;
    for (std::size_t i = b; i < e; ++i) s += sorted[i];
    mean = s / static_cast<double>(e - b);
    double q = 0;
    for (std::size_t i = b; i < e; ++i) q += (sorted[i] - mean) * (sorted[i] - mean);
    sd = std::sqrt(q / static_cast<double>(e - b - 1));
  };
  stats(0, best_k, best.lo_mean, best.lo_sd);
  stats(best_k, n, best.hi_mean, best.hi_sd);
  auto robust = [&](std::size_t b, std::size_t e, double& median, double& mad) {
    const std::size_t m = e - b;
    median = m % 2 ? sorted[b + m / 2] : 0.5 * (sorted[b + m / 2 - 1] + sorted[b + m / 2]);
    dev.clear();
    for (std::size_t i = b; i < e; ++i) dev.push_back(std::abs(sorted[i] - median));
    std::nth_element(dev.begin(), dev.begin() + static_cast<std::ptrdiff_t>(m / 2), dev.end());
    mad = 1.4826 * dev[m / 2];
  };
  robust(0, best_k, best.lo_median, best.lo_mad);
  robust(best_k, n, best.hi_median, best.hi_mad);
  best.cut = 0.5 * (sorted[best_k - 1] + sorted[best_k]);
  best.found = true;
  return best;
}

// Calls score(normal) on each candidate normal of a plane through v: the
// given `candidates`, or the normals of the planes through v and two of the
// first 8 offsets `rel` (its nearest, in order).
template <class Score>
void for_each_candidate(const std::vector<Eigen::Vector3d>& rel, const std::vector<Eigen::Vector3d>* candidates,
                        Score&& score) {
  if (candidates) {
    for (const Eigen::Vector3d& nrm : *candidates) score(nrm);
    return;
  }
  const std::size_t seeds = std::min<std::size_t>(rel.size(), 8);
  for (std::size_t a = 0; a < seeds; ++a)
    for (std::size_t b = a + 1; b < seeds; ++b) {
      const Eigen::Vector3d nrm = rel[a].cross(rel[b]);
      const double len = nrm.norm();
      // Nearly collinear seeds define no plane.
      if (len > 0.2 * rel[a].norm() * rel[b].norm()) score(nrm / len);
    }
}

// The least-squares normal of two parallel planes: the points whose offset
// `off[a]` side() puts on plane 1 (with v, at the origin) or plane 2 (0:
// neither), each plane about its own centroid. Updates `nrm` (kept on the
// side of the given one) and the centroids and counts; false where the
// inliers span no plane.
template <class Side>
bool fit_two_planes(const std::vector<Eigen::Vector3d>& rel, const std::vector<double>& off, Side&& side,
                    Eigen::Vector3d& nrm, Eigen::Vector3d& c1, Eigen::Vector3d& c2, std::size_t& n1,
                    std::size_t& n2) {
  const std::size_t take = rel.size();
  c1 = c2 = Eigen::Vector3d::Zero();
  n1 = 1, n2 = 0;
  for (std::size_t a = 0; a < take; ++a) {
    const int s = side(off[a]);
    if (s == 1) c1 += rel[a], ++n1;
    else if (s == 2) c2 += rel[a], ++n2;
  }
  c1 /= static_cast<double>(n1);
  if (n2 > 0) c2 /= static_cast<double>(n2);
  Eigen::Matrix3d cov = c1 * c1.transpose();
  for (std::size_t a = 0; a < take; ++a) {
    const int s = side(off[a]);
    if (s == 1) cov += (rel[a] - c1) * (rel[a] - c1).transpose();
    else if (s == 2) cov += (rel[a] - c2) * (rel[a] - c2).transpose();
  }
  Eigen::Vector3d values;
  Eigen::Matrix3d vectors;
  eigen_symmetric3(cov, values, vectors);
  // A line of inliers has no plane: its two smallest eigenvalues vanish.
  if (!(values(1) > 1e-12 * values(2)) || n1 < 3 || n1 + n2 < 4) return false;
  nrm = vectors.col(0).dot(nrm) < 0 ? Eigen::Vector3d(-vectors.col(0)) : Eigen::Vector3d(vectors.col(0));
  return true;
}

// The noise about the own plane (normal `nrm` through `own_c`, relative to
// v): the residuals of v and the points within 1.25 bands of it, whichever
// plane they joined, RMS corrected for the plane's three fitted degrees of
// freedom. The band truncates the noise's tails, and the planes refined on
// it fit them closer than a plane through v does: the residuals within the
// band alone read the noise low, and a noisy surface lost edges to the cut.
// The other side of a sheet the cut is for lies beyond (about 3 bands off on
// a plate 1 mu thick). False with fewer than 4 such points.
bool own_noise(const std::vector<Eigen::Vector3d>& rel, const Eigen::Vector3d& nrm, const Eigen::Vector3d& own_c,
               double band, double& sigma) {
  double ss = nrm.dot(own_c) * nrm.dot(own_c);  // v's own residual
  std::size_t in_band = 1;
  for (const Eigen::Vector3d& d : rel) {
    const double x = nrm.dot(d - own_c);
    if (std::abs(x) <= 1.25 * band) ss += x * x, ++in_band;
  }
  if (in_band < 4) return false;
  sigma = std::sqrt(ss / static_cast<double>(in_band - 3));
  return true;
}

// The local plane of point v on its own side of a sheet, by consensus over
// its `m` nearest graph neighbors under a model of two parallel planes: v's
// own side through v, and the other side of a thin sheet, if any, parallel
// to it at the mean offset of the neighbors beyond the band (a third of
// their mean distance). Each neighbor's residual is its distance to the
// nearer plane, truncated at the band (MSAC scoring, Torr & Zisserman 2000);
// the candidate normals are those of the planes through v and two of its 8
// nearest, or `candidates` when given. A single plane's consensus needs v's
// side to hold most of the neighbors: where the other side holds as many
// (a sparse patch of v's side), a plane tilted through both sides fits best.
// Under the two planes the true normal fits the neighbors of both sides. The
// winner is refined by least squares: each neighbor joins the plane it lies
// within the band of, and the normal is the least eigenvector of the
// covariance of both sides, each about its own centroid (three times). Returns the
// unit normal (zero when no plane is found) and in `sigma` the noise the own
// side's inliers show about it (RMS residual, corrected for the plane's
// three fitted degrees of freedom).
Eigen::Vector3d ring_plane(const Points& points, const NeighborGraph& graph, std::size_t v, int m,
                           const std::vector<Eigen::Vector3d>* candidates,
                           std::vector<std::pair<double, std::int32_t>>& near, std::vector<Eigen::Vector3d>& rel,
                           std::vector<double>& off, double& sigma) {
  sigma = 0;
  neighbor_distances(points, graph, v, near);
  const Eigen::Vector3d p = points.row(static_cast<Eigen::Index>(v)).transpose();
  const std::size_t take = std::min(near.size(), static_cast<std::size_t>(m));
  if (take < 3) return Eigen::Vector3d::Zero();
  // Ties by id: the same neighbors whatever the order of the CSR row.
  std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(take), near.end());
  rel.clear();
  double mean_dist = 0;
  for (std::size_t a = 0; a < take; ++a) {
    rel.push_back(points.row(near[a].second).transpose() - p);
    mean_dist += std::sqrt(near[a].first);
  }
  const double band = mean_dist / static_cast<double>(take) / 3.0;
  const double band2 = band * band;
  off.resize(take);
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  double best_cost = std::numeric_limits<double>::infinity();
  auto score = [&](const Eigen::Vector3d& nrm) {
    for (std::size_t a = 0; a < take; ++a) off[a] = nrm.dot(rel[a]);
    const double t = other_side(off, band);
    double cost = 0;
    for (double x : off) cost += std::min({band2, x * x, (x - t) * (x - t)});
    if (cost < best_cost) best_cost = cost, best = nrm;
  };
  for_each_candidate(rel, candidates, score);
  if (best.isZero()) return best;
  Eigen::Vector3d nrm = best;
  double shift = 0, t = 0;  // the own plane's and the other plane's offsets along nrm
  Eigen::Vector3d own_c = Eigen::Vector3d::Zero();
  std::size_t own = 0;
  for (int it = 0; it < 3; ++it) {
    for (std::size_t a = 0; a < take; ++a) off[a] = nrm.dot(rel[a]) - shift;
    if (it == 0) t = other_side(off, band);
    // Which plane each neighbor joins: 1 own, 2 other, 0 neither.
    auto side = [&](double x) {
      const double d0 = std::abs(x), d1 = t != 0 ? std::abs(x - t) : std::numeric_limits<double>::infinity();
      return d0 <= d1 ? (d0 <= band ? 1 : 0) : (d1 <= band ? 2 : 0);
    };
    Eigen::Vector3d c1, c2;  // v, at 0, is on its own side
    std::size_t n1 = 0, n2 = 0;
    if (!fit_two_planes(rel, off, side, nrm, c1, c2, n1, n2)) return Eigen::Vector3d::Zero();
    shift = nrm.dot(c1);
    t = n2 > 0 ? nrm.dot(c2) - shift : 0;
    if (std::abs(t) < band) t = 0;
    own_c = c1;
    own = n1;
  }
  if (own < 4 || !own_noise(rel, nrm, own_c, band, sigma)) return Eigen::Vector3d::Zero();
  return nrm;
}

// The local planes at a point v: its own side's, and the other side's of a
// thin sheet when its neighbors show one.
struct SidePlanes {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< unit; zero: no plane
  double shift = 0;  ///< the own plane's offset from v along `normal`
  double other = 0;  ///< the other side's plane's offset from the own plane (0: none)
  double sigma = 0;  ///< the noise of the own side about its plane
};

// The planes of point v, by consensus over the opt.sheet_neighbors nearest
// points of its graph 2-ring under a model of two parallel planes: v's own
// side, and the other side of a thin sheet, if any.
// - First (without `candidates`), whether a sheet may show at all: along
//   the least-squares normal of the points (a sheet's sides share it) their
//   offsets split into two runs at least 0.7 `separation` deviations apart
//   (below). Where they do not, no plane (zero normal): most flagged points
//   of a noisy surface end here, and take their 1-ring's plane (ring_plane).
// - Candidates: the normals of the planes through v and two of its 8
//   nearest, or `candidates` when given, scored by MSAC (Torr & Zisserman
//   2000): a point's residual is its distance to the nearer of the own plane
//   (through the mean of v and the points within the band of it: v's own
//   noise would tilt a plane through v) and the other plane (at the mean
//   offset of the points beyond the band, on the side holding more of them),
//   truncated at the band (a third of the mean distance of the 13 nearest).
//   A single plane's consensus needs v's side to hold most of the points:
//   where the other side holds as many, a plane tilted through both sides
//   fits best; under two planes the true normal fits both sides. The 2-ring
//   gives the consensus three times v's own neighbors: with the 13 nearest,
//   noise of a sixth of a plate's thickness let a tilted plane score best at
//   half its points.
// - Refinement, three times: the points' offsets along the normal split
//   into two runs at their best 1D 2-means cut. The runs are a sheet's two
//   sides when the sheet is evident: their means lie `separation`
//   deviations (the larger run's) apart (noise alone splits about 2.7
//   deviations apart, and the other face of a crease spreads its run wide);
//   v lies within 3 robust deviations (1.4826 median absolute deviations)
//   of its own run's median (a point between the planes, on the narrow rim
//   face of a plate, has no sheet of its own); at most 1 point in 20 lies
//   that far off both runs (the rim face's points, a step's riser); and at
//   most 1 in 20 lies in the gap, the middle fifth between the runs' means
//   (points scattered through a volume split anywhere without one).
//   Each point joins the plane of its run when within 3 deviations of the
//   run's mean; without a sheet, the own plane takes the points within the
//   band. The normal is the least eigenvector of the covariance of both
//   sides, each about its own centroid.
// - The other side lies under v: its centroid is off v's foot by at most
//   0.7 of its points' spread about it, along the plane (RMS). A step's
//   lower plane lies to one side of v; a sheet's other side surrounds it.
// The noise is the RMS residual of the points within 1.25 bands of the own
// plane, corrected for the plane's three fitted degrees of freedom (own_noise).
// SidePlanes::other is 0 where the sheet is not evident.
SidePlanes sheet_planes(const Points& points, const NeighborGraph& graph, std::size_t v, const SheetOptions& opt,
                        const std::vector<Eigen::Vector3d>* candidates, Scratch& scratch) {
  SidePlanes out;
  auto& near = scratch.near;
  auto& rel = scratch.rel;
  auto& off = scratch.off;
  auto& sorted = scratch.sorted;
  const int m = opt.sheet_neighbors;
  const double separation = opt.separation;
  // v's 2-ring (v first) and each point's squared distance to v.
  scratch.rings.collect(graph, static_cast<std::int32_t>(v), 2, scratch.ring);
  const Eigen::Vector3d p = points.row(static_cast<Eigen::Index>(v)).transpose();
  near.clear();
  for (std::size_t a = 1; a < scratch.ring.size(); ++a)
    near.emplace_back((points.row(scratch.ring[a]).transpose() - p).squaredNorm(), scratch.ring[a]);
  const std::size_t take = std::min(near.size(), static_cast<std::size_t>(m));
  if (take < 3) return out;
  // The `take` nearest, the 13 nearest among them, and the 8 nearest of
  // those in order; ties by id: the same points whatever the order of the
  // CSR rows.
  const std::size_t scale = std::min<std::size_t>(take, 13);
  const auto first = near.begin();
  const auto at = [&](std::size_t i) { return first + static_cast<std::ptrdiff_t>(i); };
  if (take < near.size()) std::nth_element(first, at(take - 1), near.end());
  if (scale < take) std::nth_element(first, at(scale - 1), at(take));
  std::partial_sort(first, at(std::min<std::size_t>(scale, 8)), at(scale));
  rel.clear();
  double mean_dist = 0;
  for (std::size_t a = 0; a < take; ++a) {
    rel.push_back(points.row(near[a].second).transpose() - p);
    if (a < scale) mean_dist += std::sqrt(near[a].first);
  }
  const double band = mean_dist / static_cast<double>(scale) / 3.0;
  const double band2 = band * band;
  off.resize(take);
  if (!candidates) {
    // Whether a sheet may show: along the least-squares normal of the
    // points (both sides of a sheet share it), their offsets split in two
    // runs nearly `separation` deviations apart. Where they do not (most
    // points of a noisy surface that the flagging let through), v's plane
    // is its 1-ring's, a single side's (ring_plane).
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& d : rel) c += d;
    c /= static_cast<double>(take + 1);
    Eigen::Matrix3d cov = c * c.transpose();
    for (const Eigen::Vector3d& d : rel) cov += (d - c) * (d - c).transpose();
    Eigen::Vector3d values;
    Eigen::Matrix3d vectors;
    eigen_symmetric3(cov, values, vectors);
    sorted.clear();
    for (const Eigen::Vector3d& d : rel) sorted.push_back(vectors.col(0).dot(d));
    sorted.push_back(0.0);  // v
    std::sort(sorted.begin(), sorted.end());
    const TwoRuns runs = two_runs(sorted, 3, scratch.dev);
    if (!(runs.found && runs.hi_mean - runs.lo_mean >= 0.7 * separation * std::max(runs.lo_sd, runs.hi_sd)))
      return out;
  }
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  double best_cost = std::numeric_limits<double>::infinity();
  auto score = [&](const Eigen::Vector3d& nrm) {
    for (std::size_t a = 0; a < take; ++a) off[a] = nrm.dot(rel[a]);
    // The own plane: through the mean of v and the points within the band
    // of it (twice, from the plane through v).
    double s = 0;
    for (int it = 0; it < 2; ++it) {
      double sum = 0, count = 1;
      for (double x : off) {
        const double in = std::abs(x - s) <= band ? 1.0 : 0.0;
        sum += in * x, count += in;
      }
      s = sum / count;
    }
    for (double& x : off) x -= s;
    const double t = other_side(off, band);
    double cost = s * s;  // v's own residual
    for (double x : off) cost += std::min({band2, x * x, (x - t) * (x - t)});
    if (cost < best_cost) best_cost = cost, best = nrm;
  };
  for_each_candidate(rel, candidates, score);
  if (best.isZero()) return out;
  Eigen::Vector3d nrm = best;
  double shift = 0, t = 0;  // the own plane's and the other plane's offsets along nrm
  Eigen::Vector3d own_c = Eigen::Vector3d::Zero(), other_c = Eigen::Vector3d::Zero();
  std::size_t own = 0;
  bool evident = false;
  double other_spread = 0;
  for (int it = 0; it < 3; ++it) {
    for (std::size_t a = 0; a < take; ++a) off[a] = nrm.dot(rel[a]) - shift;
    sorted.assign(off.begin(), off.end());
    sorted.push_back(-shift);  // v
    std::sort(sorted.begin(), sorted.end());
    const TwoRuns runs = two_runs(sorted, 3, scratch.dev);
    evident = runs.found && runs.hi_mean - runs.lo_mean >= separation * std::max(runs.lo_sd, runs.hi_sd);
    double cut = 0, own_mean = 0, other_mean = 0, reach = 0;
    bool own_low = true;
    if (evident) {
      cut = runs.cut;
      own_low = -shift < cut;
      own_mean = own_low ? runs.lo_mean : runs.hi_mean;
      other_mean = own_low ? runs.hi_mean : runs.lo_mean;
      reach = 3.0 * std::max({runs.lo_sd, runs.hi_sd, 0.02 * band});
      const double own_median = own_low ? runs.lo_median : runs.hi_median;
      const double other_median = own_low ? runs.hi_median : runs.lo_median;
      // The robust reaches; a floor for exact planes, whose deviations vanish.
      const double own_reach = 3.0 * std::max(own_low ? runs.lo_mad : runs.hi_mad, 0.02 * band);
      const double other_reach = 3.0 * std::max(own_low ? runs.hi_mad : runs.lo_mad, 0.02 * band);
      // The gap between the sides: the middle fifth between the runs' means.
      const double mid = 0.5 * (runs.lo_mean + runs.hi_mean), gap = 0.1 * (runs.hi_mean - runs.lo_mean);
      std::size_t stray = 0, between = 0;
      for (double x : off) {
        if (std::abs(x - own_median) > own_reach && std::abs(x - other_median) > other_reach) ++stray;
        if (std::abs(x - mid) < gap) ++between;
      }
      if (std::abs(-shift - own_median) > own_reach || 20 * stray > take || 20 * between > take) evident = false;
    }
    // Which plane each point joins: 1 own, 2 other, 0 neither. Without a
    // sheet, the own plane's band.
    auto side = [&](double x) {
      if (!evident) return std::abs(x) <= band ? 1 : 0;
      if ((x < cut) == own_low) return std::abs(x - own_mean) <= reach ? 1 : 0;
      return std::abs(x - other_mean) <= reach ? 2 : 0;
    };
    Eigen::Vector3d c1, c2;  // v is on its own side
    std::size_t n1 = 0, n2 = 0;
    if (!fit_two_planes(rel, off, side, nrm, c1, c2, n1, n2)) return out;
    shift = nrm.dot(c1);
    t = n2 >= 3 ? nrm.dot(c2) - shift : 0;
    own_c = c1;
    other_c = c2;
    other_spread = 0;
    if (n2 > 0) {
      double spread = 0;
      for (std::size_t a = 0; a < take; ++a)
        if (side(off[a]) == 2) {
          const Eigen::Vector3d d = rel[a] - c2;
          spread += (d - nrm.dot(d) * nrm).squaredNorm();
        }
      other_spread = std::sqrt(spread / static_cast<double>(n2));
    }
    own = n1;
  }
  if (own < 4 || !own_noise(rel, nrm, own_c, band, out.sigma)) return out;
  out.normal = nrm;
  out.shift = shift;
  // The other side lies under v (its centroid relative to v, along the plane).
  const Eigen::Vector3d lateral = other_c - nrm.dot(other_c) * nrm;
  if (evident && t != 0 && lateral.norm() <= 0.7 * other_spread) out.other = t;
  return out;
}

// Whether v may have a neighbor on another sheet: the least-squares plane of
// v and its `quick` nearest neighbors (a cheap plane of v's own side where
// the other side is farther than those) has some graph neighbor of v off it
// by more than `offset_mu` mu_v and by more than `min_slope` of the edge
// (the cut's noise bound needs the consensus planes; the fit's own residual is no
// bound: the other side may be among those few neighbors). A point that is
// not flagged keeps all its edges: every neighbor lies near its plane, so
// no edge of it crosses to another side.
bool near_other_side(const Points& points, const NeighborGraph& graph, const Eigen::VectorXd& density, std::size_t v,
                     int quick, const SheetOptions& opt,
                     std::vector<std::pair<double, std::int32_t>>& near) {
  neighbor_distances(points, graph, v, near);
  const Eigen::Vector3d p = points.row(static_cast<Eigen::Index>(v)).transpose();
  const std::size_t take = std::min(near.size(), static_cast<std::size_t>(quick));
  if (take < 3) return false;
  // The `take` nearest as a set (the pairs are distinct, so the set is unique).
  std::nth_element(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(take - 1), near.end());
  Eigen::Vector3d c = Eigen::Vector3d::Zero();  // relative to p
  for (std::size_t a = 0; a < take; ++a) c += points.row(near[a].second).transpose() - p;
  c /= static_cast<double>(take + 1);
  Eigen::Matrix3d cov = c * c.transpose();
  for (std::size_t a = 0; a < take; ++a) {
    const Eigen::Vector3d d = points.row(near[a].second).transpose() - p - c;
    cov += d * d.transpose();
  }
  // A rough plane suffices here: the closed form, unchecked.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(cov);
  const Eigen::Vector3d nrm = solver.eigenvectors().col(0);
  if (!nrm.allFinite()) return true;
  const double limit = opt.offset_mu * density(static_cast<Eigen::Index>(v));
  const double slope2 = opt.min_slope * opt.min_slope;
  for (const auto& [d2, j] : near) {
    const double off = std::abs(nrm.dot(points.row(j).transpose() - p - c));
    if (off > limit && off * off > slope2 * d2) return true;
  }
  return false;
}

}  // namespace

std::size_t separate_sheets(const Points& points, NeighborGraph& graph, const Eigen::VectorXd& density,
                            const SheetOptions& opt) {
  opt.validate();
  const std::size_t n = graph.num_vertices();
  FEATLINE_CHECK(static_cast<std::size_t>(points.rows()) == n && static_cast<std::size_t>(density.size()) == n,
                 "separate_sheets: points, graph and density differ in size");
  const int team = detail::resolve_threads(opt.threads);
  // The points that may neighbor another side; only their edges can go.
  std::vector<std::uint8_t> flagged(n, 0);
#pragma omp parallel num_threads(team)
  {
    std::vector<std::pair<double, std::int32_t>> near;
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i)
      flagged[static_cast<std::size_t>(i)] =
          near_other_side(points, graph, density, static_cast<std::size_t>(i), opt.quick_neighbors, opt,
                          near);
  }
  std::vector<std::int32_t> slot(n, -1), ids;
  for (std::size_t v = 0; v < n; ++v)
    if (flagged[v]) {
      slot[v] = static_cast<std::int32_t>(ids.size());
      ids.push_back(static_cast<std::int32_t>(v));
    }
  const auto m = static_cast<std::int64_t>(ids.size());
  // Their consensus planes.
  std::vector<SidePlanes> planes(ids.size());
#pragma omp parallel num_threads(team)
  {
    Scratch scratch(n);
#pragma omp for schedule(static)
    for (std::int64_t s = 0; s < m; ++s) {
      const auto k = static_cast<std::size_t>(s);
      planes[k] = sheet_planes(points, graph, static_cast<std::size_t>(ids[k]), opt, nullptr, scratch);
    }
  }
  // A sheet is a surface: the points of its sides see it, not v alone. v
  // keeps the planes of its 2-ring where they show a sheet evident and at
  // least a quarter of its flagged neighbors see one too; alone, a split is
  // chance (some direction splits most scattered sets: the paper's random
  // cube, points through a shell). Every other point takes its 1-ring's
  // plane (ring_plane), as before the 2-ring: the 2-ring's single plane
  // next to a sheet (on the narrow rim face of a plate) let the noise bound
  // cut the rim apart. One pass over the first planes: the result does not
  // depend on the order.
  {
    std::vector<std::uint8_t> alone(ids.size(), 0);
#pragma omp parallel for num_threads(team) schedule(static)
    for (std::int64_t s = 0; s < m; ++s) {
      const auto k = static_cast<std::size_t>(s);
      if (planes[k].other == 0) {
        alone[k] = 1;
        continue;
      }
      const auto v = static_cast<std::size_t>(ids[k]);
      std::size_t seen = 0, near_flagged = 0;
      for (const std::int32_t* j = graph.begin(v); j != graph.end(v); ++j) {
        const std::int32_t b = slot[static_cast<std::size_t>(*j)];
        if (b < 0) continue;
        ++near_flagged;
        seen += planes[static_cast<std::size_t>(b)].other != 0;
      }
      alone[k] = 4 * seen < near_flagged;
    }
#pragma omp parallel num_threads(team)
    {
      Scratch scratch(n);
#pragma omp for schedule(static)
      for (std::int64_t s = 0; s < m; ++s) {
        const auto k = static_cast<std::size_t>(s);
        if (!alone[k]) continue;
        SidePlanes single;
        single.normal = ring_plane(points, graph, static_cast<std::size_t>(ids[k]), opt.plane_neighbors, nullptr,
                                   scratch.near, scratch.rel, scratch.off, single.sigma);
        planes[k] = single;
      }
    }
  }
  const double cos_parallel = std::cos(opt.parallel_deg * 3.14159265358979323846 / 180.0);
  // The planes of a sheet's two sides share their normal's direction, so the
  // neighbors' normals vote on v's: where the principal axis of its flagged
  // neighbors' (and its own) normal tensor holds `normal_agreement` of the
  // tensor's trace, v's planes may be fitted again from that axis (noise
  // lets the consensus of the few seeds through v settle on a tilted plane;
  // the axis averages the neighbors' planes, which come from other seeds).
  // Where v shows no sheet but a neighbor does, the 2-ring's planes from
  // the axis replace v's when they show the sheet evident; where v's normal
  // is off the axis by more than parallel_deg, the 1-ring's plane from the
  // axis replaces it otherwise. One pass, reading the first planes only:
  // the result does not depend on the order.
  std::vector<SidePlanes> voted = planes;
#pragma omp parallel num_threads(team)
  {
    Scratch scratch(n);
    std::vector<Eigen::Vector3d> axis(1);
#pragma omp for schedule(static)
    for (std::int64_t s = 0; s < m; ++s) {
      const auto k = static_cast<std::size_t>(s);
      const auto v = static_cast<std::size_t>(ids[k]);
      const Eigen::Vector3d& own = planes[k].normal;
      Eigen::Matrix3d tensor = own * own.transpose();
      bool sheet = planes[k].other != 0;
      for (const std::int32_t* j = graph.begin(v); j != graph.end(v); ++j) {
        const std::int32_t b = slot[static_cast<std::size_t>(*j)];
        if (b < 0) continue;
        const Eigen::Vector3d& nb = planes[static_cast<std::size_t>(b)].normal;
        tensor += nb * nb.transpose();
        sheet = sheet || planes[static_cast<std::size_t>(b)].other != 0;
      }
      const double trace = tensor.trace();
      if (!(trace > 0)) continue;
      Eigen::Vector3d values;
      Eigen::Matrix3d vectors;
      eigen_symmetric3(tensor, values, vectors);
      if (values(2) < opt.normal_agreement * trace) continue;
      axis[0] = vectors.col(2);
      const bool off_axis = own.isZero() || std::abs(own.dot(axis[0])) < cos_parallel;
      if (sheet && planes[k].other == 0) {
        const SidePlanes refit = sheet_planes(points, graph, v, opt, &axis, scratch);
        if (!refit.normal.isZero() && refit.other != 0) {
          voted[k] = refit;
          continue;
        }
      }
      if (!off_axis) continue;
      SidePlanes refit;
      refit.normal =
          ring_plane(points, graph, v, opt.plane_neighbors, &axis, scratch.near, scratch.rel, scratch.off, refit.sigma);
      if (!refit.normal.isZero()) voted[k] = refit;
    }
  }
  planes = std::move(voted);
  // Whether point q lies nearer the other side's plane of the point with
  // planes `s` at `p` than its own plane.
  auto on_other_side = [](const SidePlanes& s, const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    if (s.other == 0) return false;
    const double x = s.normal.dot(q - p) - s.shift;
    return std::abs(x - s.other) < std::abs(x);
  };
  // Whether the edge v-j joins two sides of a sheet. Symmetric in v and j.
  auto across = [&](std::size_t v, std::int32_t j) {
    const std::int32_t a = slot[v], b = slot[static_cast<std::size_t>(j)];
    if (a < 0 || b < 0) return false;
    const SidePlanes& pa = planes[static_cast<std::size_t>(a)];
    const SidePlanes& pb = planes[static_cast<std::size_t>(b)];
    const Eigen::Vector3d& na = pa.normal;
    const Eigen::Vector3d& nb = pb.normal;
    if (na.isZero() || nb.isZero() || std::abs(na.dot(nb)) < cos_parallel) return false;
    const Eigen::Vector3d pv = points.row(static_cast<Eigen::Index>(v)).transpose();
    const Eigen::Vector3d pj = points.row(j).transpose();
    const Eigen::Vector3d d = pj - pv;
    const double off = std::min(std::abs(na.dot(d)), std::abs(nb.dot(d)));
    if (!(off > opt.offset_mu * std::min(density(static_cast<Eigen::Index>(v)), density(j))) ||
        !(off > opt.min_slope * d.norm()))
      return false;
    // Beyond the noise: far off the planes, or, where both ends see a sheet
    // evident (sheet_planes), each end nearer the other's other side than
    // its own: the sides of a sheet only a few noise deviations apart.
    if (off > opt.noise_factor * std::max(pa.sigma, pb.sigma)) return true;
    return on_other_side(pa, pv, pj) && on_other_side(pb, pj, pv);
  };
  std::vector<std::int64_t> kept(n + 1, 0);
#pragma omp parallel for num_threads(team) schedule(static)
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i) {
    const auto v = static_cast<std::size_t>(i);
    std::int64_t k = graph.degree(v);
    if (flagged[v])
      for (const std::int32_t* j = graph.begin(v); j != graph.end(v); ++j) k -= across(v, *j) ? 1 : 0;
    kept[v + 1] = k;
  }
  std::partial_sum(kept.begin(), kept.end(), kept.begin());
  const auto cut = static_cast<std::size_t>(static_cast<std::int64_t>(graph.targets.size()) - kept[n]) / 2;
  if (cut == 0) return 0;
  std::vector<std::int32_t> targets(static_cast<std::size_t>(kept[n]));
#pragma omp parallel for num_threads(team) schedule(static)
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i) {
    const auto v = static_cast<std::size_t>(i);
    std::int32_t* out = targets.data() + kept[v];
    if (!flagged[v]) {
      std::copy(graph.begin(v), graph.end(v), out);
      continue;
    }
    for (const std::int32_t* j = graph.begin(v); j != graph.end(v); ++j)
      if (!across(v, *j)) *out++ = *j;
  }
  graph.offsets = std::move(kept);
  graph.targets = std::move(targets);
  return cut;
}

}  // namespace featline
