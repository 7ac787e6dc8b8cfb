#include "featline/noise.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "detail/parallel.h"
#include "featline/neighborhoods.h"

namespace featline {

NoiseEstimate estimate_noise(const Points& points, const NeighborGraph& graph, const Eigen::VectorXd& density,
                             int stride, int threads, int rings) {
  const std::size_t n = static_cast<std::size_t>(points.rows());
  FEATLINE_CHECK(graph.num_vertices() == n && static_cast<std::size_t>(density.size()) == n,
                 "points, graph and density differ in size");
  FEATLINE_CHECK(stride >= 1, "stride must be >= 1");
  FEATLINE_CHECK(rings >= 1 && rings <= 16, "rings must lie in [1, 16]");
  const std::size_t m = (n + static_cast<std::size_t>(stride) - 1) / static_cast<std::size_t>(stride);
  std::vector<double> ratio(m, -1.0);
#pragma omp parallel num_threads(detail::resolve_threads(threads))
  {
    RingCollector collector(rings > 1 ? n : 0);
    std::vector<std::int32_t> hood;
#pragma omp for schedule(static)
    for (std::int64_t s = 0; s < static_cast<std::int64_t>(m); ++s) {
      const std::size_t i = static_cast<std::size_t>(s) * static_cast<std::size_t>(stride);
      const double mu = density[static_cast<Eigen::Index>(i)];
      if (!(mu > 0)) continue;
      collector.collect(graph, static_cast<std::int32_t>(i), rings, hood);  // the point first
      const Eigen::Vector3d p = points.row(static_cast<Eigen::Index>(i)).transpose();
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const std::int32_t q : hood) mean += points.row(q).transpose() - p;
      mean /= static_cast<double>(hood.size());
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (const std::int32_t q : hood) {
        const Eigen::Vector3d d = points.row(q).transpose() - p - mean;
        cov.noalias() += d * d.transpose();
      }
      cov /= static_cast<double>(hood.size());
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(cov, Eigen::EigenvaluesOnly);
      ratio[static_cast<std::size_t>(s)] = std::sqrt(std::max(0.0, es.eigenvalues()[0])) / mu;
    }
  }
  ratio.erase(std::remove(ratio.begin(), ratio.end(), -1.0), ratio.end());
  NoiseEstimate est;
  est.samples = ratio.size();
  if (ratio.empty()) return est;
  const auto mid = ratio.begin() + static_cast<std::ptrdiff_t>(ratio.size() / 2);
  std::nth_element(ratio.begin(), mid, ratio.end());
  est.sigma = *mid;
  return est;
}

AutoParameters choose_parameters(const NoiseEstimate& noise, GraphKind graph) {
  const bool sparse = graph == GraphKind::Delaunay;
  const double unit = sparse ? 1.0 / 0.74 : 1.0;  // the graph's mu against the kNN graph's
  AutoParameters p;
  if (noise.sigma < 0.15 * unit) {
    p.regime = "clean";
    if (sparse) p.tau = 1.2;
  } else if (noise.sigma < 0.35 * unit) {
    p.regime = "noisy";
    p.rings = 3;
    p.tau = 0.9;
    p.bridge_hops = 0;
    p.recovery_rings = 4;
    p.junction_rings = 6;
    p.grow_rings = 8;
    p.widest_rings = 12;
    p.fit_stride = 8;
    p.grow_tolerance = 1.0;
    p.mixture_iterations = 3;
  } else {
    p.regime = "very noisy";
    p.rings = 4;
    p.tau = 0.75;
    p.bridge_hops = 0;
    p.recovery_rings = 6;
    p.junction_rings = 9;
    p.grow_rings = 12;
    p.widest_rings = 18;
    p.fit_stride = 8;
    p.mixture_iterations = 3;
  }
  if (sparse) {
    if (p.regime != "clean") ++p.rings;
    ++p.recovery_rings;
    ++p.junction_rings;
    if (p.grow_rings > 0) ++p.grow_rings;
    if (p.widest_rings > 0) ++p.widest_rings;
  }
  p.loss_scale = std::max(0.5, 3.0 * noise.sigma);
  return p;
}

}  // namespace featline
