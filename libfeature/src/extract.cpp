#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <optional>
#include <utility>

#include "detail/parallel.h"
#include "detect/density.h"
#include "detect/fillets.h"
#include "detect/normal_jumps.h"
#include "detect/normals.h"
#include "detect/patterns.h"
#include "detect/spanning_graph.h"
#include "geometry/morton.h"
#include "detect/delaunay.h"
#include "detect/edge_weights.h"
#include "detect/neighbor_graph.h"
#include "detect/noise.h"
#include "detect/penalties.h"
#include "detect/sheets.h"
#include "detect/pruning.h"
#include "featline/extract.h"
#include "recover/recovery.h"

namespace featline {
namespace {

class StageClock {
 public:
  StageClock(FeatureResult& r, const ExtractOptions& opt) : result_(r), opt_(opt) {}
  /// Starts a stage; `already_ms` of it were spent before the call.
  void start(const std::string& name, double already_ms = 0.0) {
    stop();
    name_ = name;
    if (opt_.progress) opt_.progress(name);
    begin_ = std::chrono::steady_clock::now() - std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                    std::chrono::duration<double, std::milli>(already_ms));
  }
  void stop() {
    if (name_.empty()) return;
    const auto ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin_).count();
    result_.timings.push_back({name_, ms});
    name_.clear();
  }

 private:
  FeatureResult& result_;
  const ExtractOptions& opt_;
  std::string name_;
  std::chrono::steady_clock::time_point begin_;
};

