// bench_enrich: what enrich_point_cloud (Sec. 5.2) buys the Delaunay filter,
// and what it costs.
//
// Per row (shape, N, noise): sample, extract_features (with recovery),
// enrich_point_cloud, then the Delaunay-filtered triangles (delaunay_graph)
// of the raw and of the enriched cloud. Quality: the share of the true
// sharp-edge length along triangle edges with dihedral above 30 degrees
// (tests/support/mesh_metrics.h, sharp_edge_share), within 0.5 and 0.25 mu,
// and the length of sharp edges farther than 2 mu from every true one.
// Times: medians over --runs of extract and enrich, and their ratio from the
// same runs; one Delaunay run each. The 1M row times extract and enrich only.
//
//   bench_enrich [--runs R] [--threads T] [--quick] [--snap] [--seed S]
//
// Prints a markdown table.

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "detect/delaunay.h"
#include "featline/enrich.h"
#include "featline/io.h"
#include "featline/extract.h"
#include "geometry/triangles.h"
#include "mesh_metrics.h"
#include "metrics.h"
#include "shapes.h"

#ifndef FEATLINE_DATA
#define FEATLINE_DATA "data"
#endif

namespace {

namespace ft = featline::testing;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

ft::Shape sample(const std::string& shape, std::size_t n, double noise, unsigned seed) {
  if (shape == "cube") return ft::sample_cube_surface(n, seed, noise);
  static const featline::TriangleMesh fandisk = featline::read_triangle_mesh(FEATLINE_DATA "/fandisk.off");
  return ft::sample_mesh(fandisk, n, seed, noise);
}

// Length (in mu) of the sharp triangle edges whose midpoint is farther than
// 2 mu from every true sharp edge.
double false_sharp(const featline::Points& points, const featline::Triangles& tris,
                   const std::vector<ft::Segment>& truth, double mu) {
  double length = 0;
  for (const ft::Segment& e : ft::sharp_mesh_edges(points, tris, 30.0)) {
    const Eigen::Vector3d m = 0.5 * (e.a + e.b);
    double best = 1e300;
    for (const ft::Segment& t : truth) best = std::min(best, ft::point_segment_distance(m, t));
    if (best > 2.0 * mu) length += (e.b - e.a).norm();
  }
  return length / mu;
}

void row(const std::string& shape, std::size_t n, double noise, int runs, int threads, bool snap, bool quality,
         unsigned seed) {
  const ft::Shape s = sample(shape, n, noise, seed);
  featline::ExtractOptions eopt;
  eopt.threads = threads;
  featline::EnrichOptions opt;
  opt.threads = threads;
  opt.snap = snap;
  std::vector<double> extract_ms, enrich_ms, ratio;
  featline::FeatureResult f;
  featline::EnrichResult e;
  for (int r = 0; r < runs; ++r) {
    auto t = Clock::now();
    f = featline::extract_features(s.cloud, eopt);
    extract_ms.push_back(ms_since(t));
    t = Clock::now();
    e = featline::enrich_point_cloud(s.cloud, f, opt);
    enrich_ms.push_back(ms_since(t));
    ratio.push_back(enrich_ms.back() / extract_ms.back());
  }
  const double mu = f.mean_density;
  std::printf("| %s | %zu | %.1f | %zu (%zu / %zu / %zu) | %.0f | %.0f | %.3f |", shape.c_str(), n, noise,
              e.num_added(), e.line_points, e.crease_plane_points, e.corner_plane_points, median(extract_ms),
              median(enrich_ms), median(ratio));
  if (quality) {
    featline::DelaunayOptions dopt;
    dopt.threads = threads;
    auto t = Clock::now();
    const featline::DelaunayResult raw = featline::delaunay_graph(s.cloud.points, dopt);
    const double raw_ms = ms_since(t);
    t = Clock::now();
    const featline::DelaunayResult enr = featline::delaunay_graph(e.points, dopt);
    const double enr_ms = ms_since(t);
    const double r5 = ft::sharp_edge_share(s.cloud.points, raw.triangles, s.creases, mu, 30.0, 0.5);
    const double e5 = ft::sharp_edge_share(e.points, enr.triangles, s.creases, mu, 30.0, 0.5);
    const double r25 = ft::sharp_edge_share(s.cloud.points, raw.triangles, s.creases, mu, 30.0, 0.25);
    const double e25 = ft::sharp_edge_share(e.points, enr.triangles, s.creases, mu, 30.0, 0.25);
    const double r10 = ft::sharp_edge_share(s.cloud.points, raw.triangles, s.creases, mu, 30.0, 1.0);
    const double e10 = ft::sharp_edge_share(e.points, enr.triangles, s.creases, mu, 30.0, 1.0);
    const double rf = false_sharp(s.cloud.points, raw.triangles, s.creases, mu);
    const double ef = false_sharp(e.points, enr.triangles, s.creases, mu);
    std::printf(" %.3f -> %.3f | %.3f -> %.3f | %.3f -> %.3f | %.0f -> %.0f | %.0f / %.0f |\n", r10, e10, r5, e5, r25, e25,
                rf, ef, raw_ms, enr_ms);
  } else {
    std::printf(" | | | |\n");
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3, threads = 0;
  unsigned seed = 1;
  bool quick = false, snap = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) {
      runs = std::atoi(argv[++i]);
    } else if (a == "--threads" && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else if (a == "--quick") {
      quick = true;
    } else if (a == "--snap") {
      snap = true;
    } else if (a == "--seed" && i + 1 < argc) {
      seed = static_cast<unsigned>(std::strtoul(argv[++i], nullptr, 10));
    } else {
      std::cerr << "usage: bench_enrich [--runs R] [--threads T] [--quick] [--snap] [--seed S]\n";
      return 2;
    }
  }
  if (runs < 1 || threads < 0) {
    std::cerr << "bench_enrich: --runs must be >= 1 and --threads >= 0\n";
    return 2;
  }
  if (threads > 0) omp_set_num_threads(threads);
  std::printf("threads %d, runs %d, seed %u%s\n\n", threads > 0 ? threads : omp_get_max_threads(), runs, seed,
              snap ? ", --snap" : "");
  std::printf(
      "| shape | points | noise (mu) | added (line / crease / corner) | extract ms | enrich ms | enrich / extract | "
      "sharp-edge share, 1 mu: raw -> enriched | 0.5 mu | 0.25 mu | false sharp mu | Delaunay ms raw / enriched |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string shape : {"cube", "fandisk"})
    for (const double noise : {0.0, 0.2}) row(shape, quick ? 20000 : 50000, noise, runs, threads, snap, true, seed);
  if (!quick) row("fandisk", 1000000, 0.0, runs, threads, snap, false, seed);
  return 0;
}
