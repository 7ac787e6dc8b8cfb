// bench_render: time of featline::render_points (and shading_normals,
// render_mesh) on fandisk samples, per thread count.
//
// For each size, samples data/fandisk.off (tests' sample_mesh, no noise),
// runs extract_features once (with recovery, untimed here but reported),
// then for each thread count times shading_normals and render_points (the
// default options: iso view, 2x2 supersampling, spacing = mean_density)
// over --runs runs, and checks that every thread count gives the same
// pixels. Last, render_mesh of data/fandisk.off itself. Prints a markdown
// table (times in ms: median, min, max).
//
//   bench_render [--sizes N,N,...] [--runs R] [--threads T,T,...] [--size WxH] [--seed S]
//                [--out DIR]

#include <malloc.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "featline/io.h"
#include "featline/extract.h"
#include "featline/render.h"
#include "shapes.h"

#ifndef FEATLINE_DATA
#define FEATLINE_DATA "data"
#endif

namespace {

constexpr const char* kUsage =
    "usage: bench_render [--sizes N,N,...] [--runs R] [--threads T,T,...] [--size WxH] [--seed S] [--out DIR]\n"
    "  --sizes    fandisk sample sizes (default 100000,1000000)\n"
    "  --runs     timed runs per row; times are medians (default 5)\n"
    "  --threads  thread counts (default 1,2)\n"
    "  --size     picture size (default 1024x768)\n"
    "  --seed     seed of the sampling (default 1)\n"
    "  --out      write DIR/fandisk_N.png and DIR/fandisk_mesh.png\n";

struct Config {
  std::vector<std::size_t> sizes{100000, 1000000};
  std::vector<int> threads{1, 2};
  int runs = 5;
  int width = 1024, height = 768;
  std::uint64_t seed = 1;
  std::string out;
};

std::vector<long> numbers(const std::string& name, const std::string& list) {
  std::vector<long> v;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const long x = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || x <= 0) throw std::invalid_argument(name + ": bad value '" + item + "'");
    v.push_back(x);
  }
  if (v.empty()) throw std::invalid_argument(name + " needs a value");
  return v;
}

Config parse(int argc, char** argv) {
  Config c;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      std::exit(0);
    } else if (a == "--sizes") {
      c.sizes.clear();
      for (const long n : numbers(a, value())) c.sizes.push_back(static_cast<std::size_t>(n));
    } else if (a == "--threads") {
      c.threads.clear();
      for (const long t : numbers(a, value())) c.threads.push_back(static_cast<int>(t));
    } else if (a == "--runs") {
      c.runs = static_cast<int>(numbers(a, value()).front());
    } else if (a == "--size") {
      const std::string s = value();
      const std::size_t x = s.find('x');
      if (x == std::string::npos) throw std::invalid_argument("--size: expected WxH");
      c.width = static_cast<int>(numbers(a, s.substr(0, x)).front());
      c.height = static_cast<int>(numbers(a, s.substr(x + 1)).front());
    } else if (a == "--seed") {
      c.seed = static_cast<std::uint64_t>(numbers(a, value()).front());
    } else if (a == "--out") {
      c.out = value();
    } else {
      throw std::invalid_argument("unknown argument '" + a + "'\n" + kUsage);
    }
  }
  return c;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Median, min and max of a few times.
std::string stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  const double median = v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
  std::ostringstream os;
  os << std::fixed << std::setprecision(0) << median << " | " << v.front() << " | " << v.back();
  return os.str();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

int run(int argc, char** argv) {
  const Config c = parse(argc, argv);
  const featline::TriangleMesh fandisk = featline::read_triangle_mesh(FEATLINE_DATA "/fandisk.off");
  const int most = *std::max_element(c.threads.begin(), c.threads.end());
  std::cout << "| input | threads | extract s | shading_normals ms | min | max | render ms | min | max | M points/s "
               "| same picture |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::size_t n : c.sizes) {
    const featline::testing::Shape shape = featline::testing::sample_mesh(fandisk, n, c.seed);
    featline::ExtractOptions eo;
    eo.threads = most;
    auto t0 = std::chrono::steady_clock::now();
    const featline::FeatureResult result = featline::extract_features(shape.cloud, eo);
    const double extract_s = ms_since(t0) / 1000;
    const featline::FeatureLines lines = featline::feature_lines(shape.cloud, result);
    std::vector<std::uint8_t> first;
    for (const int t : c.threads) {
      omp_set_num_threads(t);
      featline::RenderOptions o;
      o.width = c.width;
      o.height = c.height;
      o.spacing = result.mean_density;
      o.threads = t;
      std::vector<double> shading_ms, render_ms;
      featline::Image img;
      for (int r = 0; r < c.runs; ++r) {
        t0 = std::chrono::steady_clock::now();
        const featline::Points normals = featline::shading_normals(shape.cloud, result, t);
        shading_ms.push_back(ms_since(t0));
        t0 = std::chrono::steady_clock::now();
        img = featline::render_points(shape.cloud.points, normals, lines, o);
        render_ms.push_back(ms_since(t0));
      }
      if (first.empty()) first = img.rgb;
      if (!c.out.empty() && t == c.threads.front())
        featline::write_png(c.out + "/fandisk_" + std::to_string(n) + ".png", img);
      std::cout << "| fandisk " << n << " points | " << t << " | " << std::fixed << std::setprecision(1) << extract_s
                << " | " << stats(shading_ms) << " | " << stats(render_ms) << " | " << std::setprecision(1)
                << static_cast<double>(n) / (median(render_ms) * 1000) << " | " << (img.rgb == first ? "yes" : "NO")
                << " |\n";
    }
  }
  // The mesh itself, with its sharp edges as lines.
  featline::FeatureLines edges;
  for (const featline::testing::Segment& s : featline::testing::sharp_edges(fandisk, 30.0).creases) {
    featline::FeatureLines::Line l;
    l.vertices.resize(2, 3);
    l.vertices.row(0) = s.a.transpose();
    l.vertices.row(1) = s.b.transpose();
    edges.lines.push_back(l);
  }
  std::vector<std::uint8_t> first;
  for (const int t : c.threads) {
    featline::RenderOptions o;
    o.width = c.width;
    o.height = c.height;
    o.threads = t;
    std::vector<double> render_ms;
    featline::Image img;
    for (int r = 0; r < c.runs; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      img = featline::render_mesh(fandisk.vertices, fandisk.faces, edges, o);
      render_ms.push_back(ms_since(t0));
    }
    if (first.empty()) first = img.rgb;
    if (!c.out.empty() && t == c.threads.front()) featline::write_png(c.out + "/fandisk_mesh.png", img);
    std::cout << "| fandisk.off, " << fandisk.faces.rows() << " triangles | " << t << " | - | - | - | - | "
              << stats(render_ms) << " | - | " << (img.rgb == first ? "yes" : "NO") << " |\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);  // as the featline command (tools/main.cpp)
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  try {
    return run(argc, argv);
  } catch (const std::invalid_argument& e) {
    std::cerr << "bench_render: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bench_render: error: " << e.what() << '\n';
    return 1;
  }
}
