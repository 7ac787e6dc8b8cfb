#include "recover/line_smoothing.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace featline {
namespace {

double tricube(double u) {
  const double a = 1.0 - std::abs(u) * std::abs(u) * std::abs(u);
  return a > 0 ? a * a * a : 0.0;
}

}  // namespace

void LineSmoothingOptions::validate() const {
  FEATLINE_CHECK(std::isfinite(half_width) && half_width > 0, "line smoothing half_width must be positive and finite");
  FEATLINE_CHECK(robust_iterations >= 0 && robust_iterations <= 100,
                 "line smoothing robust_iterations must lie in [0, 100]");
}

Points smooth_polyline(const Points& positions, const std::vector<double>& params, bool closed, double period,
                       const std::vector<char>& fixed, const LineSmoothingOptions& opt) {
  opt.validate();
  const auto m = static_cast<std::size_t>(positions.rows());
  FEATLINE_CHECK(params.size() == m, "smooth_polyline: one parameter per vertex");
  FEATLINE_CHECK(fixed.empty() || fixed.size() == m, "smooth_polyline: fixed must be empty or one flag per vertex");
  for (std::size_t i = 0; i < m; ++i) {
    FEATLINE_CHECK(std::isfinite(params[i]), "smooth_polyline: parameters must be finite");
    FEATLINE_CHECK(i == 0 || params[i] >= params[i - 1], "smooth_polyline: parameters must not decrease");
  }
  if (closed && m > 0)
    FEATLINE_CHECK(std::isfinite(period) && period > params.back() - params.front(),
                   "smooth_polyline: the period of a loop must exceed the span of its parameters");
  const double h = opt.half_width;
  Points out = positions;
  if (m < 3) return out;

  // Signed parameter distance from vertex i to vertex j (the shorter way round a loop).
  const auto offset = [&](std::size_t i, std::size_t j) {
    double d = params[j] - params[i];
    if (closed) d -= period * std::round(d / period);
    return d;
  };
  std::vector<double> robust(m, 1.0);
  std::vector<std::size_t> window;
  std::vector<double> us;  // the window's parameters with positive weight
  for (int round = 0; round <= opt.robust_iterations; ++round) {
    for (std::size_t i = 0; i < m; ++i) {
      if (!fixed.empty() && fixed[i]) continue;
      // The vertices within h of i, walking both ways (each once on a loop).
      window.clear();
      window.push_back(i);
      for (std::size_t step = 1; step < m; ++step) {
        if (!closed && step > i) break;
        const std::size_t j = (i + m - step) % m;
        if (std::abs(offset(i, j)) >= h) break;
        window.push_back(j);
      }
      // Forward, on a loop, up to the backward walk's last vertex.
      const std::size_t ahead = m - window.size();
      for (std::size_t step = 1; step <= ahead; ++step) {
        if (!closed && i + step >= m) break;
        const std::size_t j = (i + step) % m;
        if (std::abs(offset(i, j)) >= h) break;
        window.push_back(j);
      }
      Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
      Eigen::Matrix3d b = Eigen::Matrix3d::Zero();  // row k: sum w u^k p^T
      us.clear();
      for (const std::size_t j : window) {
        const double u = offset(i, j) / h;
        const double w = tricube(u) * robust[j];
        if (!(w > 0)) continue;
        const Eigen::Vector3d basis(1.0, u, u * u);
        a += w * basis * basis.transpose();
        b += w * basis * positions.row(static_cast<Eigen::Index>(j));
        us.push_back(u);
      }
      std::sort(us.begin(), us.end());
      if (std::unique(us.begin(), us.end()) - us.begin() < 3) {
        out.row(static_cast<Eigen::Index>(i)) = positions.row(static_cast<Eigen::Index>(i));
        continue;
      }
      const Eigen::LDLT<Eigen::Matrix3d> ldlt(a);
      const Eigen::Matrix3d coef = ldlt.solve(b);
      if (ldlt.info() != Eigen::Success || !coef.allFinite()) {
        out.row(static_cast<Eigen::Index>(i)) = positions.row(static_cast<Eigen::Index>(i));
        continue;
      }
      out.row(static_cast<Eigen::Index>(i)) = coef.row(0);  // the quadratic at u = 0
    }
    if (round == opt.robust_iterations) break;
    std::vector<double> e(m);
    for (std::size_t i = 0; i < m; ++i)
      e[i] = (positions.row(static_cast<Eigen::Index>(i)) - out.row(static_cast<Eigen::Index>(i))).norm();
    std::vector<double> sorted = e;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(m / 2), sorted.end());
    const double s = sorted[m / 2];
    if (!(s > 0) || !std::isfinite(s)) break;  // exact data: nothing to reweight
    for (std::size_t i = 0; i < m; ++i) {
      const double u = e[i] / (6.0 * s);
      robust[i] = u < 1 ? (1 - u * u) * (1 - u * u) : 0.0;
    }
  }
  return out;
}

}  // namespace featline
