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

/// Removes the rungs between two lines (this project's addition to Sec.
/// 3.3): where two creases run a few mu apart, the spanning graph joins
/// them here and there by a short strip across (docs/design.md#rungs). A
/// rung is an open strip of length at most `max_length` between two
/// junctions of three strips each, at both of which the two other strips
/// leave in opposite directions within `straight_deg` degrees: the line
/// runs on past it. Corners (strips leaving at an angle) and lines ending
/// on another line (one end not a junction) are kept. So would be a short
/// crease of its own joining two lines that both run on past it; the normal
/// jumps do not tell it from a rung (docs/design.md#rungs).
/// @return the new pattern, edges a < b, sorted
std::vector<Edge> remove_rungs(const Points& points, const std::vector<Edge>& pattern, double max_length,
                               double straight_deg = 35.0);

/// Detaches the short branches (this project's reading of Sec. 3.3): at a
/// junction, an open strip ending at an end point and of fewer than
/// `max_edges` edges is cut off the junction (its edge at the junction is
/// removed) and stays as a line of its own, where two other strips carry
/// the line on; with one other strip the longest short one stays attached,
/// with none the two longest. Repeated until none changes, so a short tree
/// hanging off a line comes off (a shorter fork of it as a piece of its
/// own). Pruning with a lower branch limit
/// keeps the creases of small features; this keeps them from making
/// junctions that are no corners (docs/design.md#detached-branches).
/// @return the new pattern (the input's edges less those cut, in its order)
std::vector<Edge> detach_short_branches(std::size_t num_vertices, const std::vector<Edge>& pattern, double max_edges);

/// Keeps a component of fewer than `min_edges` edges only on evidence of
/// its own (docs/design.md#detached-branches): the lower quartile of its
/// points' normal jumps is at least `min_jump` (radians), and not every
/// point of it lies within `beside` (length units) of the pattern's longer
/// components (a strand doubling a line). Longer components stay as they
/// are.
/// @param points  N x 3
/// @param jump    N, the normal jumps (radians)
/// @return the new pattern (the input's edges less the removed, in its order)
std::vector<Edge> keep_evident_pieces(const Points& points, const std::vector<Edge>& pattern, double min_edges,
                                      const Eigen::VectorXd& jump, double min_jump, double beside);

/// Per-point labels from the crease and border patterns (LabelBits):
/// degree 1 in the crease pattern is an end point, >= 3 a junction.
std::vector<std::uint8_t> classify_points(std::size_t num_vertices, const std::vector<Edge>& crease,
                                          const std::vector<Edge>& border);

}  // namespace featline
