// bench_extract: time and quality of featline::extract_features on one
// configuration (shape, N, noise, directional reading, options).
//
// Run one configuration per process, so that the peak RSS (getrusage
// ru_maxrss) belongs to it; bench/run_bench.sh loops over configurations.
// The timings are the medians over --reps runs (each stage separately and
// the wall time of the whole call); quality and counts come from the first
// run (results do not depend on the run or the thread count).
//
//   bench_extract [--shape cube|fandisk] [--n N] [--noise X] [--directional along|printed]
//                 [--threads T] [--reps R] [--k K] [--rings R] [--tau T] [--alpha A]
//                 [--seed S] [--tol F] [--mesh PATH] [--commit HASH] [--tsv]
//   bench_extract --about
//
// --tsv prints one line of tab-separated key=value fields instead of the
// text report; --about prints the machine, compiler and build only.

#include <malloc.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "featline/io.h"
#include "featline/extract.h"
#include "metrics.h"
#include "shapes.h"

#ifndef FEATLINE_DATA
#define FEATLINE_DATA "data"
#endif
#ifndef FEATLINE_BUILD_TYPE
#define FEATLINE_BUILD_TYPE "unknown"
#endif

namespace {

using featline::testing::Shape;

constexpr const char* kUsage =
    "usage: bench_extract [--shape cube|fandisk] [--n N] [--noise X] [--directional along|printed]\n"
    "                     [--threads T] [--reps R] [--graph knn|delaunay] [--k K] [--rings R]\n"
    "                     [--tau T] [--alpha A] [--seed S] [--tol F] [--mesh PATH] [--commit HASH] [--tsv]\n"
    "       bench_extract --about\n"
    "  --shape        cube: surface of the cube of edge 2 (12 creases); fandisk: samples of\n"
    "                 data/fandisk.off, truth its edges sharper than 30 degrees (default cube)\n"
    "  --n            number of points (default 100000)\n"
    "  --noise        std. dev. of the displacement along the normal, in units of the\n"
    "                 nominal spacing sqrt(area / N) (default 0)\n"
    "  --directional  reading of the directional term of Sec. 3.2 (default along)\n"
    "  --threads      worker threads; 0: OpenMP's default (default: the CPUs available)\n"
    "  --reps         timed runs; stage times are their medians (default 1)\n"
    "  --graph        neighbor graph: knn, or delaunay (Sec. 2.1's filtered Delaunay\n"
    "                 triangles; default knn)\n"
    "  --k --rings --tau --alpha   ExtractOptions fields (defaults: the library's)\n"
    "  --tau-border --bridge --border-bridge --min-component --curvature max|spacing\n"
    "                              more ExtractOptions fields\n"
    "  --paper                     the paper's settings: rings 1, tau 1, Eq. (4) with\n"
    "                              kappa_max, printed directional term, no gap bridging\n"
    "  --seed         sampling seed (default 1)\n"
    "  --tol          quality tolerance in units of the mean density mu (default 1.5)\n"
    "  --mesh         mesh of --shape fandisk (default " FEATLINE_DATA
    "/fandisk.off)\n"
    "  --commit       commit to print (default unknown)\n"
    "  --tsv          one line of tab-separated key=value fields\n"
    "  --about        print machine, compiler and build, then exit\n";

struct Config {
  std::string shape = "cube";
  std::size_t n = 100000;
  double noise = 0.0;
  std::string directional = "along";
  int threads = -1;  // -1: the CPUs available
  int reps = 1;
  std::uint64_t seed = 1;
  double tol = 1.5;
  std::string mesh = FEATLINE_DATA "/fandisk.off";
  std::string commit = "unknown";
  bool tsv = false;
  bool about = false;
  featline::ExtractOptions opt;
};

[[noreturn]] void usage_error(const std::string& what) { throw std::invalid_argument(what); }

double to_double(const std::string& name, const std::string& s) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || errno != 0 || *end != '\0' || !std::isfinite(v))
    usage_error(name + " must be a finite number, got '" + s + "'");
  return v;
}

long long to_int(const std::string& name, const std::string& s) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || errno != 0 || *end != '\0') usage_error(name + " must be an integer, got '" + s + "'");
  return v;
}