// Pattern edges in input ids, a < b, sorted.
std::vector<Edge> to_input_ids(const std::vector<Edge>& edges, const std::vector<std::int32_t>& order) {
  std::vector<Edge> out;
  out.reserve(edges.size());
  for (const Edge& e : edges) {
    const std::int32_t a = order[static_cast<std::size_t>(e.a)], b = order[static_cast<std::size_t>(e.b)];
    out.push_back({std::min(a, b), std::max(a, b)});
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Scatters a per-point array from Morton order back to input order.
Eigen::VectorXd to_input_order(const Eigen::VectorXd& v, const std::vector<std::int32_t>& order, int threads) {
  Eigen::VectorXd out(v.size());
#pragma omp parallel for num_threads(detail::resolve_threads(threads)) schedule(static)
  for (Eigen::Index i = 0; i < v.size(); ++i) out[order[static_cast<std::size_t>(i)]] = v[i];
  return out;
}

// The stages' options of one run: the one place where ExtractOptions are
// resolved, the unset automatic fields from `chosen`, the other unset ones
// at the stages' defaults.
struct StageOptions {
  KnnOptions knn{13, 0, 4.0};
  DelaunayOptions delaunay;
  bool separate_sheets = true;
  SheetOptions sheets;
  PenaltyOptions penalties;
  bool normal_jumps = true;
  double jump_gate = 0.0, jump_strong = 25.0;  // degrees
  bool drop_fillets = true;
  FilletOptions fillets;
  EdgeWeightOptions weights;
  PruneOptions prune;
  std::optional<double> rho;  // unset: sqrt(N) / 2
  int bridge_hops = 0;
  int border_bridge_hops = 3;
  double merge_junctions = 2.5;
  double rung_length = 5.0;  // in rings times the mean density; 0: off
  double branch_rings = 5.0;  // crease branches: in rings, in graph edges; 0: the paper's limit alone
  RecoveryOptions recovery;
  AutoParameters used;  // the automatic parameters as resolved
};

// Calls f(tuning field, stage field) for every field of Tuning that is not
// automatic and whose default is a value of its stage's options.
template <class T, class S, class F>
void for_each_tuned(T& t, S& s, F&& f) {
  f(t.long_edge_factor, s.knn.long_edge_factor);
  f(t.delaunay_long_edge_factor, s.delaunay.long_edge_factor);
  f(t.separate_sheets, s.separate_sheets);
  f(t.delaunay_umbrella, s.delaunay.umbrella);
  f(t.delaunay_long_triangle_filter, s.delaunay.long_triangle_filter);
  f(t.curvature_scale, s.penalties.curvature_scale);
  f(t.kappa_mu_ref, s.penalties.kappa_mu_ref);
  f(t.normal_jumps, s.normal_jumps);
  f(t.drop_fillets, s.drop_fillets);
  f(t.jump_gate, s.jump_gate);
  f(t.jump_strong, s.jump_strong);
  f(t.gamma, s.weights.gamma);
  f(t.tau_border, s.weights.tau_border);
  f(t.border_depth, s.weights.border_depth);
  f(t.directional, s.weights.directional);
  f(t.branch_factor, s.prune.branch_factor);
  f(t.min_component_factor, s.prune.min_component_factor);
  f(t.border_bridge_hops, s.border_bridge_hops);
  f(t.merge_junctions, s.merge_junctions);
  f(t.rung_length, s.rung_length);
  f(t.branch_rings, s.branch_rings);
  auto& r = s.recovery;
  f(t.loss, r.refine_options.loss);
  f(t.refine_iterations, r.refine_options.max_iterations);
  f(t.refine_change_tolerance, r.refine_options.change_tolerance);
  f(t.spline_degree, r.spline.degree);
  f(t.knot_spacing, r.spline.knot_spacing);
  f(t.spline_smoothing, r.spline.smoothing);
  f(t.vote_margin, r.vote_margin);
  f(t.regroup_passes, r.regroup_passes);
  f(t.mixture_outlier, r.mixture_outlier);
  f(t.fit_agreement, r.fit_agreement);
  f(t.line_window, r.line_window);
  f(t.line_robust, r.line_robust);
  f(t.junction_rounds, r.junction_rounds);
  f(t.split_junctions, r.split_junctions);
  f(t.junction_wedges, r.junction_wedges);
  f(t.wedge_restarts, r.wedge_restarts);
  f(t.drop_spurs, r.drop_spurs);
  f(t.max_move, r.max_move);
  f(t.min_plane_rms, r.min_plane_rms);
  f(t.plane_rms_factor, r.plane_rms_factor);
  f(t.min_crease_angle, r.min_crease_angle);
  f(t.curved, r.curved);
  f(t.curved_max_move, r.curved_max_move);
  f(t.curved_f, r.curved_f);
}

StageOptions resolve(const ExtractOptions& o, const AutoParameters& chosen) {
  StageOptions s;
  const Tuning& t = o.tuning;
  for_each_tuned(t, s, [](const auto& given, auto& field) {
    if (given) field = *given;
  });
  const int threads = o.threads.value_or(0);  // 0: OpenMP's default
  s.knn.k = o.k;
  s.knn.threads = threads;
  s.delaunay.threads = threads;
  s.delaunay.pieces = t.delaunay_pieces.value_or(0);  // 0: by the number of points
  s.penalties.rings = o.rings.value_or(chosen.rings);
  s.penalties.threads = threads;
  s.weights.alpha = o.alpha.value_or(chosen.alpha);
  s.weights.tau = o.tau.value_or(chosen.tau);
  s.weights.threads = threads;
  s.rho = t.rho;
  s.bridge_hops = t.bridge_hops.value_or(chosen.bridge_hops);
  RecoveryOptions& r = s.recovery;
  r.rings = t.recovery_rings.value_or(chosen.recovery_rings);
  r.junction_rings = t.junction_rings.value_or(chosen.junction_rings);
  r.grow_rings = t.grow_rings.value_or(chosen.grow_rings);
  r.widest_rings = t.widest_rings.value_or(chosen.widest_rings);
  r.fit_stride = t.fit_stride.value_or(chosen.fit_stride);
  r.grow_tolerance = t.grow_tolerance.value_or(chosen.grow_tolerance);
  r.mixture_iterations = t.mixture_iterations.value_or(chosen.mixture_iterations);
  r.refine_options.scale = t.loss_scale.value_or(chosen.loss_scale);
  r.refine = o.refine;
  r.threads = threads;
  AutoParameters& u = s.used;
  u.regime = chosen.regime;
  u.rings = s.penalties.rings;
  u.alpha = s.weights.alpha;
  u.tau = s.weights.tau;
  u.bridge_hops = s.bridge_hops;
  u.recovery_rings = r.rings;
  u.junction_rings = r.junction_rings;
  u.grow_rings = r.grow_rings;
  u.widest_rings = r.widest_rings;
  u.fit_stride = r.fit_stride;
  u.grow_tolerance = r.grow_tolerance;
  u.mixture_iterations = r.mixture_iterations;
  u.loss_scale = r.refine_options.scale;
  return s;
}

// The values extract_features takes when `automatic` is off.
const AutoParameters& fixed_parameters() { return auto_choices().front().values; }

}  // namespace

Tuning with_defaults(const Tuning& tuning) {
  Tuning t = tuning;
  const StageOptions s = resolve(ExtractOptions{}, fixed_parameters());
  for_each_tuned(t, s, [](auto& given, const auto& field) {
    if (!given) given = field;
  });
  return t;
}

void ExtractOptions::validate() const {
  const StageOptions s = resolve(*this, fixed_parameters());
  FEATLINE_CHECK(!threads || *threads >= 0, "threads must be >= 0");
  FEATLINE_CHECK(!tuning.delaunay_pieces || (*tuning.delaunay_pieces >= 1 && *tuning.delaunay_pieces <= 64),
                 "delaunay_pieces must lie in [1, 64]");
  KnnOptions{s.knn.k, s.knn.threads}.validate();
  FEATLINE_CHECK(s.knn.long_edge_factor == 0 || (s.knn.long_edge_factor >= 1 && std::isfinite(s.knn.long_edge_factor)),
                 "long_edge_factor must be 0 (off) or at least 1");
  s.penalties.validate();
  s.weights.validate();
  s.prune.validate();
  if (graph == GraphKind::Delaunay) s.delaunay.validate();
  if (recover) s.recovery.validate();
  FEATLINE_CHECK(!s.rho || (*s.rho > 0 && std::isfinite(*s.rho)), "rho must be positive and finite");
  FEATLINE_CHECK(s.merge_junctions >= 0 && std::isfinite(s.merge_junctions), "merge_junctions must be >= 0");
  FEATLINE_CHECK(s.rung_length >= 0 && std::isfinite(s.rung_length), "rung_length must be finite and >= 0");
  FEATLINE_CHECK(s.branch_rings >= 0 && std::isfinite(s.branch_rings), "branch_rings must be finite and >= 0");
  FEATLINE_CHECK(s.jump_gate >= 0 && s.jump_gate <= 90 && s.jump_strong >= 0 && s.jump_strong <= 90,
                 "jump_gate and jump_strong must lie in [0, 90] degrees");
  FEATLINE_CHECK(s.bridge_hops >= 0 && s.bridge_hops <= 8 && s.border_bridge_hops >= 0 && s.border_bridge_hops <= 8,
                 "bridge_hops and border_bridge_hops must lie in [0, 8]");
}

FeatureCounts count_features(const FeatureResult& result) {
  FeatureCounts c;
  c.points = result.labels.size();
  c.graph_edges = result.graph_edges;
  for (std::uint8_t l : result.labels) {
    c.crease_points += (l & kLabelCrease) ? 1 : 0;
    c.border_points += (l & kLabelBorder) ? 1 : 0;
    c.junctions += (l & kLabelJunction) ? 1 : 0;
    c.ends += (l & kLabelEnd) ? 1 : 0;
  }
  for (const Strip& s : result.strips) {
    if (s.kind == FeatureKind::Crease)
      ++(s.closed ? c.crease_loops : c.crease_strips);
    else
      ++(s.closed ? c.border_loops : c.border_strips);
  }
  return c;
}

namespace {

// The patterns of Sec. 3.2-3.3 from the candidate edges, and the normals'
// orientation when `orient`.
struct Patterns {
  Points oriented;
  std::vector<Edge> crease, border;
  std::vector<StageTime> timings;  // in the order of the report
};

// Three independent tasks side by side (each single-threaded, so the
// result does not depend on the thread count): the orientation of the
// normals, which only the output uses, the crease pattern and the border
// pattern. Their stage times overlap.
Patterns find_patterns(const Points& pts, const NeighborGraph& graph, const PointPenalties& pen,
                       const EdgeCandidates& cand, const StageOptions& opt, bool orient, bool border_pattern,
                       double rho, int rho_edges, double mean_density, int threads, const Eigen::VectorXd* jump,
                       double min_jump) {
  const std::size_t n = static_cast<std::size_t>(pts.rows());
  Patterns out;
  Points& oriented = out.oriented;
  std::vector<Edge>&crease = out.crease, &border = out.border;
  StageTime t_normals{"normals", 0}, t_crease_msg{"crease spanning graph", 0}, t_border_msg{"border spanning graph", 0},
      t_bridge{"gap bridging", 0}, t_prune{"pruning", 0}, t_border_prune{"border pruning", 0},
      t_merge{"junction merging", 0};
  std::exception_ptr failure[3];
  const auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  };
#pragma omp parallel sections num_threads(std::min(3, detail::resolve_threads(threads)))
  {
#pragma omp section
    try {
      if (orient) {
        const auto t = std::chrono::steady_clock::now();
        oriented = orient_normals(pts, graph, pen.normal);
        t_normals.ms = since(t);
      }
    } catch (...) {
      failure[0] = std::current_exception();
    }
#pragma omp section
    try {
      auto t = std::chrono::steady_clock::now();
      std::vector<Edge> msg = minimum_spanning_graph(n, cand.crease, rho_edges);
      t_crease_msg.ms = since(t);
      // Crease gaps are bridged before pruning, so that a piece cut off
      // near a corner is still attached when the spurs are judged.
      if (opt.bridge_hops > 0) {
        t = std::chrono::steady_clock::now();
        msg = bridge_gaps(graph, pts, msg, rho_edges, opt.bridge_hops);
        t_bridge.ms = since(t);
      }
      t = std::chrono::steady_clock::now();
      // Crease branches down to branch_rings x rings edges are kept, those
      // under the paper's rho x branch_factor cut off their junctions as
      // lines of their own; they need the normal jumps as their evidence,
      // which the Delaunay graph's 1-rings of about 6 are too small to give
      // (`jump` is null there; docs/design.md#detached-branches).
      PruneOptions crease_prune = opt.prune;
      const bool pieces = jump && opt.branch_rings > 0 &&
                          opt.branch_rings * opt.penalties.rings < opt.prune.branch_factor * rho;
      if (pieces) {
        crease_prune.branch_factor = opt.branch_rings * opt.penalties.rings / rho;
        // Components too are judged on their evidence below, not dropped
        // for being under rho x min_component_factor: rho grows with the
        // cloud (sqrt(N) / 2) while the pieces that gaps in the evidence
        // leave along a long shallow crease do not. A component with no
        // line to continue needs twice a branch's length: the false pieces
        // that noise and tight curvature leave on smooth faces are about a
        // branch long (docs/design.md#detached-branches).
        crease_prune.min_component_factor =
            std::min(crease_prune.min_component_factor, 2.0 * crease_prune.branch_factor);
      }
      crease = prune_pattern(n, msg, cand.crease, rho, crease_prune, &graph);
      if (pieces) crease = detach_short_branches(n, crease, opt.prune.branch_factor * rho);
      // Rungs between two creases a few mu apart (docs/design.md#rungs),
      // before junctions are merged: merging a rung's two ends would pinch
      // the two lines into one point.
      if (opt.rung_length > 0) crease = remove_rungs(pts, crease, opt.rung_length * opt.penalties.rings * mean_density);
      t_prune.ms = since(t);
      if (opt.merge_junctions > 0 && !crease.empty()) {
        t = std::chrono::steady_clock::now();
        for (int round = 0; round < 3; ++round) {  // a merge can make strands parallel, and back
          std::vector<Edge> merged =
              merge_junctions(pts, crease, pen.corner, opt.merge_junctions * opt.penalties.rings * mean_density);
          if (merged == crease) break;
          crease = std::move(merged);
        }
        t_merge.ms = since(t);
      }
      // The pieces, also those that rung removal and merging cut off, on
      // their evidence: jumps of at least jump_strong, not beside a line
      // within 2 mu.
      if (pieces) {
        t = std::chrono::steady_clock::now();
        crease = keep_evident_pieces(pts, crease, opt.prune.branch_factor * rho, *jump, min_jump, 2.0 * mean_density);
        t_prune.ms += since(t);
      }
    } catch (...) {
      failure[1] = std::current_exception();
    }
#pragma omp section
    try {
      if (border_pattern) {
        auto t = std::chrono::steady_clock::now();
        const std::vector<Edge> msg = minimum_spanning_graph(n, cand.border, rho_edges);
        t_border_msg.ms = since(t);
        // Border gaps are bridged after pruning, once the fragments on
        // smooth parts are gone; bridging may leave a spur beside its
        // target, so the bridged pattern is pruned again.
        t = std::chrono::steady_clock::now();
        border = prune_pattern(n, msg, cand.border, rho, opt.prune, &graph);
        if (opt.border_bridge_hops > 0 && !border.empty())
          border = prune_pattern(n, bridge_gaps(graph, pts, border, rho_edges, opt.border_bridge_hops), cand.border,
                                 rho, opt.prune, &graph);
        t_border_prune.ms = since(t);
      }
    } catch (...) {
      failure[2] = std::current_exception();
    }
  }
  for (const std::exception_ptr& f : failure)
    if (f) std::rethrow_exception(f);
  if (orient) out.timings.push_back(t_normals);
  out.timings.push_back(t_crease_msg);
  if (border_pattern) out.timings.push_back(t_border_msg);
  if (opt.bridge_hops > 0) out.timings.push_back(t_bridge);
  out.timings.push_back(t_prune);
  if (border_pattern) out.timings.push_back(t_border_prune);
  if (opt.merge_junctions > 0 && !crease.empty()) out.timings.push_back(t_merge);
  return out;
}

// Recovery (Sec. 4) on the Morton-ordered points `pts`; its result goes to
// `result` in input order, junctions in ascending input id.
void recover_in_input_order(const Points& pts, const NeighborGraph& graph, const Eigen::VectorXd& mu,
                            const std::vector<std::int32_t>& order, const RecoveryOptions& options,
                            FeatureResult& result) {
  const std::size_t n = order.size();
  const auto N = static_cast<Eigen::Index>(n);
  std::vector<std::int32_t> rank(n);  // input id -> Morton id
  for (std::size_t i = 0; i < n; ++i) rank[static_cast<std::size_t>(order[i])] = static_cast<std::int32_t>(i);
  std::vector<Strip> strips = result.strips;
  for (Strip& s : strips)
    for (std::int32_t& v : s.vertices) v = rank[static_cast<std::size_t>(v)];
  std::vector<std::uint8_t> labels(n);
  for (std::size_t i = 0; i < n; ++i) labels[i] = result.labels[static_cast<std::size_t>(order[i])];
  RecoveryOptions ropt = options;
  ropt.noise = result.noise.sigma;
  RecoveryResult rec = recover_features(pts, graph, mu, strips, labels, ropt);
  RecoveryResult& out = result.recovery;
  out.positions.resize(N, 3);
  out.side.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    out.positions.row(order[i]) = rec.positions.row(static_cast<Eigen::Index>(i));
    out.side[static_cast<std::size_t>(order[i])] = rec.side[i];
  }
  out.splines = std::move(rec.splines);
  out.lines = std::move(rec.lines);
  out.smoothed = std::move(rec.smoothed);
  // Junctions in ascending input id, their sector labels renumbered to match.
  const std::size_t J = rec.junctions.size();
  std::vector<std::size_t> by_id(J);
  for (std::size_t j = 0; j < J; ++j) by_id[j] = j;
  std::sort(by_id.begin(), by_id.end(), [&](std::size_t a, std::size_t b) {
    return order[static_cast<std::size_t>(rec.junctions[a])] < order[static_cast<std::size_t>(rec.junctions[b])];
  });
  const auto first_sector = static_cast<std::int32_t>(2 * result.strips.size());
  std::vector<std::int32_t> degree(J), new_base(J);
  for (std::size_t j = 0; j < J; ++j) {
    const std::int32_t end = j + 1 < J ? rec.sector_base[j + 1] : std::numeric_limits<std::int32_t>::max();
    degree[j] = j + 1 < J ? end - rec.sector_base[j] : 0;
  }
  if (J > 0) {  // the last junction's degree: its planes, else its incident strip ends
    std::int32_t ends = 0;
    const std::int32_t last = rec.junctions[J - 1];
    for (const Strip& st : strips)
      if (!st.closed && st.vertices.size() >= 2 && st.kind == FeatureKind::Crease)
        ends += (st.vertices.front() == last) + (st.vertices.back() == last);
    const auto planes = static_cast<std::int32_t>(rec.corner_planes[J - 1].size());
    degree[J - 1] = planes > 0 ? planes : ends;
  }
  std::int32_t base = first_sector;
  for (const std::size_t j : by_id) {
    new_base[j] = base;
    base += degree[j];
  }
  for (std::int32_t& side : out.side) {
    if (side < first_sector) continue;
    const auto j = static_cast<std::size_t>(std::upper_bound(rec.sector_base.begin(), rec.sector_base.end(), side) -
                                            rec.sector_base.begin() - 1);
    side = new_base[j] + (side - rec.sector_base[j]);
  }
  for (const std::size_t j : by_id) {
    out.junctions.push_back(order[static_cast<std::size_t>(rec.junctions[j])]);
    out.sector_base.push_back(new_base[j]);
    out.corners.push_back(rec.corners[j]);
    out.corner_planes.push_back(std::move(rec.corner_planes[j]));
    out.split_corners.push_back(std::move(rec.split_corners[j]));
    out.passing_points.push_back(std::move(rec.passing_points[j]));
  }
  out.stats = rec.stats;
  out.timings = rec.timings;
  for (const auto& [name, ms] : rec.timings) result.timings.push_back({name, ms});
  result.recovered = true;
}

