/// @file test_refine.cpp
/// Robust Ceres refinement of wedge and corner plane fits (ALGORITHM.md
/// Sec. 4 "Refinement"): accuracy against known wedges and cube corners with
/// noise and gross outliers, equality with least squares without a robust
/// loss, summary consistency, degenerate inputs, invariance, argument
/// checks, silence on stderr and the time per call.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "recover/refine.h"
#include "shapes.h"

namespace featline {
namespace {

using testing::Rng;

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Rotation by `angle` about a random axis.
Eigen::Matrix3d small_rotation(Rng& rng, double angle) {
  return Eigen::AngleAxisd(angle, rng.unit_vector()).toRotationMatrix();
}

// Total least-squares plane of the rows `ids`: through the centroid,
// normal along the smallest eigenvector, oriented like `orient`.
Plane least_squares_plane(const Points& points, const std::vector<std::int32_t>& ids, const Eigen::Vector3d& orient) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const std::int32_t i : ids) mean += points.row(i).transpose();
  mean /= static_cast<double>(ids.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const std::int32_t i : ids) {
    const Eigen::Vector3d d = points.row(i).transpose() - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  if (n.dot(orient) < 0) n = -n;
  return Plane{n, n.dot(mean)};
}

// The line of two planes: a point (the one nearest `ref`) and a unit direction.
struct Line {
  Eigen::Vector3d point;
  Eigen::Vector3d direction;
};

Line intersection(const std::array<Plane, 2>& p, const Eigen::Vector3d& ref) {
  const Eigen::Vector3d& na = p[0].normal;
  const Eigen::Vector3d& nb = p[1].normal;
  const double c = na.dot(nb), det = 1 - c * c;
  const double ra = p[0].offset - na.dot(ref), rb = p[1].offset - nb.dot(ref);
  const Eigen::Vector3d point = ref + (ra - c * rb) / det * na + (rb - c * ra) / det * nb;
  return Line{point, na.cross(nb).normalized()};
}

double point_line_distance(const Eigen::Vector3d& x, const Line& line) {
  const Eigen::Vector3d d = x - line.point;
  return (d - d.dot(line.direction) * line.direction).norm();
}

// Largest distance of `line` from `truth` over the stretch of `truth` within
// `half_length` of its point (the distance is convex along the line).
double line_distance(const Line& line, const Line& truth, double half_length) {
  double worst = 0;
  for (const double t : {-half_length, half_length}) {
    const Eigen::Vector3d x = truth.point + t * truth.direction;
    const Eigen::Vector3d on_line = line.point + (x - line.point).dot(line.direction) * line.direction;
    worst = std::max(worst, point_line_distance(on_line, truth));
  }
  return worst;
}

// Calls that also check that nothing reaches stderr (glog, Ceres).
RefineSummary wedge(const Points& points, const std::vector<std::int32_t>& a, const std::vector<std::int32_t>& b,
                    std::array<Plane, 2>& planes, const Eigen::Vector3d& reference, double unit,
                    const RefineOptions& opt = {}) {
  ::testing::internal::CaptureStderr();
  RefineSummary s;
  try {
    s = refine_wedge(points, a, b, planes, reference, unit, opt);
  } catch (...) {
    ::testing::internal::GetCapturedStderr();
    throw;
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  return s;
}

RefineSummary corner_fit(const Points& points, const std::vector<std::vector<std::int32_t>>& groups,
                         std::vector<Plane>& planes, Eigen::Vector3d& corner, double unit,
                         const RefineOptions& opt = {}) {
  ::testing::internal::CaptureStderr();
  RefineSummary s;
  try {
    s = refine_corner(points, groups, planes, corner, unit, opt);
  } catch (...) {
    ::testing::internal::GetCapturedStderr();
    throw;
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  return s;
}

// ---------------------------------------------------------------- synthetic wedge

/// A local neighborhood of a crease: two half-planes at dihedral angle
/// `angle_deg` meeting along a line through `origin` (both in a random
/// orientation), `per_side` points each within x in [-4, 4], t in [0.2, 4]
/// units of the crease (x along it, t across). Gaussian noise of `noise`
/// units along the normal; exactly round(outliers * per_side) points per
/// side are gross outliers, displaced by 1.5-3 units to the outer side (3-6
/// loss scales), which biases a least-squares fit.
struct WedgeCase {
  Points points;
  std::vector<std::int32_t> a, b;                  ///< the two groups
  std::vector<std::int32_t> inliers_a, inliers_b;  ///< their points that are not outliers
  std::array<Plane, 2> truth;                      ///< true planes, normals away from the inside of the V
  Line crease;                                     ///< true crease, point = origin
  double unit = 1;
};

WedgeCase make_wedge(std::uint64_t seed, double angle_deg, double noise, double outliers, int per_side = 30,
                     double unit = 1.0, const Eigen::Vector3d& origin = Eigen::Vector3d::Zero()) {
  Rng rng(seed);
  const Eigen::Matrix3d rot = testing::random_rotation(seed + 1000);
  const double phi = (180.0 - angle_deg) / 2.0 * kPi / 180.0;
  const Eigen::Vector3d axis = rot * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d sheet[2] = {rot * Eigen::Vector3d(0, std::cos(phi), std::sin(phi)),
                                    rot * Eigen::Vector3d(0, -std::cos(phi), std::sin(phi))};
  WedgeCase w;
  w.unit = unit;
  w.crease = Line{origin, axis};
  w.points.resize(2 * per_side, 3);
  const int num_outliers = static_cast<int>(std::lround(outliers * per_side));
  for (int j = 0; j < 2; ++j) {
    Eigen::Vector3d n = axis.cross(sheet[j]).normalized();
    if (n.dot(sheet[1 - j]) > 0) n = -n;  // away from the other sheet: out of the V
    w.truth[j] = Plane{n, n.dot(origin)};
    const std::vector<std::int32_t> rank = testing::random_permutation(per_side, seed * 7 + j);
    for (int i = 0; i < per_side; ++i) {
      const double x = rng.uniform(-4, 4), t = rng.uniform(0.2, 4);
      const bool outlier = rank[i] < num_outliers;
      const double off = outlier ? rng.uniform(1.5, 3.0) : noise * rng.normal();
      const int row = j * per_side + i;
      w.points.row(row) = (origin + unit * (x * axis + t * sheet[j] + off * n)).transpose();
      (j == 0 ? w.a : w.b).push_back(row);
      if (!outlier) (j == 0 ? w.inliers_a : w.inliers_b).push_back(row);
    }
  }
  return w;
}

// The linear fit of each group's inliers, perturbed by `tilt` radians and
// an offset shift of `shift` units: the kind of error an outlier-biased
// linear fit has, without its occasional breakdown (a least-squares fit of
// all points is sometimes tilted by tens of degrees, out of any local
// method's reach).
std::array<Plane, 2> wedge_start(const WedgeCase& w, std::uint64_t seed, double tilt, double shift) {
  Rng rng(seed);
  std::array<Plane, 2> p = {least_squares_plane(w.points, w.inliers_a, w.truth[0].normal),
                            least_squares_plane(w.points, w.inliers_b, w.truth[1].normal)};
  for (Plane& q : p) {
    q.normal = small_rotation(rng, tilt) * q.normal;
    q.offset += shift * w.unit * (rng.uniform() < 0.5 ? -1 : 1);
  }
  return p;
}

struct WedgeErrors {
  double angle = 0;  ///< largest normal error, radians
  double line = 0;   ///< crease distance over +-3 units, in units
};

WedgeErrors wedge_errors(const std::array<Plane, 2>& p, const WedgeCase& w) {
  WedgeErrors e;
  for (int j = 0; j < 2; ++j) e.angle = std::max(e.angle, angle_between(p[j].normal, w.truth[j].normal));
  e.line = line_distance(intersection(p, w.crease.point), w.crease, 3 * w.unit) / w.unit;
  return e;
}

// Mean and worst errors of one loss over the trials.
struct ErrorStats {
  double mean_line = 0, worst_line = 0, worst_angle = 0;
  void add(const WedgeErrors& e, int trials) {
    mean_line += e.line / trials;
    worst_line = std::max(worst_line, e.line);
    worst_angle = std::max(worst_angle, e.angle);
  }
};

std::ostream& operator<<(std::ostream& os, const ErrorStats& s) {
  return os << s.mean_line << " / " << s.worst_line << " units, " << s.worst_angle * 180 / kPi << " deg";
}

class RefineWedgeAngle : public ::testing::TestWithParam<double> {};

// 15% one-sided gross outliers: least squares is bent by them, Huber
// (bounded influence) less so, Cauchy (redescending) ignores them.
TEST_P(RefineWedgeAngle, RobustFitRecoversPlanesDespiteOutliers) {
  const double angle_deg = GetParam();
  constexpr int kTrials = 20;
  ErrorStats start, none, huber, cauchy;
  for (int trial = 0; trial < kTrials; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const WedgeCase w = make_wedge(100 + trial, angle_deg, 0.05, 0.15);
    const std::array<Plane, 2> p0 = wedge_start(w, 200 + trial, 3.0 * kPi / 180, 0.3);
    const WedgeErrors e0 = wedge_errors(p0, w);
    start.add(e0, kTrials);
    // Reference: the start crease point near the truth, as a detector would give it.
    const Eigen::Vector3d reference = intersection(p0, w.crease.point).point;
    for (const RobustLoss loss : {RobustLoss::None, RobustLoss::Huber, RobustLoss::Cauchy}) {
      RefineOptions opt;
      opt.loss = loss;
      std::array<Plane, 2> p = p0;
      const RefineSummary s = wedge(w.points, w.a, w.b, p, reference, w.unit, opt);
      ASSERT_TRUE(s.usable);
      EXPECT_LE(s.final_cost, s.initial_cost);
      const WedgeErrors e = wedge_errors(p, w);
      (loss == RobustLoss::None ? none : loss == RobustLoss::Huber ? huber : cauchy).add(e, kTrials);
      if (loss == RobustLoss::Cauchy) {
        EXPECT_TRUE(s.converged);
        EXPECT_LT(e.line, e0.line);
        EXPECT_LT(e.angle, 4.0 * kPi / 180);
      }
    }
  }
  std::cout << "wedge " << angle_deg << " deg, crease error mean / worst, worst normal: start " << start << "; None "
            << none << "; Huber " << huber << "; Cauchy " << cauchy << "\n";
  EXPECT_GT(none.mean_line, 2 * start.mean_line);
  EXPECT_LT(huber.mean_line, 0.5 * none.mean_line);
  EXPECT_LT(huber.mean_line, start.mean_line);
  EXPECT_LT(cauchy.mean_line, 0.25 * start.mean_line);
  EXPECT_LT(cauchy.worst_line, 0.3);
}

INSTANTIATE_TEST_SUITE_P(Angles, RefineWedgeAngle, ::testing::Values(90.0, 120.0));

TEST(RefineWedge, NoLossOnCleanDataEqualsLeastSquares) {
  for (const double angle_deg : {90.0, 120.0}) {
    SCOPED_TRACE(angle_deg);
    const WedgeCase w = make_wedge(7, angle_deg, 0.05, 0.0);
    const std::array<Plane, 2> ls = {least_squares_plane(w.points, w.a, w.truth[0].normal),
                                     least_squares_plane(w.points, w.b, w.truth[1].normal)};
    std::array<Plane, 2> p = wedge_start(w, 8, 5.0 * kPi / 180, 0.5);
    RefineOptions opt;
    opt.loss = RobustLoss::None;
    const RefineSummary s = wedge(w.points, w.a, w.b, p, w.crease.point, w.unit, opt);
    ASSERT_TRUE(s.usable);
    EXPECT_TRUE(s.converged);
    for (int j = 0; j < 2; ++j) {
      EXPECT_LT(angle_between(p[j].normal, ls[j].normal), 1e-6);
      EXPECT_NEAR(p[j].offset, ls[j].offset, 1e-6);
      EXPECT_NEAR(p[j].normal.norm(), 1.0, 1e-12);
    }
    // Least-squares cost: half the sum of squared distances, in units.
    double cost = 0;
    for (int j = 0; j < 2; ++j)
      for (const std::int32_t i : j == 0 ? w.a : w.b) {
        const double r = ls[j].signed_distance(w.points.row(i).transpose()) / w.unit;
        cost += 0.5 * r * r;
      }
    EXPECT_NEAR(s.final_cost, cost, 1e-9);
  }
}

TEST(RefineWedge, SummaryIsConsistent) {
  const WedgeCase w = make_wedge(11, 90.0, 0.05, 0.15);
  const std::array<Plane, 2> start = wedge_start(w, 12, 2.0 * kPi / 180, 0.2);
  const Eigen::Vector3d reference = w.crease.point + Eigen::Vector3d(0.1, -0.2, 0.05);
  std::array<Plane, 2> p = start;
  const RefineSummary s = wedge(w.points, w.a, w.b, p, reference, w.unit);
  ASSERT_TRUE(s.usable);
  EXPECT_TRUE(s.converged);
  EXPECT_GE(s.iterations, 1);
  EXPECT_LT(s.final_cost, s.initial_cost);
  EXPECT_GT(s.final_cost, 0);
  const double moved = (intersection(p, reference).point - intersection(start, reference).point).norm();
  EXPECT_NEAR(s.moved, moved, 1e-9);
  EXPECT_TRUE(s.changed);  // the start was shifted by 0.2 units
  EXPECT_EQ(s.changed, s.moved > RefineOptions{}.change_tolerance * w.unit);

  // Restarting from the result: nothing left to do.
  std::array<Plane, 2> again = p;
  const RefineSummary s2 = wedge(w.points, w.a, w.b, again, reference, w.unit);
  ASSERT_TRUE(s2.usable);
  EXPECT_TRUE(s2.converged);
  EXPECT_LT(s2.moved, 1e-4);
  EXPECT_FALSE(s2.changed);
  EXPECT_NEAR(s2.initial_cost, s.final_cost, 1e-9);
  EXPECT_LE(s2.final_cost, s2.initial_cost + 1e-12);

  // A large tolerance: the same move is not a change.
  RefineOptions loose;
  loose.change_tolerance = 10;
  std::array<Plane, 2> q = start;
  const RefineSummary s3 = wedge(w.points, w.a, w.b, q, reference, w.unit, loose);
  ASSERT_TRUE(s3.usable);
  EXPECT_NEAR(s3.moved, s.moved, 1e-12);
  EXPECT_FALSE(s3.changed);

  // One iteration is allowed: fewer steps, still a usable decrease.
  RefineOptions one;
  one.max_iterations = 1;
  std::array<Plane, 2> r = start;
  const RefineSummary s4 = wedge(w.points, w.a, w.b, r, reference, w.unit, one);
  ASSERT_TRUE(s4.usable);
  EXPECT_LE(s4.iterations, 1);
  EXPECT_LE(s4.final_cost, s4.initial_cost);
}

TEST(RefineWedge, InvariantToPointOrderRigidMotionAndScale) {
  const WedgeCase w = make_wedge(21, 120.0, 0.05, 0.15);
  const std::array<Plane, 2> start = wedge_start(w, 22, 2.0 * kPi / 180, 0.2);
  const Eigen::Vector3d reference = w.crease.point;
  std::array<Plane, 2> base = start;
  const RefineSummary s = wedge(w.points, w.a, w.b, base, reference, w.unit);
  ASSERT_TRUE(s.usable);

  // Reversed group order.
  std::vector<std::int32_t> ra(w.a.rbegin(), w.a.rend()), rb(w.b.rbegin(), w.b.rend());
  std::array<Plane, 2> rev = start;
  ASSERT_TRUE(wedge(w.points, ra, rb, rev, reference, w.unit).usable);
  for (int j = 0; j < 2; ++j) {
    EXPECT_LT(angle_between(rev[j].normal, base[j].normal), 1e-6);
    EXPECT_NEAR(rev[j].offset, base[j].offset, 1e-6);
  }

  // x -> scale R x + t, with the unit scaled alike.
  const double scale = 0.01;
  const Eigen::Matrix3d rot = testing::random_rotation(23);
  const Eigen::Vector3d t(100, -50, 20);
  Points moved_points(w.points.rows(), 3);
  for (Eigen::Index i = 0; i < w.points.rows(); ++i)
    moved_points.row(i) = (scale * rot * w.points.row(i).transpose() + t).transpose();
  std::array<Plane, 2> mp;
  for (int j = 0; j < 2; ++j) {
    mp[j].normal = rot * start[j].normal;
    mp[j].offset = scale * start[j].offset + mp[j].normal.dot(t);
  }
  const RefineSummary sm = wedge(moved_points, w.a, w.b, mp, scale * rot * reference + t, scale * w.unit);
  ASSERT_TRUE(sm.usable);
  EXPECT_NEAR(sm.final_cost, s.final_cost, 1e-6 * s.final_cost);
  EXPECT_NEAR(sm.moved, scale * s.moved, 1e-6 * scale);
  for (int j = 0; j < 2; ++j) {
    EXPECT_LT(angle_between(mp[j].normal, rot * base[j].normal), 1e-6);
    EXPECT_NEAR(mp[j].offset, scale * base[j].offset + mp[j].normal.dot(t), 1e-6 * scale);
  }
}

// ---------------------------------------------------------------- synthetic cube corner

/// The corner at `origin` of three faces x = 0, y = 0, z = 0 (rotated),
/// `per_face` points each on [0.2, 5]^2 units, outward normals -x, -y, -z;
/// noise and exactly round(outliers * per_face) outliers per face as in
/// make_wedge (outward, 1.5-3 units).
struct CornerCase {
  Points points;
  std::vector<std::vector<std::int32_t>> groups;
  std::vector<std::vector<std::int32_t>> inliers;
  std::vector<Plane> truth;
  Eigen::Vector3d corner;
  double unit = 1;
};

CornerCase make_corner(std::uint64_t seed, double noise, double outliers, int per_face = 40, double unit = 1.0,
                       const Eigen::Vector3d& origin = Eigen::Vector3d::Zero()) {
  Rng rng(seed);
  const Eigen::Matrix3d rot = testing::random_rotation(seed + 1000);
  CornerCase c;
  c.unit = unit;
  c.corner = origin;
  c.points.resize(3 * per_face, 3);
  c.groups.resize(3);
  c.inliers.resize(3);
  const int num_outliers = static_cast<int>(std::lround(outliers * per_face));
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d n = -rot.col(j);
    const Eigen::Vector3d u = rot.col((j + 1) % 3), v = rot.col((j + 2) % 3);
    c.truth.push_back(Plane{n, n.dot(origin)});
    const std::vector<std::int32_t> rank = testing::random_permutation(per_face, seed * 7 + j);
    for (int i = 0; i < per_face; ++i) {
      const double a = rng.uniform(0.2, 5), b = rng.uniform(0.2, 5);
      const bool outlier = rank[i] < num_outliers;
      const double off = outlier ? rng.uniform(1.5, 3.0) : noise * rng.normal();
      const int row = j * per_face + i;
      c.points.row(row) = (origin + unit * (a * u + b * v + off * n)).transpose();
      c.groups[j].push_back(row);
      if (!outlier) c.inliers[j].push_back(row);
    }
  }
  return c;
}

// The point minimizing the squared distances to the planes (quadric error
// metric) with a tiny ridge toward `near`.
Eigen::Vector3d quadric_corner(const std::vector<Plane>& planes, const Eigen::Vector3d& near) {
  Eigen::Matrix3d a = 1e-9 * Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = 1e-9 * near;
  for (const Plane& p : planes) {
    a += p.normal * p.normal.transpose();
    b += p.offset * p.normal;
  }
  return a.ldlt().solve(b);
}

TEST(RefineCorner, RobustFitRecoversCubeCornerDespiteOutliers) {
  constexpr int kTrials = 20;
  double start_err = 0, mean_err[3] = {0, 0, 0}, worst_err[3] = {0, 0, 0}, worst_angle[3] = {0, 0, 0};
  for (int trial = 0; trial < kTrials; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const CornerCase c = make_corner(300 + trial, 0.05, 0.15);
    Rng rng(400 + trial);
    std::vector<Plane> p0;
    for (int j = 0; j < 3; ++j) {
      Plane p = least_squares_plane(c.points, c.inliers[j], c.truth[j].normal);
      p.normal = small_rotation(rng, 3.0 * kPi / 180) * p.normal;
      p0.push_back(p);
    }
    const Eigen::Vector3d x0 = quadric_corner(p0, c.corner) + 0.3 * c.unit * rng.unit_vector();
    const double e0 = (x0 - c.corner).norm() / c.unit;
    start_err += e0 / kTrials;
    for (const RobustLoss loss : {RobustLoss::None, RobustLoss::Huber, RobustLoss::Cauchy}) {
      RefineOptions opt;
      opt.loss = loss;
      std::vector<Plane> p = p0;
      Eigen::Vector3d x = x0;
      const RefineSummary s = corner_fit(c.points, c.groups, p, x, c.unit, opt);
      ASSERT_TRUE(s.usable);
      EXPECT_LE(s.final_cost, s.initial_cost);
      EXPECT_NEAR(s.moved, (x - x0).norm(), 1e-12);
      EXPECT_EQ(s.changed, s.moved > 0.05 * c.unit);
      double angle = 0;
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(p[j].signed_distance(x), 0.0, 1e-12);
        EXPECT_NEAR(p[j].normal.norm(), 1.0, 1e-12);
        angle = std::max(angle, angle_between(p[j].normal, c.truth[j].normal));
      }
      const double e = (x - c.corner).norm() / c.unit;
      const int k = static_cast<int>(loss);
      mean_err[k] += e / kTrials;
      worst_err[k] = std::max(worst_err[k], e);
      worst_angle[k] = std::max(worst_angle[k], angle);
      if (loss == RobustLoss::Cauchy) {
        EXPECT_TRUE(s.converged);
        EXPECT_LT(e, e0);
        EXPECT_LT(angle, 4.0 * kPi / 180);
      }
    }
  }
  std::cout << "corner error mean / worst, worst normal: start " << start_err;
  for (int k = 0; k < 3; ++k)
    std::cout << "; "
              << (k == 0   ? "None "
                  : k == 1 ? "Huber "
                           : "Cauchy ")
              << mean_err[k] << " / " << worst_err[k] << " units, " << worst_angle[k] * 180 / kPi << " deg";
  std::cout << "\n";
  EXPECT_GT(mean_err[0], 2 * start_err);
  EXPECT_LT(mean_err[1], 0.5 * mean_err[0]);
  EXPECT_LT(mean_err[2], 0.3 * start_err);
  EXPECT_LT(worst_err[2], 0.25);
}

TEST(RefineCorner, NoLossOnCleanDataMatchesLeastSquaresThroughTheCorner) {
  // Without outliers or noise the planes pass through the true corner:
  // least squares recovers it exactly from a perturbed start.
  const CornerCase c = make_corner(31, 0.0, 0.0);
  Rng rng(32);
  std::vector<Plane> p = c.truth;
  for (Plane& q : p) q.normal = small_rotation(rng, 5.0 * kPi / 180) * q.normal;
  Eigen::Vector3d x = c.corner + 0.5 * rng.unit_vector();
  RefineOptions opt;
  opt.loss = RobustLoss::None;
  const RefineSummary s = corner_fit(c.points, c.groups, p, x, c.unit, opt);
  ASSERT_TRUE(s.usable);
  EXPECT_TRUE(s.converged);
  EXPECT_LT((x - c.corner).norm(), 1e-6);
  for (int j = 0; j < 3; ++j) EXPECT_LT(angle_between(p[j].normal, c.truth[j].normal), 1e-6);
  EXPECT_LT(s.final_cost, 1e-10);
}

TEST(RefineCorner, TwoPlanesMatchTheWedgeFit) {
  // k = 2: the corner is free along the crease; the prior keeps it at the
  // crease point nearest the start, and the planes equal refine_wedge's.
  const WedgeCase w = make_wedge(41, 90.0, 0.05, 0.15);
  const std::array<Plane, 2> start = wedge_start(w, 42, 2.0 * kPi / 180, 0.2);
  const Eigen::Vector3d x0 = w.crease.point + Eigen::Vector3d(0.3, 0.2, -0.1);
  std::array<Plane, 2> wp = start;
  ASSERT_TRUE(wedge(w.points, w.a, w.b, wp, x0, w.unit).usable);
  std::vector<Plane> cp(start.begin(), start.end());
  Eigen::Vector3d x = x0;
  const RefineSummary s = corner_fit(w.points, {w.a, w.b}, cp, x, w.unit);
  ASSERT_TRUE(s.usable);
  for (int j = 0; j < 2; ++j) EXPECT_LT(angle_between(cp[j].normal, wp[j].normal), 1e-3);
  const Line crease = intersection(wp, x0);
  EXPECT_LT(point_line_distance(x, crease), 1e-3);
  EXPECT_LT((x - crease.point).norm(), 0.02);
}

TEST(RefineCorner, InvariantToRigidMotionAndScale) {
  const CornerCase c = make_corner(51, 0.05, 0.15);
  std::vector<Plane> start;
  for (int j = 0; j < 3; ++j) start.push_back(least_squares_plane(c.points, c.groups[j], c.truth[j].normal));
  const Eigen::Vector3d x0 = quadric_corner(start, c.corner);
  std::vector<Plane> p = start;
  Eigen::Vector3d x = x0;
  const RefineSummary s = corner_fit(c.points, c.groups, p, x, c.unit);
  ASSERT_TRUE(s.usable);

  const double scale = 250;
  const Eigen::Matrix3d rot = testing::random_rotation(52);
  const Eigen::Vector3d t(-3, 7, 1);
  Points mp(c.points.rows(), 3);
  for (Eigen::Index i = 0; i < c.points.rows(); ++i)
    mp.row(i) = (scale * rot * c.points.row(i).transpose() + t).transpose();
  std::vector<Plane> q = start;
  for (Plane& pl : q) pl.normal = rot * pl.normal;
  Eigen::Vector3d y = scale * rot * x0 + t;
  const RefineSummary sm = corner_fit(mp, c.groups, q, y, scale * c.unit);
  ASSERT_TRUE(sm.usable);
  EXPECT_LT((y - (scale * rot * x + t)).norm(), 1e-6 * scale);
  EXPECT_NEAR(sm.final_cost, s.final_cost, 1e-6 * s.final_cost);
  for (int j = 0; j < 3; ++j) EXPECT_LT(angle_between(q[j].normal, rot * p[j].normal), 1e-6);
}

// ---------------------------------------------------------------- degenerate inputs

bool same(const Plane& a, const Plane& b) {
  // Bitwise: NaN inputs must come back as they went in.
  for (int i = 0; i < 3; ++i)
    if (std::memcmp(&a.normal[i], &b.normal[i], sizeof(double)) != 0) return false;
  return std::memcmp(&a.offset, &b.offset, sizeof(double)) == 0;
}

void expect_wedge_rejected(const Points& points, const std::vector<std::int32_t>& a, const std::vector<std::int32_t>& b,
                           const std::array<Plane, 2>& start, const Eigen::Vector3d& reference, double unit,
                           const std::string& what) {
  SCOPED_TRACE(what);
  for (const RobustLoss loss : {RobustLoss::None, RobustLoss::Huber, RobustLoss::Cauchy}) {
    RefineOptions opt;
    opt.loss = loss;
    std::array<Plane, 2> p = start;
    const RefineSummary s = wedge(points, a, b, p, reference, unit, opt);
    EXPECT_FALSE(s.usable);
    EXPECT_FALSE(s.changed);
    EXPECT_EQ(s.moved, 0.0);
    EXPECT_TRUE(same(p[0], start[0]) && same(p[1], start[1]));
  }
}

TEST(RefineWedge, DegenerateInputsAreNotUsableAndLeaveInputsUnchanged) {
  const WedgeCase w = make_wedge(61, 90.0, 0.05, 0.0);
  const std::array<Plane, 2> start = wedge_start(w, 62, 0.02, 0.1);
  const Eigen::Vector3d ref = w.crease.point;
  expect_wedge_rejected(w.points, {}, w.b, start, ref, 1, "empty group");
  expect_wedge_rejected(w.points, w.a, {w.b[0], w.b[1]}, start, ref, 1, "two points");
  expect_wedge_rejected(w.points, w.a, {w.b[0], w.b[0], w.b[0], w.b[0]}, start, ref, 1, "coincident points");

  Points collinear = w.points;
  for (int i = 0; i < 5; ++i) collinear.row(w.b[i]) = (w.crease.point + i * w.crease.direction).transpose();
  expect_wedge_rejected(collinear, w.a, {w.b[0], w.b[1], w.b[2], w.b[3], w.b[4]}, start, ref, 1, "collinear points");

  Points with_nan = w.points;
  with_nan(w.a[3], 1) = kNaN;
  expect_wedge_rejected(with_nan, w.a, w.b, start, ref, 1, "NaN point");
  Points with_inf = w.points;
  with_inf(w.b[0], 2) = std::numeric_limits<double>::infinity();
  expect_wedge_rejected(with_inf, w.a, w.b, start, ref, 1, "infinite point");
  expect_wedge_rejected(w.points, w.a, w.b, start, Eigen::Vector3d(kNaN, 0, 0), 1, "NaN reference");

  std::array<Plane, 2> parallel = start;
  parallel[1] = Plane{parallel[0].normal, parallel[0].offset + 1};
  expect_wedge_rejected(w.points, w.a, w.b, parallel, ref, 1, "parallel start planes");
  std::array<Plane, 2> zero = start;
  zero[0].normal.setZero();
  expect_wedge_rejected(w.points, w.a, w.b, zero, ref, 1, "zero normal");
  std::array<Plane, 2> nan_plane = start;
  nan_plane[1].offset = kNaN;
  expect_wedge_rejected(w.points, w.a, w.b, nan_plane, ref, 1, "NaN offset");

  // Both groups on one noise-free plane: the refit planes coincide, no crease.
  const WedgeCase flat = make_wedge(63, 90.0, 0.0, 0.0);
  const std::vector<std::int32_t> half1(flat.a.begin(), flat.a.begin() + 15), half2(flat.a.begin() + 15, flat.a.end());
  const std::array<Plane, 2> tilted = wedge_start(flat, 64, 0.1, 0.1);
  std::array<Plane, 2> p = tilted;
  const RefineSummary s = wedge(flat.points, half1, half2, p, ref, 1, RefineOptions{RobustLoss::None});
  EXPECT_FALSE(s.usable);
  EXPECT_TRUE(same(p[0], tilted[0]) && same(p[1], tilted[1]));
}

TEST(RefineCorner, DegenerateInputsAreNotUsableAndLeaveInputsUnchanged) {
  const CornerCase c = make_corner(71, 0.05, 0.0);
  const auto rejected = [&](const Points& points, const std::vector<std::vector<std::int32_t>>& groups,
                            const std::vector<Plane>& start, const Eigen::Vector3d& x0, const std::string& what) {
    SCOPED_TRACE(what);
    std::vector<Plane> p = start;
    Eigen::Vector3d x = x0;
    const RefineSummary s = corner_fit(points, groups, p, x, c.unit);
    EXPECT_FALSE(s.usable);
    EXPECT_EQ(s.moved, 0.0);
    for (std::size_t j = 0; j < p.size(); ++j) EXPECT_TRUE(same(p[j], start[j]));
    EXPECT_EQ(std::memcmp(x.data(), x0.data(), sizeof(x0)), 0);
  };
  rejected(c.points, {c.groups[0], {}, c.groups[2]}, c.truth, c.corner, "empty group");
  rejected(c.points, {c.groups[0], c.groups[1], {c.groups[2][0], c.groups[2][1]}}, c.truth, c.corner, "two points");
  rejected(c.points, {c.groups[0], c.groups[1], std::vector<std::int32_t>(6, c.groups[2][0])}, c.truth, c.corner,
           "coincident points");
  Points with_nan = c.points;
  with_nan(c.groups[1][5], 0) = kNaN;
  rejected(with_nan, c.groups, c.truth, c.corner, "NaN point");
  rejected(c.points, c.groups, c.truth, Eigen::Vector3d(0, kNaN, 0), "NaN corner");
  std::vector<Plane> parallel(3, c.truth[0]);
  rejected(c.points, c.groups, parallel, c.corner, "all start planes parallel");
  std::vector<Plane> zero = c.truth;
  zero[2].normal.setZero();
  rejected(c.points, c.groups, zero, c.corner, "zero normal");
}

// ---------------------------------------------------------------- invalid calls

TEST(RefineOptions, ValidateRejectsInvalidValues) {
  EXPECT_NO_THROW(RefineOptions{}.validate());
  RefineOptions o;
  o.scale = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.scale = kNaN;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.max_iterations = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.change_tolerance = -1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.loss = static_cast<RobustLoss>(7);
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

TEST(RefineWedge, InvalidArgumentsThrow) {
  const WedgeCase w = make_wedge(81, 90.0, 0.05, 0.0);
  std::array<Plane, 2> p = w.truth;
  const Eigen::Vector3d ref = w.crease.point;
  EXPECT_THROW(wedge(w.points, w.a, w.b, p, ref, 0.0), std::invalid_argument);
  EXPECT_THROW(wedge(w.points, w.a, w.b, p, ref, -1.0), std::invalid_argument);
  EXPECT_THROW(wedge(w.points, w.a, w.b, p, ref, kNaN), std::invalid_argument);
  EXPECT_THROW(wedge(w.points, w.a, {-1, 0, 1}, p, ref, 1.0), std::invalid_argument);
  EXPECT_THROW(wedge(w.points, {0, 1, static_cast<std::int32_t>(w.points.rows())}, w.b, p, ref, 1.0),
               std::invalid_argument);
  RefineOptions bad;
  bad.scale = -1;
  EXPECT_THROW(wedge(w.points, w.a, w.b, p, ref, 1.0, bad), std::invalid_argument);
  EXPECT_TRUE(same(p[0], w.truth[0]) && same(p[1], w.truth[1]));
}

TEST(RefineCorner, InvalidArgumentsThrow) {
  const CornerCase c = make_corner(91, 0.05, 0.0);
  std::vector<Plane> p = c.truth;
  Eigen::Vector3d x = c.corner;
  EXPECT_THROW(corner_fit(c.points, c.groups, p, x, 0.0), std::invalid_argument);
  std::vector<Plane> two(c.truth.begin(), c.truth.begin() + 2);
  EXPECT_THROW(corner_fit(c.points, c.groups, two, x, 1.0), std::invalid_argument);
  std::vector<Plane> one(1, c.truth[0]);
  EXPECT_THROW(corner_fit(c.points, {c.groups[0]}, one, x, 1.0), std::invalid_argument);
  EXPECT_THROW(corner_fit(c.points, {c.groups[0], c.groups[1], {0, 1, 100000}}, p, x, 1.0), std::invalid_argument);
  RefineOptions bad;
  bad.max_iterations = 0;
  EXPECT_THROW(corner_fit(c.points, c.groups, p, x, 1.0, bad), std::invalid_argument);
}

// Callers run refinements of different features in parallel.
TEST(RefineThreads, ConcurrentCallsGiveTheSerialResults) {
  constexpr int kCases = 8;
  std::vector<WedgeCase> cases;
  std::vector<std::array<Plane, 2>> serial, parallel;
  for (int i = 0; i < kCases; ++i) {
    cases.push_back(make_wedge(500 + i, 90.0, 0.05, 0.15));
    serial.push_back(wedge_start(cases.back(), 600 + i, 3.0 * kPi / 180, 0.3));
  }
  parallel = serial;
  for (int i = 0; i < kCases; ++i)
    ASSERT_TRUE(refine_wedge(cases[i].points, cases[i].a, cases[i].b, serial[i], cases[i].crease.point, 1.0).usable);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t)
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 10; ++rep)
        for (int i = t; i < kCases; i += 2) {
          std::array<Plane, 2> p = parallel[i];
          refine_wedge(cases[i].points, cases[i].a, cases[i].b, p, cases[i].crease.point, 1.0);
          if (rep == 9) parallel[i] = p;
        }
    });
  for (std::thread& th : threads) th.join();
  for (int i = 0; i < kCases; ++i)
    for (int j = 0; j < 2; ++j) {
      EXPECT_EQ(parallel[i][j].normal, serial[i][j].normal);
      EXPECT_EQ(parallel[i][j].offset, serial[i][j].offset);
    }
}

