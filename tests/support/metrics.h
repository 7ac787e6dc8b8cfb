#pragma once
/// @file metrics.h
/// Quality of detected feature points against known feature lines, for the
/// tests and the quality benchmark (namespace featline::testing).
///
/// All functions are O((#points + #samples) log) and meant to be called on
/// clouds of 1e6 points with thousands of true segments.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "featline/result.h"
#include "featline/types.h"
#include "shapes.h"

namespace featline::testing {

/// Mean distance of a point to its nearest other point (the spacing h of
/// bench/eval and of the coverage figures); 0 for fewer than two points.
double mean_nn_spacing(const Points& points);

/// Euclidean distance from p to the closed segment s (degenerate segments
/// are points).
double point_segment_distance(const Eigen::Vector3d& p, const Segment& s);

/// Precision, recall and F1 of a set of detected points against true lines.
struct LineQuality {
  std::size_t detected = 0;       ///< number of detected points
  std::size_t detected_near = 0;  ///< detected points within tol of a true segment
  double true_length = 0.0;       ///< total length of the true segments
  double covered_length = 0.0;    ///< length of the true segments within tol of a detection
  double precision = 1.0;         ///< detected_near / detected (1 when nothing is detected)
  double recall = 1.0;            ///< covered_length / true_length (1 when there is no truth)
  double f1 = 1.0;                ///< 2 P R / (P + R), 0 when P + R = 0
};

/// Quality of the points i with `detected[i]` against `truth`:
/// - precision: fraction of detected points within `tol` (absolute length)
///   of the nearest true segment (exact distances; a hash grid of cell 2 tol
///   over the segments finds the candidates);
/// - recall: fraction of the true total length within `tol` of some
///   detected point; each segment is cut into pieces of length <= tol / 4
///   and a piece counts (with its length) when its midpoint has a detected
///   point within tol (a hash grid over the detected points).
/// @param[in] points   N x 3
/// @param[in] detected N flags
/// @param[in] truth    true segments
/// @param[in] tol      > 0, length units
LineQuality line_quality(const Points& points, const std::vector<bool>& detected, const std::vector<Segment>& truth,
                         double tol);

/// As above with detected[i] = (labels[i] & mask) != 0.
/// @param[in] labels N LabelBits values (FeatureResult::labels)
LineQuality line_quality(const Points& points, const std::vector<std::uint8_t>& labels, std::uint8_t mask,
                         const std::vector<Segment>& truth, double tol);

/// Crease (kLabelCrease vs shape.creases) and border (kLabelBorder vs
/// shape.borders) quality of a labeling of shape.cloud.
struct FeatureQuality {
  LineQuality crease;
  LineQuality border;
};

/// line_quality for creases and borders of a shape at tolerance `tol`.
FeatureQuality feature_quality(const Shape& shape, const std::vector<std::uint8_t>& labels, double tol);

/// How well detected junctions match the true corners.
struct CornerQuality {
  std::size_t true_corners = 0;     ///< number of true corners
  std::size_t found = 0;            ///< true corners with a junction point within tol
  std::size_t junction_points = 0;  ///< points labeled kLabelJunction
  std::size_t junctions_near = 0;   ///< junction points within tol of a true corner
};

/// Matches the points labeled kLabelJunction against `corners` at
/// distance `tol` (brute force over the corners; meant for few corners).
CornerQuality corner_quality(const Points& points, const std::vector<std::uint8_t>& labels,
                             const std::vector<Eigen::Vector3d>& corners, double tol);

/// Distance of line vertices to the true feature lines, the measure of
/// feature recovery (Sec. 4). The vertices measured are the non-junction
/// vertices of the crease strips whose detected point lies within `tol` of a
/// true crease (the same set for every variant, so the variants compare);
/// the `_all` fields measure every vertex and every junction.
struct RecoveryQuality {
  std::size_t vertices = 0;    ///< crease strip vertices that are not junctions
  std::size_t measured = 0;    ///< ... of which measured (detected point within tol)
  double rms_detected = 0.0;   ///< RMS distance of the detected points, length units
  double rms_smoothed = 0.0;   ///< ... of the spline positions s(t_p)
  double rms_recovered = 0.0;  ///< ... of the recovered positions
  /// junctions within 3 tol of a true corner (a split junction counts
  /// twice, each of its corners against its nearest true corner)
  std::size_t corners = 0;
  double corner_detected = 0.0;   ///< RMS distance of those junctions' points to the true corner
  double corner_recovered = 0.0;  ///< ... of their recovered corners
  /// Over every vertex, the ones left out above included: what a user gets.
  double rms_detected_all = 0.0;   ///< RMS over all `vertices` of the detected points' distance
  double rms_recovered_all = 0.0;  ///< ... of the recovered positions
  std::size_t junctions = 0;       ///< all junctions (a split junction counts twice)
  double corner_recovered_all = 0.0;  ///< RMS distance of every recovered corner to its nearest true corner
};

/// Recovery quality of a result with result.recovered set.
RecoveryQuality recovery_quality(const Shape& shape, const FeatureResult& result, double tol);

/// Degree of every vertex in an edge list on `num_vertices` vertices.
std::vector<int> pattern_degrees(std::size_t num_vertices, const std::vector<Edge>& edges);

}  // namespace featline::testing
