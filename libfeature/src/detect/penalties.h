#pragma once
/// @file penalties.h
/// Correlation ellipsoids and the point penalties (1)-(8) (paper Sec. 3.1).

#include <Eigen/Core>

#include "featline/types.h"

namespace featline {

/// Options of compute_penalties.
struct PenaltyOptions {
  int rings = 1;  ///< neighborhood radius in graph edges (Sec. 3.1: 1 clean, 2-5 noisy)
  CurvatureScale curvature_scale = CurvatureScale::Spacing;  ///< see CurvatureScale (docs/design.md#curvature-penalty)
  double kappa_mu_ref = 0.75;  ///< Spacing: kappa * mu that gives a zero penalty
  int threads = 0;             ///< 0: OpenMP's default
  void validate() const;
};

/// Per-point analysis of the neighborhoods (Sec. 3.1). All arrays N long.
struct PointPenalties {
  Points normal;              ///< N x 3, e0 (unoriented)
  Points direction;           ///< N x 3, e2: crease or border direction
  Eigen::VectorXd curvature;  ///< kappa, Eq. (3)
  Eigen::VectorXd w_kappa;    ///< curvature penalty, Eq. (4) (see CurvatureScale)
  Eigen::VectorXd crease;     ///< scalar factor of Eq. (5)
  Eigen::VectorXd border1;    ///< scalar factor of Eq. (6)
  Eigen::VectorXd border2;    ///< Eq. (7)
  /// How far the neighborhood reaches beyond p toward the middle of the
  /// angular gap of Eq. (7), in units of p's spacing: about 0 on the outer
  /// rim of a sheet, the distance to the rim for points inside it.
  Eigen::VectorXd border_depth;
  Eigen::VectorXd corner;     ///< Eq. (8)
};

/// Eigen-decomposition of a symmetric 3x3 matrix: eigenvalues ascending and
/// unit eigenvectors as the columns of `vectors`. Uses the closed form and
/// falls back to the iterative solver when the closed form's residual is
/// not small against the largest eigenvalue.
void eigen_symmetric3(const Eigen::Matrix3d& m, Eigen::Vector3d& values, Eigen::Matrix3d& vectors);

/// Largest angular gap (radians, in [0, 2 pi]) between the directions from
/// `center` to `neighbors` projected onto the plane orthogonal to `normal`
/// (the beta of Eq. (7)), accurate to 4e-6 rad. Neighbors that project onto the center are
/// ignored; with fewer than two directions the gap is 2 pi.
double largest_angular_gap(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, const Points& points,
                           const std::int32_t* neighbors, std::size_t count);

/// Penalties (1)-(8) for every point from its r-ring neighborhood.
/// @param[in] points  N x 3
/// @param[in] graph   neighbor graph
/// @param[in] density mu, N values (sampling_density)
PointPenalties compute_penalties(const Points& points, const NeighborGraph& graph, const Eigen::VectorXd& density,
                                 const PenaltyOptions& opt = {});

}  // namespace featline
