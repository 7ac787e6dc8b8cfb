#include "geometry/triangles.h"

#include <algorithm>
#include <cstddef>
#include <tuple>

namespace featline {

void orient_consistently(Triangles& tri) {
  // Breadth-first over the triangles, each neighbor across an edge traversed the other way.
  const std::size_t nt = tri.size();
  std::vector<std::tuple<std::int32_t, std::int32_t, std::size_t>> half;  // (min, max, triangle)
  half.reserve(3 * nt);
  for (std::size_t t = 0; t < nt; ++t)
    for (int e = 0; e < 3; ++e) {
      const std::int32_t a = tri[t][e], b = tri[t][(e + 1) % 3];
      half.emplace_back(std::min(a, b), std::max(a, b), t);
    }
  std::sort(half.begin(), half.end());
  const auto same_direction = [&](std::size_t t, std::size_t u, std::int32_t a, std::int32_t b) {
    // Does triangle u traverse a -> b in the same direction as t?
    const auto dir = [&](std::size_t x) {
      for (int e = 0; e < 3; ++e)
        if (tri[x][e] == a && tri[x][(e + 1) % 3] == b) return 1;
      return -1;
    };
    return dir(t) == dir(u);
  };
  std::vector<char> seen(nt, 0);
  std::vector<std::size_t> queue;
  for (std::size_t start = 0; start < nt; ++start) {
    if (seen[start]) continue;
    seen[start] = 1;
    queue.assign(1, start);
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::size_t t = queue[head];
      for (int e = 0; e < 3; ++e) {
        const std::int32_t a = tri[t][e], b = tri[t][(e + 1) % 3];
        auto it =
            std::lower_bound(half.begin(), half.end(), std::make_tuple(std::min(a, b), std::max(a, b), std::size_t{0}));
        std::size_t count = 0;
        for (auto jt = it; jt != half.end() && std::get<0>(*jt) == std::min(a, b) && std::get<1>(*jt) == std::max(a, b);
             ++jt)
          ++count;
        if (count != 2) continue;  // a border or a non-manifold edge: no constraint
        for (; it != half.end() && std::get<0>(*it) == std::min(a, b) && std::get<1>(*it) == std::max(a, b); ++it) {
          const std::size_t u = std::get<2>(*it);
          if (u == t || seen[u]) continue;
          if (same_direction(t, u, a, b)) std::swap(tri[u][1], tri[u][2]);
          seen[u] = 1;
          queue.push_back(u);
        }
      }
    }
  }
}

}  // namespace featline