// Detection on a cloud without exact duplicates; `order` is its Morton
// order, which took `order_ms`.
FeatureResult extract_distinct(const PointCloud& cloud, const ExtractOptions& given,
                               const std::vector<std::int32_t>& order, double order_ms) {
  const std::size_t n = cloud.size();
  FEATLINE_CHECK(n > static_cast<std::size_t>(given.k), "extract_features needs more than k points");
  FEATLINE_CHECK(cloud.normals.rows() == 0 || cloud.has_normals(), "normals must be given for every point or none");
  const auto N = static_cast<Eigen::Index>(n);

  FeatureResult result;
  StageClock clock(result, given);
  const int threads = given.threads.value_or(0);
  const StageOptions graph_opt = resolve(given, fixed_parameters());  // the stages before the noise estimate

  clock.start("spatial order", order_ms);
  Points pts(N, 3);
#pragma omp parallel for num_threads(detail::resolve_threads(threads)) schedule(static)
  for (Eigen::Index i = 0; i < N; ++i) pts.row(i) = cloud.points.row(order[static_cast<std::size_t>(i)]);

  NeighborGraph graph;
  if (given.graph == GraphKind::Delaunay) {
    clock.start("delaunay graph");
    graph = std::move(delaunay_graph(pts, graph_opt.delaunay).graph);
  } else {
    clock.start("knn graph");
    graph = knn_graph(pts, graph_opt.knn);
  }

  clock.start("density");
  Eigen::VectorXd mu = sampling_density(pts, graph, threads);

  clock.start("noise estimate");
  const bool sparse = given.graph == GraphKind::Delaunay;  // about 6 neighbors, not 14
  result.noise = estimate_noise(pts, graph, mu, 8, threads, sparse ? 2 : 1);
  if (graph_opt.separate_sheets) {
    clock.start("sheet separation");
    SheetOptions sheet_opt = graph_opt.sheets;
    sheet_opt.threads = threads;
    result.sheet_edges_cut = separate_sheets(pts, graph, mu, sheet_opt);
    // Density and noise of the sides apart, where the cut reaches enough
    // points to matter: cut edges at under 1% of the points (about half as
    // many edges) move neither the mean density nor the lower quartile.
    if (result.sheet_edges_cut > 0 && 200 * result.sheet_edges_cut >= n) {
      mu = sampling_density(pts, graph, threads);
      result.noise = estimate_noise(pts, graph, mu, 8, threads, sparse ? 2 : 1);
    }
  }
  result.graph_edges = graph.num_edges();
  result.density = to_input_order(mu, order, threads);
  result.mean_density = mu.mean();
  const AutoParameters chosen = choose_parameters(result.noise, given.graph);
  const StageOptions opt = resolve(given, given.automatic ? chosen : fixed_parameters());
  result.parameters = opt.used;
  result.parameters.regime = chosen.regime;
  for (const AutoField& f : auto_fields())
    if (f.get(opt.used) != f.get(chosen)) {
      result.parameters.regime = chosen.regime + " (some values given)";
      break;
    }

  clock.start("penalties");
  const PointPenalties pen = compute_penalties(pts, graph, mu, opt.penalties);
  result.curvature = to_input_order(pen.curvature, order, threads);
  result.crease_penalty = to_input_order(pen.crease, order, threads);
  result.border_penalty = to_input_order(pen.border1.cwiseMin(pen.border2), order, threads);
  result.corner_penalty = to_input_order(pen.corner, order, threads);

  result.normals.resize(N, 3);
  if (cloud.has_normals()) {
    clock.start("normals");
    for (Eigen::Index i = 0; i < N; ++i) {
      const Eigen::RowVector3d input_normal = cloud.normals.row(order[static_cast<std::size_t>(i)]);
      const double len = input_normal.norm();
      Eigen::RowVector3d e0 = pen.normal.row(i);
      if (len > 0 && std::isfinite(len)) e0 = input_normal / len;  // the input's normals win
      result.normals.row(order[static_cast<std::size_t>(i)]) = e0;
    }
  }
  const auto set_oriented = [&](const Points& oriented) {
#pragma omp parallel for num_threads(detail::resolve_threads(threads)) schedule(static)
    for (Eigen::Index i = 0; i < N; ++i) result.normals.row(order[static_cast<std::size_t>(i)]) = oriented.row(i);
  };

  if (result.mean_density <= 0) {
    if (!cloud.has_normals()) {
      clock.start("normals");
      set_oriented(orient_normals(pts, graph, pen.normal));
    }
    clock.stop();
    result.status = Status::Degenerate;
    result.message = "all points coincide: no features";
    result.labels.assign(n, 0);
    return result;
  }

  // Normal jumps (docs/design.md#normal-jumps) over the same graph. The
  // noise's own jumps are about sigma radians at the median (sigma: the
  // residual per spacing), so the thresholds rise with 2.7 and 4.3 times it
  // and the rescue fades out where sigma nears 0.37, the noise of a cloud
  // without a surface.
  NormalJumps jumps;
  EdgeWeightOptions weight_opt = opt.weights;
  if (opt.normal_jumps) {
    clock.start("normal jumps");
    NormalJumpOptions jo;
    jo.threads = threads;
    jumps = normal_jumps(pts, graph, mu, result.noise.sigma, jo);
    result.normal_jump = to_input_order(jumps.jump, order, threads);
    constexpr double kRadian = 3.14159265358979323846 / 180.0;
    const double sigma = result.noise.sigma;
    weight_opt.jump_gate = opt.jump_gate > 0 ? std::max(opt.jump_gate * kRadian, 2.7 * sigma) : 0.0;
    weight_opt.jump_strong = std::max(opt.jump_strong * kRadian, 4.3 * sigma);
  }
  clock.start("edge weights");
  const EdgeCandidates cand =
      compute_edge_weights(pts, graph, mu, pen, weight_opt, opt.normal_jumps ? &jumps.jump : nullptr);
  result.rho = opt.rho ? *opt.rho : std::sqrt(static_cast<double>(n)) / 2.0;
  const int rho_edges = std::max(1, static_cast<int>(std::lround(result.rho)));
  clock.stop();

  if (given.progress) given.progress("normals and patterns");
  Patterns found = find_patterns(pts, graph, pen, cand, opt, !cloud.has_normals(), given.border, result.rho,
                                 rho_edges, result.mean_density, threads,
                                 opt.normal_jumps && given.graph == GraphKind::Knn ? &jumps.jump : nullptr,
                                 weight_opt.jump_strong);
  if (!cloud.has_normals()) set_oriented(found.oriented);
  result.timings.insert(result.timings.end(), found.timings.begin(), found.timings.end());
  std::vector<Edge> crease = std::move(found.crease);  // drop_fillets may take strips out
  const std::vector<Edge>& border = found.border;
  // Fillets read the one-sided normals, which the Delaunay graph's 1-rings
  // of about 6 are too small to give (docs/design.md#fillets).
  if (opt.drop_fillets && opt.normal_jumps && given.graph == GraphKind::Knn && !crease.empty()) {
    clock.start("fillets");
    FilletOptions fo = opt.fillets;
    fo.threads = threads;
    crease = drop_fillets(pts, graph, crease, jumps.normal, result.mean_density, result.noise.sigma, fo,
                          &result.fillet_strips);
    clock.stop();
  }

  clock.start("strips");
  result.crease_edges = to_input_ids(crease, order);
  result.border_edges = to_input_ids(border, order);
  result.labels = classify_points(n, result.crease_edges, result.border_edges);
  result.strips = decompose_strips(n, result.crease_edges, FeatureKind::Crease);
  for (Strip& s : decompose_strips(n, result.border_edges, FeatureKind::Border)) result.strips.push_back(std::move(s));
  clock.stop();

  if (given.recover) {
    if (given.progress) given.progress("recovery");
    recover_in_input_order(pts, graph, mu, order, opt.recovery, result);
  }
  return result;
}

