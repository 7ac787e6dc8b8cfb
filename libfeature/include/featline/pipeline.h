#pragma once
/// @file pipeline.h
/// Feature detection end to end (paper Sec. 2, 3): neighbor graph, density,
/// penalties, edge weights, minimum spanning graphs, pruning, strips.

#include <functional>
#include <string>

#include "featline/edge_weights.h"
#include "featline/feature_result.h"
#include "featline/neighbor_graph.h"
#include "featline/penalties.h"
#include "featline/pruning.h"
#include "featline/types.h"

namespace featline {

/// All options of extract_features; the defaults are the paper's.
struct ExtractOptions {
  int k = 13;     ///< kNN graph (Sec. 2.1)
  int rings = 2;  ///< neighborhood radius (Sec. 3.1: 1 for clean data; see README)
  CurvatureScale curvature_scale = CurvatureScale::Spacing;  ///< see penalties.h
  double kappa_mu_ref = 0.75;                                ///< see penalties.h
  double alpha = 0.5;                                        ///< crease weight mix (Sec. 3.2)
  double gamma = 0.5;                                        ///< border weight mix (Sec. 3.2)
  double tau = 1.1;                                          ///< crease penalty tolerance (Sec. 3.2: 1; see README)
  double tau_border = 0.9;                               ///< border penalty tolerance (Sec. 3.2 uses tau; see README)
  double rho = 0.0;                                      ///< long-cycle allowance in edges; <= 0: sqrt(N)/2 (Sec. 3.2)
  DirectionalTerm directional = DirectionalTerm::Along;  ///< see edge_weights.h
  PruneOptions prune;                                    ///< pruning of both patterns (Sec. 3.3)
  int bridge_hops = 2;         ///< bridge crease gaps of up to this many graph edges (spanning_graph.h; 0: off)
  int border_bridge_hops = 3;  ///< the same for border loops (bridged after pruning, then pruned again)
  bool border = true;          ///< also extract the border pattern
  int threads = 0;             ///< 0: OpenMP's default; results do not depend on it
  /// Called with a stage name when the stage starts (for progress output).
  std::function<void(const std::string&)> progress;
  void validate() const;
};

/// Runs detection on a cloud (N > k points). Internally reorders the points
/// along a Morton curve for locality; all results are in input order and do
/// not depend on `threads`.
/// @throws std::invalid_argument for invalid options or N <= k.
FeatureResult extract_features(const PointCloud& cloud, const ExtractOptions& opt = {});

}  // namespace featline
