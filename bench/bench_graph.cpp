// bench_graph: time, peak memory and edges per point of one neighbor graph
// (Sec. 2.1: the kNN graph or the Delaunay-filtered graph) on a sampled
// cube or fandisk, as extract_features builds it: points in Morton order
// first. One graph per process, so that the peak RSS is that graph's own;
// bench/run_graph.sh runs both graphs at several sizes and prints the table.
//
//   bench_graph [--graph knn|delaunay] [--shape cube|fandisk] [--n N] [--noise X]
//               [--reps R] [--threads T] [--seed S] [--tsv]

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "detect/delaunay.h"
#include "featline/io.h"
#include "detect/neighbor_graph.h"
#include "geometry/morton.h"
#include "shapes.h"

namespace {

struct Config {
  std::string graph = "knn";
  std::string shape = "cube";
  std::size_t n = 100000;
  double noise = 0.0;
  int reps = 3;
  int threads = 2;
  int pieces = 0;
  std::uint64_t seed = 1;
  bool tsv = false;
};

constexpr const char* kUsage =
    "usage: bench_graph [--graph knn|delaunay] [--shape cube|fandisk] [--n N] [--noise X]\n"
    "                   [--reps R] [--threads T] [--pieces P] [--seed S] [--tsv]\n";

Config parse(int argc, char** argv) {
  Config c;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--graph") {
      c.graph = value();
      if (c.graph != "knn" && c.graph != "delaunay") throw std::invalid_argument("--graph must be knn or delaunay");
    } else if (a == "--shape") {
      c.shape = value();
      if (c.shape != "cube" && c.shape != "fandisk") throw std::invalid_argument("--shape must be cube or fandisk");
    } else if (a == "--n") {
      c.n = static_cast<std::size_t>(std::stoull(value()));
    } else if (a == "--noise") {
      c.noise = std::stod(value());
    } else if (a == "--reps") {
      c.reps = std::max(1, std::stoi(value()));
    } else if (a == "--threads") {
      c.threads = std::stoi(value());
    } else if (a == "--pieces") {
      c.pieces = std::stoi(value());
    } else if (a == "--seed") {
      c.seed = std::stoull(value());
    } else if (a == "--tsv") {
      c.tsv = true;
    } else if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      std::exit(0);
    } else {
      throw std::invalid_argument("unknown argument '" + a + "'");
    }
  }
  return c;
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

int run(const Config& c) {
  featline::testing::Shape shape =
      c.shape == "cube" ? featline::testing::sample_cube_surface(c.n, c.seed, c.noise)
                        : featline::testing::sample_mesh(featline::read_triangle_mesh(FEATLINE_DATA "/fandisk.off"),
                                                         c.n, c.seed, c.noise);
  const std::vector<std::int32_t> order = featline::detail::morton_order(shape.cloud.points, c.threads);
  featline::Points pts(static_cast<Eigen::Index>(order.size()), 3);
  for (std::size_t i = 0; i < order.size(); ++i)
    pts.row(static_cast<Eigen::Index>(i)) = shape.cloud.points.row(order[i]);
  shape = {};
  const double rss_input = peak_rss_mib();

  std::vector<double> ms;
  std::size_t edges = 0, triangles = 0;
  for (int r = 0; r < c.reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    if (c.graph == "knn") {
      const featline::NeighborGraph g = featline::knn_graph(pts, featline::KnnOptions{13, c.threads});
      edges = g.num_edges();
    } else {
      featline::DelaunayOptions opt;
      opt.threads = c.threads;
      opt.pieces = c.pieces;
      const featline::DelaunayResult d = featline::delaunay_graph(pts, opt);
      edges = d.graph.num_edges();
      triangles = d.triangles.size();
    }
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  const double med = ms[ms.size() / 2];
  const double per_point = 2.0 * static_cast<double>(edges) / static_cast<double>(pts.rows());
  std::ostringstream runs;
  for (std::size_t i = 0; i < ms.size(); ++i) runs << (i ? "," : "") << std::fixed << std::setprecision(1) << ms[i];
  if (c.tsv) {
    std::cout << "graph=" << c.graph << "\tshape=" << c.shape << "\tn=" << c.n << "\tnoise=" << c.noise
              << "\tthreads=" << c.threads << "\treps=" << c.reps << "\tms=" << std::fixed << std::setprecision(1)
              << med << "\truns=" << runs.str() << "\tedges=" << edges << "\tedges_per_point=" << std::setprecision(2)
              << per_point << "\ttriangles=" << triangles << "\trss_input_mib=" << std::setprecision(1) << rss_input
              << "\trss_peak_mib=" << peak_rss_mib() << '\n';
  } else {
    std::cout << c.graph << " graph of " << c.n << " " << c.shape << " points, " << c.threads << " threads: median "
              << std::fixed << std::setprecision(1) << med << " ms of " << c.reps << " (" << runs.str() << "), "
              << edges << " edges (" << std::setprecision(2) << per_point << " per point), peak RSS "
              << std::setprecision(1) << peak_rss_mib() << " MiB (" << rss_input << " before the graph)\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse(argc, argv));
  } catch (const std::invalid_argument& e) {
    std::cerr << "bench_graph: " << e.what() << '\n' << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bench_graph: error: " << e.what() << '\n';
    return 1;
  }
}
