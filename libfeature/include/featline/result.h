#pragma once
/// @file result.h
/// What extract_features returns: per-point penalties and labels, the
/// pruned crease and border patterns, their strips and loops, the
/// recovered lines and corners (Sec. 4), the noise estimate and the
/// parameters used.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "featline/types.h"

namespace featline {

/// A uniform B-spline curve on the parameter domain [t_begin, t_end].
///
/// With m spans of length h = (t_end - t_begin) / m and degree p, `knots`
/// always holds m + 2p + 1 ascending values:
/// - open (clamped): p + 1 copies of t_begin, t_begin + i h (i = 1..m-1),
///   p + 1 copies of t_end; m + p control points.
/// - closed (periodic): knots[j] = t_begin + (j - p) h, j = 0..m+2p; m control
///   points, the j-th B-spline (j = 0..m+p-1) weighs control.row(j mod m), so
///   the curve is C^(p-1) across the seam t_begin == t_end.
/// A curve of zero length (all vertices coincident) has degree 0, one
/// control point and t_begin == t_end; it is that constant point. (If the
/// least-squares solve ever failed, fit_spline returns the same constant at
/// the centroid over the full domain.)
struct Spline {
  int degree = 3;                 ///< p
  bool closed = false;            ///< periodic (a loop)
  std::vector<double> knots;      ///< m + 2p + 1 values, see above
  Points control;                 ///< (m + p) x 3 (open) or m x 3 (closed)
  double t_begin = 0, t_end = 0;  ///< parameter domain (chord length); closed: period = t_end - t_begin

