#pragma once
/// @file corners.h
/// The corner point of a junction from its incident planes (paper Sec. 4.2).

#include <Eigen/Core>
#include <vector>

#include "geometry/plane.h"

namespace featline {

/// Result of quadric_corner.
struct CornerFit {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< the corner, length units
  /// Number of eigenvalues of Q = sum w n n^T above kCornerRankThreshold x
  /// the largest: 3 = a well-determined corner, 2 = a line (two planes, or
  /// several through one line), 1 = a plane, 0 = no plane of positive weight.
  int rank = 0;
  double rms = 0.0;  ///< weighted RMS distance of position to the planes, length units
};

/// Relative eigenvalue threshold of quadric_corner: eigenvalues of Q at or
/// below this fraction of the largest are treated as zero. Two planes whose
/// normals are theta apart give a ratio of about theta^2 / 4, so the
/// threshold corresponds to theta of about 2e-3 rad.
constexpr double kCornerRankThreshold = 1e-6;

/// Corner by the quadric error metric (Garland & Heckbert; Sec. 4.2): the
/// point x minimizing sum_j w_j (n_j . x - d_j)^2 + reg |x - reference|^2 in
/// the limit reg -> 0, computed with the truncated pseudo-inverse of
/// Q = sum w n n^T about the reference: x = reference + sum over the
/// eigenpairs (lambda_k > kCornerRankThreshold lambda_max) of
/// v_k (v_k . g) / lambda_k, where g = sum w n (d - n . reference). With 3 or
/// more independent planes this is the least-squares corner; with fewer, the
/// point of their intersection set closest to reference (1 plane: the
/// projection of reference; 2 planes: the point of their line closest to it).
/// Not a hot function (once per junction); uses Eigen's iterative solver.
/// @param[in] planes     k planes with unit normals
/// @param[in] reference  a point near the corner (e.g. the junction point), length units
/// @param[in] weights    optional, k values >= 0 (default: all 1)
/// @throws std::invalid_argument if weights has not k values
CornerFit quadric_corner(const std::vector<Plane>& planes, const Eigen::Vector3d& reference,
                         const std::vector<double>* weights = nullptr);

}  // namespace featline
