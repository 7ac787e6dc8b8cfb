#include "detect/spanning_graph.h"

#include <algorithm>
#include <vector>

#include "detect/disjoint_set.h"
#include "detect/pattern_search.h"

namespace featline {

std::vector<Edge> minimum_spanning_graph(std::size_t num_vertices, const std::vector<WeightedEdge>& edges, int rho) {
  FEATLINE_CHECK(rho >= 1, "rho must be >= 1");
  detail::DisjointSet sets(num_vertices);
  detail::PatternSearch search(num_vertices);
  std::vector<Edge> pattern;
  for (const WeightedEdge& e : edges) {
    FEATLINE_CHECK(e.a >= 0 && e.b >= 0 && static_cast<std::size_t>(e.a) < num_vertices &&
                       static_cast<std::size_t>(e.b) < num_vertices && e.a != e.b,
                   "edge end point out of range");
    // A cycle is allowed only if it is longer than rho edges, Sec. 3.2.
    if (!sets.unite(e.a, e.b) && !search.path_longer(e.a, e.b, rho)) continue;
    search.add(e.a, e.b);
    pattern.push_back({std::min(e.a, e.b), std::max(e.a, e.b)});
  }
  return pattern;
}

std::vector<Edge> bridge_gaps(const NeighborGraph& graph, const Points& points, const std::vector<Edge>& pattern,
                              int rho, int max_hops) {
  FEATLINE_CHECK(rho >= 1 && max_hops >= 0, "rho must be >= 1 and max_hops >= 0");
  const std::size_t n = graph.num_vertices();
  FEATLINE_CHECK(static_cast<std::size_t>(points.rows()) == n, "points and graph differ in size");
  std::vector<Edge> out = pattern;
  if (max_hops == 0) return out;
  std::vector<int> degree(n, 0);
  detail::PatternSearch search(n);
  detail::DisjointSet pieces(n);  // a target on another piece needs no path search
  for (const Edge& e : pattern) {
    FEATLINE_CHECK(std::max(e.a, e.b) < static_cast<std::int32_t>(n) && std::min(e.a, e.b) >= 0,
                   "edge end point out of range");
    ++degree[static_cast<std::size_t>(e.a)];
    ++degree[static_cast<std::size_t>(e.b)];
    search.add(e.a, e.b);
    pieces.unite(e.a, e.b);
  }
  std::vector<std::int32_t> ends;
  for (std::size_t v = 0; v < n; ++v)
    if (degree[v] == 1) ends.push_back(static_cast<std::int32_t>(v));

  std::vector<std::uint32_t> seen(n, 0);
  std::vector<std::int32_t> parent(n, -1), queue;
  std::vector<std::pair<double, std::int32_t>> found;
  std::uint32_t stamp = 0;
  for (const std::int32_t e : ends) {
    if (degree[static_cast<std::size_t>(e)] != 1) continue;  // bridged meanwhile
    ++stamp;
    queue.assign(1, e);
    seen[static_cast<std::size_t>(e)] = stamp;
    std::int32_t target = -1;
    std::size_t ring_begin = 0;
    for (int hop = 1; hop <= max_hops && target < 0; ++hop) {
      const std::size_t ring_end = queue.size();
      found.clear();
      for (std::size_t h = ring_begin; h < ring_end; ++h) {
        const std::size_t v = static_cast<std::size_t>(queue[h]);
        for (const std::int32_t* w = graph.begin(v); w != graph.end(v); ++w) {
          const std::size_t ws = static_cast<std::size_t>(*w);
          if (seen[ws] == stamp) continue;
          seen[ws] = stamp;
          parent[ws] = static_cast<std::int32_t>(v);
          if (degree[ws] == 0)
            queue.push_back(*w);  // bridges run through points off the pattern only
          else
            found.push_back({(points.row(*w) - points.row(e)).squaredNorm(), *w});
        }
      }
      // A vertex within rho pattern edges would close a short cycle
      // (Sec. 3.2). Nearest first, and only a few: in a patch of noise
      // every neighbor is on the pattern.
      std::sort(found.begin(), found.end());
      if (found.size() > 4) found.resize(4);
      for (const auto& [d, w] : found)
        if (pieces.find(w) != pieces.find(e) || search.path_longer(e, w, rho)) {
          target = w;
          break;
        }
      ring_begin = ring_end;
    }
    if (target < 0) continue;
    // Only the end of a line at least rho/2 long reaches out: fragments of
    // noise stay apart and go with pruning. Tested last, as the walk along
    // the line is the costly part; a piece of at most rho/2 vertices cannot
    // reach so far.
    const int reach = std::max(1, rho / 2);
    if (pieces.set_size(e) <= reach || !search.line_reaches(e, reach, 16)) continue;
    for (std::int32_t v = target; v != e; v = parent[static_cast<std::size_t>(v)]) {
      const std::int32_t p = parent[static_cast<std::size_t>(v)];
      search.add(v, p);
      pieces.unite(v, p);
      ++degree[static_cast<std::size_t>(v)];
      ++degree[static_cast<std::size_t>(p)];
      out.push_back({std::min(v, p), std::max(v, p)});
    }
  }
  return out;
}

}  // namespace featline