  /// Number of spans m.
  int spans() const { return static_cast<int>(knots.size()) - 2 * degree - 1; }
  /// s(t). Closed: t wraps around the period; open: t is clamped to the domain.
  Eigen::Vector3d position(double t) const;
  /// First derivative ds/dt (about unit length for chord-length parameters),
  /// with the same handling of t as position(). Zero for a constant curve.
  Eigen::Vector3d derivative(double t) const;
};

/// Points along the spline about `step` apart in arc length: an integer
/// number of equal arc-length pieces, the count rounded from length / step.
/// Open curves include both ends (at least 2 points); closed curves do not
/// repeat the first point (at least 3 points). A zero-length curve gives
/// its one point.
/// @param[in] step > 0, length units
/// @return K x 3 positions in curve order, starting at s(t_begin)
Points sample_spline(const Spline& spline, double step);

/// Wall time of one stage.
struct StageTime {
  std::string name;
  double ms = 0.0;
};

/// Counters of a recovery run, in the manner of a solver summary.
struct RecoveryStats {
  std::size_t splines = 0;        ///< strips and loops smoothed
  std::size_t wedges = 0;         ///< crease points with a two-plane fit
  std::size_t wedges_failed = 0;  ///< crease points left at their spline position
  std::size_t wedges_grown = 0;   ///< crease points fitted on the wider neighborhood (Tuning::grow_rings)
  std::size_t wedges_widest = 0;  ///< ... of wedges_grown: grown on to Tuning::widest_rings
  /// crease points of `wedges` placed between the fits about them (Tuning::fit_stride)
  std::size_t wedges_interpolated = 0;
  /// crease points of `wedges` placed on the line of a neighbor's fit,
  /// their own having failed (within 4 strip vertices, moving at most 1.2 mu)
  std::size_t wedges_borrowed = 0;
  std::size_t wedges_curved = 0;  ///< crease points moved onto curved side patches (Tuning::curved)
  /// crease points whose fit from the votes' groups gave no line, fitted
  /// again from consensus planes (Tuning::wedge_restarts)
  std::size_t wedges_restarted = 0;
  /// crease points a junction placed, moved between that place and a wedge
  /// fit of their own (Tuning::junction_wedges)
  std::size_t wedges_beside_junctions = 0;
  /// crease points whose recovered position the final guard rejected (far
  /// from the detected point, or off the line of their neighbors along the
  /// strip): back at their spline position, or their detected point
  std::size_t rejected = 0;
  std::size_t corners = 0;          ///< junctions with a corner fit
  std::size_t corners_failed = 0;   ///< junctions left at their detected position
  std::size_t corners_split = 0;    ///< ... of `corners`: junctions holding two corners (RecoveryResult::split_corners)
  std::size_t corners_passing = 0;  ///< ... of `corners`: junctions of a corner and a crease passing by it
  /// ... of `corners`: fitted without the strips found to be no crease at
  /// the corner (spurs: two sectors of one face about them)
  std::size_t corners_spurs = 0;
  std::size_t corners_grown = 0;   ///< ... of `corners`: fitted on the wider neighborhood (Tuning::grow_rings)
  std::size_t corners_widest = 0;  ///< ... of corners_grown: grown on to Tuning::widest_rings
  /// ... of `corners`: corners the final guard rejected (far from the
  /// junction point), back at the junction point
  std::size_t corners_rejected = 0;
  std::size_t refined = 0;         ///< Ceres refinements that were usable
  std::size_t refine_changed = 0;  ///< ... of which moved the feature by more than the change tolerance
  double refine_initial_cost = 0;  ///< sum of the robust costs at the linear fits
  double refine_final_cost = 0;    ///< ... and after the refinement
  int junction_rounds_max = 0;     ///< most voting rounds any junction needed
  double spline_rms = 0;           ///< RMS distance of strip vertices to their splines, length units
};

/// Result of recover_features. Point arrays are in the index space of the
/// inputs (N points).
struct RecoveryResult {
  /// N x 3: recovered positions; equal to the input position where a point
  /// was not moved (points off the features).
  Points positions;
  /// N: which side of which feature a point near a feature lies on, -1 for
  /// none. Crease strip s: 2 s (group A) or 2 s + 1 (group B), A and B as
  /// in fit_wedge_2d with the strip's direction as the frame's z axis.
  /// Junction j: sector_base[j] + t for its sector t (0 .. k - 1 for its k
  /// strips, spurs left out, see corners_spurs; in counterclockwise order
  /// about the corner's axis, sector t after strip t); sector_base[0] =
  /// 2 * (number of strips). Points near a junction get its sector.
  std::vector<std::int32_t> side;
  std::vector<std::int32_t> sector_base;  ///< per junction
  std::vector<Spline> splines;            ///< per strip of the input, in the same order
  /// Per strip: the recovered polyline, one row per strip vertex; ends at a
  /// junction lie on its recovered corner.
  std::vector<Points> lines;
  /// Per strip: the spline positions s(t_p) of its vertices (before the wedge fits).
  std::vector<Points> smoothed;
  std::vector<std::int32_t> junctions;  ///< point id of each junction (degree >= 3)
  /// recovered corner of each junction (of a split one: the midpoint of
  /// its bridge, see split_corners; of one without a corner fit: the mean
  /// of its strips' wedge fits at its point, else its detected point)
  std::vector<Eigen::Vector3d> corners;
  std::vector<std::vector<Plane>> corner_planes;  ///< the planes of each junction's sectors
  /// Per junction: empty, or the two corners of a junction found to hold two
  /// (a junction of 4 strips whose planes meet in two points joined by a
  /// short crease, the bridge); its entry in `corners` is then the bridge's
  /// midpoint, and each strip ends at its own corner, then along the bridge.
  std::vector<std::vector<Eigen::Vector3d>> split_corners;
  /// Per junction: empty, or one point where a crease passes by the corner
  /// a few mu off, merged with it into the junction (two of its strips are
  /// that crease, running both ways): the crease's point nearest the
  /// corner, where those two strips end.
  std::vector<std::vector<Eigen::Vector3d>> passing_points;
  RecoveryStats stats;
  std::vector<StageTime> timings;  ///< the recovery's stages in the order they ran
};

/// Estimated noise of a cloud.
struct NoiseEstimate {
  /// The median over the smooth parts of the sampled points' sqrt(lambda_0) /
  /// mu: the RMS distance of a point's 1-ring (its kNN neighbors and itself)
  /// to their least-squares plane, in units of the point's density. Points
  /// near creases, corners, small features and thin sheets only raise the
  /// ratio, and on some parts they are most of the points, so the estimate
  /// is the lower quartile times the median-to-quartile ratio of a surface
  /// without features (1.18): about 0 for exact samples of a smooth surface,
  /// about 0.6 sigma / mu for Gaussian noise of standard deviation sigma
  /// along the normal, saturating near 0.4 when the noise exceeds the spacing.
  double sigma = 0.0;
  std::size_t samples = 0;  ///< points the median was taken over
};

/// The parameters the noise estimate chooses (a row of auto_choices(),
/// extract.h, which holds their values), or those a run used
/// (FeatureResult::parameters).
struct AutoParameters {
  std::string regime;           ///< "clean", "noisy" or "very noisy"
  int rings = 0;                ///< penalty neighborhood (Sec. 3.1)
  double alpha = 0.0;           ///< crease weight mix (Sec. 3.2)
  double tau = 0.0;             ///< crease penalty tolerance (Sec. 3.2)
  int bridge_hops = 0;          ///< crease gap bridging
  int recovery_rings = 0;       ///< neighborhood of the wedge fits (Sec. 4.1)
  int junction_rings = 0;       ///< neighborhood of the corner fits (Sec. 4.2)
  int grow_rings = 0;           ///< wider wedge neighborhood where the faces stay planar (0: none)
  int widest_rings = 0;         ///< ... and the widest, tried by the grown fits (0: none)
  int fit_stride = 0;           ///< wedge fits at every fit_stride-th crease vertex (Sec. 4.1)
  double grow_tolerance = 0.0;  ///< ... taken where both sides' RMS residuals grow by at most this share
  int mixture_iterations = 0;   ///< rounds of the wedge and junction mixture fits (0: hard groups)
  double loss_scale = 0.0;      ///< robust loss scale of the refinement, in mu
};

/// Bits of the per-point label (the `label` property of LABELS.ply).
enum LabelBits : std::uint8_t {
  kLabelCrease = 1,    ///< on the crease pattern
  kLabelBorder = 2,    ///< on the border pattern
  kLabelJunction = 4,  ///< crease pattern vertex of degree >= 3 (corner)
  kLabelEnd = 8,       ///< crease pattern vertex of degree 1
};

/// Kind of a feature line (the `kind` property of LINES.ply).
enum class FeatureKind : std::uint8_t { Crease = 1, Border = 2 };

/// A crease strip or border loop: a maximal path of the pattern whose inner
/// vertices have degree 2 (ending at junctions or end points), or a loop.
struct Strip {
  FeatureKind kind = FeatureKind::Crease;
  bool closed = false;                 ///< a loop: last vertex joins the first
  std::vector<std::int32_t> vertices;  ///< point ids in order along the line
};

/// How a run ended, in the manner of a solver summary.
enum class Status {
  Ok,          ///< features computed
  Degenerate,  ///< valid but degenerate input (e.g. all points coincide); no features
};

/// Result of feature detection. Every per-point array is in input order.
struct FeatureResult {
  Status status = Status::Ok;
  std::string message;  ///< human-readable summary of a non-Ok status

