#include "recover/refine.h"

#include <ceres/ceres.h>
#include <ceres/sphere_manifold.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>

namespace featline {
namespace {

// Well-posedness thresholds (see refine.h).
constexpr double kMinSpread = 1e-3;    // RMS spread across a group's principal direction, units of `unit`
constexpr double kMinSine = 1e-3;      // sine of the angle between two planes / second singular value of the normals
constexpr double kPriorWeight = 1e-3;  // corner prior, per coordinate, residual in units of `unit`
constexpr double kMaxLocal = 1e9;      // farthest point from the reference or start corner, units of `unit`
// Tighter than Ceres' defaults (1e-6, 1e-8, 1e-10): the results must not
// depend on the frame or the point order.
constexpr double kFunctionTolerance = 1e-10;
constexpr double kParameterTolerance = 1e-10;
constexpr double kGradientTolerance = 1e-12;

// All residuals are evaluated in a local frame: positions minus a center,
// divided by `unit`, so the problem is O(1) whatever the cloud's scale.

// One plane's group of points as one residual block (Sec. 4.1, 4.2): the
// signed distance r_i of point q_i is n . q_i - d (a wedge's plane (n, d))
// or n . (q_i - x) (a corner's plane with normal n through x). Residual i
// is sign(r_i) sqrt(w_i rho(r_i^2)), so that half the block's squared norm
// is the group's robust cost sum_i w_i rho(r_i^2) / 2 (Ceres' convention
// for a loss on each residual) and Ceres minimizes exactly that cost; its
// derivative by r_i is sqrt(w_i) rho'(r_i^2) |r_i| / sqrt(rho(r_i^2)). One
// block per plane instead of one per point: Ceres' cost per residual block
// dominated the refinement (most of its time at thousands of blocks).
class GroupCost final : public ceres::CostFunction {
 public:
  enum class Form { Wedge, Corner };
  GroupCost(Form form, const Eigen::Vector3d* q, std::size_t count, const std::vector<double>* weights,
            const ceres::LossFunction* loss)
      : form_(form), q_(q), weights_(weights), loss_(loss) {
    set_num_residuals(static_cast<int>(count));
    mutable_parameter_block_sizes()->push_back(3);
    mutable_parameter_block_sizes()->push_back(form == Form::Wedge ? 1 : 3);
  }
  bool Evaluate(double const* const* p, double* residuals, double** jac) const override {
    const Eigen::Map<const Eigen::Vector3d> n(p[0]);
    const int count = num_residuals();
    for (int i = 0; i < count; ++i) {
      const Eigen::Vector3d& q = q_[i];
      double r;
      Eigen::Vector3d by_n;  // dr / dn
      if (form_ == Form::Wedge) {
        r = n.dot(q) - p[1][0];
        by_n = q;
      } else {
        by_n = q - Eigen::Map<const Eigen::Vector3d>(p[1]);
        r = n.dot(by_n);
      }
      const double w = weights_ != nullptr ? (*weights_)[static_cast<std::size_t>(i)] : 1.0;
      double f = r, g = 1.0;  // residual, d residual / dr
      if (loss_ != nullptr) {
        double rho[3];
        loss_->Evaluate(r * r, rho);
        const double root = std::sqrt(rho[0]);
        f = std::copysign(root, r);
        g = root > 0 ? rho[1] * std::abs(r) / root : std::sqrt(rho[1]);
      }
      const double sw = std::sqrt(w);
      residuals[i] = sw * f;
      if (jac == nullptr) continue;
      const double d = sw * g;
      if (jac[0] != nullptr)
        for (int c = 0; c < 3; ++c) jac[0][3 * i + c] = d * by_n[c];
      if (jac[1] != nullptr) {
        if (form_ == Form::Wedge)
          jac[1][i] = -d;
        else
          for (int c = 0; c < 3; ++c) jac[1][3 * i + c] = -d * n[c];
      }
    }
    return true;
  }

