#pragma once
// An oriented plane, the building block of the wedge and corner fits (Sec. 4).
// Its helpers (fits, intersections, nearest plane) are in geometry/plane.h.

#include <Eigen/Core>

namespace featline {

/// The plane { x : normal . x = offset } with a unit normal.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;

  /// Signed distance of x (positive on the side the normal points to).
  double signed_distance(const Eigen::Vector3d& x) const { return normal.dot(x) - offset; }
};

}  // namespace featline
