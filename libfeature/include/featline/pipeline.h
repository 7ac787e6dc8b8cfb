#pragma once
/// @file pipeline.h
/// Feature detection end to end (paper Sec. 2, 3): neighbor graph, density,
/// penalties, edge weights, minimum spanning graphs, pruning, strips.

#include <functional>
#include <string>

#include "featline/delaunay.h"
#include "featline/edge_weights.h"
#include "featline/feature_result.h"
#include "featline/neighbor_graph.h"
#include "featline/noise.h"
#include "featline/penalties.h"
#include "featline/pruning.h"
#include "featline/recovery.h"
#include "featline/types.h"

namespace featline {

/// RecoveryOptions with rings, junction_rings, grow_rings, widest_rings,
/// grow_tolerance, mixture_iterations, fit_stride and the loss scale left
/// to the noise estimate (0; grow_rings, widest_rings, grow_tolerance and
/// mixture_iterations -1).
inline RecoveryOptions auto_recovery_options() {
  RecoveryOptions r;
  r.rings = 0;
  r.junction_rings = 0;
  r.grow_rings = -1;
  r.widest_rings = -1;
  r.fit_stride = 0;
  r.grow_tolerance = -1;
  r.mixture_iterations = -1;
  r.refine_options.scale = 0;
  return r;
}

/// All options of extract_features; the defaults are the paper's, except
/// that rings, alpha, tau, bridge_hops and the recovery's rings,
/// junction_rings, grow_rings, widest_rings, grow_tolerance, mixture_iterations and fit_stride default to "auto":
/// chosen from the cloud's estimated noise (noise.h). Give a value to fix one.
struct ExtractOptions {
  int k = 13;  ///< kNN graph (Sec. 2.1)
  /// kNN graph: drop the edges longer than this times the k-th-neighbor
  /// distance at either end (drop_long_edges: what joins a far outlier to
  /// the surface); 0 keeps them all.
  double long_edge_factor = 4.0;
  GraphKind graph = GraphKind::Knn;  ///< the neighbor graph (Sec. 2.1)
  DelaunayOptions delaunay;          ///< its filters when graph == Delaunay
  int rings = 0;                     ///< neighborhood radius (Sec. 3.1: 1 clean, 2-5 noisy); 0: auto
  CurvatureScale curvature_scale = CurvatureScale::Spacing;  ///< see penalties.h
  double kappa_mu_ref = 0.75;                                ///< see penalties.h
  double alpha = -1.0;                                       ///< crease weight mix (Sec. 3.2); < 0: auto
  double gamma = 0.5;                                        ///< border weight mix (Sec. 3.2)
  double tau = 0.0;                                          ///< crease penalty tolerance (Sec. 3.2: 1); 0: auto
  double tau_border = 0.9;                               ///< border penalty tolerance (Sec. 3.2 uses tau; see README)
  double rho = 0.0;                                      ///< long-cycle allowance in edges; <= 0: sqrt(N)/2 (Sec. 3.2)
  DirectionalTerm directional = DirectionalTerm::Along;  ///< see edge_weights.h
  PruneOptions prune;                                    ///< pruning of both patterns (Sec. 3.3)
  int bridge_hops = -1;        ///< bridge crease gaps of up to this many graph edges (0: off; < 0: auto)
  int border_bridge_hops = 3;  ///< the same for border loops (bridged after pruning, then pruned again)
  /// Merge junctions joined by crease strips shorter than this many times
  /// rings * mean mu (patterns.h merge_junctions; 0: off).
  double merge_junctions = 2.5;
  bool border = true;   ///< also extract the border pattern
  bool recover = true;  ///< run feature recovery (Sec. 4) after detection
  /// Its options (`threads` is taken from here; rings, junction_rings,
  /// fit_stride and refine_options.scale 0: auto; grow_rings, widest_rings, grow_tolerance
  /// and mixture_iterations -1: auto).
  RecoveryOptions recovery = auto_recovery_options();
  int threads = 0;  ///< 0: OpenMP's default; results do not depend on it
  /// Called with a stage name when the stage starts (for progress output).
  std::function<void(const std::string&)> progress;
  void validate() const;
};

/// `opt` with every "auto" field (rings, alpha, tau, bridge_hops, the
/// recovery's rings, junction_rings, grow_rings, widest_rings, grow_tolerance, mixture_iterations, fit_stride and
/// loss scale)
/// set from `p`.
ExtractOptions with_parameters(const ExtractOptions& opt, const AutoParameters& p);

/// Largest coordinate magnitude extract_features takes: squared distances
/// and their sums over a neighborhood must stay finite.
inline constexpr double kMaxCoordinate = 1e150;

/// Runs detection on a cloud (N > k points). Internally reorders the points
/// along a Morton curve for locality; all results are in input order and do
/// not depend on `threads`. Exact duplicates are merged first (when more
/// than k distinct points remain): detection runs on the distinct points,
/// and every copy takes the values of its first occurrence (penalties,
/// normal, recovered position and side; the crease and border label bits,
/// not the junction and end bits), while edges, strips and junctions name
/// first occurrences only.
/// @throws std::invalid_argument for invalid options, non-finite points,
///         coordinates beyond +-kMaxCoordinate or N <= k.
FeatureResult extract_features(const PointCloud& cloud, const ExtractOptions& opt = {});

}  // namespace featline
