#pragma once
/// @file sheets.h
/// Separation of the two sides of a thin sheet in the neighbor graph.
///
/// The paper's neighbor graph (Sec. 2.1) joins every point to its nearest
/// neighbors. Where two surfaces face each other closer than the kNN radius
/// (the two sides of a thin wall or plate, the walls of a narrow slot), the
/// graph joins them, and every later stage that walks it (the correlation
/// matrices of Sec. 3.1, the spanning graph, the recovery's neighborhoods)
/// mixes the two sides: a flat wall looks like a crease. An edge between
/// two sides is recognised from the local planes at its ends: the planes
/// are nearly parallel, and each end lies well off the other end's plane,
/// in the direction of its normal, beyond the noise or, where the points
/// around both ends show the sheet's two sides (their offsets along the
/// normal split into two runs with a gap), nearer the other side's plane.
/// An edge across a crease joins planes at an angle, and an edge along a
/// curved surface stays close to both planes, so neither is cut.

#include <cstddef>

#include "featline/types.h"

#include <Eigen/Core>

namespace featline {

/// Options of separate_sheets.
struct SheetOptions {
  /// Each end's local plane: the consensus plane of it and its
  /// `plane_neighbors` nearest graph neighbors under a model of two parallel
  /// planes (sheets.cpp), its own side's when the other side is among them.
  int plane_neighbors = 13;
  /// Where the points nearby may show a sheet's two sides, the planes of
  /// both: the consensus over the `sheet_neighbors` nearest points of its
  /// graph 2-ring, split along the normal into two runs (sheets.cpp).
  int sheet_neighbors = 40;
  /// A point's plane is fitted again from its neighbors' normals where they
  /// agree (their tensor's principal axis holds this share of its trace)
  /// and its own is off that axis by more than parallel_deg (sheets.cpp).
  double normal_agreement = 0.75;
  /// The consensus planes are fitted only at the points whose least-squares
  /// plane over their `quick_neighbors` nearest has some neighbor off it as
  /// an edge to be cut would be (sheets.cpp): the other points keep their edges.
  int quick_neighbors = 6;
  /// The planes count as parallel within this angle (degrees). Creases are
  /// sharper than 30 degrees (ALGORITHM.md, truth of the evaluation).
  double parallel_deg = 25.0;
  /// An end lies off the other's plane by more than offset_mu times the
  /// smaller density mu of the two ends (Sec. 2.2) ...
  double offset_mu = 0.5;
  /// ... and by more than noise_factor standard deviations of the noise, so
  /// that noise alone never separates points of one side. The noise is the
  /// larger of the given one and the residuals of the two ends' plane fits,
  /// which see the noise of each side alone.
  double noise_factor = 5.0;
  /// ... or, nearer than that, a sheet is evident at both ends (the offsets
  /// of the points around each split into two runs whose means lie
  /// `separation` deviations apart, with a gap between them, sheets.cpp) and
  /// each end lies nearer the other end's other side than its own plane.
  double separation = 4.0;
  /// ... and the edge climbs off the planes at more than this share of its
  /// length (sine of its angle to them): an edge between the two sides
  /// runs across them, one along a curved side stays near its planes.
  double min_slope = 0.35;
  int threads = 0;  ///< 0: OpenMP's default
  void validate() const;
};

/// Removes from `graph` its edges between the two sides of a thin sheet (see
/// the file comment); the graph stays symmetric and is left untouched when
/// no edge goes. The noise bound is each side's own: the residuals of the
/// consensus planes (a cloud-wide estimate mixes the sides it is to find).
/// @param[in] points N x 3; graph on N vertices; density N values (mu_i).
/// @return the number of undirected edges removed; the result does not
///         depend on `threads`.
std::size_t separate_sheets(const Points& points, NeighborGraph& graph, const Eigen::VectorXd& density,
                            const SheetOptions& opt);

}  // namespace featline
