#include "geometry/morton.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "detail/parallel.h"

namespace featline::detail {
namespace {

// Spreads the low 21 bits of v so that two zero bits separate each.
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

// Stable LSD radix sort of `key`, carrying `value` along, 8 bits per pass;
// a pass whose digit is the same for every key is skipped. Each thread
// counts and scatters its own slice, slices in order, so the result is the
// same for any thread count (and equal keys keep their input order).
void radix_sort(std::vector<std::uint64_t>& key, std::vector<std::int32_t>& value, int team) {
  const std::size_t n = key.size();
  std::uint64_t all_and = ~std::uint64_t{0}, all_or = 0;
  for (const std::uint64_t k : key) {
    all_and &= k;
    all_or |= k;
  }
  const std::uint64_t varying = all_and ^ all_or;  // bits that differ somewhere
  team = static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(team), n / 65536)));
  std::vector<std::uint64_t> key2(n);
  std::vector<std::int32_t> value2(n);
  std::vector<std::size_t> count(static_cast<std::size_t>(team) * 256);
  for (int shift = 0; shift < 64; shift += 8) {
    if (((varying >> shift) & 0xff) == 0) continue;
#pragma omp parallel num_threads(team)
    {
      // The team may be smaller than asked for (a nested region).
      const auto slices = static_cast<std::size_t>(omp_get_num_threads());
      const auto t = static_cast<std::size_t>(omp_get_thread_num());
      const std::size_t begin = n * t / slices, end = n * (t + 1) / slices;
      std::size_t* c = count.data() + 256 * t;
      std::fill(c, c + 256, 0);
      for (std::size_t i = begin; i < end; ++i) ++c[(key[i] >> shift) & 0xff];
#pragma omp barrier
#pragma omp single
      {
        std::size_t sum = 0;  // digit-major, then slice: stable
        for (std::size_t d = 0; d < 256; ++d)
          for (std::size_t s = 0; s < slices; ++s) {
            const std::size_t here = count[256 * s + d];
            count[256 * s + d] = sum;
            sum += here;
          }
      }
      for (std::size_t i = begin; i < end; ++i) {
        const std::size_t at = c[(key[i] >> shift) & 0xff]++;
        key2[at] = key[i];
        value2[at] = value[i];
      }
    }
    key.swap(key2);
    value.swap(value2);
  }
}

}  // namespace

std::vector<std::int32_t> morton_order(const Points& points, int threads, std::vector<std::uint64_t>* codes) {
  const Eigen::Index n = points.rows();
  std::vector<std::int32_t> order(static_cast<std::size_t>(n));
  if (n == 0) return order;
  const Eigen::RowVector3d lo = points.colwise().minCoeff();
  const Eigen::RowVector3d hi = points.colwise().maxCoeff();
  const double extent = (hi - lo).maxCoeff();
  const double top = double((1 << 21) - 1);
  const double scale = extent > 0 ? top / extent : 0.0;

  std::vector<std::uint64_t> key(static_cast<std::size_t>(n));
  const int team = resolve_threads(threads);
#pragma omp parallel for num_threads(team) schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) {
    std::uint64_t code = 0;
    for (int d = 0; d < 3; ++d) {
      // A subnormal extent makes the scale infinite and an overflowing one
      // the offset: clamp, so that NaN and Inf never reach the cast.
      const double x = std::floor((points(i, d) - lo[d]) * scale);
      const auto q = static_cast<std::uint64_t>(x >= 0 ? std::min(x, top) : 0.0);
      code |= spread_bits(q) << d;
    }
    key[static_cast<std::size_t>(i)] = code;
    order[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(i);
  }
  radix_sort(key, order, team);
  if (codes) *codes = std::move(key);
  return order;
}

}  // namespace featline::detail