 private:
  Form form_;
  const Eigen::Vector3d* q_;
  const std::vector<double>* weights_;
  const ceres::LossFunction* loss_;
};

// Weak prior w x on the corner (its start is the frame's origin): fixes the
// gauge along directions that no plane constrains.
class CornerPrior {
 public:
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = T(kPriorWeight) * x[i];
    return true;
  }
};

std::unique_ptr<ceres::LossFunction> make_loss(const RefineOptions& opt) {
  switch (opt.loss) {
    case RobustLoss::Huber:
      return std::make_unique<ceres::HuberLoss>(opt.scale);
    case RobustLoss::Cauchy:
      return std::make_unique<ceres::CauchyLoss>(opt.scale);
    case RobustLoss::None:
      break;
  }
  return nullptr;
}

// rho(r^2) / 2, Ceres' convention for the cost of one residual.
double robust_cost(const ceres::LossFunction* loss, double r) {
  const double s = r * r;
  if (loss == nullptr) return 0.5 * s;
  double rho[3];
  loss->Evaluate(s, rho);
  return 0.5 * rho[0];
}

ceres::Solver::Options solver_options(const RefineOptions& opt) {
  ceres::Solver::Options o;
  // The normal equations of these small problems are cheaper than QR, and
  // in local units J^T J is well conditioned.
  o.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.max_num_iterations = opt.max_iterations;
  o.num_threads = 1;  // callers parallelize over features
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.function_tolerance = kFunctionTolerance;
  o.parameter_tolerance = kParameterTolerance;
  o.gradient_tolerance = kGradientTolerance;
  return o;
}

ceres::Problem::Options problem_options() {
  ceres::Problem::Options o;
  // The manifold and the costs live on the caller's stack (the costs apply
  // the loss themselves); ids are checked and blocks are added once, so
  // Ceres' own checks would only cost time.
  o.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.disable_all_safety_checks = true;
  return o;
}

void check_ids(const std::vector<std::int32_t>& ids, Eigen::Index n) {
  for (const std::int32_t i : ids) FEATLINE_CHECK(i >= 0 && i < n, "point id out of range");
}

// Appends the group's points, minus `center`, in units of `unit`, to `out`;
// false (with `out` in an unspecified state) when the group cannot define a
// plane: fewer than 3 points, a non-finite or too distant point, or
// coincident or collinear points.
bool append_local_group(const Points& points, const std::vector<std::int32_t>& ids, const Eigen::Vector3d& center,
                        double unit, std::vector<Eigen::Vector3d>& out) {
  if (ids.size() < 3) return false;
  const std::size_t first = out.size();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const std::int32_t i : ids) {
    const Eigen::Vector3d q = (points.row(i).transpose() - center) / unit;
    // Beyond kMaxLocal the squared residuals could overflow.
    if (!q.allFinite() || q.cwiseAbs().maxCoeff() > kMaxLocal) return false;
    out.push_back(q);
    mean += q;
  }
  mean /= static_cast<double>(ids.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = first; i < out.size(); ++i) cov += (out[i] - mean) * (out[i] - mean).transpose();
  cov /= static_cast<double>(ids.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov, Eigen::EigenvaluesOnly);
  // Eigenvalues ascending: the middle one is the variance across the
  // principal direction, zero for collinear or coincident points.
  return eig.eigenvalues()[1] >= kMinSpread * kMinSpread;
}

void check_weights(const std::vector<double>* weights, std::size_t count) {
  if (weights == nullptr) return;
  FEATLINE_CHECK(weights->size() == count, "weights must have one value per point of the group");
  for (const double w : *weights) FEATLINE_CHECK(std::isfinite(w) && w >= 0, "weights must be finite and >= 0");
}

