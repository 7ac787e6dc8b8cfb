#pragma once
/// @file noise.h
/// Noise level of a cloud (this project's addition: the paper tunes the
/// parameters by hand, Table 1; extract.h chooses them from this estimate).

#include "featline/result.h"
#include "featline/types.h"

namespace featline {

/// Estimates the noise from every `stride`-th point (in the order of
/// `points`; a space-filling order makes that an even subsample).
/// @param graph    the kNN graph of the points
/// @param density  N, mu_i (Sec. 2.2)
/// @throws std::invalid_argument for mismatched sizes or stride < 1.
/// @param rings    the neighborhood, in graph edges (1 for the kNN graph; the
///                 sparser Delaunay graph needs 2 for as many points)
NoiseEstimate estimate_noise(const Points& points, const NeighborGraph& graph, const Eigen::VectorXd& density,
                             int stride = 8, int threads = 0, int rings = 1);

}  // namespace featline
