#include "detect/noise.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "detail/parallel.h"
#include "detect/neighborhoods.h"
#include "featline/extract.h"

namespace featline {

namespace {

// Median over lower quartile of the points' sqrt(lambda_0) / mu on noisy
// planes, spheres and cubes: 1.16-1.20 on the kNN graph's 1-rings for noise
// from 0.05 to 1 spacing (the spread of a 14-point fit's residual), 1.18-1.28
// on the Delaunay graph's 2-rings.
constexpr double kMedianPerQuartile = 1.18;
constexpr double kMedianPerQuartileRings = 1.22;

}  // namespace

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
  // The lower quartile, scaled to the median of a surface without features:
  // creases, corners, small features and sheets only raise a point's ratio,
  // and on a part made of them (narrow faces, thin walls) they are more than
  // half of the points, so the median would take their value, not the noise.
  const auto quartile = ratio.begin() + static_cast<std::ptrdiff_t>(ratio.size() / 4);
  std::nth_element(ratio.begin(), quartile, ratio.end());
  est.sigma = (rings > 1 ? kMedianPerQuartileRings : kMedianPerQuartile) * *quartile;
  return est;
}

namespace {

// A row's values, in the order of the report's parameters.
AutoParameters row(const char* regime, int rings, double tau, int bridge_hops, int recovery_rings, int junction_rings,
                   int grow_rings, int widest_rings, int fit_stride, double grow_tolerance, int mixture_iterations) {
  AutoParameters p;
  p.regime = regime;
  p.rings = rings;
  p.alpha = 0.5;
  p.tau = tau;
  p.bridge_hops = bridge_hops;
  p.recovery_rings = recovery_rings;
  p.junction_rings = junction_rings;
  p.grow_rings = grow_rings;
  p.widest_rings = widest_rings;
  p.fit_stride = fit_stride;
  p.grow_tolerance = grow_tolerance;
  p.mixture_iterations = mixture_iterations;
  p.loss_scale = 0.5;
  return p;
}

// The Delaunay graph's mu against the kNN graph's on the same cloud.
constexpr double kDelaunayUnit = 1.0 / 0.74;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Share of the clean row's noise bound up to which its tau holds unchanged.
constexpr double kTauRampStart = 2.0 / 3.0;

}  // namespace

const std::vector<AutoChoice>& auto_choices() {
  //                                            rings tau  bridge rec junc grow widest stride grow_tol mixture
  static const std::vector<AutoChoice> table = {
      {GraphKind::Knn, 0.15, row("clean", 2, 1.1, 2, 3, 4, 0, 0, 4, 0.3, 0)},
      {GraphKind::Knn, 0.35, row("noisy", 3, 0.9, 0, 4, 6, 8, 12, 8, 1.0, 3)},
      {GraphKind::Knn, kInf, row("very noisy", 4, 0.75, 0, 6, 9, 12, 18, 8, 0.3, 3)},
      {GraphKind::Delaunay, 0.15 * kDelaunayUnit, row("clean", 2, 1.2, 2, 4, 5, 0, 0, 4, 0.3, 0)},
      {GraphKind::Delaunay, 0.35 * kDelaunayUnit, row("noisy", 4, 0.9, 0, 5, 7, 9, 13, 8, 1.0, 3)},
      {GraphKind::Delaunay, kInf, row("very noisy", 5, 0.75, 0, 7, 10, 13, 19, 8, 0.3, 3)},
  };
  return table;
}

const std::vector<AutoField>& auto_fields() {
  static const std::vector<AutoField> fields = {
      {"rings", "--rings", true, [](const AutoParameters& p) { return double(p.rings); }},
      {"alpha", "--alpha", false, [](const AutoParameters& p) { return p.alpha; }},
      {"tau", "--tau", false, [](const AutoParameters& p) { return p.tau; }},
      {"bridge", "--bridge", true, [](const AutoParameters& p) { return double(p.bridge_hops); }},
      {"recovery_rings", "--recovery-rings", true, [](const AutoParameters& p) { return double(p.recovery_rings); }},
      {"junction_rings", "--junction-rings", true, [](const AutoParameters& p) { return double(p.junction_rings); }},
      {"grow_rings", "--grow-rings", true, [](const AutoParameters& p) { return double(p.grow_rings); }},
      {"widest_rings", "--widest-rings", true, [](const AutoParameters& p) { return double(p.widest_rings); }},
      {"fit_stride", "--fit-stride", true, [](const AutoParameters& p) { return double(p.fit_stride); }},
      {"grow_tolerance", "--grow-tolerance", false, [](const AutoParameters& p) { return p.grow_tolerance; }},
      {"mixture", "--mixture", true, [](const AutoParameters& p) { return double(p.mixture_iterations); }},
      {"loss_scale", "--loss-scale", false, [](const AutoParameters& p) { return p.loss_scale; }},
  };
  return fields;
}

AutoParameters choose_parameters(const NoiseEstimate& noise, GraphKind graph) {
  const AutoChoice* chosen = nullptr;
  const AutoChoice* next = nullptr;
  double lower = 0.0;  // the chosen row's lowest estimate
  for (const AutoChoice& c : auto_choices()) {
    if (c.graph != graph) continue;
    if (chosen && noise.sigma < chosen->sigma_below) {
      next = &c;
      break;
    }
    if (chosen) lower = chosen->sigma_below;
    chosen = &c;
  }
  FEATLINE_CHECK(chosen != nullptr, "no automatic choices for this graph kind");
  AutoParameters p = chosen->values;
  // The clean row's tolerance falls to the noisy row's over the upper third
  // of the clean estimates: there the noise's share of the curvature and
  // crease penalties (Sec. 3.1) brings face edges under the clean tau, and
  // their trees join the creases as false strips and spurs.
  if (next && lower == 0.0 && std::isfinite(noise.sigma)) {
    const double start = kTauRampStart * chosen->sigma_below;
    const double t = std::clamp((noise.sigma - start) / (chosen->sigma_below - start), 0.0, 1.0);
    p.tau = chosen->values.tau + t * (next->values.tau - chosen->values.tau);
  }
  p.loss_scale = std::max(p.loss_scale, kLossScalePerSigma * noise.sigma);
  return p;
}

std::string auto_choices_markdown() {
  std::ostringstream os;
  os << "| graph | regime | noise below |";
  for (const AutoField& f : auto_fields()) os << ' ' << f.flag << " |";
  os << "\n|---|---|---|";
  for (std::size_t i = 0; i < auto_fields().size(); ++i) os << "---|";
  os << '\n';
  for (const AutoChoice& c : auto_choices()) {
    os << "| " << (c.graph == GraphKind::Delaunay ? "delaunay" : "knn") << " | " << c.values.regime << " | ";
    if (std::isinf(c.sigma_below))
      os << '-';
    else
      os << std::setprecision(3) << c.sigma_below;
    os << " |";
    for (const AutoField& f : auto_fields()) {
      os << ' ' << std::setprecision(6) << f.get(c.values);
      if (std::string(f.key) == "loss_scale") os << " or " << kLossScalePerSigma << " x noise, the larger";
      os << " |";
    }
    os << '\n';
  }
  return os.str();
}

}  // namespace featline
