#include "recover/splines.h"

#include <Eigen/Cholesky>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

namespace featline {
namespace {

constexpr int kMaxDegree = 7;
// Systems up to this many control points are solved densely; larger ones
// through their band, so the cost stays linear in the curve length.
constexpr Eigen::Index kDenseMax = 48;
// Lower bound of the smoothing weight: keeps the normal equations definite.
constexpr double kMinSmoothing = 1e-9;

using Row3 = Eigen::Matrix<double, 1, 3>;

// Nonzero B-splines at one parameter: N_{first..first+degree}.
struct Basis {
  int first = 0;  // extended B-spline index of value[0]
  std::array<double, kMaxDegree + 1> value{};
  std::array<double, kMaxDegree + 1> slope{};
};

// The span s (knots[s] <= t < knots[s+1], s in [p, p+m-1]) holding t after
// wrapping (closed) or clamping (open); t is updated. Requires a positive domain.
int locate(const Spline& sp, double& t) {
  const int m = sp.spans();
  const double len = sp.t_end - sp.t_begin;
  if (sp.closed) {
    double x = std::fmod(t - sp.t_begin, len);
    if (!std::isfinite(x)) x = 0.0;
    if (x < 0) x += len;
    if (x >= len) x = 0.0;  // x was a tiny negative number
    t = sp.t_begin + x;
  } else {
    t = t < sp.t_begin ? sp.t_begin : (t > sp.t_end ? sp.t_end : t);
    if (!std::isfinite(t)) t = sp.t_begin;
  }
  const double k = std::floor((t - sp.t_begin) / len * m);
  return sp.degree + static_cast<int>(std::min<double>(m - 1, std::max(0.0, k)));
}

// B-splines of degree p on span s at t by the triangular Cox-de Boor
// recurrence; derivatives from the degree p-1 values when `slopes` is set.
void eval_basis(const double* u, int p, int s, double t, bool slopes, Basis& b) {
  std::array<double, kMaxDegree + 1> left{}, right{};
  double* v = b.value.data();
  b.first = s - p;
  v[0] = 1.0;
  if (slopes) b.slope[0] = 0.0;
  for (int d = 1; d <= p; ++d) {
    left[d] = t - u[s + 1 - d];
    right[d] = u[s + d] - t;
    if (slopes && d == p) {
      // N'_{j,p} = p (N_{j,p-1} / (u_{j+p} - u_j) - N_{j+1,p-1} / (u_{j+p+1} - u_{j+1})), j = s - p + r.
      for (int r = 0; r <= p; ++r) {
        double g = 0.0;
        if (r >= 1) g += v[r - 1] / (u[s + r] - u[s - p + r]);
        if (r <= p - 1) g -= v[r] / (u[s + r + 1] - u[s - p + r + 1]);
        b.slope[r] = p * g;
      }
    }
    double saved = 0.0;
    for (int r = 0; r < d; ++r) {
      const double w = v[r] / (right[r + 1] + left[d - r]);
      v[r] = saved + right[r + 1] * w;
      saved = left[d - r] * w;
    }
    v[d] = saved;
  }
}

// Control row weighted by extended B-spline j.
Eigen::Index control_index(const Spline& sp, int j) {
  return sp.closed ? static_cast<Eigen::Index>(j % static_cast<int>(sp.control.rows())) : j;
}

Eigen::Vector3d evaluate(const Spline& sp, double t, bool derivative) {
  if (sp.control.rows() == 0) return Eigen::Vector3d::Zero();
  if (!(sp.t_end > sp.t_begin)) {
    return derivative ? Eigen::Vector3d::Zero() : Eigen::Vector3d(sp.control.row(0).transpose());
  }
  assert(sp.degree <= kMaxDegree && sp.spans() >= 1);
  const int s = locate(sp, t);
  Basis b;
  eval_basis(sp.knots.data(), sp.degree, s, t, derivative, b);
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int r = 0; r <= sp.degree; ++r) {
    out += (derivative ? b.slope[r] : b.value[r]) * sp.control.row(control_index(sp, b.first + r)).transpose();
  }
  return out;
}

// Uniform knots of `sp` (degree, closed, domain set) with m spans.
void make_knots(Spline& sp, int m) {
  const int p = sp.degree;
  const double len = sp.t_end - sp.t_begin;
  sp.knots.resize(static_cast<std::size_t>(m + 2 * p + 1));
  for (int j = 0; j <= m + 2 * p; ++j) {
    const int i = sp.closed ? j - p : std::min(m, std::max(0, j - p));
    sp.knots[static_cast<std::size_t>(j)] = i == m ? sp.t_end : sp.t_begin + len * i / m;
  }
}

// Normal-equation matrix of K unknowns: dense for small K, else a band of
// half-width bw (cyclic for loops; requires K > 2 bw + 1 then).
class NormalMatrix {
 public:
  NormalMatrix(Eigen::Index k, int bw) : k_(k), bw_(bw), dense_(k <= kDenseMax) {
    if (dense_)
      a_.setZero(k, k);
    else
      band_.assign(static_cast<std::size_t>(k * (2 * bw + 1)), 0.0);
  }