Config parse(int argc, char** argv) {
  Config c;
  c.opt.recover = false;  // detection only; bench_recovery measures recovery
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      std::exit(0);
    } else if (a == "--about") {
      c.about = true;
    } else if (a == "--tsv") {
      c.tsv = true;
    } else if (a == "--shape") {
      c.shape = value();
      if (c.shape != "cube" && c.shape != "fandisk") usage_error("--shape must be cube or fandisk");
    } else if (a == "--n") {
      const long long n = to_int(a, value());
      if (n <= 0 || n > 100000000) usage_error("--n must lie in [1, 1e8]");
      c.n = static_cast<std::size_t>(n);
    } else if (a == "--noise") {
      c.noise = to_double(a, value());
      if (c.noise < 0) usage_error("--noise must be >= 0");
    } else if (a == "--directional") {
      c.directional = value();
      if (c.directional == "along")
        c.opt.tuning.directional = featline::DirectionalTerm::Along;
      else if (c.directional == "printed")
        c.opt.tuning.directional = featline::DirectionalTerm::Printed;
      else
        usage_error("--directional must be along or printed");
    } else if (a == "--threads") {
      const long long t = to_int(a, value());
      if (t < 0 || t > 1024) usage_error("--threads must lie in [0, 1024]");
      c.threads = static_cast<int>(t);
    } else if (a == "--reps") {
      const long long r = to_int(a, value());
      if (r < 1 || r > 1000) usage_error("--reps must lie in [1, 1000]");
      c.reps = static_cast<int>(r);
    } else if (a == "--k") {
      c.opt.k = static_cast<int>(to_int(a, value()));
    } else if (a == "--rings") {
      c.opt.rings = static_cast<int>(to_int(a, value()));
    } else if (a == "--graph") {
      const std::string v = value();
      if (v == "knn")
        c.opt.graph = featline::GraphKind::Knn;
      else if (v == "delaunay")
        c.opt.graph = featline::GraphKind::Delaunay;
      else
        usage_error("--graph must be knn or delaunay");
    } else if (a == "--tau") {
      c.opt.tau = to_double(a, value());
    } else if (a == "--alpha") {
      c.opt.alpha = to_double(a, value());
    } else if (a == "--tau-border") {
      c.opt.tuning.tau_border = to_double(a, value());
    } else if (a == "--bridge") {
      c.opt.tuning.bridge_hops = static_cast<int>(to_int(a, value()));
    } else if (a == "--border-bridge") {
      c.opt.tuning.border_bridge_hops = static_cast<int>(to_int(a, value()));
    } else if (a == "--min-component") {
      c.opt.tuning.min_component_factor = to_double(a, value());
    } else if (a == "--curvature") {
      const std::string v = value();
      if (v == "max")
        c.opt.tuning.curvature_scale = featline::CurvatureScale::Max;
      else if (v == "spacing")
        c.opt.tuning.curvature_scale = featline::CurvatureScale::Spacing;
      else
        usage_error("--curvature must be max or spacing");
    } else if (a == "--paper") {  // the paper's settings, Sec. 3 as printed
      c.opt.rings = 1;
      c.opt.tau = 1.0;
      c.opt.tuning.tau_border = 1.0;
      c.opt.tuning.curvature_scale = featline::CurvatureScale::Max;
      c.opt.tuning.directional = featline::DirectionalTerm::Printed;
      c.directional = "printed";
      c.opt.tuning.bridge_hops = 0;
      c.opt.tuning.border_bridge_hops = 0;
    } else if (a == "--seed") {
      const long long s = to_int(a, value());
      if (s < 0) usage_error("--seed must be >= 0");
      c.seed = static_cast<std::uint64_t>(s);
    } else if (a == "--tol") {
      c.tol = to_double(a, value());
      if (!(c.tol > 0)) usage_error("--tol must be positive");
    } else if (a == "--mesh") {
      c.mesh = value();
    } else if (a == "--commit") {
      c.commit = value();
    } else {
      usage_error("unknown argument '" + a + "'");
    }
  }
  if (c.threads < 0) {
    cpu_set_t set;
    c.threads = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : 0;
  }
  c.opt.threads = c.threads;
  c.opt.validate();  // std::invalid_argument with file:line for bad k, rings, tau, alpha
  return c;
}

// --- machine -----------------------------------------------------------------

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) break;
    std::string m = line.substr(colon + 1);
    m.erase(0, m.find_first_not_of(" \t"));
    return m;
  }
  return "unknown";
}

