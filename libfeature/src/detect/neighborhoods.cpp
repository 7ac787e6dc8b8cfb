#include "detect/neighborhoods.h"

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
  // Every neighbor is written at the end and kept only when new: no branch
  // on the stamp, which a neighborhood's overlapping rows make unpredictable.
  if (buf_.size() < 64) buf_.resize(64);
  buf_[0] = center;
  std::size_t size = 1, ring_begin = 0;
  for (int r = 0; r < rings; ++r) {
    const std::size_t ring_end = size;
    for (std::size_t q = ring_begin; q < ring_end; ++q) {
      const std::size_t v = static_cast<std::size_t>(buf_[q]);
      const std::int32_t* w = graph.begin(v);
      const std::int32_t* end = graph.end(v);
      if (buf_.size() < size + static_cast<std::size_t>(end - w))
        buf_.resize(2 * (size + static_cast<std::size_t>(end - w)));
      std::int32_t* dst = buf_.data();
      for (; w != end; ++w) {
        const std::size_t ws = static_cast<std::size_t>(*w);
        dst[size] = *w;
        size += stamp_[ws] != current_ ? 1 : 0;
        stamp_[ws] = current_;
      }
    }
    ring_begin = ring_end;
  }
  out.assign(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(size));
}

}  // namespace featline
