#pragma once
// What feature recovery (Sec. 4) returns; part of FeatureResult.

#include <cstdint>
#include <string>
#include <vector>

#include "featline/recovery/plane.h"
#include "featline/recovery/splines.h"
#include "featline/types.h"

namespace featline {

/// Counters of a recovery run, in the manner of a solver summary.
struct RecoveryStats {
  std::size_t splines = 0;        ///< strips and loops smoothed
  std::size_t wedges = 0;         ///< crease points with a two-plane fit
  std::size_t wedges_failed = 0;  ///< crease points left at their spline position
  std::size_t wedges_grown = 0;   ///< crease points fitted on the wider neighborhood (RecoveryOptions::grow_rings)
  std::size_t wedges_widest = 0;  ///< ... of wedges_grown: grown on to RecoveryOptions::widest_rings
  /// crease points of `wedges` placed between the fits about them (RecoveryOptions::fit_stride)
  std::size_t wedges_interpolated = 0;
  /// crease points of `wedges` placed on the line of a neighbor's fit,
  /// their own having failed (within 4 strip vertices, moving at most 1.2 mu)
  std::size_t wedges_borrowed = 0;
  std::size_t wedges_curved = 0;  ///< crease points moved onto curved side patches (recovery/patches.h)
  /// crease points whose fit from the votes' groups gave no line, fitted
  /// again from consensus planes (RecoveryOptions; choice 28 of the README)
  std::size_t wedges_restarted = 0;
  /// crease points a junction placed, moved between that place and a wedge
  /// fit of their own (RecoveryOptions::junction_wedges)
  std::size_t wedges_beside_junctions = 0;
  std::size_t corners = 0;          ///< junctions with a corner fit
  std::size_t corners_failed = 0;   ///< junctions left at their detected position
  std::size_t corners_split = 0;    ///< ... of `corners`: junctions holding two corners (RecoveryResult::split_corners)
  std::size_t corners_passing = 0;  ///< ... of `corners`: junctions of a corner and a crease passing by it
  /// ... of `corners`: fitted without the strips found to be no crease at
  /// the corner (spurs: two sectors of one face about them)
  std::size_t corners_spurs = 0;
  std::size_t corners_grown = 0;   ///< ... of `corners`: fitted on the wider neighborhood (RecoveryOptions::grow_rings)
  std::size_t corners_widest = 0;  ///< ... of corners_grown: grown on to RecoveryOptions::widest_rings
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
  /// Wall time of each recovery stage, ms, in the order they ran.
  std::vector<std::pair<std::string, double>> timings;
};

}  // namespace featline