  void add(Eigen::Index i, Eigen::Index j, double v) {
    if (dense_) {
      a_(i, j) += v;
      return;
    }
    Eigen::Index off = j - i;
    if (off > k_ / 2) off -= k_;
    if (off < -k_ / 2) off += k_;
    assert(off >= -bw_ && off <= bw_);
    band_[static_cast<std::size_t>(i * (2 * bw_ + 1) + off + bw_)] += v;
  }

  // Solves A x = rhs; false when the factorization failed.
  bool solve(const Eigen::MatrixX3d& rhs, Eigen::MatrixX3d& x) const {
    if (dense_) {
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(a_);
      if (ldlt.info() != Eigen::Success) return false;
      x = ldlt.solve(rhs);
      return x.allFinite();
    }
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(band_.size());
    for (Eigen::Index i = 0; i < k_; ++i) {
      for (int off = -bw_; off <= bw_; ++off) {
        const double v = band_[static_cast<std::size_t>(i * (2 * bw_ + 1) + off + bw_)];
        if (v != 0.0) entries.emplace_back(i, ((i + off) % k_ + k_) % k_, v);
      }
    }
    Eigen::SparseMatrix<double> a(k_, k_);
    a.setFromTriplets(entries.begin(), entries.end());
    // The band needs no reordering: natural order fills in only the last
    // rows of a cyclic band.
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::NaturalOrdering<int>> ldlt(a);
    if (ldlt.info() != Eigen::Success) return false;
    x = ldlt.solve(rhs);
    return ldlt.info() == Eigen::Success && x.allFinite();
  }

 private:
  Eigen::Index k_;
  int bw_;
  bool dense_;
  Eigen::MatrixXd a_;
  std::vector<double> band_;
};

// Control points (relative to the centroid) of the penalized least-squares
// fit of `centered` at `params` for the knots of `sp`; false on failure.
bool solve_control(Spline& sp, const Points& centered, const std::vector<double>& params, double smoothing) {
  const int p = sp.degree;
  const int m = sp.spans();
  const Eigen::Index k = sp.closed ? m : m + p;
  const Eigen::Index n = centered.rows();
  NormalMatrix a(k, std::max(p, 2));
  Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Zero(k, 3);
  sp.control.setZero(k, 3);  // control_index reads the row count
  Basis b;
  for (Eigen::Index i = 0; i < n; ++i) {
    double t = params[static_cast<std::size_t>(i)];
    const int span = locate(sp, t);  // wraps or clamps t
    eval_basis(sp.knots.data(), p, span, t, false, b);
    std::array<Eigen::Index, kMaxDegree + 1> idx{};
    for (int r = 0; r <= p; ++r) idx[r] = control_index(sp, b.first + r);
    for (int r = 0; r <= p; ++r) {
      rhs.row(idx[r]) += b.value[r] * centered.row(i);
      for (int c = 0; c <= p; ++c) a.add(idx[r], idx[c], b.value[r] * b.value[c]);
    }
  }
  // Second differences of the control points, per vertex as heavy as the
  // data. Open curves divide by the Greville abscissae's spacing (uneven at
  // clamped ends, scaled to 1 inside), so straight lines are not penalized.
  if (k >= 3) {
    const double w = std::max(smoothing, kMinSmoothing) * static_cast<double>(n) / static_cast<double>(k);
    const double h = (sp.t_end - sp.t_begin) / m;
    auto greville = [&](Eigen::Index j) {
      double g = 0.0;
      for (int q = 1; q <= p; ++q) g += sp.knots[static_cast<std::size_t>(j + q)];
      return g / p;
    };
    const Eigen::Index first = sp.closed ? 0 : 1, last = sp.closed ? k - 1 : k - 2;
    for (Eigen::Index j = first; j <= last; ++j) {
      std::array<double, 3> coef{1.0, -2.0, 1.0};
      std::array<Eigen::Index, 3> idx{(j - 1 + k) % k, j, (j + 1) % k};
      if (!sp.closed) {
        const double gm = greville(j - 1), g0 = greville(j), gp = greville(j + 1);
        const double scale = 2.0 * h * h / (gp - gm);
        coef = {scale / (g0 - gm), -scale * (1.0 / (g0 - gm) + 1.0 / (gp - g0)), scale / (gp - g0)};
      }
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) a.add(idx[r], idx[c], w * coef[r] * coef[c]);
    }
  }
  Eigen::MatrixX3d x;
  if (!a.solve(rhs, x)) return false;
  sp.control = x;
  return true;
}

