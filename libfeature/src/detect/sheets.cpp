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

// The local plane of point v on its own side of a sheet, by consensus over
// its `m` nearest graph neighbors: of the planes through v and two of its 8
// nearest, the one the neighbors fit best with residuals truncated at a
// third of their mean distance, refitted by least squares to v and the
// neighbors within that band. Where the other side of a thin sheet is among
// the neighbors, it holds fewer of them than v's own side, whose plane
// therefore fits best (on exact or mildly noisy data). Returns the
// unit normal (zero when no plane is found) and in `sigma` the noise the
// inliers show about it: their RMS residual, corrected for the plane's
// three fitted degrees of freedom.
Eigen::Vector3d local_normal(const Points& points, const NeighborGraph& graph, std::size_t v, int m,
                             std::vector<std::pair<double, std::int32_t>>& near, std::vector<Eigen::Vector3d>& rel,
                             double& sigma) {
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
  const std::size_t seeds = std::min<std::size_t>(take, 8);
  // MSAC scoring (Torr & Zisserman 2000): the sum of the squared residuals
  // truncated at the band, smallest wins. A plain inlier count would prefer
  // a plane tilted through a line of v's side and a cluster of the other's.
  const double band2 = band * band;
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  double best_cost = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < seeds; ++a)
    for (std::size_t b = a + 1; b < seeds; ++b) {
      Eigen::Vector3d nrm = rel[a].cross(rel[b]);
      const double len = nrm.norm();
      // Nearly collinear seeds define no plane.
      if (!(len > 0.2 * rel[a].norm() * rel[b].norm())) continue;
      nrm /= len;
      double cost = 0;
      for (const Eigen::Vector3d& d : rel) cost += std::min(band2, nrm.dot(d) * nrm.dot(d));
      if (cost < best_cost) best_cost = cost, best = nrm;
    }
  std::size_t best_count = 0;
  for (const Eigen::Vector3d& d : rel) best_count += std::abs(best.dot(d)) <= band ? 1 : 0;
  if (best_count < 2) return Eigen::Vector3d::Zero();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();  // relative to p, which is an inlier
  std::size_t inliers = 1;
  for (const Eigen::Vector3d& d : rel)
    if (std::abs(best.dot(d)) <= band) c += d, ++inliers;
  c /= static_cast<double>(inliers);
  Eigen::Matrix3d cov = c * c.transpose();
  for (const Eigen::Vector3d& d : rel)
    if (std::abs(best.dot(d)) <= band) cov += (d - c) * (d - c).transpose();
  Eigen::Vector3d values;
  Eigen::Matrix3d vectors;
  eigen_symmetric3(cov, values, vectors);
  // A line of inliers has no plane: its two smallest eigenvalues vanish.
  if (!(values(1) > 1e-12 * values(2)) || inliers < 4) return Eigen::Vector3d::Zero();
  sigma = std::sqrt(std::max(values(0), 0.0) / static_cast<double>(inliers - 3));
  return vectors.col(0);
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
#pragma omp for schedule(static)
    for (std::int64_t s = 0; s < m; ++s) {
      const auto k = static_cast<std::size_t>(s);
      normal[k] = local_normal(points, graph, static_cast<std::size_t>(ids[k]), opt.plane_neighbors, near, rel,
                               local_sigma[k]);
    }
  }
  const double cos_parallel = std::cos(opt.parallel_deg * 3.14159265358979323846 / 180.0);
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
