#include "featline/penalties.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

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

namespace {

// Monotone stand-in for atan2 on [0, 4): cheap to sort by.
double pseudo_angle(double x, double y) {
  const double t = y / (std::abs(x) + std::abs(y));
  return x >= 0 ? (y >= 0 ? t : 4.0 + t) : 2.0 - t;
}

}  // namespace

double largest_angular_gap(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, const Points& points,
                           const std::int32_t* neighbors, std::size_t count) {
  // Any orthonormal basis of the tangent plane.
  const Eigen::Vector3d n = normal.normalized();
  Eigen::Vector3d u = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  u = (u - n * n.dot(u)).normalized();
  const Eigen::Vector3d v = n.cross(u);
  struct Dir {
    double key, x, y;
  };
  Dir buf[512];
  std::vector<Dir> heap;
  Dir* dirs = buf;
  if (count > 512) {
    heap.resize(count);
    dirs = heap.data();
  }
  std::size_t m = 0;
  for (std::size_t j = 0; j < count; ++j) {
    const Eigen::Vector3d d = points.row(neighbors[j]).transpose() - center;
    const double x = d.dot(u), y = d.dot(v);
    if (x == 0.0 && y == 0.0) continue;
    dirs[m++] = {pseudo_angle(x, y), x, y};
  }
  if (m < 2) return kTwoPi;
  std::sort(dirs, dirs + m, [](const Dir& a, const Dir& b) { return a.key < b.key; });
  // The pseudo-angle distorts gaps by less than a factor 2, so only gaps at
  // least half the largest pseudo-gap need their true angle.
  auto pseudo_gap = [&](std::size_t j) {
    return j == 0 ? dirs[0].key + 4.0 - dirs[m - 1].key : dirs[j].key - dirs[j - 1].key;
  };
  double largest_pseudo = 0.0;
  for (std::size_t j = 0; j < m; ++j) largest_pseudo = std::max(largest_pseudo, pseudo_gap(j));
  double gap = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    if (pseudo_gap(j) < 0.5 * largest_pseudo) continue;
    const Dir& a = dirs[j == 0 ? m - 1 : j - 1];
    const Dir& b = dirs[j];
    double g = std::atan2(a.x * b.y - a.y * b.x, a.x * b.x + a.y * b.y);
    if (g < 0 || (j == 0 && g == 0 && pseudo_gap(0) > 2.0)) g += kTwoPi;
    gap = std::max(gap, g);
  }
  return gap;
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
