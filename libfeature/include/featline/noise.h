#pragma once
/// @file noise.h
/// Noise level of a cloud, and the detection and recovery parameters chosen
/// from it (this project's addition: the paper tunes them by hand, Table 1).

#include <string>

#include "featline/types.h"

namespace featline {

/// Estimated noise of a cloud.
struct NoiseEstimate {
  /// Median over the sampled points of sqrt(lambda_0) / mu: the RMS distance
  /// of a point's 1-ring (its kNN neighbors and itself) to their
  /// least-squares plane, in units of the point's density. Creases and
  /// corners are a small share of the points, so the median reflects the
  /// smooth parts: about 0 for exact samples of a smooth surface, about
  /// 0.6 sigma / mu for Gaussian noise of standard deviation sigma along the
  /// normal, saturating near 0.4 when the noise exceeds the spacing.
  double sigma = 0.0;
  std::size_t samples = 0;  ///< points the median was taken over
};

/// Estimates the noise from every `stride`-th point (in the order of
/// `points`; a space-filling order makes that an even subsample).
/// @param graph    the kNN graph of the points
/// @param density  N, mu_i (Sec. 2.2)
/// @throws std::invalid_argument for mismatched sizes or stride < 1.
/// @param rings    the neighborhood, in graph edges (1 for the kNN graph; the
///                 sparser Delaunay graph needs 2 for as many points)
NoiseEstimate estimate_noise(const Points& points, const NeighborGraph& graph, const Eigen::VectorXd& density,
                             int stride = 8, int threads = 0, int rings = 1);

/// Parameters chosen from a noise estimate (the `--auto` of the tool).
struct AutoParameters {
  std::string regime;           ///< "clean", "noisy" or "very noisy"
  int rings = 2;                ///< penalty neighborhood (Sec. 3.1)
  double alpha = 0.5;           ///< crease weight mix (Sec. 3.2)
  double tau = 1.1;             ///< crease penalty tolerance (Sec. 3.2)
  int bridge_hops = 2;          ///< crease gap bridging
  int recovery_rings = 3;       ///< neighborhood of the wedge fits (Sec. 4.1)
  int junction_rings = 4;       ///< neighborhood of the corner fits (Sec. 4.2)
  int grow_rings = 0;           ///< wider wedge neighborhood where the faces stay planar (recovery.h; 0: none)
  int widest_rings = 0;         ///< ... and the widest, tried by the grown fits (recovery.h; 0: none)
  int fit_stride = 4;           ///< wedge fits at every fit_stride-th crease vertex (recovery.h)
  double grow_tolerance = 0.3;  ///< ... taken where both sides' RMS residuals grow by at most this share
  int mixture_iterations = 0;   ///< rounds of the wedge and junction mixture fits (recovery.h; 0: hard groups)
  double loss_scale = 0.5;      ///< robust loss scale of the refinement, in mu (refine.h)
};

/// The three regimes, calibrated on sampled cubes and fandisks (README):
/// sigma < 0.15: rings 2, tau 1.1, bridging 2 hops, recovery rings 3 / 4;
/// sigma < 0.35: rings 3, tau 0.9, no bridging, recovery rings 4 / 6, grown to 8
///               (residuals up to twice the narrow fit's), then to 12, fit stride 8;
/// otherwise:    rings 4, tau 0.75, no bridging, recovery rings 6 / 9, grown to 12
///               (residuals up to 1.3 times), then to 18, fit stride 8
/// (wedge / junction neighborhoods: the plane fits' variance falls with
/// their size; a wedge fit grows where both faces stay planar). The loss scale is max(0.5, 3 sigma) mu.
/// alpha stays 0.5: with the spacing-scaled curvature penalty, the paper's
/// lower alpha for noisy data lost creases here.
///
/// For the Delaunay graph (about 6 neighbors a point, against about 17 for
/// the kNN graph) sigma comes from 2-rings and is in units of that graph's
/// mu, about 0.74 of the kNN graph's mu on the same cloud, so the
/// thresholds are 0.2 and 0.47; the clean regime takes tau 1.2, the noisy
/// ones one ring more, and the recovery one ring more throughout
/// (calibrated on cubes and fandisks of 30k points; README).
AutoParameters choose_parameters(const NoiseEstimate& noise, GraphKind graph = GraphKind::Knn);

}  // namespace featline
