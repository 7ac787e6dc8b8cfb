#pragma once
/// @file normal_jumps.h
/// One-sided normals and the angle by which they jump between neighbors:
/// evidence of a crease that neither blurs with the neighborhood's size nor
/// fades with the crease's angle (docs/design.md#normal-jumps).

#include <Eigen/Core>

#include "featline/types.h"

namespace featline {

/// Options of normal_jumps.
struct NormalJumpOptions {
  /// The 1-ring planes that fit p within this share of the best one's score
  /// blend into p's normal (the Gaussian weight's width, relative to the
  /// best score): on a smooth surface many planes fit about equally and
  /// their blend is the local normal; beside a crease only the planes of
  /// p's own side fit.
  double blend = 0.25;
  int nearest = 6;  ///< the jump is read to this many nearest graph neighbors
  int threads = 0;  ///< 0: OpenMP's default
  void validate() const;
};

/// Per-point one-sided normals and their jumps. All arrays N long.
struct NormalJumps {
  Points normal;         ///< N x 3, unit, unoriented
  Eigen::VectorXd jump;  ///< largest angle (radians, [0, pi/2]) between p's normal and a near neighbor's
};

/// For every point p, the least-squares plane of each 1-ring that contains
/// p (its own and its graph neighbors') is scored by its RMS residual plus
/// p's distance to it; the planes that score near the best blend into p's
/// normal. Beside a crease p's own 1-ring straddles it and scores badly,
/// and the planes of p's side win: the normal is that side's, not the
/// mixture of both sides that the correlation ellipsoid of Sec. 3.1 sees.
/// The jump at p is the largest angle between its normal and those of its
/// `nearest` nearest graph neighbors: the crease's angle within a spacing
/// of it, a few degrees elsewhere.
/// @param density     mu per point (sampling_density)
/// @param noise_ratio the noise estimate's sigma (residual per mu): it sets
///                    the floor under which score differences are noise
NormalJumps normal_jumps(const Points& points, const NeighborGraph& graph, const Eigen::VectorXd& density,
                         double noise_ratio, const NormalJumpOptions& opt = {});

}  // namespace featline
