#pragma once
/// @file patterns.h
/// Classification of pattern vertices and the decomposition of a pattern
/// into strips and loops (paper Sec. 3.3, 4.1).

#include <vector>

#include "featline/result.h"
#include "featline/types.h"

namespace featline {

/// Decomposes a pattern into strips: maximal paths whose inner vertices
/// have degree 2, ending at vertices of degree 1 or >= 3, and closed loops
/// of degree-2 vertices. Deterministic: strips start at the smallest vertex
/// id and run toward its smallest unvisited neighbor.
std::vector<Strip> decompose_strips(std::size_t num_vertices, const std::vector<Edge>& pattern, FeatureKind kind);

/// Merges clusters of junctions (this project's addition to Sec. 3.3): on
/// noisy corners the pattern often meets in two or three junctions a few mu
/// apart, joined by short strips that form small cycles. Junctions joined by
/// an open strip of length at most `max_length` (length units) form a
/// cluster; the strips inside a cluster are removed and the strips leaving
/// it end at its representative (the member of least corner penalty, ties
/// by id) instead of their own member, so an edge into a merged junction
/// may span several graph edges. Loops and other strips are unchanged.
/// Before that, doubled strands go: of two open strips joining the same two
/// junctions, the longer one is removed when each of its vertices lies
/// within `max_length` of the other strip.
/// @param points          N x 3
/// @param corner_penalty  N, Eq. (8)
/// @return the new pattern, edges a < b, sorted
std::vector<Edge> merge_junctions(const Points& points, const std::vector<Edge>& pattern,
                                  const Eigen::VectorXd& corner_penalty, double max_length);

/// Per-point labels from the crease and border patterns (LabelBits):
/// degree 1 in the crease pattern is an end point, >= 3 a junction.
std::vector<std::uint8_t> classify_points(std::size_t num_vertices, const std::vector<Edge>& crease,
                                          const std::vector<Edge>& border);

}  // namespace featline