// Unit normal and offset of `plane` with its normal rescaled to unit length;
// false when the plane is not finite or its normal is zero.
bool normalized(const Plane& plane, Eigen::Vector3d& n, double& d) {
  const double len = plane.normal.norm();
  if (!std::isfinite(len) || !std::isfinite(plane.offset) || !(len > 0)) return false;
  n = plane.normal / len;
  d = plane.offset / len;
  return n.allFinite() && std::isfinite(d);
}

// Second singular value of the k x 3 matrix of unit normals: zero when all
// planes are parallel.
double second_singular_value(const std::vector<Eigen::Vector3d>& normals) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& n : normals) m += n * n.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(m, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, eig.eigenvalues()[1]));
}

// The point of the line { n_a . p = d_a, n_b . p = d_b } nearest the origin
// (unit normals, not parallel): p = alpha n_a + beta n_b.
Eigen::Vector3d nearest_line_point(const Eigen::Vector3d& na, double da, const Eigen::Vector3d& nb, double db) {
  const double c = na.dot(nb);
  const double det = 1.0 - c * c;
  const double alpha = (da - c * db) / det;
  const double beta = (db - c * da) / det;
  return alpha * na + beta * nb;
}

// Ceres counts the start (iteration 0) as a successful step. Without a
// later one the parameters are still the start values, which are then kept
// as they are rather than renormalized (the cost must not grow by rounding).
bool accepted_a_step(const ceres::Solver::Summary& cs) { return cs.num_successful_steps > 1; }

void fill_summary(const ceres::Solver::Summary& cs, RefineSummary& s) {
  s.converged = cs.termination_type == ceres::CONVERGENCE;
  // Ceres records the start as iteration 0.
  s.iterations = cs.iterations.empty() ? 0 : static_cast<int>(cs.iterations.size()) - 1;
}

}  // namespace

void RefineOptions::validate() const {
  FEATLINE_CHECK(loss == RobustLoss::None || loss == RobustLoss::Huber || loss == RobustLoss::Cauchy,
                 "loss must be None, Huber or Cauchy");
  FEATLINE_CHECK(std::isfinite(scale) && scale > 0, "scale must be positive and finite");
  FEATLINE_CHECK(max_iterations >= 1, "max_iterations must be >= 1");
  FEATLINE_CHECK(std::isfinite(change_tolerance) && change_tolerance >= 0,
                 "change_tolerance must be non-negative and finite");
}

