#pragma once
/// @file refine.h
/// Robust nonlinear refinement of the wedge (Sec. 4.1) and corner (Sec. 4.2)
/// plane fits with Ceres (this project's addition, ALGORITHM.md Sec. 4
/// "Refinement"): the linear fits are the starting point; a robust loss on
/// the point-to-plane distances keeps outliers and mis-grouped points from
/// bending the planes.
///
/// Residuals are point-to-plane distances divided by `unit` (the sampling
/// density mu), so costs, the loss scale and the tolerances do not change
/// when the cloud is rescaled.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "featline/types.h"
#include "geometry/plane.h"

namespace featline {

/// Options of refine_wedge and refine_corner.
struct RefineOptions {
  /// Robust loss (project choice). Huber's bounded influence still lets many
  /// one-sided gross outliers (several `scale`s away) tilt a plane; Cauchy
  /// ignores them when the start is near (test_refine.cpp has the numbers).
  RobustLoss loss = RobustLoss::Huber;
  double scale = 0.5;              ///< distance where the loss turns robust, in units of `unit` (project choice)
  int max_iterations = 20;         ///< Levenberg-Marquardt iterations, >= 1 (project choice)
  double change_tolerance = 0.05;  ///< the result "changed" when the feature point (wedge: the crease point nearest
                                   ///< the reference; corner: the corner) moved by more than this, in units of `unit`
  /// Throws std::invalid_argument unless scale > 0, max_iterations >= 1,
  /// change_tolerance >= 0 (all finite) and loss is a listed value.
  void validate() const;
};

/// How a refinement ended, like ceres::Solver::Summary.
struct RefineSummary {
  bool converged = false;   ///< Ceres reported convergence (or no iterations were needed)
  bool usable = false;      ///< the result is finite and well-posed; when false the inputs are returned unchanged
  double initial_cost = 0;  ///< at the start: sum over the points of rho(r^2) / 2 (Ceres convention), r in units
  double final_cost = 0;    ///< the same at the result; <= initial_cost when usable
  int iterations = 0;       ///< Levenberg-Marquardt iterations performed (successful and unsuccessful steps)
  double moved = 0;         ///< displacement of the feature point, length units (0 when not usable)
  bool changed = false;     ///< moved > change_tolerance * unit
};

/// Robust refit of the two planes of a wedge (Sec. 4.1 "Projection"): each
/// plane is refitted to its own group of points with the robust loss,
/// starting from the linear fit; the unit normal lives on the sphere
/// (ceres::SphereManifold<3>), the offset is a free scalar. The crease is the
/// planes' intersection line.
///
/// Not usable (inputs returned unchanged) when: a group has fewer than 3
/// points or its points do not span a plane (RMS spread across the group's
/// principal direction below 1e-3 unit: coincident or collinear points); a
/// point is farther than 1e9 units from `reference`; an input is not finite
/// or a start normal is zero; the start or the result planes are parallel
/// (sine of their angle below 1e-3); Ceres fails. Never prints; calls on
/// different outputs may run concurrently (Ceres runs on one thread).
///
/// @param[in]     points    N x 3 positions
/// @param[in]     group_a   point ids (rows of `points`) on plane 0; repeats count twice
/// @param[in]     group_b   point ids on plane 1
/// @param[in,out] planes    start: the linear fits (normals need not be exactly unit; their
///                          orientation is kept); result: the refined planes with unit normals
/// @param[in]     reference the detected crease point; `moved` is the displacement of the crease
///                          point nearest to it
/// @param[in]     unit      sampling density mu at the crease, length units, > 0
/// @param[in]     opt       options
/// @param[in]     weights_a optional, one value >= 0 per id of group_a: each point's loss (and
///                          cost) is scaled by it, so 2 counts like a repeated point, 0 like none
/// @param[in]     weights_b the same for group_b
/// Throws std::invalid_argument on invalid options, unit <= 0, a point id out of range, or
/// weights of the wrong count, negative or not finite.
RefineSummary refine_wedge(const Points& points, const std::vector<std::int32_t>& group_a,
                           const std::vector<std::int32_t>& group_b, std::array<Plane, 2>& planes,
                           const Eigen::Vector3d& reference, double unit, const RefineOptions& opt = {},
                           const std::vector<double>* weights_a = nullptr,
                           const std::vector<double>* weights_b = nullptr);

/// Robust refit of a corner (Sec. 4.2): k >= 2 planes through one common
/// point x; the residual of point q of group j is n_j . (q - x) / unit. The
/// unknowns are x and the k unit normals (each on ceres::SphereManifold<3>),
/// starting from the normals of `planes` and from `corner` (the start
/// offsets are not used: x fixes them). A weak prior (weight 1e-3 per
/// coordinate, in units of `unit`) pins x to its start along directions the
/// planes leave free, so that with k = 2 the result is the crease point
/// nearest the start corner; elsewhere its bias is negligible. The prior is
/// not part of the reported costs.
///
/// Not usable (inputs returned unchanged) on the degenerate groups of
/// refine_wedge (distances measured from the start corner), non-finite
/// inputs or zero start normals, or when the normals, at the start or in the
/// result, do not span two dimensions (all planes parallel: second singular
/// value of the k x 3 normal matrix below 1e-3), or when Ceres fails. Never
/// prints; thread-safe like refine_wedge.
///
/// @param[in]     points  N x 3 positions
/// @param[in]     groups  k point-id lists, group j lies on plane j
/// @param[in,out] planes  k planes; result: refined unit normals, offsets n_j . corner
/// @param[in,out] corner  start: the linear (quadric error) corner; result: the refined corner
/// @param[in]     unit    sampling density mu at the corner, length units, > 0
/// @param[in]     opt     options
/// @param[in]     weights optional, one list per group with one value >= 0 per id, as in
///                        refine_wedge
/// Throws std::invalid_argument on invalid options, unit <= 0, k < 2,
/// planes.size() != groups.size(), a point id out of range, or invalid weights.
RefineSummary refine_corner(const Points& points, const std::vector<std::vector<std::int32_t>>& groups,
                            std::vector<Plane>& planes, Eigen::Vector3d& corner, double unit,
                            const RefineOptions& opt = {}, const std::vector<std::vector<double>>* weights = nullptr);

}  // namespace featline
