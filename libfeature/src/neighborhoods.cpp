#include "featline/neighborhoods.h"

#include <algorithm>

namespace featline {

RingCollector::RingCollector(std::size_t num_vertices) : stamp_(num_vertices, 0) {}

void RingCollector::collect(const NeighborGraph& graph, std::int32_t center, int rings,
                            std::vector<std::int32_t>& out) {
  out.clear();
  out.push_back(center);
  if (rings <= 0) return;
  if (rings == 1) {
    out.insert(out.end(), graph.begin(static_cast<std::size_t>(center)), graph.end(static_cast<std::size_t>(center)));
    return;
  }
  if (++current_ == 0) {  // stamp wrap-around: reset once every 2^32 queries
    std::fill(stamp_.begin(), stamp_.end(), 0);
    current_ = 1;
  }
  stamp_[static_cast<std::size_t>(center)] = current_;
  std::size_t ring_begin = 0;
  for (int r = 0; r < rings; ++r) {
    const std::size_t ring_end = out.size();
    for (std::size_t q = ring_begin; q < ring_end; ++q) {
      const std::size_t v = static_cast<std::size_t>(out[q]);
      for (const std::int32_t* w = graph.begin(v); w != graph.end(v); ++w) {
        if (stamp_[static_cast<std::size_t>(*w)] == current_) continue;
        stamp_[static_cast<std::size_t>(*w)] = current_;
        out.push_back(*w);
      }
    }
    ring_begin = ring_end;
  }
}

}  // namespace featline
