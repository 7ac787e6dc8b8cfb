#pragma once
/// @file enrich.h
/// Point-cloud enrichment along the recovered features (paper Sec. 5.2):
/// new points on the feature lines, on the two fitted planes beside each
/// crease and on the planes of each corner, so that an ordinary
/// reconstruction (the Delaunay filter of Sec. 2.1) keeps the creases.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "featline/result.h"
#include "featline/types.h"

namespace featline {

/// What an enriched point is (the `added` property of ENRICHED.ply).
enum class Added : std::uint8_t {
  Original = 0,     ///< an input point (moved onto its plane when snapped)
  Line = 1,         ///< on a recovered crease (up to 0.25 spacing into its wedge) or border line, or a recovered corner
  CreasePlane = 2,  ///< on a fitted plane beside a crease
  CornerPlane = 3,  ///< on a plane of a corner
};

/// Options of enrich_point_cloud. Lengths are in units of mu, the median
/// sampling density (Sec. 2.2) of the points on the feature patterns.
struct EnrichOptions {
  double line_spacing = 0.5;  ///< spacing of the new points along the lines and across the planes
  double band = 2.0;          ///< the planes are sampled out to this distance from their line or corner
  /// Move the input points within `band` of a crease or corner (those the
  /// recovery gave a side, RecoveryResult::side) onto their fitted plane.
  bool snap = false;
  /// Sample each side of a crease on a quadratic height field over its plane
  /// (the quadratic patches of the recovery), which follows a curved face; false: the plane.
  bool curved = true;
  int threads = 0;  ///< threads of the per-vertex fits (0: OpenMP's default); the result does not depend on it
  /// Throws std::invalid_argument unless 0 < line_spacing <= band, band is finite and threads >= 0.
  void validate() const;
};

/// The enriched cloud: the input points first, in input order, then the new
/// ones.
struct EnrichResult {
  Points points;                    ///< (N + M) x 3
  Points normals;                   ///< (N + M) x 3 unit normals
  std::vector<std::uint8_t> added;  ///< N + M, Added
  double spacing = 0.0;             ///< the spacing used, length units (line_spacing * mu)
  std::size_t line_points = 0;      ///< new points of each kind
  std::size_t crease_plane_points = 0;
  std::size_t corner_plane_points = 0;
  std::size_t snapped = 0;  ///< input points moved onto a plane (snap)
  std::size_t num_added() const { return line_points + crease_plane_points + corner_plane_points; }
};

/// Enriches a cloud along the features of `result` (Sec. 5.2).
/// 1. Lines: each strip's recovered line is resampled at `spacing`
///    (resample_feature_lines), the strips meeting at a junction sharing its
///    recovered corner; every vertex becomes a point. A crease vertex away
///    from junctions whose faces meet at theta degrees (between their
///    in-face directions) is moved into the wedge between them, along the
///    bisector, by min(0.25, (cos theta + 0.07) / cos(theta / 2)) `spacing`
///    where that is positive (0.1 at a right angle, none beyond 94 degrees),
///    so that the Delaunay filter's umbrellas close through both faces
///    (docs/design.md#enrich-wedge).
/// 2. Crease planes: at each vertex of a crease line, each side's plane is
///    the plane through the line's tangent that best fits (total least
///    squares, through the line) the input points the recovery put on that
///    side within 3 mu; near a junction the vertex takes the planes of the
///    nearest vertex 3 mu further in. Points go out from the vertex across
///    the line on each plane at `spacing` steps up to `band`.
/// 3. Corner planes: around each recovered corner, each sector's plane is
///    sampled on a grid of `spacing` within `band` of the corner.
/// A plane point is kept only where it lies on the sampled surface: its
/// nearest input point is within `band` of it, lies on the same side or
/// sector (or on no feature), and the plane point is within 0.5 mu of that
/// point's tangent plane; and only when no new point is already within
/// 0.6 `spacing`. New points take the normal of their plane (a line vertex:
/// the mean of its sides' normals), oriented like the result's normals of
/// the side's points; input points keep cloud.normals when the cloud has
/// them, else result.normals.
/// Deterministic (sequential after the per-vertex fits, which do not depend
/// on the thread count).
/// @throws std::invalid_argument when `result` has no recovery
///         (result.recovered) or does not match the cloud, or for bad options.
EnrichResult enrich_point_cloud(const PointCloud& cloud, const FeatureResult& result, const EnrichOptions& opt = {});

}  // namespace featline
