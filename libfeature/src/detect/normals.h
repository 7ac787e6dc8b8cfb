#pragma once
/// @file normals.h
/// Consistent orientation of the estimated normals.

#include "featline/types.h"

namespace featline {

/// Orients the normals consistently: within each connected component of
/// the graph, from a seed (the point of largest z, whose normal is turned
/// to +z), along a minimum spanning tree of the weights 1 - |n_i . n_j|
/// (Hoppe et al. 1992), flipping each normal to agree with its tree parent.
/// The tree is grown by Prim's method with a bucket queue of 1024 levels.
/// @param[in] points  N x 3
/// @param[in] graph   neighbor graph on N vertices
/// @param[in] normals N x 3 unit vectors, unoriented
/// @return N x 3 oriented normals.
Points orient_normals(const Points& points, const NeighborGraph& graph, const Points& normals);

}  // namespace featline
