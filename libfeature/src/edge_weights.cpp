#include "featline/edge_weights.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "detail/parallel.h"

namespace featline {
namespace {

// Vertex blocks whose candidate lists are concatenated in block order, so
// the result does not depend on the thread count.
constexpr std::int64_t kBlock = 4096;

bool lighter(const WeightedEdge& x, const WeightedEdge& y) {
  if (x.weight != y.weight) return x.weight < y.weight;
  if (x.a != y.a) return x.a < y.a;
  return x.b < y.b;
}

// Directional term of Sec. 3.2 for scalar penalty s, direction e2, edge u.
// Along keeps the crease scalar as a floor; for the border it only scales
// the angle, as the scalar of Eq. (6) does not separate border from
// interior points of irregular samples (README, quality benchmark).
double directional(DirectionalTerm reading, bool crease, double s, const Eigen::Vector3d& e2,
                   const Eigen::Vector3d& u) {
  if (reading == DirectionalTerm::Printed) return s * std::abs(e2.dot(u));
  const double off_axis = e2.cross(u).norm();
  return crease ? s + (1.0 - s) * off_axis : s * off_axis;
}

}  // namespace

void EdgeWeightOptions::validate() const {
  FEATLINE_CHECK(alpha >= 0 && alpha <= 1, "alpha must lie in [0, 1]");
  FEATLINE_CHECK(gamma >= 0 && gamma <= 1, "gamma must lie in [0, 1]");
  FEATLINE_CHECK(tau > 0 && tau_border > 0, "tau and tau_border must be positive");
  FEATLINE_CHECK(threads >= 0, "threads must be >= 0");
}

EdgeCandidates compute_edge_weights(const Points& points, const NeighborGraph& graph, const Eigen::VectorXd& density,
                                    const PointPenalties& pen, const EdgeWeightOptions& opt) {
  opt.validate();
  const std::int64_t n = static_cast<std::int64_t>(graph.num_vertices());
  FEATLINE_CHECK(points.rows() == n && density.size() == n && pen.crease.size() == n,
                 "points, graph, density and penalties differ in size");
  const std::int64_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::vector<WeightedEdge>> crease(static_cast<std::size_t>(blocks));
  std::vector<std::vector<WeightedEdge>> border(static_cast<std::size_t>(blocks));
  const int threads = detail::resolve_threads(opt.threads);

#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (std::int64_t blk = 0; blk < blocks; ++blk) {
    auto& cr = crease[static_cast<std::size_t>(blk)];
    auto& bo = border[static_cast<std::size_t>(blk)];
    const std::int64_t end = std::min(n, (blk + 1) * kBlock);
    for (std::int64_t i = blk * kBlock; i < end; ++i) {
      const Eigen::Vector3d p = points.row(i).transpose();
      const Eigen::Vector3d ep = pen.direction.row(i).transpose();
      for (const std::int32_t* jt = graph.begin(static_cast<std::size_t>(i));
           jt != graph.end(static_cast<std::size_t>(i)); ++jt) {
        const std::int64_t j = *jt;
        if (j <= i) continue;
        const Eigen::Vector3d d = points.row(j).transpose() - p;
        const double len = d.norm();
        const Eigen::Vector3d u = len > 0 ? Eigen::Vector3d(d / len) : Eigen::Vector3d::Zero();
        const Eigen::Vector3d eq = pen.direction.row(j).transpose();
        const double mu_sum = density[i] + density[j];
        const double length_term = mu_sum > 0 ? 2.0 * len / mu_sum : 0.0;

        // w_c(e), Sec. 3.2
        const double crease_part =
            opt.alpha * (pen.w_kappa[i] + pen.w_kappa[j]) +
            (1.0 - opt.alpha) * (std::min(directional(opt.directional, true, pen.crease[i], ep, u), pen.corner[i]) +
                                 std::min(directional(opt.directional, true, pen.crease[j], eq, u), pen.corner[j]));
        if (crease_part <= opt.tau)
          cr.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j),
                        static_cast<float>(crease_part + length_term)});

        // w_b(e), Sec. 3.2
        const double border_part = opt.gamma * (pen.border2[i] + pen.border2[j]) +
                                   (1.0 - opt.gamma) * (directional(opt.directional, false, pen.border1[i], ep, u) +
                                                        directional(opt.directional, false, pen.border1[j], eq, u));
        if (border_part <= opt.tau_border)
          bo.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j),
                        static_cast<float>(border_part + length_term)});
      }
    }
  }

  auto gather = [](std::vector<std::vector<WeightedEdge>>& parts) {
    std::size_t total = 0;
    for (const auto& p : parts) total += p.size();
    std::vector<WeightedEdge> all;
    all.reserve(total);
    for (auto& p : parts) {
      all.insert(all.end(), p.begin(), p.end());
      std::vector<WeightedEdge>().swap(p);
    }
    std::sort(all.begin(), all.end(), lighter);
    return all;
  };
  EdgeCandidates out;
  out.crease = gather(crease);
  out.border = gather(border);
  return out;
}

}  // namespace featline
