#pragma once
/// @file plane.h
/// Plane helpers of the wedge and corner fits (Sec. 4) and of the mesher:
/// the least-squares plane, the intersection line of two planes, the angle
/// between two directions' lines and the nearest of several planes. The
/// Plane itself is public (featline/types.h): results hold planes.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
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

/// Least-squares plane of the points rows ids[0..count) of `points` (Sec. 4.1
/// "Projection"): the centroid and the eigenvector of the smallest eigenvalue
/// of the (weighted) correlation matrix about it. The sign of the normal is
/// unspecified.
/// @param[in] points   N x 3
/// @param[in] ids      count row indices into points, or null for rows 0..count
/// @param[in] count    number of points
/// @param[out] plane   the fitted plane (left unchanged on failure)
/// @param[out] rms     optional: RMS (weighted) distance of the points to the plane, length units
/// @param[in] weights  optional: count values >= 0, weights[k] belongs to ids[k]
/// @return false when fewer than 3 points have positive weight, or the points
///         are coincident or collinear (middle eigenvalue <= 1e-10 x largest)
bool fit_plane(const Points& points, const std::int32_t* ids, std::size_t count, Plane& plane, double* rms = nullptr,
               const double* weights = nullptr);

/// Intersection line of two planes (Sec. 4.1 "Projection": the crease is the
/// line where the wedge's two planes meet).
/// @param[in] a, b       planes with unit normals
/// @param[in] reference  any point, length units
/// @param[out] point     the point of the line closest to reference
/// @param[out] direction unit direction of the line, a.normal x b.normal normalized
/// @param[in] min_angle  radians; planes whose normals (or their negations) are closer are parallel
/// @return false (outputs unchanged) when the planes are nearly parallel
bool intersect_planes(const Plane& a, const Plane& b, const Eigen::Vector3d& reference, Eigen::Vector3d& point,
                      Eigen::Vector3d& direction, double min_angle = 1e-3);

}  // namespace featline
