#include "detect/normals.h"

#include <algorithm>
#include <cmath>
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

  // Seeds in order of decreasing z (ties: lower id first) so that every
  // component starts at its top. The first component is usually all of
  // the cloud: only the points it leaves are sorted.
  const auto higher = [&](std::int32_t a, std::int32_t b) {
    const double za = points(a, 2), zb = points(b, 2);
    return za != zb ? za > zb : a < b;
  };
  std::vector<std::int32_t> seeds;
  if (n > 0) {
    std::int32_t top = 0;
    for (std::size_t i = 1; i < n; ++i)
      if (higher(static_cast<std::int32_t>(i), top)) top = static_cast<std::int32_t>(i);
    seeds.push_back(top);
  }
  bool rest_sorted = false;

  for (std::size_t next = 0; next < seeds.size() || !rest_sorted; ++next) {
    if (next == seeds.size()) {  // the first component is done: the rest, top first
      for (std::size_t i = 0; i < n; ++i)
        if (!done[i]) seeds.push_back(static_cast<std::int32_t>(i));
      std::sort(seeds.begin() + static_cast<std::ptrdiff_t>(next), seeds.end(), higher);
      rest_sorted = true;
      if (next == seeds.size()) break;
    }
    const std::int32_t seed = seeds[next];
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
