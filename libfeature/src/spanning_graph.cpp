#include "featline/spanning_graph.h"

#include "detail/disjoint_set.h"

#include <vector>

namespace featline {
namespace {

// Adjacency of the growing pattern and a breadth-first search with visit
// stamps, so no per-search reset is needed.
class PatternSearch {
 public:
  explicit PatternSearch(std::size_t n) : adj_(n), stamp_(n, 0), depth_(n, 0) {}

  void add(std::int32_t a, std::int32_t b) {
    adj_[static_cast<std::size_t>(a)].push_back(b);
    adj_[static_cast<std::size_t>(b)].push_back(a);
  }

  /// True when no path of at most `limit` edges joins `from` and `to`
  /// (pathLonger of Sec. 3.2).
  bool path_longer(std::int32_t from, std::int32_t to, int limit) {
    ++current_;
    queue_.clear();
    queue_.push_back(from);
    stamp_[static_cast<std::size_t>(from)] = current_;
    depth_[static_cast<std::size_t>(from)] = 0;
    for (std::size_t head = 0; head < queue_.size(); ++head) {
      const std::int32_t v = queue_[head];
      const int d = depth_[static_cast<std::size_t>(v)];
      if (d >= limit) continue;
      for (std::int32_t w : adj_[static_cast<std::size_t>(v)]) {
        if (w == to) return false;
        if (stamp_[static_cast<std::size_t>(w)] == current_) continue;
        stamp_[static_cast<std::size_t>(w)] = current_;
        depth_[static_cast<std::size_t>(w)] = d + 1;
        queue_.push_back(w);
      }
    }
    return true;
  }

 private:
  std::vector<std::vector<std::int32_t>> adj_;
  std::vector<std::uint32_t> stamp_;
  std::vector<int> depth_;
  std::vector<std::int32_t> queue_;
  std::uint32_t current_ = 0;
};

}  // namespace

std::vector<Edge> minimum_spanning_graph(std::size_t num_vertices, const std::vector<WeightedEdge>& edges,
                                         int rho) {
  FEATLINE_CHECK(rho >= 1, "rho must be >= 1");
  detail::DisjointSet sets(num_vertices);
  PatternSearch search(num_vertices);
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

}  // namespace featline
