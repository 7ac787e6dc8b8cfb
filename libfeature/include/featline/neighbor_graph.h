#pragma once
/// @file neighbor_graph.h
/// The Riemannian (k-nearest-neighbor) graph of a point cloud (paper Sec. 2.1).

#include "featline/types.h"

namespace featline {

/// Options of knn_graph.
struct KnnOptions {
  int k = 13;       ///< neighbors per point (paper Sec. 2.1, Table 1: 10-16)
  int threads = 0;  ///< 0: OpenMP's default
  void validate() const;
};

/// Symmetric k-nearest-neighbor graph: the union of the directed edges from
/// every point to its k nearest other points. Ties at the k-th distance are
/// broken by the kd-tree's traversal order, which does not depend on the
/// thread count. Exact duplicates are ordinary neighbors at distance 0.
/// @param[in] points N x 3, N > k.
/// @return CSR graph on N vertices; the result does not depend on `threads`.
NeighborGraph knn_graph(const Points& points, const KnnOptions& opt = {});

/// For every point, its k nearest other points by brute force, as a
/// reference for tests: N x k ids, ties broken by point id.
std::vector<std::vector<std::int32_t>> knn_brute_force(const Points& points, int k);

}  // namespace featline
