// bench_mesh: time and quality of featline::mesher::mesh_point_cloud on one
// configuration (shape, N, noise, features on or off).
//
// Each run samples the shape, runs extract_features (with recovery) and
// mesh_point_cloud, timing the two separately; the times are medians over
// --runs. After the last run the peak RSS is read (so it covers sampling,
// extraction and meshing, not the measuring), then the last mesh is measured
// against the true surface (tests/support/mesh_metrics.h) in units of its
// MeshResult::mu: two-sided distances, recall of the true sharp edges by the
// mesh's edges sharper than 30 degrees (within 1 mu), false sharp length,
// triangle angles and check_mesh's findings.
//
//   bench_mesh SHAPE N NOISE [--runs R] [--no-features] [--threads T] [--seed S]
//              [--out MESH.ply] [--json]
//
// Prints one line of tab-separated key=value fields (or a JSON object with
// --json); check_mesh's problem lines go to stderr.

#include <malloc.h>
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "featline/io.h"
#include "featline/mesher/mesher.h"
#include "featline/extract.h"
#include "mesh_metrics.h"
#include "shapes.h"

#ifndef FEATLINE_DATA
#define FEATLINE_DATA "data"
#endif

namespace {

namespace ft = featline::testing;

constexpr const char* kUsage =
    "usage: bench_mesh SHAPE N NOISE [--runs R] [--no-features] [--threads T] [--seed S]\n"
    "                  [--out MESH.ply] [--json]\n"
    "  SHAPE          cube (edge 2), cylinder (closed, radius 1, height 2), box (the cube\n"
    "                 without its top), sphere (radius 1), fandisk (data/fandisk.off; sharp\n"
    "                 edges: its edges over 30 degrees)\n"
    "  N              points; NOISE: std. dev. along the normal, in units of the spacing\n"
    "  --runs         timed runs; times are medians (default 1)\n"
    "  --no-features  mesh without the feature lines (MeshOptions::features = false)\n"
    "  --threads      threads (ExtractOptions::threads and OpenMP's default; default: OpenMP's)\n"
    "  --seed         seed of the sampling (default 1); the truth samples use seed + 7919\n"
    "  --out          write the last mesh (.ply, .off, .obj or .stl)\n"
    "  --json         print a JSON object instead of key=value fields\n";

constexpr std::uint64_t kTruthSeedOffset = 7919;

struct Config {
  std::string shape;
  std::size_t n = 0;
  double noise = 0.0;
  int runs = 1;
  bool features = true;
  int threads = 0;
  std::uint64_t seed = 1;
  std::string out;
  bool json = false;
};

double number(const std::string& name, const char* s) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (*s == '\0' || *end != '\0') throw std::invalid_argument(name + " must be a number, got '" + s + "'");
  return v;
}

Config parse(int argc, char** argv) {
  Config c;
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      std::exit(0);
    } else if (a == "--runs") {
      c.runs = std::max(1, static_cast<int>(number(a, value())));
    } else if (a == "--no-features") {
      c.features = false;
    } else if (a == "--threads") {
      c.threads = static_cast<int>(number(a, value()));
    } else if (a == "--seed") {
      c.seed = static_cast<std::uint64_t>(number(a, value()));
    } else if (a == "--out") {
      c.out = value();
    } else if (a == "--json") {
      c.json = true;
    } else if (a.size() > 1 && a[0] == '-') {
      throw std::invalid_argument("unknown argument '" + a + "'\n" + kUsage);
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 3) throw std::invalid_argument(std::string("need SHAPE N NOISE\n") + kUsage);
  c.shape = positional[0];
  if (c.shape != "cube" && c.shape != "cylinder" && c.shape != "box" && c.shape != "sphere" && c.shape != "fandisk")
    throw std::invalid_argument("SHAPE must be cube, cylinder, box, sphere or fandisk");
  const double n = number("N", positional[1].c_str());
  if (!(n >= 10)) throw std::invalid_argument("N must be at least 10");
  c.n = static_cast<std::size_t>(n);
  c.noise = number("NOISE", positional[2].c_str());
  if (!(c.noise >= 0)) throw std::invalid_argument("NOISE must be >= 0");
  if (c.threads < 0) throw std::invalid_argument("--threads must be >= 0");
  return c;
}