int cpus_available() {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0) return CPU_COUNT(&set);
  return static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN));
}

std::string compiler() {
#if defined(__clang__)
  return std::string("Clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("GCC ") + __VERSION__;
#else
  return __VERSION__;
#endif
}

std::string build_type() {
  std::string b = FEATLINE_BUILD_TYPE;
#ifndef NDEBUG
  b += " (assertions on: times are not representative)";
#endif
  return b;
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: KiB
}

// --- runs --------------------------------------------------------------------

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

Shape make_shape(const Config& c) {
  if (c.shape == "cube") return featline::testing::sample_cube_surface(c.n, c.seed, c.noise);
  const featline::TriangleMesh mesh = featline::read_triangle_mesh(c.mesh);
  return featline::testing::sample_mesh(mesh, c.n, c.seed, c.noise);
}

std::string key_of(std::string stage) {
  std::replace(stage.begin(), stage.end(), ' ', '_');
  return stage;
}

std::string fixed(double v, int digits) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

int run(int argc, char** argv) {
  const Config c = parse(argc, argv);
  const std::string machine = cpu_model() + ", " + std::to_string(cpus_available()) + " CPUs";
  if (c.about) {
    std::cout << "machine: " << machine << "\ncompiler: " << compiler() << "\nbuild: " << build_type()
              << "\ncommit: " << c.commit << '\n';
    return 0;
  }

  const Shape shape = make_shape(c);
  const double rss_input = peak_rss_mib();

  // Quality and counts are taken from the first run, whose result is then
  // dropped so that later runs peak at the same memory.
  std::vector<std::string> stages;
  std::map<std::string, std::vector<double>> stage_ms;
  std::vector<double> totals;
  featline::testing::LineQuality q;
  featline::testing::CornerQuality corners;
  featline::FeatureCounts counts;
  double mu = 0.0, tol = 0.0;
  bool ok = true;
  std::string message;
  for (int r = 0; r < c.reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const featline::FeatureResult res = featline::extract_features(shape.cloud, c.opt);
    totals.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    for (const featline::StageTime& t : res.timings) {
      if (r == 0) stages.push_back(t.name);
      stage_ms[t.name].push_back(t.ms);
    }
    if (r > 0) continue;
    mu = res.mean_density;
    tol = c.tol * mu;
    q = featline::testing::line_quality(shape.cloud.points, res.labels, featline::kLabelCrease, shape.creases, tol);
    corners = featline::testing::corner_quality(shape.cloud.points, res.labels, shape.corners, tol);
    counts = featline::count_features(res);
    ok = res.status == featline::Status::Ok;
    message = res.message;
  }
  const double rss_peak = peak_rss_mib();
  const double total = median(totals);

  // Fields shared by both outputs, in print order.
  std::vector<std::pair<std::string, std::string>> f = {
      {"shape", c.shape},
      {"n", std::to_string(c.n)},
      {"noise", fixed(c.noise, 2)},
      {"directional", c.directional},
      {"threads", std::to_string(c.threads)},
      {"reps", std::to_string(c.reps)},
      {"graph", c.opt.graph == featline::GraphKind::Delaunay ? "delaunay" : "knn"},
      {"k", std::to_string(c.opt.k)},
      {"rings", std::to_string(c.opt.rings.value_or(0))},
      {"tau", fixed(c.opt.tau.value_or(0.0), 3)},
      {"alpha", fixed(c.opt.alpha.value_or(-1.0), 3)},
      {"seed", std::to_string(c.seed)},
      {"status", ok ? "ok" : "degenerate"},
  };
  for (const std::string& s : stages) f.push_back({"t_" + key_of(s), fixed(median(stage_ms[s]), 1)});
  f.push_back({"t_total", fixed(total, 1)});
  f.push_back({"t_total_min", fixed(*std::min_element(totals.begin(), totals.end()), 1)});
  f.push_back({"t_total_max", fixed(*std::max_element(totals.begin(), totals.end()), 1)});
  {
    std::string runs;
    for (const double t : totals) runs += (runs.empty() ? "" : ",") + fixed(t, 1);
    f.push_back({"t_total_runs", runs});
  }
  f.push_back({"points_per_s", fixed(total > 0 ? static_cast<double>(c.n) / (total / 1000.0) : 0.0, 0)});
  f.push_back({"rss_input_mib", fixed(rss_input, 1)});
  f.push_back({"rss_peak_mib", fixed(rss_peak, 1)});
  f.push_back({"mu", std::to_string(mu)});
  f.push_back({"tol_mu", fixed(c.tol, 2)});
  f.push_back({"precision", fixed(q.precision, 4)});
  f.push_back({"recall", fixed(q.recall, 4)});
  f.push_back({"f1", fixed(q.f1, 4)});
  f.push_back({"crease_points", std::to_string(counts.crease_points)});
  f.push_back({"crease_strips", std::to_string(counts.crease_strips)});
  f.push_back({"crease_loops", std::to_string(counts.crease_loops)});
  f.push_back({"junctions", std::to_string(counts.junctions)});
  f.push_back({"ends", std::to_string(counts.ends)});
  f.push_back({"border_points", std::to_string(counts.border_points)});
  f.push_back({"corners_true", std::to_string(corners.true_corners)});
  f.push_back({"corners_found", std::to_string(corners.found)});
  f.push_back({"graph_edges", std::to_string(counts.graph_edges)});

  if (c.tsv) {
    for (std::size_t i = 0; i < f.size(); ++i) std::cout << (i ? "\t" : "") << f[i].first << '=' << f[i].second;
    std::cout << '\n';
    return 0;
  }

  std::cout << "featline bench_extract\n"
            << "machine:  " << machine << "\ncompiler: " << compiler() << "\nbuild:    " << build_type()
            << "\ncommit:   " << c.commit << "\nthreads:  " << c.threads << (c.threads == 0 ? " (OpenMP default)" : "")
            << "\n\nconfig: shape " << c.shape << ", N " << c.n << ", noise " << c.noise << " spacing, directional "
            << c.directional << ", k " << c.opt.k << ", rings " << c.opt.rings.value_or(0) << ", tau "
            << c.opt.tau.value_or(0.0) << ", alpha " << c.opt.alpha.value_or(-1.0) << ", seed " << c.seed << "\n\n";
  std::cout << std::left << std::setw(24) << "stage" << std::right << std::setw(12) << "median ms" << std::setw(10)
            << "min" << std::setw(10) << "max" << '\n';
  auto row = [](const std::string& name, const std::vector<double>& v) {
    std::cout << std::left << std::setw(24) << name << std::right << std::setw(12) << fixed(median(v), 1)
              << std::setw(10) << fixed(*std::min_element(v.begin(), v.end()), 1) << std::setw(10)
              << fixed(*std::max_element(v.begin(), v.end()), 1) << '\n';
  };
  for (const std::string& s : stages) row(s, stage_ms[s]);
  row("total (extract_features)", totals);
  std::cout << "\nruns: " << c.reps << " (";
  for (std::size_t r = 0; r < totals.size(); ++r) std::cout << (r ? ", " : "") << fixed(totals[r], 1);
  std::cout << " ms); throughput " << fixed(static_cast<double>(c.n) / (total / 1000.0), 0)
            << " points/s\npeak RSS: " << fixed(rss_peak, 1) << " MiB (after sampling: " << fixed(rss_input, 1)
            << " MiB)\n\n";
  if (!ok) std::cout << "status: degenerate: " << message << '\n';
  std::cout << "crease quality (run 1, tol " << c.tol << " mu = " << tol << "): precision " << fixed(q.precision, 4)
            << ", recall " << fixed(q.recall, 4) << ", F1 " << fixed(q.f1, 4) << " (" << q.detected
            << " detected points, " << shape.creases.size() << " true segments)\n"
            << "corners: " << corners.found << " of " << corners.true_corners << " with a junction within tol\n"
            << "counts: " << counts.crease_points << " crease points, " << counts.crease_strips << " strips, "
            << counts.crease_loops << " loops, " << counts.junctions << " junctions, " << counts.ends << " ends, "
            << counts.border_points << " border points, " << counts.graph_edges << " graph edges\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // The same allocator settings as the featline command (tools/main.cpp);
  // run_bench.sh also sets its huge-page tunable.
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  try {
    return run(argc, argv);
  } catch (const featline::IoError& e) {
    std::cerr << "bench_extract: error: " << e.what() << '\n';
    return 3;
  } catch (const std::invalid_argument& e) {
    std::cerr << "bench_extract: error: " << e.what() << '\n' << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bench_extract: error: " << e.what() << '\n';
    return 1;
  }
}
