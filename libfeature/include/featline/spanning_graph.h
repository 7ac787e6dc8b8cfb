#pragma once
/// @file spanning_graph.h
/// The minimum spanning graph (paper Sec. 3.2).

#include "featline/edge_weights.h"
#include "featline/types.h"

#include <vector>

namespace featline {

/// Kruskal-like minimum spanning graph: takes the edges in the given order
/// (ascending weight); an edge joining two components is added; an edge
/// closing a cycle is added only when the current pattern holds no path of
/// at most `rho` edges between its end points (the cycle would be longer
/// than rho).
/// @param[in] num_vertices N
/// @param[in] edges sorted candidates
/// @param[in] rho   long-cycle allowance in edges (Sec. 3.2: sqrt(N)/2)
/// @return the pattern's edges, in the order they were added.
std::vector<Edge> minimum_spanning_graph(std::size_t num_vertices,
                                         const std::vector<WeightedEdge>& edges, int rho);

}  // namespace featline
