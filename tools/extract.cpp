// featline extract: point cloud in; labels, lines and a report out.

#include "featline/extract.h"

#include <chrono>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "cli_util.h"
#include "commands.h"
#include "extraction.h"
#include "featline/io.h"

namespace featline::tools {
namespace {

struct ExtractArgs {
  std::string input, labels, lines, report, format, splines, spline_lines;
  bool drop_invalid = false;
  bool auto_parameters = true;
  std::string directional = "along";
  std::string curvature = "spacing";
  std::string refine = "ceres";
  std::string graph = "knn";
  std::string loss = "huber";
  std::optional<double> rho;  // 0: sqrt(N) / 2, as unset
  ExtractOptions opt;
};

// Every spline of the recovery, for --splines.
nlohmann::ordered_json splines_json(const FeatureResult& r) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (std::size_t s = 0; s < r.recovery.splines.size(); ++s) {
    const Spline& sp = r.recovery.splines[s];
    nlohmann::ordered_json control = nlohmann::ordered_json::array();
    for (Eigen::Index i = 0; i < sp.control.rows(); ++i)
      control.push_back({sp.control(i, 0), sp.control(i, 1), sp.control(i, 2)});
    list.push_back({{"strip", s},
                    {"kind", r.strips[s].kind == FeatureKind::Crease ? "crease" : "border"},
                    {"closed", sp.closed},
                    {"degree", sp.degree},
                    {"t_begin", sp.t_begin},
                    {"t_end", sp.t_end},
                    {"knots", sp.knots},
                    {"control", control}});
  }
  return {{"format", "featline splines 1"},
          {"note", "uniform B-splines, chord-length parameters; closed: periodic, control point j mod m"},
          {"splines", list}};
}

// The options as given. An automatic value left unset is written as in
// earlier reports: 0 (rings, tau, rho, the recovery and junction rings, the
// fit stride, the loss scale) or -1 (alpha, bridge, grow and widest rings,
// grow tolerance, mixture).
nlohmann::ordered_json options_json(const ExtractArgs& a) {
  const ExtractOptions& o = a.opt;
  const Tuning& t = o.tuning;
  return {{"graph", a.graph},
          {"k", o.k},
          {"separate_sheets", *t.separate_sheets},
          {"rings", o.rings.value_or(0)},
          {"alpha", o.alpha.value_or(-1.0)},
          {"gamma", *t.gamma},
          {"tau", o.tau.value_or(0.0)},
          {"tau_border", *t.tau_border},
          {"border_depth", *t.border_depth},
          {"normal_jumps", *t.normal_jumps},
          {"drop_fillets", *t.drop_fillets},
          {"jump_gate", *t.jump_gate},
          {"jump_strong", *t.jump_strong},
          {"rho", a.rho.value_or(0.0)},
          {"directional", a.directional},
          {"curvature", a.curvature},
          {"kappa_ref", *t.kappa_mu_ref},
          {"bridge", t.bridge_hops.value_or(-1)},
          {"merge_junctions", *t.merge_junctions},
          {"rung_length", *t.rung_length},
          {"auto", a.auto_parameters},
          {"border_bridge", *t.border_bridge_hops},
          {"branch_factor", *t.branch_factor},
          {"branch_rings", *t.branch_rings},
          {"min_component_factor", *t.min_component_factor},
          {"border", o.border},
          {"recover", o.recover},
          {"curved", *t.curved},
          {"refine", a.refine},
          {"loss", a.loss},
          {"loss_scale", t.loss_scale.value_or(0.0)},
          {"recovery_rings", t.recovery_rings.value_or(0)},
          {"junction_rings", t.junction_rings.value_or(0)},
          {"grow_rings", t.grow_rings.value_or(-1)},
          {"widest_rings", t.widest_rings.value_or(-1)},
          {"grow_tolerance", t.grow_tolerance.value_or(-1.0)},
          {"mixture", t.mixture_iterations.value_or(-1)},
          {"fit_stride", t.fit_stride.value_or(0)},
          {"fit_agreement", *t.fit_agreement},
          {"line_window", *t.line_window},
          {"split_junctions", *t.split_junctions},
          {"junction_wedges", *t.junction_wedges},
          {"wedge_restarts", *t.wedge_restarts},
          {"drop_spurs", *t.drop_spurs},
          {"knot_spacing", *t.knot_spacing},
          {"threads", o.threads.value_or(0)}};
}

// The report's "parameters": the values used, named by the table's columns.
nlohmann::ordered_json parameters_json(const AutoParameters& used, const std::string& regime) {
  nlohmann::ordered_json p;
  p["regime"] = regime;
  for (const AutoField& f : auto_fields()) {
    if (f.integer)
      p[f.key] = static_cast<int>(f.get(used));
    else
      p[f.key] = f.get(used);
  }
  return p;
}

// " [automatic: ...]" for a flag's help: its values in the table, per regime
// (clean, noisy, very noisy) and graph.
std::string auto_help(const std::string& key) {
  const AutoField* field = nullptr;
  for (const AutoField& f : auto_fields())
    if (key == f.key) field = &f;
  if (field == nullptr) throw std::logic_error("no automatic parameter " + key);
  std::ostringstream os;
  os << " [automatic (clean/noisy/very noisy): ";
  if (key == "loss_scale") os << kLossScalePerSigma << " x noise estimate, at least ";
  for (const GraphKind g : {GraphKind::Knn, GraphKind::Delaunay}) {
    os << (g == GraphKind::Knn ? "knn " : ", delaunay ");
    bool first = true;
    for (const AutoChoice& c : auto_choices()) {
      if (c.graph != g) continue;
      os << (first ? "" : "/") << field->get(c.values);
      first = false;
    }
  }
  os << ']';
  return os.str();
}

// The table's clean kNN row, for --no-auto.
std::string fixed_help() {
  const AutoParameters& p = auto_choices().front().values;
  std::ostringstream os;
  os << "choose the automatic values (every flag whose help says \"automatic\") from the estimated noise where no "
        "value is given (default); --no-auto: the clean kNN row of the table (";
  bool first = true;
  for (const AutoField& f : auto_fields()) {
    os << (first ? "" : ", ") << f.flag << ' ' << f.get(p);
    first = false;
  }
  os << ')';
  return os.str();
}

int run_extract(const ExtractArgs& args, const CommonOptions& common) {
  const auto t_start = std::chrono::steady_clock::now();
  ExtractOptions opt = args.opt;
  if (common.threads > 0) opt.threads = common.threads;  // else OpenMP's default
  opt.tuning.directional = args.directional == "printed" ? DirectionalTerm::Printed : DirectionalTerm::Along;
  opt.tuning.curvature_scale = args.curvature == "max" ? CurvatureScale::Max : CurvatureScale::Spacing;
  opt.automatic = args.auto_parameters;
  opt.refine = args.refine == "none" ? RefineMethod::None : RefineMethod::Ceres;
  opt.graph = args.graph == "delaunay" ? GraphKind::Delaunay : GraphKind::Knn;
  opt.tuning.loss = args.loss == "cauchy" ? RobustLoss::Cauchy : RobustLoss::Huber;
  if (args.rho && *args.rho > 0) opt.tuning.rho = args.rho;
  if ((!args.splines.empty() || !args.spline_lines.empty()) && !opt.recover)
    throw std::invalid_argument("--splines and --spline-lines need the recovery (drop --no-recover)");

  const auto t_read = std::chrono::steady_clock::now();
  std::size_t dropped_invalid = 0;
  const PointCloud cloud =
      read_input(args.input, args.format, args.drop_invalid, common, static_cast<std::size_t>(opt.k) + 1,
                 "need more than k = " + std::to_string(opt.k), &dropped_invalid);
  const double read_ms = ms_since(t_read);

  const bool progress = !common.quiet && cloud.size() >= kProgressPoints;
  if (progress)
    std::cerr << "featline: read " << cloud.size() << " points in " << static_cast<long>(read_ms) << " ms\n";
  const FeatureResult result = extract_for_command(args.input, cloud, opt, common, progress);

  OutputBatch outputs;  // every output, or none
  const auto t_write = std::chrono::steady_clock::now();
  if (progress) std::cerr << "featline: writing outputs...\n";
  if (!args.labels.empty()) write_labels_ply(args.labels, cloud, result);
  if (!args.lines.empty()) write_lines(args.lines, cloud, result);
  if (!args.splines.empty())
    write_file_atomically(args.splines, [&](std::ostream& os) { os << splines_json(result).dump(1) << '\n'; });
  if (!args.spline_lines.empty()) {
    std::vector<Points> samples;
    std::vector<bool> closed;
    std::vector<FeatureKind> kinds;
    for (std::size_t s = 0; s < result.recovery.splines.size(); ++s) {
      samples.push_back(sample_spline(result.recovery.splines[s], 0.5 * result.mean_density));
      closed.push_back(result.recovery.splines[s].closed);
      kinds.push_back(result.strips[s].kind);
    }
    write_polylines(args.spline_lines, samples, closed, kinds);
  }
  const double write_ms = ms_since(t_write);

  const FeatureCounts c = count_features(result);
  if (!args.report.empty()) {
    nlohmann::ordered_json report;
    report["input"] = args.input;
    report["status"] = result.status == Status::Ok ? "ok" : "degenerate";
    if (!result.message.empty()) report["message"] = result.message;
    report["counts"] = {{"points", c.points},
                        {"dropped_invalid", dropped_invalid},
                        {"graph_edges", c.graph_edges},
                        {"sheet_edges_cut", result.sheet_edges_cut},
                        {"fillet_strips", result.fillet_strips},
                        {"crease_points", c.crease_points},
                        {"border_points", c.border_points},
                        {"junctions", c.junctions},
                        {"ends", c.ends},
                        {"crease_strips", c.crease_strips},
                        {"crease_loops", c.crease_loops},
                        {"border_strips", c.border_strips},
                        {"border_loops", c.border_loops}};
    report["mean_density"] = result.mean_density;
    report["noise"] = {{"estimate", result.noise.sigma}, {"samples", result.noise.samples}};
    report["parameters"] =
        parameters_json(result.parameters, !args.auto_parameters ? "fixed (--no-auto)" : result.parameters.regime);
    report["rho"] = result.rho;
    report["options"] = options_json(args);
    if (result.recovered) {
      const RecoveryStats& st = result.recovery.stats;
      report["recovery"] = {{"splines", st.splines},
                            {"spline_rms", st.spline_rms},
                            {"wedges", st.wedges},
                            {"wedges_failed", st.wedges_failed},
                            {"wedges_curved", st.wedges_curved},
                            {"wedges_grown", st.wedges_grown},
                            {"wedges_widest", st.wedges_widest},
                            {"wedges_interpolated", st.wedges_interpolated},
                            {"wedges_borrowed", st.wedges_borrowed},
                            {"wedges_beside_junctions", st.wedges_beside_junctions},
                            {"wedges_restarted", st.wedges_restarted},
                            {"rejected", st.rejected},
                            {"corners", st.corners},
                            {"corners_failed", st.corners_failed},
                            {"corners_split", st.corners_split},
                            {"corners_passing", st.corners_passing},
                            {"corners_spurs", st.corners_spurs},
                            {"corners_grown", st.corners_grown},
                            {"corners_widest", st.corners_widest},
                            {"corners_rejected", st.corners_rejected},
                            {"junction_rounds_max", st.junction_rounds_max},
                            {"refined", st.refined},
                            {"refine_changed", st.refine_changed},
                            {"refine_initial_cost", st.refine_initial_cost},
                            {"refine_final_cost", st.refine_final_cost}};
    }
    nlohmann::ordered_json times;
    times["read"] = read_ms;
    for (const StageTime& t : result.timings) times[t.name] = t.ms;
    times["write"] = write_ms;
    times["total"] = ms_since(t_start);
    report["time_ms"] = times;
    write_file_atomically(args.report, [&](std::ostream& os) { os << report.dump(2) << '\n'; });
  }
  outputs.commit();

  if (!common.quiet) {
    for (const std::string* path : {&args.labels, &args.lines, &args.splines, &args.spline_lines, &args.report})
      if (!path->empty()) std::cout << "wrote " << *path << '\n';
    std::cout << args.input << ": " << c.points << " points, " << c.crease_points << " crease points in "
              << c.crease_strips << " strips and " << c.crease_loops << " loops, " << c.junctions << " junctions, "
              << c.ends << " ends, " << c.border_points << " border points in " << c.border_loops << " loops and "
              << c.border_strips << " strips";
    if (result.recovered)
      std::cout << "; recovered " << result.recovery.stats.wedges << " crease points and "
                << result.recovery.stats.corners << " corners";
    std::cout << "; noise " << std::setprecision(2) << result.noise.sigma << " (" << result.parameters.regime << ") ("
              << static_cast<long>(ms_since(t_start)) << " ms)\n";
    if (result.status != Status::Ok) std::cout << "note: " << result.message << '\n';
  }
  return kOk;
}

}  // namespace

