#pragma once
/// @file neighbor_graph.h
/// The Riemannian (k-nearest-neighbor) graph of a point cloud (paper Sec. 2.1).

#include "featline/types.h"

namespace featline {

/// Options of knn_graph.
struct KnnOptions {
  int k = 13;       ///< neighbors per point (paper Sec. 2.1, Table 1: 10-16)
  int threads = 0;  ///< 0: OpenMP's default
  /// When positive, the edges drop_long_edges(points, graph, k, factor)
  /// would remove are left out as the graph is built (the same graph, one
  /// pass less); 0 keeps every edge.
  double long_edge_factor = 0;
  void validate() const;
};

/// Symmetric k-nearest-neighbor graph: the union of the directed edges from
/// every point to its k nearest other points. Ties at the k-th distance are
/// broken by the kd-tree's traversal order, which does not depend on the
/// thread count. Exact duplicates are ordinary neighbors at distance 0.
/// @param[in] points N x 3, N > k.
/// @return CSR graph on N vertices; the result does not depend on `threads`.
NeighborGraph knn_graph(const Points& points, const KnnOptions& opt = {});

/// The graph without its edges longer than `factor` times the k-th-neighbor
/// distance r at either end (r_i: the k-th shortest edge of vertex i, which
/// in a knn_graph is its k-th nearest neighbor; all its edges when it has
/// fewer). In the union of kNN lists, a point far off the surface still
/// joins its nearest surface points, whose own neighbors lie within r of
/// them: those edges go, and such an outlier keeps only its edges to other
/// outliers (or none), while a surface point's neighborhood stays on the
/// surface. Edges across a change of density by up to factor^2 stay.
/// @param[in] points N x 3; graph on N vertices; k >= 1; factor >= 1.
/// @return a symmetric CSR graph; does not depend on `threads`.
NeighborGraph drop_long_edges(const Points& points, const NeighborGraph& graph, int k, double factor, int threads = 0);

/// For every point, its k nearest other points by brute force, as a
/// reference for tests: N x k ids, ties broken by point id.
std::vector<std::vector<std::int32_t>> knn_brute_force(const Points& points, int k);

}  // namespace featline
