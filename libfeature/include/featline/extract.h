#pragma once
/// @file extract.h
/// Feature extraction end to end (paper Sec. 2-4): neighbor graph, density,
/// penalties, edge weights, minimum spanning graphs, pruning, strips, and
/// the recovery of the lines and corners; the options, and the table of the
/// parameters chosen from the cloud's estimated noise.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "featline/result.h"
#include "featline/types.h"

namespace featline {

/// The expert parameters of extract_features. Every field is optional.
/// Unset, the fields marked "automatic" are chosen from the cloud's
/// estimated noise (auto_choices()); the others take the default named here
/// (the paper's value, or this project's choice where the paper has none).
/// Lengths are in units of the sampling density mu unless said otherwise.
struct Tuning {
  // Detection (Sec. 2-3).
  /// kNN graph: drop the edges longer than this times the k-th-neighbor
  /// distance at either end (what joins a far outlier to the surface); 0
  /// keeps them all, else >= 1. Default 4.
  std::optional<double> long_edge_factor;
  /// Delaunay graph: the long-triangle filter's factor (Sec. 2.1), > 1. Default 3 (paper).
  std::optional<double> delaunay_long_edge_factor;
  /// Cut the graph's edges between the two sides of a thin sheet (a wall or
  /// plate thinner than the neighbors' reach): nearly parallel local planes,
  /// each end well off the other's plane. Default on.
  std::optional<bool> separate_sheets;
  std::optional<bool> delaunay_umbrella;              ///< Delaunay graph: the umbrella filter (Sec. 2.1). Default on
  std::optional<bool> delaunay_long_triangle_filter;  ///< Delaunay graph: the long-triangle filter. Default on
  /// Delaunay graph: pieces of the Delaunay step, one Qhull run each, in
  /// [1, 64]. Default 1 below 32768 distinct points, else 2.
  std::optional<int> delaunay_pieces;
  std::optional<CurvatureScale> curvature_scale;  ///< the curvature penalty (4). Default Spacing
  std::optional<double> kappa_mu_ref;             ///< Spacing: kappa mu of a zero curvature penalty. Default 0.75
  /// Crease evidence from the jumps of one-sided normals between neighbors
  /// (docs/design.md#normal-jumps): a crease edge whose ends' jumps average
  /// at least jump_strong is a candidate whatever tau. Default on.
  std::optional<bool> normal_jumps;
  /// Drop the crease strips that are fillets: round edges between two flat
  /// faces, across which the one-sided normals turn gradually instead of in
  /// one step (docs/design.md#fillets). kNN graph with normal_jumps only.
  /// Default on.
  std::optional<bool> drop_fillets;
  /// Degrees, in [0, 90]. jump_strong (default 25; 90: never) is raised to
  /// 4.3 times the noise estimate's sigma in radians where that is larger.
  /// jump_gate (default 0: off) makes a crease edge need a jump of at least
  /// this (or 2.7 sigma) at one end.
  std::optional<double> jump_gate;
  std::optional<double> jump_strong;
  std::optional<double> gamma;                    ///< border weight mix (Sec. 3.2). Default 0.5
  std::optional<double> tau_border;               ///< border penalty tolerance (Sec. 3.2). Default 0.9
  /// Border edges: weight, per spacing, of how far the cloud reaches beyond each end toward its
  /// angular gap (docs/design.md#border-depth); 0 gives the paper's weight. Default 1
  std::optional<double> border_depth;
  std::optional<double> rho;                   ///< long-cycle allowance in edges, > 0 (Sec. 3.2). Default sqrt(N) / 2
  std::optional<DirectionalTerm> directional;  ///< the directional term of Sec. 3.2. Default Along
  std::optional<double> branch_factor;         ///< prune branches shallower than rho times this (Sec. 3.3). Default 0.5
  /// Drop components of fewer than rho times this edges. Default 0.5. With
  /// branch_rings, crease components down to twice its branch floor are
  /// kept where their normal jumps are evidence (docs/design.md#detached-branches).
  std::optional<double> min_component_factor;
  std::optional<int> bridge_hops;         ///< bridge crease gaps of up to this many edges, [0, 8] (0: off). Automatic
  std::optional<int> border_bridge_hops;  ///< the same for border loops, after pruning. Default 3
  /// Merge junctions joined by crease strips shorter than this times rings
  /// times the mean mu (0: off). Default 2.5.
  std::optional<double> merge_junctions;
  /// Remove rungs: crease strips shorter than this times rings times the
  /// mean mu between two junctions of 3 strips where the line runs on
  /// straight (0: off). Default 5.
  std::optional<double> rung_length;
  /// Crease branches (Sec. 3.3) shorter than rho * branch_factor but of at
  /// least this times the penalty rings in graph edges are kept as lines of
  /// their own, cut off the junction they hang from where two other strips
  /// carry the line on, so that the creases of small features stay without
  /// making junctions that are no corners (docs/design.md#detached-branches).
  /// Crease components of at least twice that, shorter than rho *
  /// min_component_factor, are judged on the same evidence instead of dropped.
  /// kNN graph with normal jumps only; 0: the paper's pruning alone. Default 5.
  std::optional<double> branch_rings;

