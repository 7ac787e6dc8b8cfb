// featline triangulate: point cloud in; the Delaunay-filtered triangles out
// (Sec. 2.1 "Delaunay filtering"; the paper's Figures 3 and 4).

#include <chrono>
#include <iostream>
#include <memory>

#include "commands.h"
#include "detect/delaunay.h"
#include "featline/io.h"

namespace featline::tools {
namespace {

struct TriangulateArgs {
  std::string input, output, format;
  bool drop_invalid = false;
  DelaunayOptions opt;
};

int run_triangulate(const TriangulateArgs& args, const CommonOptions& common) {
  const auto t_start = std::chrono::steady_clock::now();
  const PointCloud cloud =
      read_input(args.input, args.format, args.drop_invalid, common, 4, "need at least 4 to triangulate");
  DelaunayOptions opt = args.opt;
  opt.threads = common.threads;
  if (!common.quiet && cloud.size() >= 50000) std::cerr << "featline: Delaunay tetrahedralization...\n";
  DelaunayResult r;
  try {
    r = delaunay_graph(cloud.points, opt);
  } catch (const DelaunayError& e) {
    throw IoError(args.input + ": triangulation failed: " + e.what());
  }
  const MeshWriteInfo w = write_triangle_mesh(args.output, cloud.points, r.triangles);
  if (!common.quiet) {
    const auto ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
    std::cout << "wrote " << args.output << '\n'
              << args.input << ": " << cloud.size() << " points, " << r.tetrahedra << " tetrahedra, "
              << r.gabriel_triangles << " Gabriel triangles, " << r.umbrella_triangles << " after the umbrella filter, "
              << r.triangles.size() << " kept, " << w.faces << " written";
    if (w.dropped_faces > 0) std::cout << " (" << w.dropped_faces << " non-manifold left out)";
    std::cout << " (" << static_cast<long>(ms) << " ms)\n";
  }
  return kOk;
}

}  // namespace

Runner add_triangulate(CLI::App& app, const CommonOptions& common) {
  auto args = std::make_shared<TriangulateArgs>();
  app.add_option("input", args->input, "point cloud: .ply .off .obj .xyz .pts .txt")->required();
  app.add_option("-o,--output", args->output, "MESH.ply, .off, .obj or .stl (OpenMesh's writers)")->required();
  app.add_option("--format", args->format, "input format, overriding the extension")
      ->check(CLI::IsMember({"ply", "off", "obj", "xyz", "pts", "txt"}, CLI::ignore_case));
  app.add_flag("--drop-invalid", args->drop_invalid, "drop points with NaN/Inf coordinates instead of failing");
  app.add_option("--long-edge-factor", args->opt.long_edge_factor,
                 "drop triangles with an edge longer than this x the mean edge length at both its ends")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            try {
              if (std::stod(v) > 1.0) return {};
            } catch (const std::exception&) {
            }
            return "must be a number > 1, got '" + v + "'";
          },
          "> 1"));
  app.add_flag("!--no-umbrella", args->opt.umbrella, "skip the umbrella filter (keep every Gabriel triangle)");
  app.add_flag("!--no-long-filter", args->opt.long_triangle_filter, "skip the long-triangle filter");
  return [args, &common] { return run_triangulate(*args, common); };
}

}  // namespace featline::tools