// ---------------------------------------------------------------- weights

// A point of weight 2 counts like two copies of it, weight 0 like no point,
// weight 1 like no weight at all (the mixture fits of recovery.cpp pass
// their soft groups this way).
double plane_gap(const Plane& a, const Plane& b) {
  return std::max((a.normal - b.normal).norm(), std::abs(a.offset - b.offset));
}

TEST(RefineWedge, WeightsCountLikeRepeatedPoints) {
  const WedgeCase w = make_wedge(131, 100.0, 0.05, 0.15);
  const std::array<Plane, 2> start = wedge_start(w, 132, 0.05, 0.05);
  std::vector<double> wa(w.a.size()), wb(w.b.size());
  std::vector<std::int32_t> ra, rb;  // the same as repeated or removed points
  for (std::size_t i = 0; i < w.a.size(); ++i) {
    wa[i] = i % 3 == 0 ? 2.0 : 1.0;
    for (int r = 0; r < static_cast<int>(wa[i]); ++r) ra.push_back(w.a[i]);
  }
  for (std::size_t i = 0; i < w.b.size(); ++i) {
    wb[i] = i % 4 == 0 ? 0.0 : 1.0;
    if (wb[i] > 0) rb.push_back(w.b[i]);
  }
  for (const RobustLoss loss : {RobustLoss::None, RobustLoss::Huber, RobustLoss::Cauchy}) {
    SCOPED_TRACE(static_cast<int>(loss));
    RefineOptions opt;
    opt.loss = loss;
    opt.scale = 0.1;
    std::array<Plane, 2> weighted = start, repeated = start, ones = start, plain = start;
    const RefineSummary sw = refine_wedge(w.points, w.a, w.b, weighted, w.crease.point, w.unit, opt, &wa, &wb);
    const RefineSummary sr = refine_wedge(w.points, ra, rb, repeated, w.crease.point, w.unit, opt);
    ASSERT_TRUE(sw.usable && sr.usable);
    EXPECT_NEAR(sw.initial_cost, sr.initial_cost, 1e-9 * sr.initial_cost);
    EXPECT_NEAR(sw.final_cost, sr.final_cost, 1e-6 * sr.final_cost);
    for (int j = 0; j < 2; ++j) EXPECT_LT(plane_gap(weighted[j], repeated[j]), 1e-6);
    const std::vector<double> one_a(w.a.size(), 1.0), one_b(w.b.size(), 1.0);
    const RefineSummary so = refine_wedge(w.points, w.a, w.b, ones, w.crease.point, w.unit, opt, &one_a, &one_b);
    const RefineSummary sp = refine_wedge(w.points, w.a, w.b, plain, w.crease.point, w.unit, opt);
    EXPECT_EQ(so.final_cost, sp.final_cost);
    for (int j = 0; j < 2; ++j) EXPECT_TRUE(same(ones[j], plain[j]));
  }
}

