#include "geometry/patches.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace featline {

namespace {

Eigen::Matrix<double, 6, 1> monomials(double a, double b) {
  Eigen::Matrix<double, 6, 1> m;
  m << 1.0, a, b, a * a, a * b, b * b;
  return m;
}

}  // namespace

double QuadraticPatch::value(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d d = x - origin;
  return d.dot(n) - c.dot(monomials(d.dot(u), d.dot(w)));
}

Eigen::Vector3d QuadraticPatch::gradient(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d d = x - origin;
  const double a = d.dot(u), b = d.dot(w);
  const double ha = c[1] + 2.0 * c[3] * a + c[4] * b;
  const double hb = c[2] + c[4] * a + 2.0 * c[5] * b;
  return n - ha * u - hb * w;
}

Eigen::Vector3d QuadraticPatch::project(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d d = x - origin;
  const double a = d.dot(u), b = d.dot(w);
  return origin + a * u + b * w + c.dot(monomials(a, b)) * n;
}

Eigen::Vector2d QuadraticPatch::principal_curvatures() const {
  // Shape operator of a graph z = h(a, b) at the origin: I^-1 II with
  // I = [1 + ha^2, ha hb; ha hb, 1 + hb^2], II = Hessian / sqrt(1 + ha^2 + hb^2).
  const double ha = c[1], hb = c[2];
  Eigen::Matrix2d first, second;
  first << 1 + ha * ha, ha * hb, ha * hb, 1 + hb * hb;
  second << 2 * c[3], c[4], c[4], 2 * c[5];
  second /= std::sqrt(1 + ha * ha + hb * hb);
  const Eigen::Matrix2d shape = first.inverse() * second;
  // Real eigenvalues of the (self-adjoint in I) shape operator.
  const double tr = shape.trace(), det = shape.determinant();
  const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
  return Eigen::Vector2d(0.5 * tr - disc, 0.5 * tr + disc);
}

bool fit_quadratic_patch(const Points& points, const std::int32_t* ids, std::size_t count, const Plane& plane,
                         const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, QuadraticPatch& patch,
                         const double* weights) {
  const auto weight = [&](std::size_t j) { return weights != nullptr ? weights[j] : 1.0; };
  std::size_t positive = 0;
  double total = 0.0;
  for (std::size_t j = 0; j < count; ++j) {
    positive += weight(j) > 0.0 ? 1 : 0;
    total += weight(j);
  }
  if (positive < 12 || !(total > 0.0)) return false;
  QuadraticPatch p;
  p.n = plane.normal.normalized();
  p.origin = origin - p.n * plane.signed_distance(origin);
  p.u = direction - p.n * p.n.dot(direction);
  if (!(p.u.norm() > 1e-9)) return false;
  p.u.normalize();
  p.w = p.n.cross(p.u);
  // Coordinates scaled by the largest in-plane offset, for conditioning.
  double scale = 0.0;
  for (std::size_t j = 0; j < count; ++j) {
    if (!(weight(j) > 0.0)) continue;
    const Eigen::Vector3d d = points.row(ids[j]).transpose() - p.origin;
    const double a = d.dot(p.u), b = d.dot(p.w);
    scale = std::max(scale, a * a + b * b);
  }
  scale = std::sqrt(scale);
  if (!(scale > 0.0)) return false;
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
  for (std::size_t j = 0; j < count; ++j) {
    if (weight(j) == 0.0) continue;  // adds nothing
    const Eigen::Vector3d d = points.row(ids[j]).transpose() - p.origin;
    const Eigen::Matrix<double, 6, 1> m = monomials(d.dot(p.u) / scale, d.dot(p.w) / scale);
    const Eigen::Matrix<double, 6, 1> wm = weight(j) * m;
    for (int c = 0; c < 6; ++c)
      for (int r = c; r < 6; ++r) ata(r, c) += wm[r] * m[c];
    atb += wm * (d.dot(p.n) / scale);
  }
  for (int c = 0; c < 6; ++c)
    for (int r = c + 1; r < 6; ++r) ata(c, r) = ata(r, c);
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(ata);
  const Eigen::VectorXd diag = ldlt.vectorD();
  if (ldlt.info() != Eigen::Success || !(diag.minCoeff() > 1e-9 * diag.maxCoeff())) return false;
  const Eigen::Matrix<double, 6, 1> cs = ldlt.solve(atb);
  // Back to unscaled coordinates: h = scale * H(a / scale, b / scale).
  p.c << cs[0] * scale, cs[1], cs[2], cs[3] / scale, cs[4] / scale, cs[5] / scale;
  if (!p.c.allFinite()) return false;
  double ss = 0.0;
  for (std::size_t j = 0; j < count; ++j) {
    if (weight(j) == 0.0) continue;
    const double r = p.value(points.row(ids[j]).transpose());
    ss += weight(j) * r * r;
  }
  p.rms = std::sqrt(ss / total);
  patch = p;
  return true;
}

bool intersect_patches(const QuadraticPatch& a, const QuadraticPatch& b, const Eigen::Vector3d& start,
                       const Eigen::Vector3d& direction, double max_move, double min_angle, Eigen::Vector3d& point) {
  const Eigen::Vector3d t = direction.normalized();
  Eigen::Vector3d x = start;
  for (int iter = 0; iter < 12; ++iter) {
    const Eigen::Vector3d ga = a.gradient(x), gb = b.gradient(x);
    Eigen::Matrix3d jac;
    jac.row(0) = ga.transpose();
    jac.row(1) = gb.transpose();
    jac.row(2) = t.transpose();
    const Eigen::Vector3d f(a.value(x), b.value(x), (x - start).dot(t));
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(jac);
    if (!lu.isInvertible()) return false;
    const Eigen::Vector3d step = lu.solve(f);
    x -= step;
    if (!x.allFinite() || (x - start).norm() > max_move) return false;
    if (step.norm() <= 1e-9 * max_move) break;
  }
  if (std::abs(a.value(x)) > 1e-6 * max_move || std::abs(b.value(x)) > 1e-6 * max_move) return false;
  const Eigen::Vector3d na = a.gradient(x).normalized(), nb = b.gradient(x).normalized();
  if (line_angle(na, nb) < min_angle) return false;
  point = x;
  return true;
}

}  // namespace featline
