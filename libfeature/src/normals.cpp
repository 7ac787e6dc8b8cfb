#include "featline/normals.h"

#include <algorithm>
#include <cmath>
#include <parallel/algorithm>
#include <vector>

namespace featline {
namespace {

constexpr int kBuckets = 1024;

int bucket_of(double w) { return std::min(kBuckets - 1, std::max(0, static_cast<int>(w * kBuckets))); }

}  // namespace

Points orient_normals(const Points& points, const NeighborGraph& graph, const Points& normals) {
  const std::size_t n = graph.num_vertices();
  FEATLINE_CHECK(static_cast<std::size_t>(points.rows()) == n && static_cast<std::size_t>(normals.rows()) == n,
                 "points, graph and normals differ in size");
  Points out = normals;
  std::vector<char> done(n, 0);
  std::vector<int> key(n, kBuckets);  // best bucket seen so far
  std::vector<std::int32_t> parent(n, -1);
  std::vector<std::vector<std::int32_t>> buckets(kBuckets);

  // Seeds in order of decreasing z so that every component starts at its top.
  std::vector<std::pair<double, std::int32_t>> by_height(n);
  for (std::size_t i = 0; i < n; ++i)
    by_height[i] = {-points(static_cast<Eigen::Index>(i), 2), static_cast<std::int32_t>(i)};
  __gnu_parallel::sort(by_height.begin(), by_height.end());  // unique keys: one order for any thread count
  std::vector<std::int32_t> seeds(n);
  for (std::size_t i = 0; i < n; ++i) seeds[i] = by_height[i].second;

  for (std::int32_t seed : seeds) {
    if (done[static_cast<std::size_t>(seed)]) continue;
    if (out(seed, 2) < 0) out.row(seed) = -out.row(seed);
    key[static_cast<std::size_t>(seed)] = 0;
    buckets[0].push_back(seed);
    int lowest = 0;
    // Prim's method over 1 - |n_i . n_j| with a bucket queue (lazy deletion).
    while (lowest < kBuckets) {
      if (buckets[static_cast<std::size_t>(lowest)].empty()) {
        ++lowest;
        continue;
      }
      const std::int32_t v = buckets[static_cast<std::size_t>(lowest)].back();
      buckets[static_cast<std::size_t>(lowest)].pop_back();
      const std::size_t vs = static_cast<std::size_t>(v);
      if (done[vs] || key[vs] != lowest) continue;
      done[vs] = 1;
      const std::int32_t p = parent[vs];
      if (p >= 0 && out.row(v).dot(out.row(p)) < 0) out.row(v) = -out.row(v);
      for (const std::int32_t* w = graph.begin(vs); w != graph.end(vs); ++w) {
        const std::size_t ws = static_cast<std::size_t>(*w);
        if (done[ws]) continue;
        const int b = bucket_of(1.0 - std::abs(out.row(v).dot(normals.row(*w))));
        if (b < key[ws]) {
          key[ws] = b;
          parent[ws] = v;
          buckets[static_cast<std::size_t>(b)].push_back(*w);
          lowest = std::min(lowest, b);
        }
      }
    }
  }
  return out;
}

}  // namespace featline
