#pragma once
/// @file patches.h
/// Quadratic height fields over the planes of a wedge, and the crease point
/// where two of them meet. This project's addition to Sec. 4.1: a plane
/// fitted to a curved face over a neighborhood of radius R lies about
/// kappa R^2 / 4 off the face at the crease, which on fandisk is the larger
/// part of the recovered lines' error under noise.

#include <Eigen/Core>
#include <cstdint>

#include "featline/types.h"
#include "geometry/plane.h"

namespace featline {

/// h(a, b) = c0 + c1 a + c2 b + c3 a^2 + c4 a b + c5 b^2 over the frame
/// (origin; u, w in the plane; n its normal): a surface point is
/// origin + a u + b w + h(a, b) n.
struct QuadraticPatch {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d w = Eigen::Vector3d::UnitY();
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  Eigen::Matrix<double, 6, 1> c = Eigen::Matrix<double, 6, 1>::Zero();
  double rms = 0.0;  ///< RMS residual of the fit along n

  /// F(x) = (x - origin) . n - h(a, b): zero on the surface, about the
  /// signed distance near it.
  double value(const Eigen::Vector3d& x) const;
  /// The gradient of F at x.
  Eigen::Vector3d gradient(const Eigen::Vector3d& x) const;
  /// The surface point above or below x along n: origin + a u + b w + h(a, b) n.
  Eigen::Vector3d project(const Eigen::Vector3d& x) const;
  /// Principal curvatures (k1 <= k2, signed along n) of the height field at
  /// the frame's origin, from its first and second derivatives there.
  Eigen::Vector2d principal_curvatures() const;
};

/// Least-squares patch of the points `ids` over `plane`, in the frame with
/// origin the projection of `origin` onto the plane and u the projection of
/// `direction` (the crease direction). Needs at least 12 points spread in
/// both directions of the plane; returns false otherwise or when the fit is
/// ill-conditioned. `weights` (optional, one per id, >= 0) weight the
/// squared residuals; points of weight 0 do not count, and `rms` is the
/// weighted RMS residual.
bool fit_quadratic_patch(const Points& points, const std::int32_t* ids, std::size_t count, const Plane& plane,
                         const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, QuadraticPatch& patch,
                         const double* weights = nullptr);

/// The point of both patches in the plane through `start` normal to
/// `direction` (Newton's method from `start`). Returns false when it does
/// not converge within `max_move` of start, or the patches meet at an angle
/// under `min_angle` (radians) there.
bool intersect_patches(const QuadraticPatch& a, const QuadraticPatch& b, const Eigen::Vector3d& start,
                       const Eigen::Vector3d& direction, double max_move, double min_angle, Eigen::Vector3d& point);

}  // namespace featline
