#include "detect/penalties.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "detail/parallel.h"
#include "detect/neighborhoods.h"

namespace featline {
namespace {

constexpr double kTwoPi = 6.283185307179586476925;
constexpr double kPi = 3.1415926535897932385;

double clamp01(double v) { return std::min(1.0, std::max(0.0, v)); }

// Polar angles in [0, 2 pi) of the points (x[j], y[j]), none at the
// origin: an odd degree-11 polynomial for atan on [0, 1] (near-minimax,
// |error| < 2e-6 rad) and octant folding, without branches so that the loop
// vectorizes; several times faster than std::atan2. An AVX2 copy is chosen
// at load time where the CPU has it: element-wise operations without FMA,
// so both copies give the same bits.
__attribute__((target_clones("avx2", "default"))) void polar_angles(const double* __restrict x,
                                                                    const double* __restrict y, std::size_t m,
                                                                    double* __restrict angle) {
  constexpr double kHalfPi = 1.5707963267948966192;
#pragma omp simd
  for (std::size_t j = 0; j < m; ++j) {
    const double ax = std::abs(x[j]), ay = std::abs(y[j]);
    const double t = std::min(ax, ay) / std::max(ax, ay);
    const double s = t * t;
    double a = t * (0.99997721971882048 +
                    s * (-0.33262283378005042 +
                         s * (0.19354039031965467 +
                              s * (-0.11642648839503954 + s * (0.052647340095616765 + s * -0.011719126877673184)))));
    // Octant folding by 0/1 factors: a -> c - a where a condition holds.
    a += static_cast<double>(ay > ax) * (kHalfPi - 2.0 * a);
    a += static_cast<double>(x[j] < 0) * (kPi - 2.0 * a);
    a += static_cast<double>(y[j] < 0) * (kTwoPi - 2.0 * a);
    angle[j] = a * static_cast<double>(a < kTwoPi);
  }
}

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

// Eq. (7)'s beta from the offsets d_j = q_j - p (rows of `offsets`, any
// stride); `scratch` holds 5 * count doubles. With `depth` set, also the
// largest offset of a neighbor toward the middle of that gap (0 when none
// lies on the gap's side): how far the cloud reaches beyond p in the
// direction in which p looks like a border point.
double angular_gap_of_offsets(const double* offsets, std::size_t stride, std::size_t count,
                              const Eigen::Vector3d& normal, double* scratch, double* depth = nullptr) {
  // Any orthonormal basis of the tangent plane.
  const Eigen::Vector3d n = normal.normalized();
  Eigen::Vector3d u = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  u = (u - n * n.dot(u)).normalized();
  const Eigen::Vector3d v = n.cross(u);
  double* xs = scratch;
  double* ys = xs + count;
  double* angles = ys + count;
  double* lo = angles + count;
  double* hi = lo + count;
  std::size_t m = 0;
  for (std::size_t j = 0; j < count; ++j) {
    const double* d = offsets + j * stride;
    const double x = d[0] * u.x() + d[1] * u.y() + d[2] * u.z();
    const double y = d[0] * v.x() + d[1] * v.y() + d[2] * v.z();
    xs[m] = x;
    ys[m] = y;
    m += (x != 0.0 || y != 0.0) ? 1 : 0;
  }
  if (depth) *depth = 0.0;
  if (m < 2) return kTwoPi;
  polar_angles(xs, ys, m, angles);
  // Largest gap in linear time: with m buckets over the circle the largest
  // gap is at least one bucket wide, so it lies between the largest angle of
  // a non-empty bucket and the smallest of the next non-empty one.
  const double buckets_per_radian = static_cast<double>(m) / kTwoPi;
  for (std::size_t b = 0; b < m; ++b) {
    lo[b] = std::numeric_limits<double>::infinity();
    hi[b] = -std::numeric_limits<double>::infinity();
  }
  double first = std::numeric_limits<double>::infinity(), last = -first;
  for (std::size_t j = 0; j < m; ++j) {
    const std::size_t b = std::min(m - 1, static_cast<std::size_t>(angles[j] * buckets_per_radian));
    lo[b] = std::min(lo[b], angles[j]);
    hi[b] = std::max(hi[b], angles[j]);
    first = std::min(first, angles[j]);
    last = std::max(last, angles[j]);
  }
  // Without branches: an empty bucket (lo = inf, hi = -inf) offers
  // min(lo, hi) - before = -inf and leaves the running largest angle as it is.
  double gap = 0.0, before = first;
  if (!depth) {
    for (std::size_t b = 0; b < m; ++b) {
      gap = std::max(gap, std::min(lo[b], hi[b]) - before);
      before = std::max(before, hi[b]);
    }
    return std::max(gap, first + kTwoPi - last);
  }
  double start = last;  // the gap's first angle
  gap = first + kTwoPi - last;
  for (std::size_t b = 0; b < m; ++b) {
    const double g = std::min(lo[b], hi[b]) - before;
    if (g > gap) {
      gap = g;
      start = before;
    }
    before = std::max(before, hi[b]);
  }
  const double mid = start + 0.5 * gap;
  const double ox = std::cos(mid), oy = std::sin(mid);
  double reach = 0.0;
  for (std::size_t j = 0; j < m; ++j) reach = std::max(reach, xs[j] * ox + ys[j] * oy);
  *depth = reach;
  return gap;
}

}  // namespace

double largest_angular_gap(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, const Points& points,
                           const std::int32_t* neighbors, std::size_t count) {
  std::vector<double> offsets(3 * count), scratch(5 * count);
  for (std::size_t j = 0; j < count; ++j)
    for (int c = 0; c < 3; ++c) offsets[3 * j + static_cast<std::size_t>(c)] = points(neighbors[j], c) - center[c];
  return angular_gap_of_offsets(offsets.data(), 3, count, normal, scratch.data());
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
  pen.border_depth.resize(N);
  pen.corner.resize(N);

  const int threads = detail::resolve_threads(opt.threads);
#pragma omp parallel num_threads(threads)
  {
    RingCollector rings(n);
    std::vector<std::int32_t> hood;
    std::vector<double> offsets, scratch;  // offsets: one row of x y z per neighbor
#pragma omp for schedule(dynamic, 512)
    for (Eigen::Index i = 0; i < N; ++i) {
      rings.collect(graph, static_cast<std::int32_t>(i), opt.rings, hood);
      const std::size_t count = hood.size();
      if (offsets.size() < 3 * count) {
        offsets.resize(3 * count);
        scratch.resize(5 * count);
      }
      // Eq. (1), (2), about p for precision far from the origin.
      const double px = points(i, 0), py = points(i, 1), pz = points(i, 2);
      double sx = 0, sy = 0, sz = 0;
      for (std::size_t j = 0; j < count; ++j) {
        const auto q = static_cast<Eigen::Index>(hood[j]);
        double* d = offsets.data() + 3 * j;
        d[0] = points(q, 0) - px;
        d[1] = points(q, 1) - py;
        d[2] = points(q, 2) - pz;
        sx += d[0];
        sy += d[1];
        sz += d[2];
      }
      const double inv = 1.0 / static_cast<double>(count);
      const Eigen::Vector3d mean(sx * inv, sy * inv, sz * inv);
      double cxx = 0, cxy = 0, cxz = 0, cyy = 0, cyz = 0, czz = 0;
      for (std::size_t j = 0; j < count; ++j) {
        const double* d = offsets.data() + 3 * j;
        const double x = d[0] - mean.x(), y = d[1] - mean.y(), z = d[2] - mean.z();
        cxx += x * x;
        cxy += x * y;
        cxz += x * z;
        cyy += y * y;
        cyz += y * z;
        czz += z * z;
      }
      Eigen::Matrix3d cov;
      cov << cxx, cxy, cxz, cxy, cyy, cyz, cxz, cyz, czz;
      cov *= inv;

      Eigen::Vector3d lambda;
      Eigen::Matrix3d e;
      eigen_symmetric3(cov, lambda, e);
      const double l0 = std::max(lambda[0], 0.0), l1 = std::max(lambda[1], 0.0), l2 = std::max(lambda[2], 0.0);
      pen.normal.row(i) = e.col(0).transpose();
      pen.direction.row(i) = e.col(2).transpose();

      const double mu = density[i];
      const double dist = std::abs(e.col(0).dot(-mean));  // |e0 . (p - c)|
      // mu * mu underflows for spacings under about 1e-154; dividing twice
      // keeps kappa finite there.
      const double mu2 = mu * mu;
      const bool tiny = mu2 < std::numeric_limits<double>::min();
      pen.curvature[i] = mu > 0 ? (tiny ? 2.0 * (dist / mu) / mu : 2.0 * dist / mu2) : 0.0;  // Eq. (3)
      if (opt.curvature_scale == CurvatureScale::Spacing)
        pen.w_kappa[i] = clamp01(1.0 - pen.curvature[i] * density[i] / opt.kappa_mu_ref);
      if (l2 > 0) {
        pen.crease[i] = clamp01(std::max(l1 - l0, std::abs(l2 - (l0 + l1))) / l2);  // Eq. (5)
        // Eq. (6) reads a half-disc from the ellipse's shape alone, and an
        // anisotropic sampling (scan rows) has that shape everywhere. A
        // half-disc also has its centroid 4 R / (3 pi) inside the border (R =
        // 2 sqrt(l2), the half-disc's radius): where the centroid lies on p,
        // the point is inside the surface whatever the ellipse.
        const Eigen::Vector3d shift = mean - e.col(0) * e.col(0).dot(mean);
        const double half_disc_shift = 8.0 / (3.0 * kPi) * std::sqrt(l2);
        const double centered = clamp01(1.0 - 3.0 * shift.norm() / half_disc_shift);
        pen.border1[i] = std::max(clamp01(std::abs(l2 - 2.0 * l1) / l2), centered);  // Eq. (6)
        pen.corner[i] = clamp01((l2 - l0) / l2);                                    // Eq. (8)
        double reach = 0.0;
        const double beta =
            angular_gap_of_offsets(offsets.data() + 3, 3, count - 1, e.col(0), scratch.data(), &reach);
        pen.border2[i] = clamp01(1.0 - beta / kTwoPi);  // Eq. (7)
        pen.border_depth[i] = mu > 0 ? reach / mu : 0.0;
      } else {                                          // coincident neighborhood: nothing to detect
        pen.crease[i] = pen.border1[i] = pen.border2[i] = pen.corner[i] = 1.0;
        pen.border_depth[i] = 0.0;
      }
    }
  }
  if (opt.curvature_scale == CurvatureScale::Spacing) return pen;  // w_kappa is set in the loop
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
