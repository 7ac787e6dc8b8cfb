#pragma once
/// @file feature_result.h
/// What feature detection returns: per-point penalties and labels, the
/// pruned crease and border patterns, and their strips and loops.

#include <cstdint>
#include <string>
#include <vector>

#include "featline/noise.h"
#include "featline/recovery_result.h"
#include "featline/types.h"

namespace featline {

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

/// Wall time of one stage.
struct StageTime {
  std::string name;
  double ms = 0.0;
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
  std::vector<std::uint8_t> labels;  ///< N, LabelBits

  std::vector<Edge> crease_edges;  ///< pruned crease pattern
  std::vector<Edge> border_edges;  ///< pruned border pattern
  std::vector<Strip> strips;       ///< crease strips first, then border strips

  bool recovered = false;   ///< the recovery stage ran (Sec. 4)
  RecoveryResult recovery;  ///< its result, point ids in input order; empty when it did not run

  NoiseEstimate noise;             ///< the cloud's estimated noise (noise.h)
  AutoParameters parameters;       ///< the rings, alpha, tau, ... used: the given ones or the auto choice
  std::size_t graph_edges = 0;     ///< undirected edges of the neighbor graph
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
