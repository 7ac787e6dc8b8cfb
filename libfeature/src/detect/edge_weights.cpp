#include "detect/edge_weights.h"

#include <algorithm>
#include <cmath>
#include <exception>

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

// Directional term of Sec. 3.2 for scalar penalty s, from c = e2 . u for
// the unit direction e2 and unit edge u (|e2 x u| = sqrt(1 - c^2)). Along
// keeps the crease scalar as a floor; for the border it only scales the
// angle, as the scalar of Eq. (6) does not separate border from interior
// points of irregular samples.
struct Directional {
  bool printed;
  double crease(double s, double c, double off) const { return printed ? s * std::abs(c) : s + (1.0 - s) * off; }
  double border(double s, double c, double off) const { return printed ? s * std::abs(c) : s * off; }
};

double off_axis(double c) { return std::sqrt(std::max(0.0, 1.0 - c * c)); }

}  // namespace

void EdgeWeightOptions::validate() const {
  FEATLINE_CHECK(alpha >= 0 && alpha <= 1, "alpha must lie in [0, 1]");
  FEATLINE_CHECK(gamma >= 0 && gamma <= 1, "gamma must lie in [0, 1]");
  FEATLINE_CHECK(tau > 0 && tau_border > 0, "tau and tau_border must be positive");
  FEATLINE_CHECK(border_depth >= 0, "border_depth must be >= 0");
  FEATLINE_CHECK(jump_gate >= 0 && jump_strong >= 0, "jump_gate and jump_strong must be >= 0");
  FEATLINE_CHECK(threads >= 0, "threads must be >= 0");
}

EdgeCandidates compute_edge_weights(const Points& points, const NeighborGraph& graph, const Eigen::VectorXd& density,
                                    const PointPenalties& pen, const EdgeWeightOptions& opt,
                                    const Eigen::VectorXd* jump) {
  opt.validate();
  const std::int64_t n = static_cast<std::int64_t>(graph.num_vertices());
  FEATLINE_CHECK(points.rows() == n && density.size() == n && pen.crease.size() == n,
                 "points, graph, density and penalties differ in size");
  FEATLINE_CHECK(!jump || jump->size() == n, "jump and graph differ in size");
  const std::int64_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::vector<WeightedEdge>> crease(static_cast<std::size_t>(blocks));
  std::vector<std::vector<WeightedEdge>> border(static_cast<std::size_t>(blocks));
  const int threads = detail::resolve_threads(opt.threads);
  const Directional dir{opt.directional == DirectionalTerm::Printed};

#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (std::int64_t blk = 0; blk < blocks; ++blk) {
    auto& cr = crease[static_cast<std::size_t>(blk)];
    auto& bo = border[static_cast<std::size_t>(blk)];
    const std::int64_t end = std::min(n, (blk + 1) * kBlock);
    for (std::int64_t i = blk * kBlock; i < end; ++i) {
      const double px = points(i, 0), py = points(i, 1), pz = points(i, 2);
      const double ex = pen.direction(i, 0), ey = pen.direction(i, 1), ez = pen.direction(i, 2);
      const double wk_i = pen.w_kappa[i], crease_i = pen.crease[i], corner_i = pen.corner[i];
      const double border1_i = pen.border1[i], border2_i = pen.border2[i], mu_i = density[i];
      for (const std::int32_t* jt = graph.begin(static_cast<std::size_t>(i));
           jt != graph.end(static_cast<std::size_t>(i)); ++jt) {
        const std::int64_t j = *jt;
        if (j <= i) continue;
        const double dx = points(j, 0) - px, dy = points(j, 1) - py, dz = points(j, 2) - pz;
        const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
        const double inv = len > 0 ? 1.0 / len : 0.0;
        // e2 . u at both ends, u = d / |d| (zero for coincident points)
        const double ci = (ex * dx + ey * dy + ez * dz) * inv;
        const double cj = (pen.direction(j, 0) * dx + pen.direction(j, 1) * dy + pen.direction(j, 2) * dz) * inv;
        const double off_i = len > 0 ? off_axis(ci) : 0.0, off_j = len > 0 ? off_axis(cj) : 0.0;
        const double mu_sum = mu_i + density[j];
        const double length_term = mu_sum > 0 ? 2.0 * len / mu_sum : 0.0;

        // w_c(e), Sec. 3.2
        const double crease_part = opt.alpha * (wk_i + pen.w_kappa[j]) +
                                   (1.0 - opt.alpha) * (std::min(dir.crease(crease_i, ci, off_i), corner_i) +
                                                        std::min(dir.crease(pen.crease[j], cj, off_j), pen.corner[j]));
        bool candidate = crease_part <= opt.tau;
        if (jump) {
          const double ji = (*jump)[i], jj = (*jump)[j];
          // docs/design.md#normal-jumps: where the ends' jumps average a
          // clear angle the edge is a candidate even when the ellipsoids'
          // penalties, which fade with the crease's angle (Eq. (3)-(5)),
          // exceed tau; with a gate, an edge needs a jump at one end.
          candidate = (candidate || 0.5 * (ji + jj) >= opt.jump_strong) && std::max(ji, jj) >= opt.jump_gate;
        }
        if (candidate)
          cr.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j),
                        static_cast<float>(crease_part + length_term)});

        // w_b(e), Sec. 3.2
        const double border_part =
            opt.gamma * (border2_i + pen.border2[j]) +
            (1.0 - opt.gamma) * (dir.border(border1_i, ci, off_i) + dir.border(pen.border1[j], cj, off_j));
        if (border_part <= opt.tau_border)
          bo.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j),
                        static_cast<float>(border_part + length_term +
                                           opt.border_depth * (pen.border_depth[i] + pen.border_depth[j]))});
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
  // The two sorts side by side; an exception (out of memory) is carried out
  // of the parallel region.
  EdgeCandidates out;
  std::exception_ptr failure[2];
#pragma omp parallel sections num_threads(std::min(threads, 2))
  {
#pragma omp section
    try {
      out.crease = gather(crease);
    } catch (...) {
      failure[0] = std::current_exception();
    }
#pragma omp section
    try {
      out.border = gather(border);
    } catch (...) {
      failure[1] = std::current_exception();
    }
  }
  for (const auto& f : failure)
    if (f) std::rethrow_exception(f);
  return out;
}

}  // namespace featline
