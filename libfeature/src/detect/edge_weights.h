#pragma once
/// @file edge_weights.h
/// Crease and border edge weights of the neighbor graph (paper Sec. 3.2).

#include <vector>

#include "detect/penalties.h"
#include "featline/types.h"

namespace featline {

/// Options of the edge weights.
struct EdgeWeightOptions {
  double alpha = 0.5;       ///< crease: curvature vs. directional share (Sec. 3.2)
  double gamma = 0.5;       ///< border: angle-gap vs. directional share (Sec. 3.2)
  double tau = 1.1;         ///< drop crease edges whose penalty part exceeds tau (Sec. 3.2: 1; docs/design.md#rings-tau)
  double tau_border = 0.9;  ///< the same for border edges (the paper uses tau; docs/design.md#border-tolerance)
  /// Border edges: weight of the rim depth of both ends (PointPenalties::border_depth), added
  /// to the weight like the length term, not to the part compared with tau_border
  /// (docs/design.md#border-depth). 0: the paper's weight.
  double border_depth = 1.0;
  DirectionalTerm directional = DirectionalTerm::Along;  ///< docs/design.md#directional-term
  /// Normal jumps (docs/design.md#normal-jumps), radians; used only where a
  /// jump array is given. A crease edge needs a jump of at least jump_gate at
  /// one end, and is a candidate whatever tau where its ends' jumps average
  /// at least jump_strong.
  double jump_gate = 0.0;
  double jump_strong = 0.0;
  int threads = 0;
  void validate() const;
};

/// A candidate edge of a pattern with its weight.
struct WeightedEdge {
  std::int32_t a = 0, b = 0;  ///< a < b
  float weight = 0.0f;        ///< penalty part plus length term
};

/// Candidate edges for both patterns, each sorted by ascending weight (ties
/// by (a, b)), penalty part <= tau.
struct EdgeCandidates {
  std::vector<WeightedEdge> crease;
  std::vector<WeightedEdge> border;
};

/// Crease weight w_c(e) and border weight w_b(e) of every graph edge
/// (Sec. 3.2); keeps the edges whose penalty part is at most tau. With
/// `jump` (N normal jumps in radians, normal_jumps) the crease candidates
/// are those of EdgeWeightOptions::jump_gate and jump_strong.
EdgeCandidates compute_edge_weights(const Points& points, const NeighborGraph& graph, const Eigen::VectorXd& density,
                                    const PointPenalties& pen, const EdgeWeightOptions& opt = {},
                                    const Eigen::VectorXd* jump = nullptr);

}  // namespace featline
