#pragma once
/// @file spanning_graph.h
/// The minimum spanning graph (paper Sec. 3.2).

#include <vector>

#include "detect/edge_weights.h"
#include "featline/types.h"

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
std::vector<Edge> minimum_spanning_graph(std::size_t num_vertices, const std::vector<WeightedEdge>& edges, int rho);

/// Bridges small gaps of a spanning graph (this project's addition to
/// Sec. 3.2): a crease sampled sparsely for a sample or two has no edge
/// under tau there, so its two pieces stay apart and pruning later cuts the
/// shorter one off at the corner it leads to. From every end point
/// (degree 1, ascending id) of a line at least rho/2 edges long (a
/// breadth-first search of the pattern reaches that depth with at most 16
/// vertices per layer; fragments of noise do not) the neighbor graph is
/// searched ring by ring, up
/// to `max_hops` edges and through points off the pattern only; in the
/// first ring that holds one, the nearest of (at most four) pattern
/// vertices that lie more than rho pattern edges away (so the bridge closes
/// no short cycle) is joined through the graph path.
/// @param[in] graph    neighbor graph
/// @param[in] points   N x 3
/// @param[in] pattern  spanning graph edges
/// @param[in] rho      long-cycle allowance in edges
/// @param[in] max_hops longest bridge in graph edges; 0 returns the input
/// @return the pattern followed by the bridge edges.
std::vector<Edge> bridge_gaps(const NeighborGraph& graph, const Points& points, const std::vector<Edge>& pattern,
                              int rho, int max_hops);

}  // namespace featline
