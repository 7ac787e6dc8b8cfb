#include "detail/morton.h"

#include <algorithm>
#include <cmath>
#include <parallel/algorithm>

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

  std::vector<std::pair<std::uint64_t, std::int32_t>> keys(static_cast<std::size_t>(n));
#pragma omp parallel for num_threads(resolve_threads(threads)) schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) {
    std::uint64_t code = 0;
    for (int d = 0; d < 3; ++d) {
      // A subnormal extent makes the scale infinite and an overflowing one
      // the offset: clamp, so that NaN and Inf never reach the cast.
      const double x = std::floor((points(i, d) - lo[d]) * scale);
      const auto q = static_cast<std::uint64_t>(x >= 0 ? std::min(x, top) : 0.0);
      code |= spread_bits(q) << d;
    }
    keys[static_cast<std::size_t>(i)] = {code, static_cast<std::int32_t>(i)};
  }
  // Keys are unique (input index breaks ties), so the order is the same for
  // any thread count.
  __gnu_parallel::sort(keys.begin(), keys.end());
  for (std::size_t i = 0; i < keys.size(); ++i) order[i] = keys[i].second;
  if (codes) {
    codes->resize(keys.size());
    for (std::size_t i = 0; i < keys.size(); ++i) (*codes)[i] = keys[i].first;
  }
  return order;
}

}  // namespace featline::detail
