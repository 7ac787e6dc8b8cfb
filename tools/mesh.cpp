// featline mesh: point cloud in; a triangle mesh that keeps the recovered
// creases and borders out (advancing front, Sec. 5.1).

#include <omp.h>

#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_util.h"
#include "commands.h"
#include "extraction.h"
#include "featline/io.h"
#include "featline/mesher/mesher.h"
#include "featline/extract.h"

namespace featline::tools {
namespace {

struct MeshArgs {
  std::string input, output, features, report, format;
  std::string graph = "knn";
  bool drop_invalid = false;
  bool strict = false;
  bool min_edge_given = false, max_edge_given = false;
  mesher::MeshOptions opt;
};

// Usage errors found before any work (main turns invalid_argument into exit 2).
void validate_args(const MeshArgs& a) {
  const std::string ext = lower_extension(a.output);
  if (ext != ".ply" && ext != ".off" && ext != ".obj" && ext != ".stl")
    throw std::invalid_argument(a.output + ": unknown mesh format: extension '" + ext +
                                "' (expected .ply, .off, .obj or .stl)");
  if (!a.features.empty() && lower_extension(a.features) != ".ply")
    throw std::invalid_argument(a.features + ": --features writes PLY: use a .ply extension");
  const mesher::MeshOptions& o = a.opt;
  if (o.min_edge > o.max_edge) {
    std::ostringstream s;
    s << "need --min-edge <= --max-edge, got --min-edge " << o.min_edge << (a.min_edge_given ? "" : " (the default)")
      << " and --max-edge " << o.max_edge << (a.max_edge_given ? "" : " (the default)");
    throw std::invalid_argument(s.str());
  }
}

// The feature edges of the mesh as an ASCII PLY in the layout of LINES.ply:
// the vertices they use (ascending mesh id), then crease edges, then border
// edges, each in mesher order.
void write_feature_edges_ply(const std::string& path, const mesher::MeshResult& m) {
  const auto nv = static_cast<std::size_t>(m.vertices.rows());
  std::vector<std::int32_t> index(nv, -1);
  for (const auto& e : m.feature_edges)
    for (const std::int32_t v : e) {
      if (v < 0 || static_cast<std::size_t>(v) >= nv) throw std::logic_error("feature edge vertex out of range");
      index[static_cast<std::size_t>(v)] = 0;
    }
  std::vector<std::int32_t> used;
  for (std::size_t i = 0; i < nv; ++i)
    if (index[i] == 0) {
      index[i] = static_cast<std::int32_t>(used.size());
      used.push_back(static_cast<std::int32_t>(i));
    }
  std::string buf =
      "ply\nformat ascii 1.0\ncomment featline mesh features\nelement vertex " + std::to_string(used.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\nelement edge " + std::to_string(m.feature_edges.size()) +
      "\nproperty int vertex1\nproperty int vertex2\nproperty uchar kind\nend_header\n";
  char num[32];
  for (const std::int32_t v : used) {
    for (int c = 0; c < 3; ++c) {
      // Shortest text that reads back as the same float.
      const auto r = std::to_chars(num, num + sizeof num, static_cast<float>(m.vertices(v, c)));
      buf.append(num, r.ptr);
      buf += c < 2 ? ' ' : '\n';
    }
  }
  for (const FeatureKind kind : {FeatureKind::Crease, FeatureKind::Border})
    for (std::size_t e = 0; e < m.feature_edges.size(); ++e) {
      if (m.feature_kind[e] != kind) continue;
      buf += std::to_string(index[static_cast<std::size_t>(m.feature_edges[e][0])]) + ' ' +
             std::to_string(index[static_cast<std::size_t>(m.feature_edges[e][1])]) + ' ' +
             std::to_string(static_cast<int>(kind)) + '\n';
    }
  write_file_atomically(path, [&](std::ostream& os) { os << buf; });
}

nlohmann::ordered_json options_json(const MeshArgs& a, int threads) {
  const mesher::MeshOptions& o = a.opt;
  return {{"graph", a.graph},         {"features", o.features}, {"edge", o.edge},
          {"max_error", o.max_error}, {"min_edge", o.min_edge}, {"max_edge", o.max_edge},
          {"neighbors", o.neighbors}, {"relax", o.relax},       {"fill_holes", o.fill_holes},
          {"strict", a.strict},       {"threads", threads}};
}

int run_mesh(const MeshArgs& args, const CommonOptions& common) {
  const auto t_start = std::chrono::steady_clock::now();
  validate_args(args);
  // The mesher's checks run on OpenMP's default team; --threads bounds it too.
  if (common.threads > 0) omp_set_num_threads(common.threads);

  // Detection with recovery at featline extract's defaults.
  const CommandInput in = read_and_extract(args.input, args.format, args.drop_invalid, args.graph, common);
  const PointCloud& cloud = in.cloud;
  const FeatureResult& features = in.features;

  if (in.progress) std::cerr << "featline: meshing...\n";
  const auto t_mesh = std::chrono::steady_clock::now();
  mesher::MeshResult m;
  try {
    m = mesher::mesh_point_cloud(cloud.points, features, args.opt);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("mesh: ") + e.what());
  }
  const double mesh_ms = ms_since(t_mesh);

  const mesher::MeshCheck& c = m.check;
  // An empty mesh is no result: say why, write nothing.
  if (c.triangles == 0) {
    print_error(args.input + ": no mesh: the front made no triangle from the " + std::to_string(cloud.size()) +
                " points (no surface at their spacing)");
    return kFailure;
  }
  const std::vector<std::string>& problems = c.problems;
  if (!problems.empty()) {
    if (common.quiet && !args.strict)
      std::cerr << "featline: warning: " << args.output << ": " << problems.size()
                << " problem(s), first: " << problems.front() << '\n';
    else if (!common.quiet)
      for (const std::string& p : problems) std::cerr << "featline: warning: " << args.output << ": " << p << '\n';
    if (args.strict) {
      print_error(args.output + ": the mesh is invalid: " + problems.front());
      return kFailure;
    }
  }
  if (m.capped && !common.quiet)
    std::cerr << "featline: warning: " << args.output << ": the front stopped at the triangle cap\n";

  OutputBatch outputs;  // every output, or none
  const auto t_write = std::chrono::steady_clock::now();
  const MeshWriteInfo w = write_triangle_mesh(args.output, m.vertices, m.triangles);
  if (!args.features.empty()) write_feature_edges_ply(args.features, m);
  const double write_ms = ms_since(t_write);

  std::size_t crease = 0, border = 0;
  for (const FeatureKind k : m.feature_kind) ++(k == FeatureKind::Crease ? crease : border);
  const double under20 =
      c.triangles > 0 ? 100.0 * static_cast<double>(c.min_angle_below_20) / static_cast<double>(c.triangles) : 0.0;

  if (!args.report.empty()) {
    nlohmann::ordered_json report;
    report["input"] = args.input;
    report["output"] = args.output;
    report["valid"] = problems.empty();
    report["counts"] = {{"points", cloud.size()},
                        {"dropped_invalid", in.dropped_invalid},
                        {"mu", m.mu},
                        {"vertices", c.vertices},
                        {"unused_vertices", c.unused_vertices},
                        {"triangles", c.triangles},
                        {"written_triangles", w.faces},
                        {"dropped_triangles", w.dropped_faces},
                        {"feature_edges", m.feature_edges.size()},
                        {"crease_edges", crease},
                        {"border_edges", border},
                        {"faces", m.faces},
                        {"holes_filled", m.holes_filled},
                        {"seeds", m.seeds},
                        {"repaired", m.repaired},
                        {"pieces_dropped", m.pieces_dropped},
                        {"open_fronts", m.open_fronts},
                        {"closed_fronts", m.closed_fronts},
                        {"patches", m.patches}};
    report["check"] = {{"edges", c.edges},
                       {"border_edges", c.border_edges},
                       {"border_loops", c.border_loops},
                       {"components", c.components},
                       {"euler", c.euler},
                       {"closed", c.closed()},
                       {"manifold", c.manifold()},
                       {"non_manifold_edges", c.non_manifold_edges},
                       {"non_manifold_vertices", c.non_manifold_vertices},
                       {"inconsistent_edges", c.inconsistent_edges},
                       {"degenerate", c.degenerate},
                       {"folded", c.folded},
                       {"intersecting", c.intersecting},
                       {"min_angle_deg", c.min_angle_deg},
                       {"under_20_deg", c.min_angle_below_20},
                       {"under_20_deg_share", under20 / 100.0},
                       {"problems", problems}};
    report["outward"] = m.outward;
    report["capped"] = m.capped;
    report["options"] = options_json(args, common.threads);
    report["time_ms"] = {{"read", in.read_ms},
                         {"extract", in.extract_ms},
                         {"mesh", mesh_ms},
                         {"write", write_ms},
                         {"total", ms_since(t_start)}};
    write_file_atomically(args.report, [&](std::ostream& os) { os << report.dump(2) << '\n'; });
  }
  outputs.commit();

  if (!common.quiet) {
    for (const std::string* path : {&args.output, &args.features, &args.report})
      if (!path->empty()) std::cout << "wrote " << *path << '\n';
    std::cout << args.input << ": " << cloud.size() << " points, " << c.vertices << " vertices, " << c.triangles
              << " triangles";
    if (w.dropped_faces > 0) std::cout << " (" << w.dropped_faces << " non-manifold left out)";
    std::cout << ", " << m.feature_edges.size() << " feature edges (" << crease << " crease, " << border << " border), "
              << c.border_loops << " border loops, euler " << c.euler << ", min angle " << std::fixed
              << std::setprecision(1) << c.min_angle_deg << " deg, " << under20 << "% under 20 deg ("
              << static_cast<long>(ms_since(t_start)) << " ms)\n";
  }
  return kOk;
}

}  // namespace

Runner add_mesh(CLI::App& app, const CommonOptions& common) {
  auto args = std::make_shared<MeshArgs>();
  mesher::MeshOptions& o = args->opt;
  app.add_option("input", args->input, "point cloud: .ply .off .obj .xyz .pts .txt")->required();
  app.add_option("-o,--output", args->output, "MESH.ply, .off, .obj or .stl (OpenMesh's writers)")->required();
  app.add_option("--features", args->features, "FEATURES.ply: the mesh edges on the feature lines (ASCII)");
  app.add_option("--report", args->report, "REPORT.json: counts, the mesh check, options and stage times");
  app.add_option("--format", args->format, "input format, overriding the extension")
      ->check(CLI::IsMember({"ply", "off", "obj", "xyz", "pts", "txt"}, CLI::ignore_case));
  app.add_flag("--drop-invalid", args->drop_invalid, "drop points with NaN/Inf coordinates instead of failing");
  app.add_option("--graph", args->graph, "neighbor graph of the feature extraction: knn or delaunay")
      ->capture_default_str()
      ->check(CLI::IsMember({"knn", "delaunay"}));
  app.add_flag("!--no-features", o.features, "mesh without the feature lines (one front from a seed triangle)");
  app.add_option("--edge", o.edge, "uniform target edge length, absolute units (default: from the curvature)")
      ->check(positive());
  app.add_option("--max-error", o.max_error, "chordal error bound, in mu (mean point spacing)")
      ->capture_default_str()
      ->check(positive());
  CLI::Option* min_edge =
      app.add_option("--min-edge", o.min_edge, "shortest edge, in mu")->capture_default_str()->check(positive());
  CLI::Option* max_edge = app.add_option("--max-edge", o.max_edge, "longest edge, in mu (>= --min-edge)")
                              ->capture_default_str()
                              ->check(positive());
  app.add_option("--gradation", o.gradation, "largest ratio of a new edge to the front edge it grows from (> 1)")
      ->capture_default_str()
      ->check(above(1.0, "1"));
  app.add_option("--relax", o.relax, "sweeps of tangential relaxation at the end")
      ->capture_default_str()
      ->check(non_negative_int());
  app.add_option("--fill-holes", o.fill_holes, "close leftover front loops of at most this many edges (0: off)")
      ->capture_default_str()
      ->check(non_negative_int());
  app.add_flag("--strict", args->strict, "fail (exit 1, nothing written) when the mesh check finds a problem");
  return [args, &common, min_edge, max_edge] {
    args->min_edge_given = min_edge->count() > 0;
    args->max_edge_given = max_edge->count() > 0;
    return run_mesh(*args, common);
  };
}

}  // namespace featline::tools
