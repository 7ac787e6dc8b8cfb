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
#include "detect/penalties.h"

namespace featline {

void SheetOptions::validate() const {
  FEATLINE_CHECK(plane_neighbors >= 3 && plane_neighbors <= 64, "sheet plane_neighbors must lie in [3, 64]");
  FEATLINE_CHECK(quick_neighbors >= 3 && quick_neighbors <= 64, "sheet quick_neighbors must lie in [3, 64]");
  FEATLINE_CHECK(parallel_deg > 0 && parallel_deg < 90, "sheet parallel_deg must lie in (0, 90)");
  FEATLINE_CHECK(offset_mu >= 0 && std::isfinite(offset_mu), "sheet offset_mu must be finite and >= 0");
  FEATLINE_CHECK(noise_factor >= 0 && std::isfinite(noise_factor), "sheet noise_factor must be finite and >= 0");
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

// The signed offset of the other side of a sheet among offsets `off` along
// a candidate normal: the sign of the larger set of offsets beyond the band,
// at their mean (0: none beyond the band).
double other_side(const std::vector<double>& off, double band) {
  double pos = 0, neg = 0;
  int np = 0, nn = 0;
  for (double x : off) {
    if (x > band) pos += x, ++np;
    else if (x < -band) neg += x, ++nn;
  }
  if (np == 0 && nn == 0) return 0;
  return np >= nn ? pos / np : neg / nn;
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
Eigen::Vector3d local_normal(const Points& points, const NeighborGraph& graph, std::size_t v, int m,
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
  if (candidates) {
    for (const Eigen::Vector3d& nrm : *candidates) score(nrm);
  } else {
    const std::size_t seeds = std::min<std::size_t>(take, 8);
    for (std::size_t a = 0; a < seeds; ++a)
      for (std::size_t b = a + 1; b < seeds; ++b) {
        const Eigen::Vector3d nrm = rel[a].cross(rel[b]);
        const double len = nrm.norm();
        // Nearly collinear seeds define no plane.
        if (len > 0.2 * rel[a].norm() * rel[b].norm()) score(nrm / len);
      }
  }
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
    Eigen::Vector3d c1 = Eigen::Vector3d::Zero(), c2 = Eigen::Vector3d::Zero();  // v, at 0, is on its own side
    std::size_t n1 = 1, n2 = 0;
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
    if (!(values(1) > 1e-12 * values(2)) || n1 < 3 || n1 + n2 < 4) return Eigen::Vector3d::Zero();
    nrm = vectors.col(0).dot(nrm) < 0 ? Eigen::Vector3d(-vectors.col(0)) : Eigen::Vector3d(vectors.col(0));
    shift = nrm.dot(c1);
    t = n2 > 0 ? nrm.dot(c2) - shift : 0;
    if (std::abs(t) < band) t = 0;
    own_c = c1;
    own = n1;
  }
  // The noise: the residuals of the neighbors within 1.25 bands of the own
  // plane, whichever plane they joined. The band truncates the noise's
  // tails, and the planes refined on it fit them closer than a plane through
  // v does: the residuals within the band alone read the noise low, and a
  // noisy surface lost edges to the cut. The other side of a sheet the cut
  // is for lies beyond (about 3 bands off on a plate 1 mu thick).
  double ss = nrm.dot(own_c) * nrm.dot(own_c);  // v's own residual
  std::size_t in_band = 1;
  for (const Eigen::Vector3d& d : rel) {
    const double x = nrm.dot(d - own_c);
    if (std::abs(x) <= 1.25 * band) ss += x * x, ++in_band;
  }
  if (own < 4 || in_band < 4) return Eigen::Vector3d::Zero();
  sigma = std::sqrt(ss / static_cast<double>(in_band - 3));
  return nrm;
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
  std::vector<Eigen::Vector3d> normal(ids.size());
  std::vector<double> local_sigma(ids.size(), 0.0);
#pragma omp parallel num_threads(team)
  {
    std::vector<std::pair<double, std::int32_t>> near;
    std::vector<Eigen::Vector3d> rel;
    std::vector<double> off;
#pragma omp for schedule(static)
    for (std::int64_t s = 0; s < m; ++s) {
      const auto k = static_cast<std::size_t>(s);
      normal[k] = local_normal(points, graph, static_cast<std::size_t>(ids[k]), opt.plane_neighbors, nullptr, near,
                               rel, off, local_sigma[k]);
    }
  }
  const double cos_parallel = std::cos(opt.parallel_deg * 3.14159265358979323846 / 180.0);
  // The planes of a sheet's two sides share their normal's direction, so the
  // neighbors' normals vote on v's: where v's normal is off the principal
  // axis of its flagged neighbors' (and its own) normal tensor by more than
  // parallel_deg and that axis holds `normal_agreement` of the tensor's
  // trace, v's plane is fitted again from that axis (noise lets the
  // consensus of the few seeds through v settle on a tilted plane; the
  // neighbors' planes come from other seeds). One pass, reading the first
  // planes only: the result does not depend on the order.
  std::vector<Eigen::Vector3d> voted = normal;
  std::vector<double> voted_sigma = local_sigma;
#pragma omp parallel num_threads(team)
  {
    std::vector<std::pair<double, std::int32_t>> near;
    std::vector<Eigen::Vector3d> rel, axis(1);
    std::vector<double> off;
#pragma omp for schedule(static)
    for (std::int64_t s = 0; s < m; ++s) {
      const auto k = static_cast<std::size_t>(s);
      const auto v = static_cast<std::size_t>(ids[k]);
      Eigen::Matrix3d tensor = normal[k] * normal[k].transpose();
      for (const std::int32_t* j = graph.begin(v); j != graph.end(v); ++j) {
        const std::int32_t b = slot[static_cast<std::size_t>(*j)];
        if (b >= 0) tensor += normal[static_cast<std::size_t>(b)] * normal[static_cast<std::size_t>(b)].transpose();
      }
      const double trace = tensor.trace();
      if (!(trace > 0)) continue;
      Eigen::Vector3d values;
      Eigen::Matrix3d vectors;
      eigen_symmetric3(tensor, values, vectors);
      if (values(2) < opt.normal_agreement * trace) continue;
      if (!normal[k].isZero() && std::abs(normal[k].dot(vectors.col(2))) >= cos_parallel) continue;
      axis[0] = vectors.col(2);
      double sg = 0;
      const Eigen::Vector3d nrm = local_normal(points, graph, v, opt.plane_neighbors, &axis, near, rel, off, sg);
      if (!nrm.isZero()) voted[k] = nrm, voted_sigma[k] = sg;
    }
  }
  normal = std::move(voted);
  local_sigma = std::move(voted_sigma);
  // Whether the edge v-j joins two sides of a sheet. Symmetric in v and j.
  auto across = [&](std::size_t v, std::int32_t j) {
    const std::int32_t a = slot[v], b = slot[static_cast<std::size_t>(j)];
    if (a < 0 || b < 0) return false;
    const Eigen::Vector3d& na = normal[static_cast<std::size_t>(a)];
    const Eigen::Vector3d& nb = normal[static_cast<std::size_t>(b)];
    if (na.isZero() || nb.isZero() || std::abs(na.dot(nb)) < cos_parallel) return false;
    const Eigen::Vector3d d = points.row(j).transpose() - points.row(static_cast<Eigen::Index>(v)).transpose();
    const double off = std::min(std::abs(na.dot(d)), std::abs(nb.dot(d)));
    const double noise =
        std::max(local_sigma[static_cast<std::size_t>(a)], local_sigma[static_cast<std::size_t>(b)]);
    const double limit =
        std::max(opt.offset_mu * std::min(density(static_cast<Eigen::Index>(v)), density(j)), opt.noise_factor * noise);
    return off > limit && off > opt.min_slope * d.norm();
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