  Points normals;                    ///< N x 3, e0 oriented consistently (or the input normals)
  Eigen::VectorXd density;           ///< N, mu_i (Sec. 2.2), length units of the input
  Eigen::VectorXd curvature;         ///< N, kappa_i, Eq. (3)
  Eigen::VectorXd crease_penalty;    ///< N, scalar factor of Eq. (5), in [0, 1]
  Eigen::VectorXd border_penalty;    ///< N, min of the scalar factors of Eq. (6) and (7)
  Eigen::VectorXd corner_penalty;    ///< N, Eq. (8)
  /// N, radians: the largest angle between a point's one-sided normal and its
  /// near neighbors' (docs/design.md#normal-jumps); empty when
  /// Tuning::normal_jumps is off or the status is Degenerate
  Eigen::VectorXd normal_jump;
  std::vector<std::uint8_t> labels;  ///< N, LabelBits

  std::vector<Edge> crease_edges;  ///< pruned crease pattern
  std::vector<Edge> border_edges;  ///< pruned border pattern
  std::vector<Strip> strips;       ///< crease strips first, then border strips

  bool recovered = false;   ///< the recovery stage ran (Sec. 4)
  RecoveryResult recovery;  ///< its result, point ids in input order; empty when it did not run

  NoiseEstimate noise;             ///< the cloud's estimated noise
  AutoParameters parameters;       ///< the automatic parameters used: given, or chosen from `noise`
  std::size_t graph_edges = 0;     ///< undirected edges of the neighbor graph
  std::size_t sheet_edges_cut = 0; ///< graph edges cut between the sides of thin sheets (Tuning::separate_sheets)
  std::size_t fillet_strips = 0;   ///< crease strips dropped as fillets (Tuning::drop_fillets)
  double mean_density = 0.0;       ///< mean of mu over all points
  double rho = 0.0;                ///< long-cycle allowance used (Sec. 3.2)
  std::vector<StageTime> timings;  ///< stages in the order they ran

  std::size_t num_points() const { return labels.size(); }
};

/// Counts that the report prints, derived from a result.
struct FeatureCounts {
  std::size_t points = 0, graph_edges = 0, crease_points = 0, border_points = 0, junctions = 0, ends = 0,
              crease_strips = 0, crease_loops = 0, border_strips = 0, border_loops = 0;
};

/// Counts of a result (labels and strips).
FeatureCounts count_features(const FeatureResult& result);

}  // namespace featline
