#include "detect/normal_jumps.h"

#include <algorithm>
#include <cmath>
#include <limits>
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
  // neighbors): unit normal, centroid and RMS residual sqrt(lambda_0), in
  // one contiguous record per point.
  struct RingPlane {
    double n[3], c[3], residual;
    bool planar;  // the ring spans a plane, not a line (see below)
  };
  std::vector<RingPlane> plane(n);
  // A ring whose middle eigenvalue is under this share of its largest lies
  // along a line: its spread across the line is under a quarter of its
  // length (a plane's ring spreads about evenly).
  constexpr double kLineRatio = 0.05;
  const auto coords = [&](std::int32_t q, double* x) {
    x[0] = points(q, 0);
    x[1] = points(q, 1);
    x[2] = points(q, 2);
  };
#pragma omp parallel for num_threads(threads) schedule(static, 1024)
  for (Eigen::Index i = 0; i < N; ++i) {
    const std::int32_t* b = graph.begin(static_cast<std::size_t>(i));
    const std::int32_t* e = graph.end(static_cast<std::size_t>(i));
    double p[3];
    coords(static_cast<std::int32_t>(i), p);
    // Offsets from p (p itself adds zeros), for precision far from the origin.
    double sx = 0, sy = 0, sz = 0, cxx = 0, cxy = 0, cxz = 0, cyy = 0, cyz = 0, czz = 0;
    for (const std::int32_t* q = b; q != e; ++q) {
      const double x = points(*q, 0) - p[0], y = points(*q, 1) - p[1], z = points(*q, 2) - p[2];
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
    RingPlane& pl = plane[static_cast<std::size_t>(i)];
    for (int k = 0; k < 3; ++k) pl.n[k] = vectors(k, 0);
    pl.c[0] = p[0] + mx;
    pl.c[1] = p[1] + my;
    pl.c[2] = p[2] + mz;
    pl.residual = std::sqrt(std::max(values[0], 0.0));
    // A ring along a line (most of a point's neighbors on its own scan row)
    // fits every plane through that line about equally: its least
    // eigenvector is set by a few off-row points and the noise, not by the
    // surface.
    pl.planar = values[1] >= kLineRatio * values[2];
  }

  NormalJumps out;
  out.normal.resize(N, 3);
  out.jump.resize(N);
  // Weights under exp(-16) change no normal's last bits that matter: skipped.
  constexpr double kCut = 4.0;
  const double inv_blend = 1.0 / opt.blend;
#pragma omp parallel num_threads(threads)
  {
    std::vector<double> scores;
#pragma omp for schedule(static, 1024)
    for (Eigen::Index i = 0; i < N; ++i) {
      const std::int32_t* b = graph.begin(static_cast<std::size_t>(i));
      const std::int32_t* e = graph.end(static_cast<std::size_t>(i));
      double p[3];
      coords(static_cast<std::int32_t>(i), p);
      const auto score = [&](std::int32_t q) {
        const RingPlane& pl = plane[static_cast<std::size_t>(q)];
        return pl.residual +
               std::abs(pl.n[0] * (p[0] - pl.c[0]) + pl.n[1] * (p[1] - pl.c[1]) + pl.n[2] * (p[2] - pl.c[2]));
      };
      // Candidates: p's own plane first, then its neighbors'.
      const std::size_t m = static_cast<std::size_t>(e - b) + 1;
      scores.resize(m);
      constexpr double kNone = std::numeric_limits<double>::infinity();
      // Rings along a line take part only where none of the candidates
      // spans a plane (docs/design.md#normal-jumps).
      bool any_planar = plane[static_cast<std::size_t>(i)].planar;
      for (std::size_t k = 1; k < m && !any_planar; ++k) any_planar = plane[static_cast<std::size_t>(b[k - 1])].planar;
      const auto scored = [&](std::int32_t q) {
        return !any_planar || plane[static_cast<std::size_t>(q)].planar ? score(q) : kNone;
      };
      scores[0] = scored(static_cast<std::int32_t>(i));
      std::size_t best = 0;
      for (std::size_t k = 1; k < m; ++k) {
        scores[k] = scored(b[k - 1]);
        if (scores[k] < scores[best]) best = k;
      }
      const auto id = [&](std::size_t k) { return k == 0 ? static_cast<std::int32_t>(i) : b[k - 1]; };
      // Differences below a tenth of the noise's residual (and a thousandth
      // of the spacing, for exact samples) do not tell planes apart.
      const double floor = (0.1 * noise_ratio + 1e-3) * density[i];
      const double inv_best = 1.0 / (scores[best] + floor);
      const double* ref = plane[static_cast<std::size_t>(id(best))].n;
      double sum[3] = {0, 0, 0};
      for (std::size_t k = 0; k < m; ++k) {
        const double t = ((scores[k] + floor) * inv_best - 1.0) * inv_blend;
        if (t > kCut) continue;
        const double* nq = plane[static_cast<std::size_t>(id(k))].n;
        const double w = std::exp(-t * t);
        const double signed_w = nq[0] * ref[0] + nq[1] * ref[1] + nq[2] * ref[2] < 0 ? -w : w;
        for (int c = 0; c < 3; ++c) sum[c] += signed_w * nq[c];
      }
      // The best plane's weight is 1 and the others' add with its sign: the sum is not zero.
      const double len = std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
      for (int c = 0; c < 3; ++c) out.normal(i, c) = sum[c] / len;
    }
  }

  // The jump: the largest angle to the `nearest` nearest graph neighbors,
  // kept in a small sorted array (the graph's lists are sorted by id).
  const auto nearest = static_cast<std::size_t>(opt.nearest);
  const double* nrm = out.normal.data();  // row-major: 3 doubles per point
#pragma omp parallel num_threads(threads)
  {
    std::vector<double> near_d(nearest);
    std::vector<std::int32_t> near_id(nearest);
#pragma omp for schedule(static, 1024)
    for (Eigen::Index i = 0; i < N; ++i) {
      double p[3];
      coords(static_cast<std::int32_t>(i), p);
      std::size_t m = 0;
      for (const std::int32_t* q = graph.begin(static_cast<std::size_t>(i));
           q != graph.end(static_cast<std::size_t>(i)); ++q) {
        const double x = points(*q, 0) - p[0], y = points(*q, 1) - p[1], z = points(*q, 2) - p[2];
        const double d = x * x + y * y + z * z;
        if (m == nearest && d >= near_d[m - 1]) continue;
        std::size_t k = m < nearest ? m++ : m - 1;  // insertion from the back; ties keep the lower id first
        for (; k > 0 && near_d[k - 1] > d; --k) {
          near_d[k] = near_d[k - 1];
          near_id[k] = near_id[k - 1];
        }
        near_d[k] = d;
        near_id[k] = *q;
      }
      const double* ni = nrm + 3 * i;
      double lowest = 1.0;  // the smallest |cos| to a near neighbor
      for (std::size_t k = 0; k < m; ++k) {
        const double* nq = nrm + 3 * static_cast<std::ptrdiff_t>(near_id[k]);
        lowest = std::min(lowest, std::abs(ni[0] * nq[0] + ni[1] * nq[1] + ni[2] * nq[2]));
      }
      out.jump[i] = std::acos(std::min(1.0, lowest));
    }
  }
  return out;
}

}  // namespace featline