  // Recovery (Sec. 4).
  std::optional<int> recovery_rings;  ///< neighborhood of a wedge fit, in graph edges (Table 1 "dist"). Automatic
  std::optional<int> junction_rings;  ///< neighborhood of a corner fit, in graph edges. Automatic
  /// Wider neighborhood a wedge or corner fit moves to where its faces stay
  /// planar, in graph edges (0: never). Automatic.
  std::optional<int> grow_rings;
  /// Widest neighborhood a grown fit moves on to, in graph edges (0: never). Automatic.
  std::optional<int> widest_rings;
  /// A wedge fit grows where both sides' RMS residuals grow by at most this share. Automatic.
  std::optional<double> grow_tolerance;
  /// Rounds of the mixture fit of every wedge and corner (0: hard groups). Automatic.
  std::optional<int> mixture_iterations;
  /// Wedge fits at every fit_stride-th vertex of a crease strip (1: every vertex). Automatic.
  std::optional<int> fit_stride;
  /// Distance where the refinement's loss turns robust, in mu. Automatic.
  std::optional<double> loss_scale;
  std::optional<RobustLoss> loss;                 ///< the refinement's robust loss. Default Huber
  std::optional<int> refine_iterations;           ///< Levenberg-Marquardt iterations of the refinement. Default 20
  std::optional<double> refine_change_tolerance;  ///< a refined feature "changed" beyond this, in mu. Default 0.05
  std::optional<int> spline_degree;               ///< degree of the smoothing splines (Sec. 4.1), [1, 7]. Default 3
  std::optional<double> knot_spacing;             ///< knot spacing of the splines. Default 4
  std::optional<double> spline_smoothing;         ///< the splines' second-difference penalty. Default 1e-3
  std::optional<double> vote_margin;      ///< votes below this share of the total are left out (Sec. 4.1). Default 0.2
  std::optional<int> regroup_passes;      ///< regroupings by the nearer plane after the vote. Default 2
  std::optional<double> mixture_outlier;  ///< the mixture's background term, in noise deviations. Default 3
  std::optional<double> fit_agreement;  ///< largest gap of two fits' lines at a vertex placed between them. Default 0.2
  std::optional<double> line_window;    ///< smoothing window of the recovered lines, +-mu (0: off). Default 8
  std::optional<int> line_robust;       ///< reweighting rounds of that smoothing. Default 2
  std::optional<int> junction_rounds;   ///< cap on the voting rounds at a junction (Sec. 4.2). Default 3
  std::optional<bool> split_junctions;  ///< recover two corners at a junction whose planes meet in two. Default on
  std::optional<bool> junction_wedges;  ///< wedge fits of their own for the vertices a junction places. Default on
  std::optional<bool> wedge_restarts;   ///< restart failed wedge fits from consensus planes. Default on
  std::optional<bool> drop_spurs;       ///< fit junctions without their spurs. Default on
  std::optional<double> max_move;       ///< a crease point moves at most this far. Default 3
  std::optional<double> min_plane_rms;  ///< a fit's plane may leave this RMS residual at least. Default 0.25
  std::optional<double> plane_rms_factor;  ///< ... or this many times the noise estimate. Default 3
  std::optional<double> min_crease_angle;  ///< planes closer than this (degrees) give no line. Default 20
  std::optional<bool> curved;              ///< quadratic patches over curved sides. Default on
  std::optional<double> curved_max_move;   ///< a patch moves a crease point at most this far. Default 2
  std::optional<double> curved_f;          ///< F statistic a side's patch must exceed. Default 5
};

/// The options of extract_features: the knobs a user turns, and the rest in
/// `tuning`. The fields marked "automatic" are chosen from the cloud's
/// estimated noise when unset (auto_choices()).
struct ExtractOptions {
  GraphKind graph = GraphKind::Knn;  ///< the neighbor graph (Sec. 2.1)
  int k = 13;                        ///< neighbors per point of the kNN graph (Sec. 2.1, Table 1: 10-16)
  std::optional<int> rings;          ///< penalty neighborhood in graph edges (Sec. 3.1: 1 clean, 2-5 noisy). Automatic
  std::optional<double> alpha;       ///< crease weight mix (Sec. 3.2), [0, 1]. Automatic
  std::optional<double> tau;         ///< crease penalty tolerance (Sec. 3.2: 1), > 0. Automatic
  /// Choose the unset automatic fields from the noise estimate; false: take
  /// the table's clean row of the kNN graph whatever the noise.
  bool automatic = true;
  bool border = true;                         ///< also extract the border pattern
  bool recover = true;                        ///< run feature recovery (Sec. 4) after detection
  RefineMethod refine = RefineMethod::Ceres;  ///< refinement of the recovery's wedge and corner fits
  std::optional<int> threads;                 ///< worker threads (unset: OpenMP's default); results do not depend on it
  /// Called with a stage name when the stage starts (for progress output).
  std::function<void(const std::string&)> progress;
  Tuning tuning;  ///< everything else
  /// @throws std::invalid_argument for a value out of range.
  void validate() const;
};

/// `tuning` with every field that is not automatic set to its default
/// where unset (the automatic ones stay as given).
Tuning with_defaults(const Tuning& tuning = {});

/// One row of the table of automatic choices: the parameters for a graph
/// kind and the noise estimates below `sigma_below` (not taken by an
/// earlier row of that graph).
struct AutoChoice {
  GraphKind graph = GraphKind::Knn;
  double sigma_below = 0.0;  ///< noise estimate (noise units of the graph); the last row of a graph: infinity
  /// regime name and values; loss_scale is the floor of the scale, which is
  /// max(loss_scale, kLossScalePerSigma * sigma)
  AutoParameters values;
};

/// The loss scale grows with the noise: kLossScalePerSigma times sigma, in mu.
inline constexpr double kLossScalePerSigma = 3.0;

/// The table: the clean, noisy and very noisy rows of the kNN graph, then
/// those of the Delaunay graph. The wedge and junction neighborhoods grow with the noise, since
/// the plane fits' variance falls with their size; a wedge fit grows where
/// both faces stay planar. alpha stays 0.5: with the spacing-scaled
/// curvature penalty the paper's lower alpha for noisy data loses creases.
/// The Delaunay graph (about 6 neighbors a point, against about 17) takes
/// sigma from 2-rings in units of its own mu, about 0.74 of the kNN graph's,
/// hence thresholds 0.15 / 0.74 and 0.35 / 0.74, tau 1.2 when clean, one
/// ring more when noisy and one recovery ring more throughout.
const std::vector<AutoChoice>& auto_choices();

/// A column of the table: one automatic parameter.
struct AutoField {
  const char* key;   ///< its key in the report's "parameters"
  const char* flag;  ///< its flag of `featline extract`
  bool integer;      ///< an int (else a double)
  double (*get)(const AutoParameters&);
};

/// The columns, in the order of the report's "parameters" (after "regime").
const std::vector<AutoField>& auto_fields();

/// The parameters chosen for a noise estimate on a graph: the first row of
/// the graph's rows that `noise.sigma` lies below (else the last), with the
/// loss scale max(floor, kLossScalePerSigma * sigma).
AutoParameters choose_parameters(const NoiseEstimate& noise, GraphKind graph = GraphKind::Knn);

/// The table as markdown, one row per regime and graph, one column per field.
std::string auto_choices_markdown();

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
/// @throws DelaunayError when Qhull fails on the Delaunay graph.
FeatureResult extract_features(const PointCloud& cloud, const ExtractOptions& opt = {});

}  // namespace featline