/// A shape's samples and its truth.
struct Truth {
  std::optional<featline::TriangleMesh> mesh;  ///< for the mesh distance
  ft::SurfaceDistance::Function function;      ///< analytic distance (cylinder, sphere)
  std::vector<ft::Segment> sharp;              ///< true sharp edges: the creases, not the borders
};

ft::Shape sample(const Config& c, std::uint64_t seed, double noise, const featline::TriangleMesh& fandisk) {
  if (c.shape == "cube") return ft::sample_cube_surface(c.n, seed, noise);
  if (c.shape == "cylinder") return ft::sample_closed_cylinder(c.n, seed, noise);
  if (c.shape == "box") return ft::sample_open_box(c.n, seed, noise);
  if (c.shape == "sphere") return ft::sample_sphere(c.n, seed, noise);
  return ft::sample_mesh(fandisk, c.n, seed, noise);
}

Truth truth_of(const Config& c, const ft::Shape& shape, const featline::TriangleMesh& fandisk) {
  Truth t;
  t.sharp = shape.creases;
  if (c.shape == "cube") t.mesh = ft::true_surface_cube();
  if (c.shape == "box") t.mesh = ft::true_surface_open_box();
  if (c.shape == "fandisk") t.mesh = fandisk;
  if (c.shape == "cylinder") t.function = ft::closed_cylinder_distance();
  if (c.shape == "sphere") t.function = ft::sphere_distance();
  return t;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: KiB
}

/// A field value: a string, or a number printed with `digits` decimals.
struct Field {
  std::string key;
  std::string text;
  bool is_number = false;
};

Field text(std::string key, std::string value) { return {std::move(key), std::move(value), false}; }

Field num(std::string key, double v, int digits) {
  if (!std::isfinite(v)) return {std::move(key), v > 0 ? "inf" : "nan", true};
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return {std::move(key), os.str(), true};
}

Field count(std::string key, std::size_t v) { return {std::move(key), std::to_string(v), true}; }

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

void print(const std::vector<Field>& fields, bool json) {
  if (json) {
    std::cout << "{";
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const Field& f = fields[i];
      std::string v = f.text;
      if (!f.is_number) v = json_string(v);
      else if (v == "inf" || v == "nan") v = "null";
      std::cout << (i ? ", " : "") << json_string(f.key) << ": " << v;
    }
    std::cout << "}\n";
    return;
  }
  for (std::size_t i = 0; i < fields.size(); ++i)
    std::cout << (i ? "\t" : "") << fields[i].key << '=' << fields[i].text;
  std::cout << '\n';
}

