#pragma once
/// @file pruning.h
/// Pruning of short branches of a pattern (paper Sec. 3.3).

#include <vector>

#include "detect/edge_weights.h"
#include "featline/types.h"

namespace featline {

/// Options of prune_pattern.
struct PruneOptions {
  /// Branches of depth below rho * branch_factor are short (Sec. 3.3: rho/2).
  double branch_factor = 0.5;
  /// Components with fewer edges than rho * min_component_factor are
  /// removed after pruning (the paper is silent; 0 keeps all;
  /// docs/design.md#short-components).
  double min_component_factor = 0.5;
  void validate() const;
};

/// Prunes a pattern (Sec. 3.3): (1) at every vertex of degree > 2 with at
/// least two long branches, removes the short tree branches, and, given the
/// neighbor graph, the tree branches whose every vertex has a graph
/// neighbor on the rest of the pattern (a strand doubling a line); (2) at the
/// remaining tree-like ends, keeps the longest path (ties: least weight) and
/// removes the other branches; (3) removes short components.
/// @param[in] num_vertices N
/// @param[in] pattern edges of the spanning graph
/// @param[in] weights candidate edges with their weights (to break ties)
/// @param[in] rho     long-cycle allowance in edges
/// @param[in] graph   neighbor graph, or nullptr to skip the doubled-strand test
/// @return the remaining edges, sorted by (a, b).
std::vector<Edge> prune_pattern(std::size_t num_vertices, const std::vector<Edge>& pattern,
                                const std::vector<WeightedEdge>& weights, double rho, const PruneOptions& opt = {},
                                const NeighborGraph* graph = nullptr);

}  // namespace featline
