#pragma once
/// @file patterns.h
/// Classification of pattern vertices and the decomposition of a pattern
/// into strips and loops (paper Sec. 3.3, 4.1).

#include <vector>

#include "featline/feature_result.h"
#include "featline/types.h"

namespace featline {

/// Decomposes a pattern into strips: maximal paths whose inner vertices
/// have degree 2, ending at vertices of degree 1 or >= 3, and closed loops
/// of degree-2 vertices. Deterministic: strips start at the smallest vertex
/// id and run toward its smallest unvisited neighbor.
std::vector<Strip> decompose_strips(std::size_t num_vertices, const std::vector<Edge>& pattern, FeatureKind kind);

/// Per-point labels from the crease and border patterns (LabelBits):
/// degree 1 in the crease pattern is an end point, >= 3 a junction.
std::vector<std::uint8_t> classify_points(std::size_t num_vertices, const std::vector<Edge>& crease,
                                          const std::vector<Edge>& border);

}  // namespace featline
