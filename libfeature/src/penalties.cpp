#include "featline/penalties.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "detail/parallel.h"
#include "featline/neighborhoods.h"

namespace featline {
namespace {

constexpr double kTwoPi = 6.283185307179586476925;

double clamp01(double v) { return std::min(1.0, std::max(0.0, v)); }

}  // namespace

void PenaltyOptions::validate() const {
  FEATLINE_CHECK(rings >= 1 && rings <= 16, "rings must lie in [1, 16]");
  FEATLINE_CHECK(kappa_mu_ref > 0, "kappa_mu_ref must be positive");
  FEATLINE_CHECK(threads >= 0, "threads must be >= 0");
}

void eigen_symmetric3(const Eigen::Matrix3d& m, Eigen::Vector3d& values, Eigen::Matrix3d& vectors) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(m);
  values = solver.eigenvalues();
  vectors = solver.eigenvectors();
  const double scale = std::max(m.cwiseAbs().maxCoeff(), 1e-300);
  const double residual = (m * vectors - vectors * values.asDiagonal()).cwiseAbs().maxCoeff();
  const double orthogonality = (vectors.transpose() * vectors - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  // The closed form loses accuracy on nearly repeated eigenvalues; the
  // iterative solver does not.
  if (residual <= 1e-10 * scale && orthogonality <= 1e-10 && values.allFinite()) return;
  solver.compute(m);
  values = solver.eigenvalues();
  vectors = solver.eigenvectors();
}

double largest_angular_gap(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, const Points& points,
                           const std::int32_t* neighbors, std::size_t count) {
  // Any orthonormal basis of the tangent plane.
  const Eigen::Vector3d n = normal.normalized();
  Eigen::Vector3d u = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  u = (u - n * n.dot(u)).normalized();
  const Eigen::Vector3d v = n.cross(u);
  constexpr std::size_t kStack = 512;
  double angle_buf[kStack], lo_buf[kStack], hi_buf[kStack];
  std::vector<double> heap;
  double* angles = angle_buf;
  double* lo = lo_buf;
  double* hi = hi_buf;
  if (count > kStack) {
    heap.resize(3 * count);
    angles = heap.data();
    lo = angles + count;
    hi = lo + count;
  }
  std::size_t m = 0;
  for (std::size_t j = 0; j < count; ++j) {
    const Eigen::Vector3d d = points.row(neighbors[j]).transpose() - center;
    const double x = d.dot(u), y = d.dot(v);
    if (x == 0.0 && y == 0.0) continue;
    const double a = std::atan2(y, x);
    angles[m++] = a < 0 ? a + kTwoPi : a;
  }
  if (m < 2) return kTwoPi;
  // Largest gap in linear time: with m buckets over the circle the largest
  // gap is at least one bucket wide, so it lies between the largest angle of
  // a non-empty bucket and the smallest of the next non-empty one.
  const double width = kTwoPi / static_cast<double>(m);
  for (std::size_t b = 0; b < m; ++b) {
    lo[b] = std::numeric_limits<double>::infinity();
    hi[b] = -std::numeric_limits<double>::infinity();
  }
  for (std::size_t j = 0; j < m; ++j) {
    const std::size_t b = std::min(m - 1, static_cast<std::size_t>(angles[j] / width));
    lo[b] = std::min(lo[b], angles[j]);
    hi[b] = std::max(hi[b], angles[j]);
  }
  double gap = 0.0, first = -1.0, last = -1.0;
  for (std::size_t b = 0; b < m; ++b) {
    if (lo[b] > hi[b]) continue;  // empty
    if (first < 0)
      first = lo[b];
    else
      gap = std::max(gap, lo[b] - last);
    last = hi[b];
  }
  return std::max(gap, first + kTwoPi - last);
}

PointPenalties compute_penalties(const Points& points, const NeighborGraph& graph, const Eigen::VectorXd& density,
                                 const PenaltyOptions& opt) {
  opt.validate();
  const std::size_t n = graph.num_vertices();
  FEATLINE_CHECK(static_cast<std::size_t>(points.rows()) == n && static_cast<std::size_t>(density.size()) == n,
                 "points, graph and density differ in size");
  const auto N = static_cast<Eigen::Index>(n);
  PointPenalties pen;
  pen.normal.resize(N, 3);
  pen.direction.resize(N, 3);
  pen.curvature.resize(N);
  pen.w_kappa.resize(N);
  pen.crease.resize(N);
  pen.border1.resize(N);
  pen.border2.resize(N);
  pen.corner.resize(N);

  const int threads = detail::resolve_threads(opt.threads);
#pragma omp parallel num_threads(threads)
  {
    RingCollector rings(n);
    std::vector<std::int32_t> hood;
#pragma omp for schedule(dynamic, 512)
    for (Eigen::Index i = 0; i < N; ++i) {
      rings.collect(graph, static_cast<std::int32_t>(i), opt.rings, hood);
      const Eigen::Vector3d p = points.row(i).transpose();
      // Eq. (1), (2), about p for precision far from the origin.
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (std::int32_t q : hood) mean += points.row(q).transpose() - p;
      mean /= static_cast<double>(hood.size());
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (std::int32_t q : hood) {
        const Eigen::Vector3d d = points.row(q).transpose() - p - mean;
        cov.noalias() += d * d.transpose();
      }
      cov /= static_cast<double>(hood.size());

      Eigen::Vector3d lambda;
      Eigen::Matrix3d e;
      eigen_symmetric3(cov, lambda, e);
      const double l0 = std::max(lambda[0], 0.0), l1 = std::max(lambda[1], 0.0), l2 = std::max(lambda[2], 0.0);
      pen.normal.row(i) = e.col(0).transpose();
      pen.direction.row(i) = e.col(2).transpose();

      const double mu = density[i];
      const double dist = std::abs(e.col(0).dot(-mean));         // |e0 . (p - c)|
      pen.curvature[i] = mu > 0 ? 2.0 * dist / (mu * mu) : 0.0;  // Eq. (3)
      if (l2 > 0) {
        pen.crease[i] = clamp01(std::max(l1 - l0, std::abs(l2 - (l0 + l1))) / l2);  // Eq. (5)
        pen.border1[i] = clamp01(std::abs(l2 - 2.0 * l1) / l2);                     // Eq. (6)
        pen.corner[i] = clamp01((l2 - l0) / l2);                                    // Eq. (8)
        const double beta = largest_angular_gap(p, e.col(0), points, hood.data() + 1, hood.size() - 1);
        pen.border2[i] = clamp01(1.0 - beta / kTwoPi);  // Eq. (7)
      } else {                                          // coincident neighborhood: nothing to detect
        pen.crease[i] = pen.border1[i] = pen.border2[i] = pen.corner[i] = 1.0;
      }
    }
  }
  if (opt.curvature_scale == CurvatureScale::Spacing) {
    for (Eigen::Index i = 0; i < N; ++i)
      pen.w_kappa[i] = clamp01(1.0 - pen.curvature[i] * density[i] / opt.kappa_mu_ref);
    return pen;
  }
  // Eq. (4). kappa_max is floored at a curvature radius of 100 mu so that a
  // flat cloud's rounding noise is not blown up to a full-scale penalty.
  const double mean_mu = N > 0 ? density.mean() : 0.0;
  const double kappa_floor = mean_mu > 0 ? 1e-2 / mean_mu : 0.0;
  const double kappa_max = N > 0 ? std::max(pen.curvature.maxCoeff(), kappa_floor) : 0.0;
  for (Eigen::Index i = 0; i < N; ++i)
    pen.w_kappa[i] = kappa_max > 0 ? clamp01(1.0 - pen.curvature[i] / kappa_max) : 1.0;
  return pen;
}

}  // namespace featline
