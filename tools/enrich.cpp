// featline enrich: point cloud in; the cloud with new points along its
// recovered creases, borders and corners out (Sec. 5.2).

#include "featline/enrich.h"

#include <chrono>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_util.h"
#include "commands.h"
#include "extraction.h"
#include "featline/io.h"
#include "featline/extract.h"

namespace featline::tools {
namespace {

struct EnrichArgs {
  std::string input, output, report, format;
  std::string graph = "knn";
  bool drop_invalid = false;
  bool planes = false;
  EnrichOptions opt;
};

int run_enrich(const EnrichArgs& args, const CommonOptions& common) {
  const auto t_start = std::chrono::steady_clock::now();
  if (lower_extension(args.output) != ".ply")
    throw std::invalid_argument(args.output + ": enrich writes PLY: use a .ply extension");
  if (!args.report.empty() && lower_extension(args.report) != ".json")
    throw std::invalid_argument(args.report + ": --report writes JSON: use a .json extension");
  EnrichOptions opt = args.opt;
  opt.curved = !args.planes;
  opt.threads = common.threads;
  if (opt.line_spacing > opt.band) {
    std::ostringstream msg;
    msg << "need --line-spacing <= --band, got --line-spacing " << opt.line_spacing << " and --band " << opt.band;
    throw std::invalid_argument(msg.str());
  }

  const CommandInput in = read_and_extract(args.input, args.format, args.drop_invalid, args.graph, common);
  const PointCloud& cloud = in.cloud;
  const FeatureResult& features = in.features;
  if (features.status != Status::Ok) throw IoError(args.input + ": cannot enrich: " + features.message);

  if (in.progress) std::cerr << "featline: enriching...\n";
  const auto t_enrich = std::chrono::steady_clock::now();
  const EnrichResult e = enrich_point_cloud(cloud, features, opt);
  const double enrich_ms = ms_since(t_enrich);

  OutputBatch outputs;  // every output, or none
  const auto t_write = std::chrono::steady_clock::now();
  write_enriched_ply(args.output, e.points, e.normals, e.added);
  const double write_ms = ms_since(t_write);

  if (!args.report.empty()) {
    nlohmann::ordered_json report;
    report["input"] = args.input;
    report["output"] = args.output;
    report["counts"] = {{"points", cloud.size()},
                        {"dropped_invalid", in.dropped_invalid},
                        {"added", e.num_added()},
                        {"line_points", e.line_points},
                        {"crease_plane_points", e.crease_plane_points},
                        {"corner_plane_points", e.corner_plane_points},
                        {"snapped", e.snapped},
                        {"strips", features.strips.size()},
                        {"junctions", features.recovery.junctions.size()}};
    report["spacing"] = e.spacing;
    report["options"] = {{"graph", args.graph},  {"line_spacing", opt.line_spacing},
                         {"band", opt.band},     {"snap", opt.snap},
                         {"curved", opt.curved}, {"threads", common.threads}};
    report["time_ms"] = {{"read", in.read_ms},
                         {"extract", in.extract_ms},
                         {"enrich", enrich_ms},
                         {"write", write_ms},
                         {"total", ms_since(t_start)}};
    write_file_atomically(args.report, [&](std::ostream& os) { os << report.dump(2) << '\n'; });
  }
  outputs.commit();

  if (!common.quiet) {
    for (const std::string* path : {&args.output, &args.report})
      if (!path->empty()) std::cout << "wrote " << *path << '\n';
    std::cout << args.input << ": " << cloud.size() << " points + " << e.num_added() << " added (" << e.line_points
              << " on lines, " << e.crease_plane_points << " beside creases, " << e.corner_plane_points
              << " at corners), " << e.snapped << " snapped, spacing " << std::setprecision(4) << e.spacing << " ("
              << static_cast<long>(ms_since(t_start)) << " ms)\n";
  }
  return kOk;
}

}  // namespace

Runner add_enrich(CLI::App& app, const CommonOptions& common) {
  auto args = std::make_shared<EnrichArgs>();
  EnrichOptions& o = args->opt;
  app.add_option("input", args->input, "point cloud: .ply .off .obj .xyz .pts .txt")->required();
  app.add_option("-o,--output", args->output, "ENRICHED.ply: the input points, then the new ones")->required();
  app.add_option("--report", args->report, "REPORT.json: counts, options and stage times");
  app.add_option("--format", args->format, "input format, overriding the extension")
      ->check(CLI::IsMember({"ply", "off", "obj", "xyz", "pts", "txt"}, CLI::ignore_case));
  app.add_flag("--drop-invalid", args->drop_invalid, "drop points with NaN/Inf coordinates instead of failing");
  app.add_option("--graph", args->graph, "neighbor graph of the feature extraction: knn or delaunay")
      ->capture_default_str()
      ->check(CLI::IsMember({"knn", "delaunay"}));
  app.add_option("--line-spacing", o.line_spacing, "spacing of the new points, in mu (mean point spacing)")
      ->capture_default_str()
      ->check(positive());
  app.add_option("--band", o.band, "how far from a line or corner the planes are sampled, in mu")
      ->capture_default_str()
      ->check(positive());
  app.add_flag("--snap", o.snap, "move the input points near a crease or corner onto their fitted surfaces");
  app.add_flag("--planes", args->planes, "sample the sides of a crease on planes, not on curved patches");
  return [args, &common] { return run_enrich(*args, common); };
}

}  // namespace featline::tools
