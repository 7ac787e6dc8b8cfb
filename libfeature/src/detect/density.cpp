#include "detect/density.h"

#include <algorithm>
#include <vector>

#include "detail/parallel.h"

namespace featline {

Eigen::VectorXd sampling_density(const Points& points, const NeighborGraph& graph, int threads) {
  const std::size_t n = graph.num_vertices();
  FEATLINE_CHECK(static_cast<std::size_t>(points.rows()) == n, "points and graph differ in size");
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
#pragma omp parallel for num_threads(detail::resolve_threads(threads)) schedule(static)
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i) {
    const int deg = graph.degree(static_cast<std::size_t>(i));
    if (deg == 0) continue;
    double sum = 0.0;
    for (const std::int32_t* j = graph.begin(static_cast<std::size_t>(i)); j != graph.end(static_cast<std::size_t>(i));
         ++j)
      sum += (points.row(i) - points.row(*j)).norm();
    mu[i] = sum / deg;  // Sec. 2.2
  }

  std::vector<double> positive;
  positive.reserve(n);
  for (Eigen::Index i = 0; i < mu.size(); ++i)
    if (mu[i] > 0) positive.push_back(mu[i]);
  if (positive.empty()) return mu;
  auto mid = positive.begin() + static_cast<std::ptrdiff_t>(positive.size() / 2);
  std::nth_element(positive.begin(), mid, positive.end());
  const double floor_value = 1e-3 * *mid;
  mu = mu.cwiseMax(floor_value);
  return mu;
}

}  // namespace featline