TEST(RefineCorner, WeightsCountLikeRepeatedPoints) {
  const CornerCase c = make_corner(141, 0.05, 0.15);
  std::vector<std::vector<double>> weights(3);
  std::vector<std::vector<std::int32_t>> repeated_groups(3);
  for (std::size_t j = 0; j < 3; ++j)
    for (std::size_t i = 0; i < c.groups[j].size(); ++i) {
      const double wt = (i + j) % 5 == 0 ? 0.0 : ((i + j) % 3 == 0 ? 3.0 : 1.0);
      weights[j].push_back(wt);
      for (int r = 0; r < static_cast<int>(wt); ++r) repeated_groups[j].push_back(c.groups[j][i]);
    }
  std::vector<Plane> wp = c.truth, rp = c.truth;
  for (std::size_t j = 0; j < 3; ++j) {
    wp[j].normal = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()) * wp[j].normal;
    rp[j] = wp[j];
  }
  Eigen::Vector3d wx = c.corner + Eigen::Vector3d(0.05, -0.03, 0.02), rx = wx;
  const RefineSummary sw = refine_corner(c.points, c.groups, wp, wx, c.unit, RefineOptions{}, &weights);
  const RefineSummary sr = refine_corner(c.points, repeated_groups, rp, rx, c.unit, RefineOptions{});
  ASSERT_TRUE(sw.usable && sr.usable);
  EXPECT_NEAR(sw.final_cost, sr.final_cost, 1e-6 * sr.final_cost);
  EXPECT_LT((wx - rx).norm(), 1e-6);
  for (std::size_t j = 0; j < 3; ++j) EXPECT_LT(plane_gap(wp[j], rp[j]), 1e-6);
}