// Exact duplicates from the Morton order: equal points have equal codes,
// so the copies of a point lie in one run of equal codes (ordered by input
// id). Returns, per input point, its index among the distinct points (in
// order of first occurrence); `first` gets the input id of each distinct
// point.
std::vector<std::int32_t> distinct_points(const Points& p, const std::vector<std::int32_t>& order,
                                          const std::vector<std::uint64_t>& codes, std::vector<std::int32_t>& first) {
  const std::size_t n = order.size();
  std::vector<std::int32_t> rep(n);  // input id -> input id of its first occurrence
  for (std::size_t i = 0; i < n; ++i) rep[i] = static_cast<std::int32_t>(i);
  const auto lexicographic = [&](std::int32_t a, std::int32_t b) {
    for (int c = 0; c < 3; ++c)
      if (p(a, c) != p(b, c)) return p(a, c) < p(b, c);
    return a < b;
  };
  std::vector<std::int32_t> run;
  for (std::size_t s = 0; s < n;) {
    std::size_t e = s + 1;
    while (e < n && codes[e] == codes[s]) ++e;
    if (e - s > 1) {  // points in one cell: sorted by position, ties by id
      run.assign(order.begin() + static_cast<std::ptrdiff_t>(s), order.begin() + static_cast<std::ptrdiff_t>(e));
      std::sort(run.begin(), run.end(), lexicographic);
      for (std::size_t k = 1; k < run.size(); ++k)
        if (p.row(run[k]) == p.row(run[k - 1]))
          rep[static_cast<std::size_t>(run[k])] = rep[static_cast<std::size_t>(run[k - 1])];
    }
    s = e;
  }
  std::vector<std::int32_t> index(n);
  first.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (rep[i] == static_cast<std::int32_t>(i)) {
      index[i] = static_cast<std::int32_t>(first.size());
      first.push_back(static_cast<std::int32_t>(i));
    } else {
      index[i] = index[static_cast<std::size_t>(rep[i])];
    }
  }
  return index;
}

}  // namespace

