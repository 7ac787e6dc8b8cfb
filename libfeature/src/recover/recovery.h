#pragma once
// Feature recovery (Sec. 4): spline smoothing of every strip, the simplified
// wedge fit along creases, corner fits at junctions, and the robust
// refinement of both with Ceres.

#include <cstdint>
#include <vector>

#include "featline/result.h"
#include "featline/types.h"
#include "recover/refine.h"
#include "recover/splines.h"

namespace featline {

struct RecoveryOptions {
  SplineOptions spline;  ///< spline smoothing of the strips (Sec. 4.1); knot spacing in units of mu
  int rings = 3;         ///< neighborhood of a wedge fit, in graph edges (Table 1 "dist": 2-4)
  /// A neighbor keeps its vote's group only when |vote| is at least this
  /// share of the votes' total weight (Sec. 4.1 "near-zero votes are left out").
  double vote_margin = 0.2;
  /// After the vote, regroup each fit's neighbors by their nearer plane and
  /// refit, this many times (the votes split about the spline point, which
  /// lies off the true crease).
  int regroup_passes = 2;
  /// A wedge fit moves to the `grow_rings` neighborhood (when above
  /// `rings`; 0: never) if both sides' RMS residuals there stay within
  /// (1 + grow_tolerance) of the narrow fit's (project choice: on noisy
  /// data the line's error falls with the fit's size, where the faces
  /// stay planar; extract_features takes both from the noise, noise.h).
  /// So does a junction's fit, when grow_rings is above `junction_rings`,
  /// where every sector's residual stays within 1.3 times its narrow fit's.
  int grow_rings = 0;
  double grow_tolerance = 0.3;
  /// A wedge or junction fit grown to grow_rings grows once more, to
  /// `widest_rings` (when above grow_rings; 0: never), where every side's
  /// RMS residual stays within 1.2 (a wedge) or 1.1 (a junction's sectors)
  /// times the grown fit's (project choice: large planar faces give their
  /// lines and corners more points; extract_features takes it from the noise).
  int widest_rings = 0;
  /// Rounds of the mixture fit that follows the hard regrouping of every
  /// wedge and junction fit (recover/mixture.cpp; this project's
  /// addition): soft weights from the estimated noise, so that the noise
  /// carrying points across a crease does not pull the planes together.
  /// 0: hard groups only.
  int mixture_iterations = 3;
  /// Background term of the mixture, in standard deviations of the noise:
  /// points farther than about this from every face's plane drop out.
  double mixture_outlier = 3.0;
  /// Wedge fits at every fit_stride-th vertex of a crease strip and at its
  /// last one (project choice: neighborhoods of several rings overlap almost
  /// wholly from one strip vertex to the next). A vertex between two such
  /// anchors whose lines place it within `fit_agreement` mu of each other
  /// goes between the two places, by its index along the strip; elsewhere
  /// it is fitted by itself. 1: every vertex is fitted.
  int fit_stride = 4;
  double fit_agreement = 0.2;
  /// Last, the recovered points of each crease strip are smoothed along it
  /// by local quadratic regression (recovery/line_smoothing.h) over
  /// +-line_window mu of chord length, with `line_robust` reweighting
  /// rounds; junctions keep their corners (project choice). 0: off.
  double line_window = 8.0;
  int line_robust = 2;
  int junction_rounds = 3;  ///< cap on the voting rounds at a junction (Sec. 4.2: 2-3 suffice)
  int junction_rings = 4;   ///< neighborhood of a junction, in graph edges
  /// Two corners a few mu apart merge into one junction (patterns.h). A
  /// junction of 4 strips whose planes meet in two points, not in one, is
  /// recovered as two corners joined by a short crease, the bridge
  /// (RecoveryResult::split_corners; project choice). Likewise a junction
  /// of 5 or more strips, two of which are one crease passing the corner
  /// by a few mu, is recovered as the corner of the other strips and that
  /// crease's line.
  bool split_junctions = true;
  /// A strip vertex a junction places (on the line of its two sectors'
  /// planes) also gets a wedge fit of its own, on its neighborhood without
  /// the points nearest the junction's other planes, and goes between the
  /// two places, weighted by their points (project choice; not at split or
  /// passing junctions).
  bool junction_wedges = true;
  /// A wedge fit whose votes' groups give no crease line (planes closer
  /// than min_crease_angle, a side that is no plane, a line beyond
  /// max_move) starts again from the consensus plane of its neighborhood
  /// and a consensus plane of the points off it (project choice: a strip
  /// vertex far off the crease splits its neighbors with both faces on
  /// each side). A wider fit is taken only where it still gives a line.
  bool wedge_restarts = true;
  /// A junction of 4 or more strips two of whose neighboring sectors are
  /// one face (planes closer than min_crease_angle) leaves out the strip
  /// between them, a spur, and is fitted again with the others (project
  /// choice), where at least 3 remain.
  bool drop_spurs = true;
  /// A crease point is not moved farther than this, in units of mu (a fit
  /// that would is left out and the point keeps its spline position).
  double max_move = 3.0;
  /// The cloud's noise, sqrt(lambda_0) / mu of noise.h (extract_features
  /// sets it from its estimate). A wedge or corner fit is rejected when a
  /// plane leaves an RMS residual above max(min_plane_rms, plane_rms_factor *
  /// noise) mu: that side is curved, or a third face got into it.
  double noise = 0.0;
  double min_plane_rms = 0.25;    ///< in mu (project choice)
  double plane_rms_factor = 3.0;  ///< (project choice)
  /// Two planes closer than this (degrees) give no crease line: the point
  /// keeps its spline position (their intersection would be ill-conditioned).
  double min_crease_angle = 20.0;
  /// After the plane fits, fit a quadratic height field over each plane to
  /// its side and move the crease point to where the two meet
  /// (recovery/patches.h; this project's addition: planes fitted to curved
  /// faces lie off the crease). A point moves at most `curved_max_move` mu.
  /// A side takes its patch only when the patch's three quadratic terms
  /// lower the residual significantly: F statistic above `curved_f`.
  bool curved = true;
  double curved_max_move = 2.0;
  double curved_f = 5.0;
  /// Last, the final guard (recover/guard.cpp): a recovered crease point
  /// more than 1 mu (plus 3 noise deviations, and 4 times its neighbors'
  /// own spread) off the robust line of its 3 neighbors each way along the
  /// strip, or, without such neighbors, more than max_move (plus the
  /// noise) from its detected point, falls back to its spline position
  /// where that passes, else to its detected point; a corner more than 2
  /// mu (plus the noise) beyond its fit's own bound, max(max_move mu, the
  /// junction's radius), from its junction point goes back to that point
  /// (RecoveryStats::rejected, corners_rejected). false: off.
  bool guard = true;
  RefineMethod refine = RefineMethod::Ceres;
  RefineOptions refine_options;  ///< loss and scale of the Ceres refinement
  int threads = 0;               ///< 0: OpenMP's default; results do not depend on it
  void validate() const;
};

/// Recovers the features of a detection result (Sec. 4).
/// @param points    N x 3
/// @param graph     the neighbor graph of the detection (N vertices)
/// @param density   N, mu_i (Sec. 2.2)
/// @param strips    crease and border strips over the same ids
/// @param labels    N LabelBits
/// @throws std::invalid_argument for invalid options or mismatched sizes.
RecoveryResult recover_features(const Points& points, const NeighborGraph& graph, const Eigen::VectorXd& density,
                                const std::vector<Strip>& strips, const std::vector<std::uint8_t>& labels,
                                const RecoveryOptions& opt = {});

}  // namespace featline
