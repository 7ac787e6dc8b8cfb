// bench_recovery: accuracy and cost of feature recovery (Sec. 4).
//
// For a sampled shape with known creases it runs extract_features three
// times: detection only (for its time), recovery with the linear fits only,
// and recovery refined with Ceres; it prints the RMS distance of the line
// vertices to the true creases, in units of mu, for the detected points, the
// splines, the linear recovery and the refined recovery, the corner errors,
// and the time of every recovery stage.

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "detect/density.h"
#include "featline/io.h"
#include "detect/neighbor_graph.h"
#include "featline/extract.h"
#include "metrics.h"
#include "shapes.h"

#ifndef FEATLINE_DATA
#define FEATLINE_DATA "data"
#endif

namespace {

constexpr const char* kUsage =
    "usage: bench_recovery [--shape cube|fandisk|random-cube] [--n N] [--noise X | --noise-mu X] [--seed S]\n"
    "                      [--threads T] [--reps R] [--tol F] [--rings R] [--tau T] [--alpha A]\n"
    "                      [--recovery-rings R] [--junction-rings R] [--grow-rings R] [--widest-rings R]\n"
    "                      [--grow-tolerance X] [--mixture N] [--fit-stride K] [--fit-agreement X]\n"
    "                      [--loss huber|cauchy] [--line-window X] [--split 0|1] [--loss-scale S] [--tsv]\n"
    "  --shape   cube: cube surface of edge 2; fandisk: data/fandisk.off, edges over 30 degrees;\n"
    "            random-cube: the paper's cube (uniform in the solid between cubes of edge 2 and\n"
    "            1.6; truth: the middle cube of edge 1.8; --noise is ignored)\n"
    "  --n       points (default 100000)   --noise  std. dev. along the normal, in spacings\n"
    "  --noise-mu  the same in units of the clean sample's mu (mean kNN edge length)\n"
    "  --reps    timed runs; times are medians (default 1)\n"
    "  --tol     detected points within tol mu of a true crease are measured (default 1.5)\n"
    "  --mixture rounds of the wedge and corner mixture fits (default: auto; 0: hard sides)\n"
    "  --fit-stride  wedge fits at every K-th strip vertex (default: auto, 4 or 8; 1: all), the vertices\n"
    "            between placed between the fits' lines where these agree within X mu (0.2)\n"
    "  --line-window  half-width, in mu, of the local regression along each recovered line\n"
    "            (default 8; 0: off)\n"
    "  --split   recover a junction of 4 strips whose planes meet in two points as two corners\n"
    "            (default 1)\n"
    "  --loss    robust loss of the Ceres refinement (default huber); --loss-scale: its scale in\n"
    "            mu (default: from the noise estimate)\n"
    "  --tsv     one line of tab-separated key=value fields\n";

struct Config {
  std::string shape = "cube";
  std::size_t n = 100000;
  double noise = 0.0;
  double noise_mu = -1.0;  // >= 0: the noise in units of the clean sample's mu
  std::uint64_t seed = 1;
  int reps = 1;
  double tol = 1.5;
  bool tsv = false;
  featline::ExtractOptions opt;
};

double number(const std::string& name, const char* s) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (*s == '\0' || *end != '\0') throw std::invalid_argument(name + " must be a number, got '" + s + "'");
  return v;
}