FeatureResult extract_features(const PointCloud& cloud, const ExtractOptions& given) {
  given.validate();
  const std::size_t n = cloud.size();
  FEATLINE_CHECK(n > static_cast<std::size_t>(given.k), "extract_features needs more than k points");
  FEATLINE_CHECK(cloud.normals.rows() == 0 || cloud.has_normals(), "normals must be given for every point or none");
  // Normal columns that are zero or not finite somewhere (a file's
  // placeholders) give no orientation there: all normals are then
  // estimated and oriented as for a cloud without them.
  if (cloud.has_normals() && !cloud.has_usable_normals()) {
    PointCloud bare;
    bare.points = cloud.points;
    return extract_features(bare, given);
  }
  FEATLINE_CHECK(cloud.points.allFinite(), "extract_features needs finite points");
  FEATLINE_CHECK(cloud.points.cwiseAbs().maxCoeff() <= kMaxCoordinate,
                 "extract_features needs coordinates of magnitude at most 1e150 (kMaxCoordinate)");
  // Exact copies of a point would fill its neighborhoods (Sec. 2.1) with
  // zero-length edges: detection runs on the distinct points, and each copy
  // takes its first occurrence's values.
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::uint64_t> codes;
  const std::vector<std::int32_t> order = detail::morton_order(cloud.points, given.threads.value_or(0), &codes);
  const double order_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::vector<std::int32_t> first;
  const std::vector<std::int32_t> index = distinct_points(cloud.points, order, codes, first);
  const std::size_t m = first.size();
  if (m == n || m <= static_cast<std::size_t>(given.k)) return extract_distinct(cloud, given, order, order_ms);
  PointCloud distinct;
  distinct.points.resize(static_cast<Eigen::Index>(m), 3);
  if (cloud.has_normals()) distinct.normals.resize(static_cast<Eigen::Index>(m), 3);
  for (std::size_t u = 0; u < m; ++u) {
    distinct.points.row(static_cast<Eigen::Index>(u)) = cloud.points.row(first[u]);
    if (cloud.has_normals()) distinct.normals.row(static_cast<Eigen::Index>(u)) = cloud.normals.row(first[u]);
  }
  // The distinct points' Morton order is the order of the first
  // occurrences: the same bounding box, so the same codes.
  std::vector<std::int32_t> distinct_order;
  distinct_order.reserve(m);
  for (const std::int32_t i : order)
    if (first[static_cast<std::size_t>(index[static_cast<std::size_t>(i)])] == i)
      distinct_order.push_back(index[static_cast<std::size_t>(i)]);
  const double merge_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() - order_ms;
  FeatureResult d = extract_distinct(distinct, given, distinct_order, order_ms);

  // Back to the input: per-point values by copy, point ids of the patterns
  // to the first occurrences (ascending with the distinct ids, so edges and
  // junctions keep their order).
  const auto N = static_cast<Eigen::Index>(n);
  FeatureResult r = d;
  const auto spread = [&](const Eigen::VectorXd& v) {
    Eigen::VectorXd out(N);
    for (std::size_t i = 0; i < n; ++i) out[static_cast<Eigen::Index>(i)] = v[index[i]];
    return out;
  };
  const auto spread_rows = [&](const Points& v) {
    Points out(N, 3);
    for (std::size_t i = 0; i < n; ++i) out.row(static_cast<Eigen::Index>(i)) = v.row(index[i]);
    return out;
  };
  r.normals = spread_rows(d.normals);
  r.density = spread(d.density);
  r.curvature = spread(d.curvature);
  r.crease_penalty = spread(d.crease_penalty);
  r.border_penalty = spread(d.border_penalty);
  r.corner_penalty = spread(d.corner_penalty);
  // Empty where the jumps did not run (Tuning::normal_jumps off, or a
  // degenerate cloud stopped before them).
  if (d.normal_jump.size() > 0) r.normal_jump = spread(d.normal_jump);
  r.labels.assign(n, 0);
  // A copy lies on its first occurrence's crease or border, but a junction
  // or an end is the one vertex of the pattern.
  constexpr auto kVertexBits = static_cast<std::uint8_t>(kLabelJunction | kLabelEnd);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t l = d.labels[static_cast<std::size_t>(index[i])];
    r.labels[i] = first[static_cast<std::size_t>(index[i])] == static_cast<std::int32_t>(i)
                      ? l
                      : static_cast<std::uint8_t>(l & ~kVertexBits);
  }
  for (Edge& e : r.crease_edges) e = {first[static_cast<std::size_t>(e.a)], first[static_cast<std::size_t>(e.b)]};
  for (Edge& e : r.border_edges) e = {first[static_cast<std::size_t>(e.a)], first[static_cast<std::size_t>(e.b)]};
  for (Strip& st : r.strips)
    for (std::int32_t& v : st.vertices) v = first[static_cast<std::size_t>(v)];
  if (d.recovered) {
    r.recovery.positions = spread_rows(d.recovery.positions);
    r.recovery.side.assign(n, -1);
    for (std::size_t i = 0; i < n; ++i) r.recovery.side[i] = d.recovery.side[static_cast<std::size_t>(index[i])];
    for (std::int32_t& j : r.recovery.junctions) j = first[static_cast<std::size_t>(j)];
  }
  r.timings.insert(r.timings.begin(), StageTime{"duplicates", merge_ms});
  return r;
}

}  // namespace featline
