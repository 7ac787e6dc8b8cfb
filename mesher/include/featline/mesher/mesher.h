#pragma once
/// @file mesher.h
/// Advancing-front meshing of a point cloud (paper Sec. 5.1): triangles
/// grown from a front over local quadratic patches fitted to the points,
/// with edge lengths from the patches' curvature and a chordal error bound.
///
/// Status: smooth surfaces only. The front starts from one seed triangle
/// and covers the connected surface the seed lies on; fronts from the
/// feature lines (creases kept sharp) are not written yet.

#include <cstddef>
#include <string>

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
  std::size_t open_fronts = 0;    ///< front loops the front could not close (holes left)
  bool capped = false;            ///< stopped at the triangle cap
};

/// Meshes the surface sampled by `points` (N >= 10 finite points, of one
/// connected surface) by an advancing front from a seed triangle at the
/// point nearest to the cloud's centroid. Deterministic; prints nothing.
/// @throws std::invalid_argument for too few points or bad options.
MeshResult mesh_surface(const Points& points, const MeshOptions& opt = {});

}  // namespace featline::mesher