int run(int argc, char** argv) {
  const Config c = parse(argc, argv);
  if (c.threads > 0) omp_set_num_threads(c.threads);
  featline::TriangleMesh fandisk;
  if (c.shape == "fandisk") fandisk = featline::read_triangle_mesh(FEATLINE_DATA "/fandisk.off");

  featline::ExtractOptions eo;
  eo.recover = true;
  eo.threads = c.threads;
  featline::mesher::MeshOptions mo;
  mo.features = c.features;

  std::vector<double> extract_s, mesh_s;
  featline::mesher::MeshResult mesh;
  for (int r = 0; r < c.runs; ++r) {
    const ft::Shape shape = sample(c, c.seed, c.noise, fandisk);
    auto t0 = std::chrono::steady_clock::now();
    const featline::FeatureResult features = featline::extract_features(shape.cloud, eo);
    extract_s.push_back(seconds_since(t0));
    t0 = std::chrono::steady_clock::now();
    featline::mesher::MeshResult m = featline::mesher::mesh_point_cloud(shape.cloud.points, features, mo);
    mesh_s.push_back(seconds_since(t0));
    if (r + 1 == c.runs) mesh = std::move(m);
  }
  const double peak = peak_rss_mib();

  // The measuring: truth samples are clean samples with another seed.
  const auto t0 = std::chrono::steady_clock::now();
  const ft::Shape clean = sample(c, c.seed + kTruthSeedOffset, 0.0, fandisk);
  const Truth truth = truth_of(c, clean, fandisk);
  const ft::SurfaceDistance distance =
      truth.mesh ? ft::SurfaceDistance(*truth.mesh) : ft::SurfaceDistance(truth.function);
  const ft::MeshQuality q = ft::mesh_quality(mesh.vertices, mesh.triangles, distance,
                                             ft::as_vectors(clean.cloud.points), truth.sharp, mesh.mu);
  const double measure_s = seconds_since(t0);
  if (!c.out.empty()) featline::write_triangle_mesh(c.out, mesh.vertices, mesh.triangles);

  const featline::mesher::MeshCheck& ck = mesh.check;
  for (const std::string& p : ck.problems) std::cerr << "bench_mesh: check: " << p << '\n';
  std::ostringstream noise;
  noise << c.noise;
  const std::vector<Field> fields = {
      text("shape", c.shape),
      count("n", c.n),
      {"noise", noise.str(), true},
      text("features", c.features ? "on" : "off"),
      count("seed", c.seed),
      count("threads", static_cast<std::size_t>(c.threads > 0 ? c.threads : omp_get_max_threads())),
      count("runs", static_cast<std::size_t>(c.runs)),
      num("mu", mesh.mu, 6),
      num("extract_s", median(extract_s), 3),
      num("mesh_s", median(mesh_s), 3),
      count("vertices", ck.vertices),
      count("triangles", q.triangles),
      num("hausdorff_mu", q.hausdorff_mu, 3),
      num("mean_mu", q.mean_mu, 4),
      num("mesh_to_truth_mean_mu", q.mesh_to_truth_mean_mu, 4),
      num("mesh_to_truth_max_mu", q.mesh_to_truth_max_mu, 3),
      num("truth_to_mesh_mean_mu", q.truth_to_mesh_mean_mu, 4),
      num("truth_to_mesh_max_mu", q.truth_to_mesh_max_mu, 3),
      num("sharp_recall", q.sharp_recall, 4),
      num("false_sharp_mu", q.false_sharp_length, 1),
      num("true_sharp_mu", q.true_sharp_length, 1),
      num("sharp_mu", q.sharp_length, 1),
      count("sharp_edges", q.sharp_edges),
      num("below20_pct", 100.0 * q.below20_share, 2),
      num("min_angle_deg", q.min_angle_deg, 2),
      count("problems", ck.problems.size()),
      count("non_manifold_edges", ck.non_manifold_edges),
      count("non_manifold_vertices", ck.non_manifold_vertices),
      count("inconsistent_edges", ck.inconsistent_edges),
      count("degenerate", ck.degenerate),
      count("folded", ck.folded),
      count("intersecting", ck.intersecting),
      text("closed", ck.closed() ? "yes" : "no"),
      count("border_loops", ck.border_loops),
      count("components", ck.components),
      num("euler", static_cast<double>(ck.euler), 0),
      count("open_fronts", mesh.open_fronts),
      count("holes_filled", mesh.holes_filled),
      count("repaired", mesh.repaired),
      count("pieces_dropped", mesh.pieces_dropped),
      text("capped", mesh.capped ? "yes" : "no"),
      num("peak_mib", peak, 0),
      num("measure_s", measure_s, 2),
  };
  print(fields, c.json);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);  // as the featline command (tools/main.cpp)
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "bench_mesh: error: " << e.what() << '\n';
    return 2;
  }
}
