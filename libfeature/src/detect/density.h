#pragma once
/// @file density.h
/// Local sampling density (paper Sec. 2.2).

#include "featline/types.h"

namespace featline {

/// mu_i = mean distance from p_i to its direct graph neighbors (Sec. 2.2).
/// Points whose neighbors all coincide with them get a floor of 1e-3 times
/// the median of the positive mu values, so that later divisions stay finite;
/// if no mu is positive, all are 0.
/// @param[in] points N x 3
/// @param[in] graph  neighbor graph on N vertices
/// @param[in] threads 0: OpenMP's default; the result does not depend on it
/// @return N values in length units.
Eigen::VectorXd sampling_density(const Points& points, const NeighborGraph& graph, int threads = 0);

}  // namespace featline
