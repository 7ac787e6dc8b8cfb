#pragma once
// Adjacency of a growing pattern and the bounded breadth-first search of
// the long-cycle test (pathLonger, Sec. 3.2).

#include <cstdint>
#include <vector>

namespace featline::detail {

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
  /// (pathLonger of Sec. 3.2). A line-like pattern holds about 2 * limit
  /// vertices within `limit` edges; once the search has visited
  /// 8 * limit + 64 without meeting `to`, the pattern around `from` is a
  /// patch, not a line, and the answer is false, which keeps patches (noise)
  /// free of cycles and the search bounded.
  bool path_longer(std::int32_t from, std::int32_t to, int limit) {
    ++current_;
    queue_.clear();
    queue_.push_back(from);
    stamp_[static_cast<std::size_t>(from)] = current_;
    depth_[static_cast<std::size_t>(from)] = 0;
    const std::size_t budget = 8 * static_cast<std::size_t>(limit) + 64;
    for (std::size_t head = 0; head < queue_.size(); ++head) {
      if (queue_.size() > budget) return false;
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

}  // namespace featline::detail