// Arc length of sp over [a, b] by 3-point Gauss-Legendre.
double arc_length(const Spline& sp, double a, double b) {
  constexpr double kNode = 0.77459666924148337704;  // sqrt(3/5)
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  return half * (5.0 / 9.0 * sp.derivative(mid - half * kNode).norm() + 8.0 / 9.0 * sp.derivative(mid).norm() +
                 5.0 / 9.0 * sp.derivative(mid + half * kNode).norm());
}

}  // namespace

void SplineOptions::validate() const {
  FEATLINE_CHECK(degree >= 1 && degree <= kMaxDegree, "degree must lie in [1, 7]");
  FEATLINE_CHECK(std::isfinite(knot_spacing) && knot_spacing > 0, "knot_spacing must be positive and finite");
  FEATLINE_CHECK(std::isfinite(smoothing) && smoothing >= 0, "smoothing must be >= 0 and finite");
}

Eigen::Vector3d Spline::position(double t) const { return evaluate(*this, t, false); }

Eigen::Vector3d Spline::derivative(double t) const { return evaluate(*this, t, true); }

SplineFit fit_spline(const Points& vertices, bool closed, double unit, const SplineOptions& opt) {
  opt.validate();
  FEATLINE_CHECK(std::isfinite(unit) && unit > 0, "unit must be positive and finite");
  const Eigen::Index n = vertices.rows();
  FEATLINE_CHECK(n >= 1, "fit_spline needs at least one vertex");
  FEATLINE_CHECK(vertices.allFinite(), "vertices must be finite");

  SplineFit fit;
  fit.params.resize(static_cast<std::size_t>(n));
  fit.params[0] = 0.0;
  int distinct = 0;  // chords of positive length
  double t = 0.0;
  for (Eigen::Index i = 1; i < n; ++i) {
    const double d = (vertices.row(i) - vertices.row(i - 1)).norm();
    distinct += d > 0 ? 1 : 0;
    t += d;
    fit.params[static_cast<std::size_t>(i)] = t;
  }
  const double closing = closed && n > 1 ? (vertices.row(0) - vertices.row(n - 1)).norm() : 0.0;
  const double length = t + closing;
  // Distinct parameter values (modulo the period for loops): they bound
  // the number of control points the data can determine.
  const int n_eff = closed ? distinct + (closing > 0 ? 1 : 0) : distinct + 1;

  // Centering keeps the normal equations accurate far from the origin.
  const Row3 centroid = vertices.colwise().mean();
  const Points centered = vertices.rowwise() - centroid;

  Spline& sp = fit.spline;
  sp.closed = closed;
  sp.t_begin = 0.0;
  sp.t_end = length;
  bool solved = false;
  if (length > 0 && n_eff >= 2) {
    const double wanted = std::max(1.0, std::round(length / (opt.knot_spacing * unit)));
    int m = static_cast<int>(std::min<double>(wanted, n_eff));
    if (closed) {
      m = std::max(m, std::min(opt.degree + 1, n_eff));
      sp.degree = std::min(opt.degree, m - 1);
    } else {
      sp.degree = std::min(opt.degree, n_eff - 1);
      m = std::min(m, n_eff - sp.degree);
    }
    make_knots(sp, m);
    solved = solve_control(sp, centered, fit.params, opt.smoothing) ||
             solve_control(sp, centered, fit.params, std::max(1.0, 1e3 * opt.smoothing));
  }
  if (!solved) {
    // Zero length, or no solution: the constant curve at the centroid.
    sp.degree = 0;
    make_knots(sp, 1);
    sp.control = Points::Zero(1, 3);
  }
  sp.control.rowwise() += centroid;

  double sum = 0.0;
  for (Eigen::Index i = 0; i < n; ++i)
    sum += (sp.position(fit.params[static_cast<std::size_t>(i)]) - vertices.row(i).transpose()).squaredNorm();
  fit.rms = std::sqrt(sum / static_cast<double>(n));
  return fit;
}

