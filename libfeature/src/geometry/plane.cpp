#include "geometry/plane.h"

#include <Eigen/Geometry>
#include <cassert>
#include <cmath>

#include "detect/penalties.h"

namespace featline {

bool fit_plane(const Points& points, const std::int32_t* ids, std::size_t count, Plane& plane, double* rms,
               const double* weights) {
  FEATLINE_CHECK(ids != nullptr || count <= static_cast<std::size_t>(points.rows()),
                 "fit_plane: count exceeds the number of points");
  auto row = [&](std::size_t k) -> Eigen::Vector3d {
    const Eigen::Index i = ids != nullptr ? ids[k] : static_cast<Eigen::Index>(k);
    assert(i >= 0 && i < points.rows());
    return points.row(i).transpose();
  };
  double total = 0.0;
  int positive = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < count; ++k) {
    const double wk = weights != nullptr ? weights[k] : 1.0;
    assert(wk >= 0.0);
    if (wk == 0.0) continue;  // adds nothing: skipped for speed, same bits
    total += wk;
    ++positive;
    centroid += wk * row(k);
  }
  if (positive < 3 || !(total > 0.0)) return false;
  centroid /= total;
  // Correlation matrix about the centroid (Sec. 4.1 "Projection").
  double sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const double wk = weights != nullptr ? weights[k] : 1.0;
    if (wk == 0.0) continue;
    const Eigen::Vector3d d = row(k) - centroid;
    const Eigen::Vector3d wd = wk * d;
    sxx += wd.x() * d.x();
    sxy += wd.x() * d.y();
    sxz += wd.x() * d.z();
    syy += wd.y() * d.y();
    syz += wd.y() * d.z();
    szz += wd.z() * d.z();
  }
  Eigen::Matrix3d cov;
  cov << sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz;
  Eigen::Vector3d values;
  Eigen::Matrix3d vectors;
  eigen_symmetric3(cov, values, vectors);
  // Coincident or collinear points leave the normal undetermined.
  if (!(values[2] > 0.0) || values[1] <= 1e-10 * values[2]) return false;
  plane.normal = vectors.col(0).normalized();
  plane.offset = plane.normal.dot(centroid);
  if (rms != nullptr) {
    double sum = 0.0;
    for (std::size_t k = 0; k < count; ++k) {
      const double wk = weights != nullptr ? weights[k] : 1.0;
      const double dist = plane.normal.dot(row(k) - centroid);
      sum += wk * dist * dist;
    }
    *rms = std::sqrt(sum / total);
  }
  return true;
}

bool intersect_planes(const Plane& a, const Plane& b, const Eigen::Vector3d& reference, Eigen::Vector3d& point,
                      Eigen::Vector3d& direction, double min_angle) {
  const Eigen::Vector3d& n1 = a.normal;
  const Eigen::Vector3d& n2 = b.normal;
  const Eigen::Vector3d d = n1.cross(n2);
  const double sine = d.norm();
  const double g12 = n1.dot(n2);
  // Angle between the normals' lines, in [0, pi / 2].
  if (!(sine > 0.0) || std::atan2(sine, std::abs(g12)) < min_angle) return false;
  // point = reference + y with n1 . y = e1, n2 . y = e2 and y . d = 0:
  // y = (e1 n2 x d + e2 d x n1) / |d|^2, without the cancellation of the
  // Gram-matrix form when the planes are nearly parallel.
  const double e1 = a.offset - n1.dot(reference), e2 = b.offset - n2.dot(reference);
  point = reference + (e1 * n2.cross(d) + e2 * d.cross(n1)) / (sine * sine);
  direction = d / sine;
  return true;
}

}  // namespace featline
