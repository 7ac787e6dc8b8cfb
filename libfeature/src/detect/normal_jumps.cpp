#include "detect/normal_jumps.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "detail/parallel.h"
#include "detect/penalties.h"

namespace featline {

void NormalJumpOptions::validate() const {
  FEATLINE_CHECK(blend > 0, "blend must be positive");
  FEATLINE_CHECK(nearest >= 1, "nearest must be >= 1");
  FEATLINE_CHECK(threads >= 0, "threads must be >= 0");
}

NormalJumps normal_jumps(const Points& points, const NeighborGraph& graph, const Eigen::VectorXd& density,
                         double noise_ratio, const NormalJumpOptions& opt) {
  opt.validate();
  const std::size_t n = graph.num_vertices();
  FEATLINE_CHECK(static_cast<std::size_t>(points.rows()) == n && static_cast<std::size_t>(density.size()) == n,
                 "points, graph and density differ in size");
  const auto N = static_cast<Eigen::Index>(n);
  const int threads = detail::resolve_threads(opt.threads);

  // Each point's 1-ring plane (Eq. (1), (2) over p and its graph
  // neighbors): normal, centroid and RMS residual sqrt(lambda_0).
  Points plane_normal(N, 3), centroid(N, 3);
  Eigen::VectorXd residual(N);
#pragma omp parallel for num_threads(threads) schedule(static, 1024)
  for (Eigen::Index i = 0; i < N; ++i) {
    const std::int32_t* b = graph.begin(static_cast<std::size_t>(i));
    const std::int32_t* e = graph.end(static_cast<std::size_t>(i));
    const double px = points(i, 0), py = points(i, 1), pz = points(i, 2);
    // Offsets from p (p itself adds zeros), for precision far from the origin.
    double sx = 0, sy = 0, sz = 0, cxx = 0, cxy = 0, cxz = 0, cyy = 0, cyz = 0, czz = 0;
    for (const std::int32_t* q = b; q != e; ++q) {
      const double x = points(*q, 0) - px, y = points(*q, 1) - py, z = points(*q, 2) - pz;
      sx += x;
      sy += y;
      sz += z;
      cxx += x * x;
      cxy += x * y;
      cxz += x * z;
      cyy += y * y;
      cyz += y * z;
      czz += z * z;
    }
    const double inv = 1.0 / (static_cast<double>(e - b) + 1.0);
    const double mx = sx * inv, my = sy * inv, mz = sz * inv;
    Eigen::Matrix3d cov;
    cov << cxx * inv - mx * mx, cxy * inv - mx * my, cxz * inv - mx * mz,  //
        cxy * inv - mx * my, cyy * inv - my * my, cyz * inv - my * mz,     //
        cxz * inv - mx * mz, cyz * inv - my * mz, czz * inv - mz * mz;
    Eigen::Vector3d values;
    Eigen::Matrix3d vectors;
    eigen_symmetric3(cov, values, vectors);
    plane_normal.row(i) = vectors.col(0).transpose();
    centroid.row(i) << px + mx, py + my, pz + mz;
    residual[i] = std::sqrt(std::max(values[0], 0.0));
  }

  NormalJumps out;
  out.normal.resize(N, 3);
  out.jump.resize(N);
  const double inv_blend = 1.0 / opt.blend;
#pragma omp parallel for num_threads(threads) schedule(static, 1024)
  for (Eigen::Index i = 0; i < N; ++i) {
    const Eigen::RowVector3d p = points.row(i);
    const std::int32_t* b = graph.begin(static_cast<std::size_t>(i));
    const std::int32_t* e = graph.end(static_cast<std::size_t>(i));
    const auto score = [&](Eigen::Index q) {
      return residual[q] + std::abs(plane_normal.row(q).dot(p - centroid.row(q)));
    };
    Eigen::Index best = i;
    double best_score = score(i);
    for (const std::int32_t* q = b; q != e; ++q) {
      const double s = score(*q);
      if (s < best_score) {
        best_score = s;
        best = *q;
      }
    }
    // Differences below a tenth of the noise's residual (and a thousandth
    // of the spacing, for exact samples) do not tell planes apart.
    const double floor = (0.1 * noise_ratio + 1e-3) * density[i];
    const Eigen::RowVector3d ref = plane_normal.row(best);
    Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
    const auto blend_in = [&](Eigen::Index q) {
      const double t = ((score(q) + floor) / (best_score + floor) - 1.0) * inv_blend;
      const double w = std::exp(-t * t);
      const Eigen::RowVector3d nq = plane_normal.row(q);
      sum += (nq.dot(ref) < 0 ? -w : w) * nq;
    };
    blend_in(i);
    for (const std::int32_t* q = b; q != e; ++q) blend_in(*q);
    out.normal.row(i) = sum / sum.norm();  // the best plane's weight is 1: the sum is not zero
  }

  const auto nearest = static_cast<std::size_t>(opt.nearest);
#pragma omp parallel num_threads(threads)
  {
    std::vector<std::pair<double, std::int32_t>> by_distance;
#pragma omp for schedule(static, 1024)
    for (Eigen::Index i = 0; i < N; ++i) {
      by_distance.clear();
      for (const std::int32_t* q = graph.begin(static_cast<std::size_t>(i));
           q != graph.end(static_cast<std::size_t>(i)); ++q)
        by_distance.emplace_back((points.row(*q) - points.row(i)).squaredNorm(), *q);
      const std::size_t m = std::min(by_distance.size(), nearest);
      std::partial_sort(by_distance.begin(), by_distance.begin() + static_cast<std::ptrdiff_t>(m), by_distance.end());
      double lowest = 1.0;  // the smallest |cos| to a near neighbor
      for (std::size_t k = 0; k < m; ++k)
        lowest = std::min(lowest, std::abs(out.normal.row(i).dot(out.normal.row(by_distance[k].second))));
      out.jump[i] = std::acos(std::min(1.0, lowest));
    }
  }
  return out;
}

}  // namespace featline
