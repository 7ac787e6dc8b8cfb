// featline render: point cloud in; a PNG picture of it (or of a mesh) with
// its feature lines out, as in the paper's Figure 1.

#include "featline/render.h"

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "extraction.h"
#include "featline/io.h"

namespace featline::tools {
namespace {

struct RenderArgs {
  std::string input, output, format, mesh;
  std::string view = "iso";
  std::string size = "1024x768";
  bool drop_invalid = false;
  bool features = true;
  RenderOptions opt;
};

// A number in (lo, hi], with a plain message.
CLI::Validator in_range(double lo, double hi) {
  const std::string range =
      "(" + std::to_string(static_cast<long>(lo)) + ", " + std::to_string(static_cast<long>(hi)) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& v) -> std::string {
        try {
          std::size_t end = 0;
          const double x = std::stod(v, &end);
          if (end == v.size() && x > lo && x <= hi) return {};
        } catch (const std::exception&) {
        }
        return "must be a number in " + range + ", got '" + v + "'";
      },
      range);
}

// "WxH" in pixels, each 1 .. 16384.
void parse_size(const std::string& text, RenderOptions* opt) {
  const std::size_t x = text.find_first_of("xX");
  auto side = [](const std::string& s, int* out) {
    if (s.empty() || s.size() > 5) return false;
    for (const char c : s)
      if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    *out = std::atoi(s.c_str());
    return *out >= 1 && *out <= 16384;
  };
  if (x == std::string::npos || !side(text.substr(0, x), &opt->width) || !side(text.substr(x + 1), &opt->height))
    throw std::invalid_argument("--size: expected WxH in pixels, each 1 to 16384 (e.g. 1024x768), got '" + text + "'");
}

// Usage errors found before any work (main turns invalid_argument into exit 2).
RenderOptions checked_options(const RenderArgs& a, const CommonOptions& common) {
  if (lower_extension(a.output) != ".png")
    throw std::invalid_argument("-o: the picture must be a .png file, got '" + a.output + "'");
  RenderOptions opt = a.opt;
  try {
    opt.view = parse_view(a.view);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--view: ") + e.what());
  }
  parse_size(a.size, &opt);
  opt.threads = common.threads;
  opt.validate();
  return opt;
}

int run_render(const RenderArgs& args, const CommonOptions& common) {
  const auto t_start = std::chrono::steady_clock::now();
  RenderOptions opt = checked_options(args, common);

  // Points need normals and a spacing: from the extraction unless the input
  // has normals and no features are wanted.
  const ExtractOptions defaults;
  const std::string need = "need more than k = " + std::to_string(defaults.k);
  const auto t_read = std::chrono::steady_clock::now();
  const PointCloud cloud = read_input(args.input, args.format, args.drop_invalid, common, 1, need);
  const double read_ms = ms_since(t_read);
  const bool extract = args.features || (args.mesh.empty() && !cloud.has_normals());
  if (extract && cloud.size() <= static_cast<std::size_t>(defaults.k))
    throw IoError(args.input + ": " + std::to_string(cloud.size()) + " points, " + need);
  TriangleMesh mesh;
  if (!args.mesh.empty()) {
    mesh = read_triangle_mesh(args.mesh);
    if (mesh.faces.rows() == 0) throw IoError(args.mesh + ": no triangles to draw");
  }

  const bool progress = !common.quiet && cloud.size() >= kProgressPoints;
  if (progress)
    std::cerr << "featline: read " << cloud.size() << " points in " << static_cast<long>(read_ms) << " ms\n";
  FeatureResult result;
  FeatureLines lines;
  if (extract) {
    if (progress) std::cerr << "featline: extracting features...\n";
    ExtractOptions eopt = defaults;
    eopt.recover = args.features;
    result = extract_for_command(args.input, cloud, eopt, common, progress);
    if (args.features) lines = feature_lines(cloud, result);
    opt.spacing = result.mean_density;
  }

  if (progress) std::cerr << "featline: rendering...\n";
  const Image image =
      args.mesh.empty()
          ? render_points(cloud.points, extract ? shading_normals(cloud, result, common.threads) : cloud.normals, lines,
                          opt)
          : render_mesh(mesh.vertices, mesh.faces, lines, opt);
  write_png(args.output, image);

  if (!common.quiet) {
    std::size_t creases = 0, borders = 0;
    for (const FeatureLines::Line& l : lines.lines) ++(l.kind == FeatureKind::Crease ? creases : borders);
    std::cout << "wrote " << args.output << '\n' << args.input << ": " << cloud.size() << " points";
    if (!args.mesh.empty())
      std::cout << "; " << args.mesh << ": " << mesh.vertices.rows() << " vertices, " << mesh.faces.rows()
                << " triangles";
    std::cout << "; drew " << creases << " crease lines, " << borders << " border lines and " << lines.junctions.rows()
              << " junctions; view " << args.view << ", " << opt.width << "x" << opt.height << " ("
              << static_cast<long>(ms_since(t_start)) << " ms)\n";
  }
  return kOk;
}

}  // namespace

Runner add_render(CLI::App& app, const CommonOptions& common) {
  auto args = std::make_shared<RenderArgs>();
  RenderOptions& o = args->opt;
  app.add_option("input", args->input, "point cloud: .ply .off .obj .xyz .pts .txt")->required();
  app.add_option("-o,--output", args->output, "VIEW.png: the picture")->required();
  app.add_option("--view", args->view,
                 "front, back, left, right, top, bottom, iso, or AZ/EL in degrees (azimuth from the front toward "
                 "the right, elevation up; z is up)")
      ->capture_default_str();
  app.add_option("--size", args->size, "picture size WxH in pixels")->capture_default_str();
  app.add_option("--mesh", args->mesh, "MESH (.off .ply .obj .stl): draw this mesh instead of the points");
  app.add_option("--splat", o.splat_radius, "splat radius of a point, in mu (mean point spacing)")
      ->capture_default_str()
      ->check(in_range(0, 10));
  app.add_option("--line-width", o.line_width, "width of the feature lines, pixels")
      ->capture_default_str()
      ->check(in_range(0, 64));
  app.add_flag("!--no-features", args->features,
               "draw the surface only, no lines (points without normals still run detection for them)");
  app.add_option("--format", args->format, "input format, overriding the extension")
      ->check(CLI::IsMember({"ply", "off", "obj", "xyz", "pts", "txt"}, CLI::ignore_case));
  app.add_flag("--drop-invalid", args->drop_invalid, "drop points with NaN/Inf coordinates instead of failing");
  return [args, &common] { return run_render(*args, common); };
}

}  // namespace featline::tools