Config parse(int argc, char** argv) {
  Config c;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      std::exit(0);
    } else if (a == "--tsv") {
      c.tsv = true;
    } else if (a == "--shape") {
      c.shape = value();
      if (c.shape != "cube" && c.shape != "fandisk" && c.shape != "random-cube")
        throw std::invalid_argument("--shape must be cube, fandisk or random-cube");
    } else if (a == "--n") {
      c.n = static_cast<std::size_t>(number(a, value()));
    } else if (a == "--noise") {
      c.noise = number(a, value());
    } else if (a == "--noise-mu") {
      c.noise_mu = number(a, value());
    } else if (a == "--seed") {
      c.seed = static_cast<std::uint64_t>(number(a, value()));
    } else if (a == "--threads") {
      c.opt.threads = static_cast<int>(number(a, value()));
    } else if (a == "--reps") {
      c.reps = std::max(1, static_cast<int>(number(a, value())));
    } else if (a == "--tol") {
      c.tol = number(a, value());
    } else if (a == "--rings") {
      c.opt.rings = static_cast<int>(number(a, value()));
    } else if (a == "--tau") {
      c.opt.tau = number(a, value());
    } else if (a == "--alpha") {
      c.opt.alpha = number(a, value());
    } else if (a == "--loss") {
      const std::string loss = value();
      if (loss == "huber")
        c.opt.tuning.loss = featline::RobustLoss::Huber;
      else if (loss == "cauchy")
        c.opt.tuning.loss = featline::RobustLoss::Cauchy;
      else
        throw std::invalid_argument("--loss must be huber or cauchy");
    } else if (a == "--junction-rings") {
      c.opt.tuning.junction_rings = static_cast<int>(number(a, value()));
    } else if (a == "--mixture") {
      c.opt.tuning.mixture_iterations = static_cast<int>(number(a, value()));
    } else if (a == "--grow-rings") {
      c.opt.tuning.grow_rings = static_cast<int>(number(a, value()));
    } else if (a == "--widest-rings") {
      c.opt.tuning.widest_rings = static_cast<int>(number(a, value()));
    } else if (a == "--fit-stride") {
      c.opt.tuning.fit_stride = static_cast<int>(number(a, value()));
    } else if (a == "--line-window") {
      c.opt.tuning.line_window = number(a, value());
    } else if (a == "--split") {
      c.opt.tuning.split_junctions = number(a, value()) != 0;
    } else if (a == "--fit-agreement") {
      c.opt.tuning.fit_agreement = number(a, value());
    } else if (a == "--grow-tolerance") {
      c.opt.tuning.grow_tolerance = number(a, value());
    } else if (a == "--loss-scale") {
      c.opt.tuning.loss_scale = number(a, value());
    } else if (a == "--recovery-rings") {
      c.opt.tuning.recovery_rings = static_cast<int>(number(a, value()));
    } else {
      throw std::invalid_argument("unknown argument '" + a + "'\n" + kUsage);
    }
  }
  return c;
}