TEST(RefineWedge, InvalidWeightsThrow) {
  const WedgeCase w = make_wedge(151, 90.0, 0.05, 0.0);
  std::array<Plane, 2> p = w.truth;
  const std::vector<double> good(w.a.size(), 1.0), short_list(w.a.size() - 1, 1.0);
  std::vector<double> negative = good, nan = good;
  negative[3] = -1.0;
  nan[4] = kNaN;
  for (const std::vector<double>* bad : std::vector<const std::vector<double>*>{&short_list, &negative, &nan}) {
    EXPECT_THROW(refine_wedge(w.points, w.a, w.b, p, w.crease.point, 1.0, {}, bad, nullptr), std::invalid_argument);
    std::vector<std::vector<std::int32_t>> groups = {w.a, w.b};
    std::vector<Plane> planes = {w.truth[0], w.truth[1]};
    Eigen::Vector3d x = w.crease.point;
    const std::vector<std::vector<double>> corner_weights = {*bad, std::vector<double>(w.b.size(), 1.0)};
    EXPECT_THROW(refine_corner(w.points, groups, planes, x, 1.0, {}, &corner_weights), std::invalid_argument);
  }
  std::vector<std::vector<std::int32_t>> groups = {w.a, w.b};
  std::vector<Plane> planes = {w.truth[0], w.truth[1]};
  Eigen::Vector3d x = w.crease.point;
  const std::vector<std::vector<double>> one_list = {good};
  EXPECT_THROW(refine_corner(w.points, groups, planes, x, 1.0, {}, &one_list), std::invalid_argument);
}

}  // namespace
}  // namespace featline