RefineSummary refine_wedge(const Points& points, const std::vector<std::int32_t>& group_a,
                           const std::vector<std::int32_t>& group_b, std::array<Plane, 2>& planes,
                           const Eigen::Vector3d& reference, double unit, const RefineOptions& opt,
                           const std::vector<double>* weights_a, const std::vector<double>* weights_b) {
  opt.validate();
  FEATLINE_CHECK(std::isfinite(unit) && unit > 0, "unit must be positive and finite");
  check_ids(group_a, points.rows());
  check_ids(group_b, points.rows());
  check_weights(weights_a, group_a.size());
  check_weights(weights_b, group_b.size());

  RefineSummary s;
  if (!reference.allFinite()) return s;
  Eigen::Vector3d n[2];
  double d[2];
  for (int j = 0; j < 2; ++j) {
    if (!normalized(planes[j], n[j], d[j])) return s;
    d[j] = (d[j] - n[j].dot(reference)) / unit;  // the offset in the local frame
  }
  if (!(n[0].cross(n[1]).norm() >= kMinSine)) return s;
  // Local points of plane j: q[begin[j] .. begin[j + 1]).
  std::vector<Eigen::Vector3d> q;
  q.reserve(group_a.size() + group_b.size());
  if (!append_local_group(points, group_a, reference, unit, q)) return s;
  const std::size_t begin[3] = {0, q.size(), q.size() + group_b.size()};
  if (!append_local_group(points, group_b, reference, unit, q)) return s;

  const std::unique_ptr<ceres::LossFunction> loss = make_loss(opt);
  const std::vector<double>* weights[2] = {weights_a, weights_b};
  const auto weight = [&](int j, std::size_t i) { return weights[j] ? (*weights[j])[i - begin[j]] : 1.0; };
  const auto cost = [&](const Eigen::Vector3d* normal, const double* offset) {
    double sum = 0;
    for (int j = 0; j < 2; ++j)
      for (std::size_t i = begin[j]; i < begin[j + 1]; ++i)
        sum += weight(j, i) * robust_cost(loss.get(), normal[j].dot(q[i]) - offset[j]);
    return sum;
  };
  const double start_cost = cost(n, d);

  double param[2][4];  // normal (3) and offset (1) per plane
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 3; ++i) param[j][i] = n[j][i];
    param[j][3] = d[j];
  }
  ceres::SphereManifold<3> sphere;
  ceres::Problem problem(problem_options());
  std::deque<GroupCost> costs;  // owned here; a deque keeps their addresses
  for (int j = 0; j < 2; ++j) {
    problem.AddParameterBlock(param[j], 3, &sphere);
    problem.AddParameterBlock(param[j] + 3, 1);
    costs.emplace_back(GroupCost::Form::Wedge, q.data() + begin[j], begin[j + 1] - begin[j], weights[j], loss.get());
    problem.AddResidualBlock(&costs.back(), nullptr, param[j], param[j] + 3);
  }
  ceres::Solver::Summary cs;
  ceres::Solve(solver_options(opt), &problem, &cs);
  if (cs.termination_type == ceres::FAILURE || !cs.IsSolutionUsable()) return s;

  Eigen::Vector3d m[2];
  double e[2];
  for (int j = 0; j < 2; ++j) {
    if (!accepted_a_step(cs)) {
      m[j] = n[j];
      e[j] = d[j];
      continue;
    }
    m[j] = Eigen::Vector3d(param[j][0], param[j][1], param[j][2]);
    const double len = m[j].norm();
    if (!std::isfinite(len) || !(len > 0) || !std::isfinite(param[j][3])) return s;
    m[j] /= len;  // the manifold keeps it unit up to rounding
    e[j] = param[j][3] / len;
  }
  if (!(m[0].cross(m[1]).norm() >= kMinSine)) return s;
  // Both points are relative to the reference, in units.
  const Eigen::Vector3d before = nearest_line_point(n[0], d[0], n[1], d[1]);
  const Eigen::Vector3d after = nearest_line_point(m[0], e[0], m[1], e[1]);
  const double moved = (after - before).norm() * unit;
  if (!std::isfinite(moved)) return s;

  s.usable = true;
  fill_summary(cs, s);
  s.initial_cost = start_cost;
  s.final_cost = cost(m, e);
  s.moved = moved;
  s.changed = moved > opt.change_tolerance * unit;
  for (int j = 0; j < 2; ++j) {
    planes[j].normal = m[j];
    planes[j].offset = e[j] * unit + m[j].dot(reference);
  }
  return s;
}

