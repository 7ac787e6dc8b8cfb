#pragma once
// Adjacency of a growing pattern and the bounded breadth-first search of
// the long-cycle test (pathLonger, Sec. 3.2).

#include <cstdint>
#include <vector>

namespace featline::detail {

// Adjacency of the growing pattern and a two-sided breadth-first search
// with visit stamps, so no per-search reset is needed.
class PatternSearch {
 public:
  explicit PatternSearch(std::size_t n) : head_(n, -1), stamp_(n, 0), side_(n, 0), depth_(n, 0) {}

  void add(std::int32_t a, std::int32_t b) {
    link(a, b);
    link(b, a);
  }

  /// True when no path of at most `limit` edges joins `from` and `to`
  /// (pathLonger of Sec. 3.2), by a breadth-first search from both ends
  /// that always grows the smaller frontier by one layer. A line-like
  /// pattern holds about 2 * limit vertices within `limit` edges and a few
  /// per layer; once the searches have visited 8 * limit + 64, or one layer
  /// holds more than kMaxLayer vertices, without meeting, the pattern is a
  /// patch, not a line, and the answer is false, which keeps patches (noise)
  /// free of cycles and the search bounded.
  bool path_longer(std::int32_t from, std::int32_t to, int limit) {
    if (from == to) return false;
    ++current_;
    const std::size_t budget = 8 * static_cast<std::size_t>(limit) + 64;
    std::vector<std::int32_t>* layer[2] = {&front_[0], &front_[1]};
    int reach[2] = {0, 0};  // depth of each side's current layer
    const std::int32_t ends[2] = {from, to};
    for (int side = 0; side < 2; ++side) {
      layer[side]->assign(1, ends[side]);
      stamp_[static_cast<std::size_t>(ends[side])] = current_;
      side_[static_cast<std::size_t>(ends[side])] = static_cast<std::uint8_t>(side);
      depth_[static_cast<std::size_t>(ends[side])] = 0;
    }
    std::size_t visited = 2;
    while (reach[0] + reach[1] < limit) {
      const int side = layer[0]->size() <= layer[1]->size() ? 0 : 1;
      if (layer[side]->empty()) return true;  // its component is exhausted without meeting
      next_.clear();
      for (const std::int32_t v : *layer[side]) {
        const int d = depth_[static_cast<std::size_t>(v)];
        for (std::int32_t h = head_[static_cast<std::size_t>(v)]; h >= 0; h = next_edge_[static_cast<std::size_t>(h)]) {
          const std::int32_t w = to_[static_cast<std::size_t>(h)];
          const std::size_t ws = static_cast<std::size_t>(w);
          if (stamp_[ws] == current_) {
            if (side_[ws] != side && d + 1 + depth_[ws] <= limit) return false;
            continue;
          }
          stamp_[ws] = current_;
          side_[ws] = static_cast<std::uint8_t>(side);
          depth_[ws] = d + 1;
          next_.push_back(w);
        }
      }
      visited += next_.size();
      if (visited > budget || next_.size() > kMaxLayer) return false;
      layer[side]->swap(next_);
      ++reach[side];
    }
    return true;
  }

  /// True when the pattern around `from` is a line at least `depth` edges
  /// long: a breadth-first search reaches that depth with at most `width`
  /// vertices in every layer.
  bool line_reaches(std::int32_t from, int depth, std::size_t width) {
    ++current_;
    front_[0].assign(1, from);
    stamp_[static_cast<std::size_t>(from)] = current_;
    for (int d = 0; d < depth; ++d) {
      next_.clear();
      for (const std::int32_t v : front_[0])
        for (std::int32_t h = head_[static_cast<std::size_t>(v)]; h >= 0; h = next_edge_[static_cast<std::size_t>(h)]) {
          const std::int32_t w = to_[static_cast<std::size_t>(h)];
          if (stamp_[static_cast<std::size_t>(w)] != current_) {
            stamp_[static_cast<std::size_t>(w)] = current_;
            next_.push_back(w);
          }
        }
      if (next_.empty() || next_.size() > width) return false;
      front_[0].swap(next_);
    }
    return true;
  }

 private:
  // Prepends b to a's list of half-edges. The searches' answers do not
  // depend on the order of the lists.
  void link(std::int32_t a, std::int32_t b) {
    to_.push_back(b);
    next_edge_.push_back(head_[static_cast<std::size_t>(a)]);
    head_[static_cast<std::size_t>(a)] = static_cast<std::int32_t>(to_.size() - 1);
  }

  static constexpr std::size_t kMaxLayer = 32;
  std::vector<std::int32_t> head_;       // first half-edge of each vertex, -1: none
  std::vector<std::int32_t> next_edge_;  // next half-edge of the same vertex
  std::vector<std::int32_t> to_;         // the half-edge's other end
  std::vector<std::uint32_t> stamp_;
  std::vector<std::uint8_t> side_;
  std::vector<int> depth_;
  std::vector<std::int32_t> front_[2], next_;
  std::uint32_t current_ = 0;
};

}  // namespace featline::detail