featline::testing::Shape make_shape(const Config& c) {
  if (c.shape == "cube") return featline::testing::sample_cube_surface(c.n, c.seed, c.noise);
  if (c.shape == "random-cube") return featline::testing::sample_random_cube_solid(c.n, c.seed);
  return featline::testing::sample_mesh(featline::read_triangle_mesh(FEATLINE_DATA "/fandisk.off"), c.n, c.seed,
                                        c.noise);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

std::string fixed(double v, int digits) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

const char* const kRecoveryStages[] = {"splines",      "wedge grouping", "wedge fits", "wedge refinement",
                                       "curved sides", "sides",          "junctions",  "line smoothing"};

bool is_recovery_stage(const std::string& name) {
  for (const char* s : kRecoveryStages)
    if (name == s) return true;
  return false;
}

// Spacings per mu of the clean sample: mu (Sec. 2.2) is the mean edge
// length of its kNN graph, about 1.47 spacings here.
double spacings_per_mu(const Config& c) {
  Config clean = c;
  clean.noise = 0;
  const featline::testing::Shape s = make_shape(clean);
  const featline::NeighborGraph g =
      featline::knn_graph(s.cloud.points, featline::KnnOptions{c.opt.k, c.opt.threads.value_or(0)});
  return featline::sampling_density(s.cloud.points, g, c.opt.threads.value_or(0)).mean() / s.spacing;
}

int run(int argc, char** argv) {
  Config c = parse(argc, argv);
  if (c.noise_mu >= 0) c.noise = c.shape == "random-cube" ? 0.0 : c.noise_mu * spacings_per_mu(c);
  const featline::testing::Shape shape = make_shape(c);
  std::vector<std::pair<std::string, std::string>> f = {{"shape", c.shape},
                                                        {"n", std::to_string(c.n)},
                                                        {"noise", fixed(c.noise, 2)},
                                                        {"noise_mu", fixed(std::max(c.noise_mu, 0.0), 2)},
                                                        {"seed", std::to_string(c.seed)},
                                                        {"threads", std::to_string(c.opt.threads.value_or(0))},
                                                        {"reps", std::to_string(c.reps)}};
  std::vector<double> detect_ms;
  std::map<std::string, std::vector<double>> stage_ms;
  featline::testing::RecoveryQuality linear, refined;
  featline::RecoveryStats stats;
  double mu = 0;
  std::string regime;
  for (int r = 0; r < c.reps; ++r) {
    featline::ExtractOptions o = c.opt;
    o.recover = false;
    const featline::FeatureResult det = featline::extract_features(shape.cloud, o);
    double t = 0;
    for (const auto& s : det.timings) t += s.ms;
    detect_ms.push_back(t);
    o.recover = true;
    for (const featline::RefineMethod m : {featline::RefineMethod::None, featline::RefineMethod::Ceres}) {
      o.refine = m;
      const featline::FeatureResult res = featline::extract_features(shape.cloud, o);
      const bool ceres = m == featline::RefineMethod::Ceres;
      double total = 0;
      for (const auto& s : res.timings)
        if (is_recovery_stage(s.name)) {
          stage_ms[(ceres ? "ceres_" : "linear_") + s.name].push_back(s.ms);
          total += s.ms;
        }
      stage_ms[ceres ? "ceres_total" : "linear_total"].push_back(total);
      if (r > 0) continue;
      mu = res.mean_density;
      regime = res.parameters.regime;
      (ceres ? refined : linear) = featline::testing::recovery_quality(shape, res, c.tol * mu);
      if (ceres) stats = res.recovery.stats;
    }
  }
  const auto in_mu = [&](double d) { return fixed(mu > 0 ? d / mu : 0.0, 3); };
  f.push_back({"mu", std::to_string(mu)});
  f.push_back({"regime", regime});
  f.push_back({"vertices", std::to_string(linear.vertices)});
  f.push_back({"measured", std::to_string(linear.measured)});
  f.push_back({"rms_detected_mu", in_mu(linear.rms_detected)});
  f.push_back({"rms_spline_mu", in_mu(linear.rms_smoothed)});
  f.push_back({"rms_linear_mu", in_mu(linear.rms_recovered)});
  f.push_back({"rms_ceres_mu", in_mu(refined.rms_recovered)});
  f.push_back({"corners", std::to_string(linear.corners)});
  f.push_back({"corner_detected_mu", in_mu(linear.corner_detected)});
  f.push_back({"corner_linear_mu", in_mu(linear.corner_recovered)});
  f.push_back({"corner_ceres_mu", in_mu(refined.corner_recovered)});
  f.push_back({"corners_split", std::to_string(stats.corners_split)});
  f.push_back({"corners_passing", std::to_string(stats.corners_passing)});
  f.push_back({"corners_grown", std::to_string(stats.corners_grown)});
  f.push_back({"corners_widest", std::to_string(stats.corners_widest)});
  f.push_back({"refined", std::to_string(stats.refined)});
  f.push_back({"refine_changed", std::to_string(stats.refine_changed)});
  f.push_back({"wedges_curved", std::to_string(stats.wedges_curved)});
  f.push_back({"wedges_grown", std::to_string(stats.wedges_grown)});
  f.push_back({"wedges_widest", std::to_string(stats.wedges_widest)});
  f.push_back({"wedges_interpolated", std::to_string(stats.wedges_interpolated)});
  f.push_back({"wedges_borrowed", std::to_string(stats.wedges_borrowed)});
  f.push_back({"refine_cost_before", fixed(stats.refine_initial_cost, 1)});
  f.push_back({"refine_cost_after", fixed(stats.refine_final_cost, 1)});
  f.push_back({"t_detection", fixed(median(detect_ms), 1)});
  for (const auto& [name, v] : stage_ms) {
    std::string key = "t_" + name;
    std::replace(key.begin(), key.end(), ' ', '_');
    f.push_back({key, fixed(median(v), 1)});
  }
  const double det = median(detect_ms);
  f.push_back({"ceres_over_detection", fixed(det > 0 ? median(stage_ms["ceres_total"]) / det : 0.0, 3)});
  for (std::size_t i = 0; i < f.size(); ++i)
    std::cout << (i ? (c.tsv ? "\t" : "\n") : "") << f[i].first << (c.tsv ? "=" : ": ") << f[i].second;
  std::cout << '\n';
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);  // as the featline command (tools/main.cpp)
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "bench_recovery: error: " << e.what() << '\n';
    return 2;
  }
}
