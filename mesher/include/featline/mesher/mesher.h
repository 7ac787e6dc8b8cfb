#pragma once
/// @file mesher.h
/// Advancing-front meshing of a point cloud (paper Sec. 5.1): triangles
/// grown from a front over local quadratic patches fitted to the points,
/// with edge lengths from the patches' curvature and a chordal error bound.
///
/// mesh_point_cloud starts the fronts from the recovered feature lines:
/// every face (a part of the surface bounded by creases and borders) is
/// grown from the walks around it, over patches fitted to its own points
/// only, so the creases stay sharp. mesh_surface meshes without features
/// from one seed triangle.

#include <cstddef>
#include <string>

#include <array>
#include <vector>

#include "featline/result.h"
#include "featline/mesher/check.h"
#include "featline/types.h"

namespace featline::mesher {

/// Options of mesh_surface. Lengths in units of the cloud's mean spacing mu
/// (the mean distance of a point to its `neighbors` nearest points) unless
/// said otherwise.
struct MeshOptions {
  /// Uniform target edge length, absolute units; 0: from the curvature.
  double edge = 0.0;
  /// Chordal error bound (sagitta of an edge over a circle of the patch's
  /// largest curvature), in mu.
  double max_error = 0.05;
  double min_edge = 1.0;   ///< edge length clamp, in mu
  double max_edge = 6.0;   ///< edge length clamp, in mu
  int neighbors = 24;      ///< points of each local patch fit
  /// Safety cap on the triangles, as a multiple of the input points
  /// (the front stops and reports when it is reached).
  double max_triangles_per_point = 8.0;
  /// Bounded gradation: a new vertex's target edge length is at most this
  /// times that of the front edge it grows from (> 1).
  double gradation = 1.5;
  /// mesh_point_cloud: constrain the mesh to the feature lines; false
  /// meshes as mesh_surface does (for comparison).
  bool features = true;
  /// Sweeps of tangential relaxation of the free vertices at the end.
  int relax = 3;
  /// Front loops left open with at most this many edges are closed at the
  /// end (hole filling).
  int fill_holes = 48;
  /// Throws std::invalid_argument for values out of range.
  void validate() const;
};

/// What mesh_surface produced.
struct MeshResult {
  Points vertices;      ///< M x 3
  Triangles triangles;  ///< oriented consistently, outward for the seed's normal
  MeshCheck check;      ///< check_mesh of the result
  double mu = 0.0;      ///< the mean spacing used for the relative options
  std::size_t patches = 0;        ///< local patch fits
  std::size_t closed_fronts = 0;  ///< front loops closed
  std::size_t open_fronts = 0;    ///< holes left: groups of mesh border edges off the feature borders
  bool capped = false;            ///< stopped at the triangle cap
  std::size_t faces = 0;          ///< face walks the fronts started from (0 without features)
  /// Fronts seeded where the first fronts did not reach (another piece of
  /// the cloud, a region behind a hole, a face without a closed walk).
  std::size_t seeds = 0;
  std::size_t holes_filled = 0;   ///< leftover front loops closed at the end
  std::size_t repaired = 0;       ///< spots check_mesh found that were cut out and closed again
  std::size_t pieces_dropped = 0; ///< pieces with under 5% of the largest piece's triangles, dropped
  /// Mesh edges on the feature lines (vertex ids), with their kind.
  std::vector<std::array<std::int32_t, 2>> feature_edges;
  std::vector<FeatureKind> feature_kind;
  /// Closed outputs are turned so that their signed volume is positive
  /// (outward normals); true when that was done or needed no flip.
  bool outward = false;
};

/// Meshes the surface sampled by `points` (N >= 10 finite points, of one
/// connected surface) by an advancing front from a seed triangle at the
/// point nearest to the cloud's centroid. Deterministic; prints nothing.
/// @throws std::invalid_argument for too few points or bad options.
MeshResult mesh_surface(const Points& points, const MeshOptions& opt = {});

/// Meshes the surface sampled by `points` keeping the features of
/// `features` (a detection result of these points, with recovery): the
/// recovered creases and borders, resampled by the sizing, become chains
/// of mesh edges, junctions become mesh vertices, and no triangle spans a
/// crease. Without recovery, without strips or with opt.features false it
/// meshes as mesh_surface does. Deterministic; prints nothing.
/// @throws std::invalid_argument for too few points, bad options or a
/// result of another size.
MeshResult mesh_point_cloud(const Points& points, const FeatureResult& features, const MeshOptions& opt = {});

}  // namespace featline::mesher