Runner add_extract(CLI::App& app, const CommonOptions& common) {
  auto args = std::make_shared<ExtractArgs>();
  ExtractOptions& o = args->opt;
  Tuning& t = o.tuning;
  t = with_defaults();  // the tuning flags bind to the values of their defaults
  app.add_option("input", args->input, "point cloud: .ply .off .obj .xyz .pts .txt")->required();
  app.add_option("-o,--labels", args->labels, "LABELS.ply: per-point normals, penalties and labels");
  app.add_option("--lines", args->lines, "LINES.ply or LINES.obj: the crease and border polylines");
  app.add_option("--report", args->report, "REPORT.json: counts, options and stage times");
  app.add_option("--splines", args->splines, "SPLINES.json: the smoothing spline of every strip (Sec. 4.1)");
  app.add_option("--spline-lines", args->spline_lines, "LINES.ply or .obj: the splines sampled every mu/2");
  app.add_option("--format", args->format, "input format, overriding the extension")
      ->check(CLI::IsMember({"ply", "off", "obj", "xyz", "pts", "txt"}, CLI::ignore_case));
  app.add_flag("--drop-invalid", args->drop_invalid, "drop points with NaN/Inf coordinates instead of failing");
  app.add_option("--graph", args->graph,
                 "neighbor graph: knn (k nearest neighbors) or delaunay (Delaunay-filtered triangles, Sec. 2.1)")
      ->capture_default_str()
      ->check(CLI::IsMember({"knn", "delaunay"}));
  app.add_option("--k", o.k, "neighbors per point of the kNN graph (Sec. 2.1)")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  app.add_flag("--auto,!--no-auto", args->auto_parameters, fixed_help());
  app.add_option("--rings", o.rings,
                 "neighborhood radius in graph edges (Sec. 3.1; paper: 1 clean, 2-5 noisy)" + auto_help("rings"))
      ->check(CLI::Range(1, 16));
  app.add_option("--alpha", o.alpha, "crease weight: curvature share vs. direction (Sec. 3.2)" + auto_help("alpha"))
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--tau", o.tau, "crease penalty tolerance: edges above it are dropped (Sec. 3.2)" + auto_help("tau"))
      ->check(positive());
  app.add_flag("!--no-border", o.border, "skip the border pattern");
  app.add_flag("!--no-recover", o.recover, "skip feature recovery (Sec. 4): lines at the detected points");
  app.add_option("--refine", args->refine, "refinement of the wedge and corner fits: ceres (robust) or none")
      ->capture_default_str()
      ->check(CLI::IsMember({"ceres", "none"}));

  CLI::Option_group* g = app.add_option_group("Tuning", "the expert parameters (ExtractOptions::tuning)");
  g->add_option("--gamma", *t.gamma, "border weight: angle-gap share vs. direction (Sec. 3.2)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  g->add_option("--tau-border", *t.tau_border, "border penalty tolerance (Sec. 3.2)")
      ->capture_default_str()
      ->check(positive());
  g->add_option("--border-depth", *t.border_depth,
                "border weight of the cloud's reach beyond a point toward its angular gap, per spacing; 0: the "
                "paper's weight")
      ->capture_default_str()
      ->check(non_negative());
  g->add_option("--rho", args->rho, "long-cycle allowance in edges; 0: sqrt(N)/2 (Sec. 3.2) [0]")
      ->check(non_negative());
  g->add_option("--directional", args->directional,
                "reading of the directional term of Sec. 3.2: along (favors edges along e2) or printed")
      ->capture_default_str()
      ->check(CLI::IsMember({"along", "printed"}));
  g->add_option("--branch-factor", *t.branch_factor, "branches shallower than rho * this are pruned (Sec. 3.3)")
      ->capture_default_str()
      ->check(non_negative());
  g->add_option("--branch-rings", *t.branch_rings,
                "crease branches of at least this x rings graph edges, shorter than rho * branch-factor, stay as "
                "lines of their own, cut off their junction; crease components of at least twice that which "
                "--min-component would drop are kept on the same evidence (0: the paper's pruning alone)")
      ->capture_default_str()
      ->check(non_negative());
  g->add_option("--min-component", *t.min_component_factor,
                "components with fewer than rho * this edges are dropped (0 keeps all)")
      ->capture_default_str()
      ->check(non_negative());
  g->add_option("--bridge", t.bridge_hops,
                "bridge crease gaps of up to this many graph edges (0: off)" + auto_help("bridge"))
      ->check(CLI::Range(0, 8));
  g->add_option("--border-bridge", *t.border_bridge_hops, "bridge border-loop gaps of up to this many graph edges")
      ->capture_default_str()
      ->check(CLI::Range(0, 8));
  g->add_option("--curvature", args->curvature,
                "curvature penalty (4): spacing (kappa*mu, scale-free) or max (divided by the largest kappa)")
      ->capture_default_str()
      ->check(CLI::IsMember({"spacing", "max"}));
  g->add_option("--kappa-ref", *t.kappa_mu_ref, "spacing: kappa*mu that makes the curvature penalty 0")
      ->capture_default_str()
      ->check(positive());
  g->add_option("--merge-junctions", *t.merge_junctions,
                "merge junctions joined by strips shorter than this x rings x mu (0: off)")
      ->capture_default_str()
      ->check(non_negative());
  g->add_option("--rung-length", *t.rung_length,
                "remove rungs: strips shorter than this x rings x mu between two junctions where the line runs on "
                "straight (0: off)")
      ->capture_default_str()
      ->check(non_negative());
  g->add_flag("!--no-normal-jumps", *t.normal_jumps,
              "crease candidates from the ellipsoid penalties alone (by default an edge whose ends' one-sided "
              "normals jump by a clear angle is a crease candidate whatever tau)");
  g->add_flag("!--no-drop-fillets", *t.drop_fillets,
              "keep the crease strips that are fillets (by default a strip between two flat faces across which "
              "the one-sided normals turn gradually, a round edge, is dropped)");
  g->add_option("--jump-gate", *t.jump_gate,
                "degrees: the normal jump a crease edge needs at one end (raised with the noise; 0: no such gate)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 90.0));
  g->add_option("--jump-strong", *t.jump_strong,
                "degrees: the mean normal jump of its ends that keeps a crease edge whatever tau (raised with the "
                "noise; 90: never)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 90.0));
  g->add_flag("!--no-separate-sheets", *t.separate_sheets,
              "keep the graph's edges between the two sides of thin sheets (by default an edge whose ends' "
              "local planes are nearly parallel and each well off the other's is cut)");
  g->add_flag("!--no-split-junctions", *t.split_junctions,
              "keep every junction one corner (by default a junction of 4 strips whose planes meet in two "
              "points is recovered as two corners joined by a short crease)");
  g->add_flag("!--no-junction-wedges", *t.junction_wedges,
              "place the crease vertices near a junction on its planes' lines alone (by default each also "
              "gets a wedge fit of its own, and goes between the two places, weighted by their points)");
  g->add_flag("!--no-wedge-restarts", *t.wedge_restarts,
              "leave a crease vertex whose wedge fit gives no line at its spline point (by default the fit "
              "starts again from the neighborhood's consensus planes)");
  g->add_flag("!--keep-spurs", *t.drop_spurs,
              "fit every junction with all its strips (by default a strip between two sectors of one face, a "
              "spur, is left out and the corner fitted from the others)");
  g->add_flag("!--no-curved", *t.curved, "keep the planes of every wedge fit: no quadratic patches over curved sides");
  g->add_option("--loss", args->loss, "robust loss of the refinement")
      ->capture_default_str()
      ->check(CLI::IsMember({"huber", "cauchy"}));
  g->add_option("--loss-scale", t.loss_scale, "distance where the loss turns robust, in mu" + auto_help("loss_scale"))
      ->check(positive());
  g->add_option("--recovery-rings", t.recovery_rings,
                "neighborhood of a wedge fit in graph edges (Table 1 dist)" + auto_help("recovery_rings"))
      ->check(CLI::Range(1, 16));
  g->add_option("--junction-rings", t.junction_rings,
                "neighborhood of a corner fit in graph edges" + auto_help("junction_rings"))
      ->check(CLI::Range(1, 16));
  g->add_option("--grow-rings", t.grow_rings,
                "wider neighborhood a wedge fit moves to where both faces stay planar, in graph edges "
                "(0: never)" +
                    auto_help("grow_rings"))
      ->check(CLI::Range(0, 16));
  g->add_option("--widest-rings", t.widest_rings,
                "widest neighborhood a grown wedge or corner fit moves on to where its faces stay planar, in "
                "graph edges (0: never)" +
                    auto_help("widest_rings"))
      ->check(CLI::Range(0, 24));
  g->add_option("--grow-tolerance", t.grow_tolerance,
                "a wedge fit moves to the wider neighborhood where both sides' RMS residuals grow by at most "
                "this share" +
                    auto_help("grow_tolerance"))
      ->check(non_negative());
  g->add_option("--mixture", t.mixture_iterations,
                "rounds of the mixture fit of every wedge and corner: soft sides from the noise, "
                "unbiased where noise carries points across a crease (0: hard sides)" +
                    auto_help("mixture"))
      ->check(CLI::Range(0, 100));
  g->add_option("--fit-stride", t.fit_stride,
                "wedge fits at every K-th vertex of a crease strip (and its last); the vertices between "
                "go between the fits' lines where these agree (1: fit every vertex)" +
                    auto_help("fit_stride"))
      ->check(CLI::Range(1, 64));
  g->add_option("--fit-agreement", *t.fit_agreement,
                "largest distance, in mu, between two fits' lines at a vertex placed between them")
      ->capture_default_str()
      ->check(non_negative());
  g->add_option("--line-window", *t.line_window,
                "the recovered lines are smoothed along their strips by local quadratic regression over "
                "+-X mu (0: off)")
      ->capture_default_str()
      ->check(non_negative());
  g->add_option("--knot-spacing", *t.knot_spacing, "knot spacing of the splines, in mu")
      ->capture_default_str()
      ->check(positive());
  app.footer("Automatic choices (the noise estimate's regimes, per graph; extract.h auto_choices):\n\n" +
             auto_choices_markdown());
  return [args, &common] { return run_extract(*args, common); };
}

}  // namespace featline::tools