Points sample_spline(const Spline& spline, double step) {
  FEATLINE_CHECK(std::isfinite(step) && step > 0, "step must be positive and finite");
  const int p = spline.degree, m = spline.spans();
  FEATLINE_CHECK(p >= 0 && p <= kMaxDegree && m >= 1, "spline has an invalid knot vector");
  FEATLINE_CHECK(spline.control.rows() == (spline.closed ? m : m + p), "spline control count does not match knots");
  const double len = spline.t_end - spline.t_begin;
  if (!(len > 0)) {
    Points one(1, 3);
    one.row(0) = spline.position(spline.t_begin).transpose();
    return one;
  }

  // Cumulative arc length on a fine parameter grid; the control polygon
  // bounds the arc length, so the grid is finer than `step`.
  double polygon = 0.0;
  for (Eigen::Index j = 1; j < spline.control.rows(); ++j)
    polygon += (spline.control.row(j) - spline.control.row(j - 1)).norm();
  if (spline.closed) polygon += (spline.control.row(0) - spline.control.row(spline.control.rows() - 1)).norm();
  const auto cells = static_cast<Eigen::Index>(8.0 * m + std::ceil(std::min(2.0 * polygon / step, 1e9)));
  Eigen::VectorXd tau(cells + 1), arc(cells + 1);
  arc[0] = 0.0;
  for (Eigen::Index c = 0; c <= cells; ++c) {
    tau[c] = c == cells ? spline.t_end : spline.t_begin + len * static_cast<double>(c) / static_cast<double>(cells);
    if (c > 0) arc[c] = arc[c - 1] + arc_length(spline, tau[c - 1], tau[c]);
  }
  const double total = arc[cells];
  if (!(total > 0)) {
    Points one(1, 3);
    one.row(0) = spline.position(spline.t_begin).transpose();
    return one;
  }

  const double pieces_wanted = std::round(std::min(total / step, 1e9));
  const auto pieces = static_cast<Eigen::Index>(std::max(spline.closed ? 3.0 : 1.0, pieces_wanted));
  const Eigen::Index count = spline.closed ? pieces : pieces + 1;
  Points out(count, 3);
  Eigen::Index c = 0;
  for (Eigen::Index i = 0; i < count; ++i) {
    const double target = total * static_cast<double>(i) / static_cast<double>(pieces);
    while (c + 1 < cells && arc[c + 1] < target) ++c;
    const double d = arc[c + 1] - arc[c];
    const double f = d > 0 ? std::min(1.0, std::max(0.0, (target - arc[c]) / d)) : 0.0;
    const double ti = (!spline.closed && i == count - 1) ? spline.t_end : tau[c] + f * (tau[c + 1] - tau[c]);
    out.row(i) = spline.position(ti).transpose();
  }
  return out;
}

}  // namespace featline