RefineSummary refine_corner(const Points& points, const std::vector<std::vector<std::int32_t>>& groups,
                            std::vector<Plane>& planes, Eigen::Vector3d& corner, double unit, const RefineOptions& opt,
                            const std::vector<std::vector<double>>* weights) {
  opt.validate();
  FEATLINE_CHECK(std::isfinite(unit) && unit > 0, "unit must be positive and finite");
  FEATLINE_CHECK(groups.size() >= 2, "a corner needs at least 2 planes");
  FEATLINE_CHECK(planes.size() == groups.size(), "planes and groups must have the same size");
  FEATLINE_CHECK(weights == nullptr || weights->size() == groups.size(), "weights must have one list per group");
  for (std::size_t j = 0; j < groups.size(); ++j) {
    check_ids(groups[j], points.rows());
    if (weights != nullptr) check_weights(&(*weights)[j], groups[j].size());
  }

  RefineSummary s;
  if (!corner.allFinite()) return s;
  const std::size_t k = groups.size();
  std::vector<Eigen::Vector3d> n(k);
  // Local points of plane j: q[begin[j] .. begin[j + 1]).
  std::vector<Eigen::Vector3d> q;
  std::vector<std::size_t> begin(k + 1, 0);
  for (std::size_t j = 0; j < k; ++j) {
    double unused_offset = 0;
    if (!normalized(planes[j], n[j], unused_offset)) return s;
    if (!append_local_group(points, groups[j], corner, unit, q)) return s;
    begin[j + 1] = q.size();
  }
  if (!(second_singular_value(n) >= kMinSine)) return s;

  const std::unique_ptr<ceres::LossFunction> loss = make_loss(opt);
  const auto group_weights = [&](std::size_t j) { return weights != nullptr ? &(*weights)[j] : nullptr; };
  const auto weight = [&](std::size_t j, std::size_t i) { return weights ? (*weights)[j][i - begin[j]] : 1.0; };
  const auto cost = [&](const std::vector<Eigen::Vector3d>& normal, const Eigen::Vector3d& x) {
    double sum = 0;
    for (std::size_t j = 0; j < k; ++j)
      for (std::size_t i = begin[j]; i < begin[j + 1]; ++i)
        sum += weight(j, i) * robust_cost(loss.get(), normal[j].dot(q[i] - x));
    return sum;
  };
  const double start_cost = cost(n, Eigen::Vector3d::Zero());

  std::vector<double> param(3 * k + 3);  // k normals, then x (the corner in the local frame, start 0)
  for (std::size_t j = 0; j < k; ++j)
    for (int i = 0; i < 3; ++i) param[3 * j + i] = n[j][i];
  double* x = param.data() + 3 * k;
  ceres::SphereManifold<3> sphere;
  ceres::Problem problem(problem_options());
  std::deque<GroupCost> costs;  // owned here; a deque keeps their addresses
  problem.AddParameterBlock(x, 3);
  for (std::size_t j = 0; j < k; ++j) {
    double* nj = param.data() + 3 * j;
    problem.AddParameterBlock(nj, 3, &sphere);
    costs.emplace_back(GroupCost::Form::Corner, q.data() + begin[j], begin[j + 1] - begin[j], group_weights(j),
                       loss.get());
    problem.AddResidualBlock(&costs.back(), nullptr, nj, x);
  }
  ceres::AutoDiffCostFunction<CornerPrior, 3, 3> prior(new CornerPrior);
  problem.AddResidualBlock(&prior, nullptr, x);
  ceres::Solver::Summary cs;
  ceres::Solve(solver_options(opt), &problem, &cs);
  if (cs.termination_type == ceres::FAILURE || !cs.IsSolutionUsable()) return s;

  std::vector<Eigen::Vector3d> m(k);
  for (std::size_t j = 0; j < k; ++j) {
    if (!accepted_a_step(cs)) {
      m[j] = n[j];
      continue;
    }
    m[j] = Eigen::Vector3d(param[3 * j], param[3 * j + 1], param[3 * j + 2]);
    const double len = m[j].norm();
    if (!std::isfinite(len) || !(len > 0)) return s;
    m[j] /= len;  // the manifold keeps it unit up to rounding
  }
  const Eigen::Vector3d xl = accepted_a_step(cs) ? Eigen::Vector3d(x[0], x[1], x[2]) : Eigen::Vector3d::Zero();
  if (!xl.allFinite() || !(second_singular_value(m) >= kMinSine)) return s;
  const Eigen::Vector3d result = corner + unit * xl;
  if (!result.allFinite()) return s;

  s.usable = true;
  fill_summary(cs, s);
  s.initial_cost = start_cost;
  s.final_cost = cost(m, xl);
  s.moved = xl.norm() * unit;
  s.changed = s.moved > opt.change_tolerance * unit;
  corner = result;
  for (std::size_t j = 0; j < k; ++j) planes[j] = Plane{m[j], m[j].dot(result)};
  return s;
}

}  // namespace featline
