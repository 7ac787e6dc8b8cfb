#pragma once
/// @file wedges.h
/// Geometric kernels of the wedge fit (paper Sec. 4.1): the closed-form 2x2
/// eigen-solver and the simplified (apex-at-origin) wedge fit in the normal
/// plane of a crease. The least-squares plane and the intersection of two
/// planes are in geometry/plane.h.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "featline/types.h"
#include "geometry/plane.h"

namespace featline {

/// An eigenvalue of a symmetric 2x2 matrix with its unit eigenvector.
struct Eigen2 {
  double value = 0.0;                                 ///< eigenvalue
  Eigen::Vector2d vector = Eigen::Vector2d::UnitX();  ///< unit eigenvector (sign unspecified)
};

/// Smallest eigenvalue and its unit eigenvector of the symmetric matrix
/// [[a, b], [b, c]], in closed form (Sec. 4.1): two square roots and one
/// division. With h = (a - c) / 2, r = sqrt(h^2 + b^2) and s = r + |h| the
/// eigenvector is (-b, s) (a >= c) or (s, -b) (a < c), and the eigenvalue
/// min(a, c) - b^2 / s, which has no cancellation when b is small. Entries
/// beyond 2^+-450 are rescaled by a power of two first, so huge and tiny
/// matrices lose no accuracy. For b == 0 and a == c (any vector is an
/// eigenvector) the vector is (1, 0); the zero matrix gives value 0.
/// @param[in] a, b, c  entries of the matrix, finite
Eigen2 smallest_eigen2(double a, double b, double c);

/// Result of fit_wedge_2d.
struct WedgeSplit {
  /// False when no grouping has at least 2 points of positive weight away
  /// from the origin on each side (e.g. fewer than 4 such points, or all of
  /// them on one ray from the origin); then the other fields are the defaults.
  bool valid = false;
  /// Sum of the two groups' smallest eigenvalues: the weighted sum of squared
  /// distances of the points to their group's line (squared length units).
  double residual = 0.0;
  /// One label per input point: 0 = group A, 1 = group B. Points at the
  /// origin belong to neither group; they get 0 and contribute nothing.
  std::vector<std::uint8_t> group;
  /// Unit direction of group A's line through the origin, oriented toward
  /// A's points (sum of w q . line_a > 0).
  Eigen::Vector2d line_a = Eigen::Vector2d::UnitX();
  /// Unit direction of group B's line, oriented toward B's points. A and B
  /// are ordered so that cross(line_a, line_b) >= 0: line_a turned
  /// counterclockwise by less than pi reaches line_b.
  Eigen::Vector2d line_b = Eigen::Vector2d::UnitY();
};

/// Simplified wedge fit (Sec. 4.1). The apex is the origin; every line
/// through the origin splits the points into two groups, each of which is
/// fitted by a line through the origin (the eigenvector of the larger
/// eigenvalue of m = sum w q q^T; residual = the smaller eigenvalue). A
/// half-turn sweep of the split line visits all n groupings, one point
/// changing side per step, with both groups' m updated incrementally;
/// groupings with fewer than 2 points of positive weight in a group are
/// skipped. Returns the grouping of least total residual (the first one
/// found on ties). Points exactly on one line through the origin change side
/// together, so every grouping is strictly separable by a line.
///
/// Identity of the groups: cross(line_a, line_b) >= 0, so for a wedge of
/// opening below pi the labels are consistent between neighboring crease
/// points whose frames have the same orientation.
///
/// O(n log n) (one sort by angle); allocates only the output (thread-local
/// scratch is reused between calls). Invariant to rotation and scale of the
/// input, and to the order of the points.
/// @param[in] points   n 2D points in the crease's normal plane, apex at the origin
/// @param[in] weights  optional, n values >= 0 (default: all 1)
/// @throws std::invalid_argument if weights has not n values
WedgeSplit fit_wedge_2d(const std::vector<Eigen::Vector2d>& points, const std::vector<double>* weights = nullptr);

}  // namespace featline
