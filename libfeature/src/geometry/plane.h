#pragma once
// An oriented plane, the building block of the wedge and corner fits (Sec. 4).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <limits>

#include "featline/types.h"

namespace featline {

/// Angle between the lines of two directions (e.g. two planes' normals),
/// in [0, pi / 2] radians.
inline double line_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), std::abs(a.dot(b)));
}

/// Index of the plane nearest to x among planes[0 .. k), or -1 when the two
/// nearest are within `margin` of each other.
inline int nearest_plane(const Eigen::Vector3d& x, const Plane* planes, std::size_t k, double margin) {
  int best = -1;
  double d0 = std::numeric_limits<double>::infinity(), d1 = d0;
  for (std::size_t t = 0; t < k; ++t) {
    const double d = std::abs(planes[t].signed_distance(x));
    if (d < d0) {
      d1 = d0;
      d0 = d;
      best = static_cast<int>(t);
    } else if (d < d1) {
      d1 = d;
    }
  }
  return d1 - d0 >= margin ? best : -1;
}

}  // namespace featline
