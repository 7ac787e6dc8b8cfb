/// @file test_wedges.cpp
/// The closed-form 2x2 eigen-solver, the simplified wedge fit, the plane fit
/// and the plane intersection (paper Sec. 4.1).

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "recover/wedges.h"
#include "shapes.h"

namespace featline {
namespace {

using testing::Rng;

constexpr double kPi = 3.14159265358979323846;

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

Eigen::Vector2d unit2(double angle) { return Eigen::Vector2d(std::cos(angle), std::sin(angle)); }

// ---------------------------------------------------------------- smallest_eigen2

/// Checks the contract on [[a, b], [b, c]]: a unit eigenvector of the
/// smallest eigenvalue, both equal to Eigen's iterative solver's.
void expect_smallest_eigen(double a, double b, double c, const std::string& what) {
  SCOPED_TRACE(what);
  const Eigen2 e = smallest_eigen2(a, b, c);
  Eigen::Matrix2d m;
  m << a, b, b, c;
  const double scale = m.cwiseAbs().maxCoeff();
  ASSERT_TRUE(std::isfinite(e.value));
  ASSERT_TRUE(e.vector.allFinite());
  EXPECT_NEAR(e.vector.norm(), 1.0, 1e-14);
  // Relative to the scale; the absolute bound covers the zero matrix.
  EXPECT_LE((m * e.vector - e.value * e.vector).norm(), 1e-15 * scale + 1e-300) << "not an eigenvector";
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> ref(m);
  // Eigen's own error reaches 1e-15 of the scale on random matrices.
  EXPECT_LE(std::abs(e.value - ref.eigenvalues()[0]), 2e-15 * scale) << e.value << " vs " << ref.eigenvalues()[0];
  if (std::numeric_limits<long double>::digits > 53) {  // extended-precision reference: within 3 ulps
    const long double h = 0.5L * (static_cast<long double>(a) - c);
    const long double exact =
        0.5L * (static_cast<long double>(a) + c) - std::sqrt(h * h + static_cast<long double>(b) * b);
    EXPECT_LE(std::abs(static_cast<long double>(e.value) - exact), 7e-16L * scale);
  }
  const double gap = ref.eigenvalues()[1] - ref.eigenvalues()[0];
  if (gap > 1e-6 * scale) {  // the vector is determined up to sign
    EXPECT_LE(std::abs(cross2(e.vector, ref.eigenvectors().col(0))), 1e-15 * scale / gap + 1e-15);
  }
}

TEST(SmallestEigen2, RandomMatricesMatchEigen) {
  Rng rng(1);
  for (int t = 0; t < 20000; ++t) {
    const double a = rng.uniform(-1, 1), b = rng.uniform(-1, 1), c = rng.uniform(-1, 1);
    expect_smallest_eigen(a, b, c, "random " + std::to_string(t));
    if (HasFailure()) return;
  }
}

TEST(SmallestEigen2, KnownEigenpairs) {
  // R diag(l0, l1) R^T with l0 < l1: value l0, vector R e_x. Covers nearly
  // singular positive semi-definite matrices, as in the wedge fit.
  Rng rng(2);
  for (int t = 0; t < 20000; ++t) {
    const double l1 = rng.uniform(-1, 1);
    const double l0 = l1 - std::pow(10.0, rng.uniform(-12, 0.5));
    const Eigen::Vector2d u = unit2(rng.uniform(0, 2 * kPi)), v(-u.y(), u.x());
    const Eigen::Matrix2d m = l0 * u * u.transpose() + l1 * v * v.transpose();
    const Eigen2 e = smallest_eigen2(m(0, 0), 0.5 * (m(0, 1) + m(1, 0)), m(1, 1));
    EXPECT_NEAR(e.value, l0, 1e-15);
    EXPECT_LE(std::abs(cross2(e.vector, u)), 1e-15 / (l1 - l0));
    EXPECT_NEAR(e.vector.norm(), 1.0, 1e-15);
    if (HasFailure()) return;
  }
}

TEST(SmallestEigen2, DiagonalAndZeroOffDiagonal) {
  Eigen2 e = smallest_eigen2(3.0, 0.0, 1.0);
  EXPECT_EQ(e.value, 1.0);
  EXPECT_EQ(std::abs(e.vector.y()), 1.0);
  e = smallest_eigen2(1.0, 0.0, 3.0);
  EXPECT_EQ(e.value, 1.0);
  EXPECT_EQ(std::abs(e.vector.x()), 1.0);
  e = smallest_eigen2(-2.0, 0.0, 5.0);
  EXPECT_EQ(e.value, -2.0);
  EXPECT_EQ(std::abs(e.vector.x()), 1.0);
  // The small eigenvalue keeps its relative accuracy (no cancellation).
  e = smallest_eigen2(1.0, 0.0, 1e-20);
  EXPECT_EQ(e.value, 1e-20);
  e = smallest_eigen2(1.0, 1e-12, 0.0);
  EXPECT_NEAR(e.value, -1e-24, 1e-39);
  expect_smallest_eigen(3.0, 0.0, 1.0, "diagonal");
  expect_smallest_eigen(0.0, 1.0, 0.0, "anti-diagonal");
  expect_smallest_eigen(2.0, -1.0, 2.0, "equal diagonal");
}

TEST(SmallestEigen2, EqualEigenvaluesAndZeroMatrix) {
  for (double a : {0.0, 1.0, -4.5, 1e200, 1e-200}) {
    const Eigen2 e = smallest_eigen2(a, 0.0, a);
    EXPECT_EQ(e.value, a);
    EXPECT_NEAR(e.vector.norm(), 1.0, 1e-15);  // any unit vector is an eigenvector of a I
  }
  expect_smallest_eigen(0.0, 0.0, 0.0, "zero");
}

TEST(SmallestEigen2, HugeAndTinyScales) {
  Rng rng(3);
  for (double scale : {1e-310, 1e-300, 1e-200, 1e-150, 1e150, 1e200, 1e300, 1e307}) {
    for (int t = 0; t < 200; ++t) {
      const double a = rng.uniform(-1, 1), b = rng.uniform(-1, 1), c = rng.uniform(-1, 1);
      const Eigen2 unit = smallest_eigen2(a, b, c);
      const Eigen2 e = smallest_eigen2(a * scale, b * scale, c * scale);
      SCOPED_TRACE(scale);
      ASSERT_TRUE(std::isfinite(e.value));
      ASSERT_TRUE(e.vector.allFinite());
      if (scale >= 1e-300) {  // above the subnormals, scaling is exact
        EXPECT_NEAR(e.value / scale, unit.value, 1e-15);
        EXPECT_LE((e.vector - unit.vector).norm(), 1e-15);
      } else {
        EXPECT_NEAR(e.vector.norm(), 1.0, 1e-15);
      }
    }
  }
  // Entries of very different size.
  expect_smallest_eigen(1e200, 1e-100, 1e-200, "mixed");
  expect_smallest_eigen(1e-200, 1e100, 1e-200, "large off-diagonal");
}

// ---------------------------------------------------------------- fit_wedge_2d

/// Points on two rays from the origin at angles alpha and alpha + opening
/// (opening < pi, so the first ray is group A), at radii in [r_min, 1], moved
/// orthogonally to their ray by Gaussian noise of sigma `noise`.
struct Wedge2 {
  std::vector<Eigen::Vector2d> points;
  std::vector<std::uint8_t> truth;
  Eigen::Vector2d ray_a, ray_b;
};

Wedge2 make_wedge(Rng& rng, int n_a, int n_b, double alpha, double opening, double noise, double r_min = 0.1) {
  Wedge2 w;
  w.ray_a = unit2(alpha);
  w.ray_b = unit2(alpha + opening);
  const int n = n_a + n_b;
  std::vector<std::uint8_t> labels(n, 0);
  std::fill(labels.begin() + n_a, labels.end(), 1);
  for (int i = n - 1; i > 0; --i) std::swap(labels[i], labels[rng.index(i + 1)]);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& r = labels[i] == 0 ? w.ray_a : w.ray_b;
    w.points.push_back(rng.uniform(r_min, 1.0) * r + noise * rng.normal() * Eigen::Vector2d(-r.y(), r.x()));
  }
  w.truth = labels;
  return w;
}

/// sum |q|^2: the scale of the residual, whose rounding error is ~1e-16 of it.
double energy(const std::vector<Eigen::Vector2d>& p) {
  double e = 0;
  for (const Eigen::Vector2d& q : p) e += q.squaredNorm();
  return e;
}

double angle_between(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return std::atan2(std::abs(cross2(a, b)), a.dot(b));
}

TEST(FitWedge2d, ExactWedgesAreRecovered) {
  Rng rng(10);
  for (double opening_deg : {30.0, 60.0, 90.0, 135.0, 170.0}) {
    for (int t = 0; t < 100; ++t) {
      const int n_a = 2 + static_cast<int>(rng.index(20)), n_b = 2 + static_cast<int>(rng.index(20));
      const Wedge2 w = make_wedge(rng, n_a, n_b, rng.uniform(0, 2 * kPi), opening_deg * kPi / 180, 0.0);
      const WedgeSplit s = fit_wedge_2d(w.points);
      SCOPED_TRACE(std::to_string(opening_deg) + " deg, trial " + std::to_string(t));
      ASSERT_TRUE(s.valid);
      EXPECT_LE(s.residual, 1e-15 * energy(w.points));
      EXPECT_EQ(s.group, w.truth);
      EXPECT_LE((s.line_a - w.ray_a).norm(), 1e-14);
      EXPECT_LE((s.line_b - w.ray_b).norm(), 1e-14);
      EXPECT_GT(cross2(s.line_a, s.line_b), 0.0);
      if (HasFailure()) return;
    }
  }
}

TEST(FitWedge2d, NoisyWedgesAreRecovered) {
  Rng rng(11);
  const double noise = 0.01;
  for (double opening_deg : {90.0, 135.0}) {
    for (int t = 0; t < 100; ++t) {
      const Wedge2 w = make_wedge(rng, 15, 15, rng.uniform(0, 2 * kPi), opening_deg * kPi / 180, noise, 0.2);
      const WedgeSplit s = fit_wedge_2d(w.points);
      SCOPED_TRACE(std::to_string(opening_deg) + " deg, trial " + std::to_string(t));
      ASSERT_TRUE(s.valid);
      EXPECT_EQ(s.group, w.truth);
      // Line angle error: sd ~ noise / sqrt(sum r^2) ~ 4e-3.
      EXPECT_LT(angle_between(s.line_a, w.ray_a), 0.02);
      EXPECT_LT(angle_between(s.line_b, w.ray_b), 0.02);
      // The residual is about the sum of the squared noise, 30 sigma^2.
      EXPECT_LT(s.residual, 30 * noise * noise * 3);
      EXPECT_GT(s.residual, 30 * noise * noise / 5);
      if (HasFailure()) return;
    }
  }
}

/// Smallest eigenvalue of sum w q q^T over the points with `group` == g, by
/// Eigen's solver.
double group_residual(const std::vector<Eigen::Vector2d>& p, const std::vector<double>& w,
                      const std::vector<std::uint8_t>& group, int g) {
  Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (group[i] == g) m += w[i] * p[i] * p[i].transpose();
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(m, Eigen::EigenvaluesOnly).eigenvalues()[0];
}

/// Brute force over all line splits: one split line between each pair of
/// consecutive angles modulo pi; groups from scratch; at least 2 points of
/// positive weight per side. Returns +inf when no split qualifies.
double brute_force_residual(const std::vector<Eigen::Vector2d>& p, const std::vector<double>& w) {
  std::vector<double> angles;
  for (const Eigen::Vector2d& q : p)
    if (q.squaredNorm() > 0) angles.push_back(std::fmod(std::atan2(q.y(), q.x()) + 2 * kPi, kPi));
  std::sort(angles.begin(), angles.end());
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < angles.size(); ++k) {
    const double next = k + 1 < angles.size() ? angles[k + 1] : angles[0] + kPi;
    const Eigen::Vector2d dir = unit2(0.5 * (angles[k] + next));
    std::vector<std::uint8_t> group(p.size(), 2);
    int count[2] = {0, 0};
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p[i].squaredNorm() == 0) continue;
      group[i] = cross2(dir, p[i]) > 0 ? 0 : 1;
      count[group[i]] += w[i] > 0 ? 1 : 0;
    }
    if (count[0] < 2 || count[1] < 2) continue;
    best = std::min(best, group_residual(p, w, group, 0) + group_residual(p, w, group, 1));
  }
  return best;
}

TEST(FitWedge2d, MatchesBruteForceOnRandomPoints) {
  Rng rng(12);
  for (int t = 0; t < 1000; ++t) {
    const int n = 4 + static_cast<int>(rng.index(40));
    std::vector<Eigen::Vector2d> p(n);
    std::vector<double> w(n, 1.0);
    const bool weighted = t % 2 == 1;
    for (int i = 0; i < n; ++i) {
      // Random points near a random wedge, or anywhere in the square.
      p[i] = Eigen::Vector2d(rng.uniform(-1, 1), rng.uniform(-1, 1));
      if (weighted) w[i] = rng.uniform() < 0.1 ? 0.0 : rng.uniform(0.1, 2.0);
    }
    const WedgeSplit s = fit_wedge_2d(p, weighted ? &w : nullptr);
    const double expected = brute_force_residual(p, w);
    SCOPED_TRACE("trial " + std::to_string(t) + ", n = " + std::to_string(n));
    ASSERT_EQ(s.valid, std::isfinite(expected));
    if (!s.valid) continue;
    ASSERT_EQ(s.group.size(), p.size());
    EXPECT_NEAR(s.residual, expected, 1e-12 * (1 + expected));
    // The reported residual belongs to the reported groups.
    EXPECT_NEAR(s.residual, group_residual(p, w, s.group, 0) + group_residual(p, w, s.group, 1), 1e-12);
    // Lines are unit, the major axes of their groups, oriented toward them;
    // the identity rule holds.
    for (int g = 0; g < 2; ++g) {
      const Eigen::Vector2d& line = g == 0 ? s.line_a : s.line_b;
      Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      for (int i = 0; i < n; ++i)
        if (s.group[i] == g) {
          m += w[i] * p[i] * p[i].transpose();
          sum += w[i] * p[i];
        }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(m);
      EXPECT_NEAR(line.norm(), 1.0, 1e-14);
      EXPECT_NEAR(line.dot(m * line), eig.eigenvalues()[1], 1e-12);
      EXPECT_GT(line.dot(sum), 0.0);
    }
    EXPECT_GE(cross2(s.line_a, s.line_b), 0.0);
    if (HasFailure()) return;
  }
}

TEST(FitWedge2d, InvariantToOrderRotationAndScale) {
  Rng rng(13);
  for (int t = 0; t < 50; ++t) {
    const Wedge2 w = make_wedge(rng, 12, 9, rng.uniform(0, 2 * kPi), rng.uniform(0.5, 2.5), 0.02);
    const WedgeSplit s = fit_wedge_2d(w.points);
    ASSERT_TRUE(s.valid);
    // Rotation and scale.
    const double angle = rng.uniform(0, 2 * kPi), scale = std::pow(10.0, rng.uniform(-6, 6));
    const Eigen::Matrix2d r = Eigen::Rotation2Dd(angle).toRotationMatrix();
    std::vector<Eigen::Vector2d> moved;
    for (const Eigen::Vector2d& q : w.points) moved.push_back(scale * (r * q));
    const WedgeSplit sm = fit_wedge_2d(moved);
    ASSERT_TRUE(sm.valid);
    EXPECT_EQ(sm.group, s.group);
    EXPECT_NEAR(sm.residual, scale * scale * s.residual, 1e-9 * scale * scale * s.residual);
    EXPECT_LE((sm.line_a - r * s.line_a).norm(), 1e-9);
    EXPECT_LE((sm.line_b - r * s.line_b).norm(), 1e-9);
    // Order.
    std::vector<std::size_t> perm(w.points.size());
    std::iota(perm.begin(), perm.end(), 0);
    for (std::size_t i = perm.size() - 1; i > 0; --i) std::swap(perm[i], perm[rng.index(i + 1)]);
    std::vector<Eigen::Vector2d> shuffled;
    for (std::size_t i : perm) shuffled.push_back(w.points[i]);
    const WedgeSplit sp = fit_wedge_2d(shuffled);
    ASSERT_TRUE(sp.valid);
    for (std::size_t k = 0; k < perm.size(); ++k) EXPECT_EQ(sp.group[k], s.group[perm[k]]);
    EXPECT_NEAR(sp.residual, s.residual, 1e-12);
    // A mirror image swaps the groups.
    std::vector<Eigen::Vector2d> mirrored;
    for (const Eigen::Vector2d& q : w.points) mirrored.emplace_back(q.x(), -q.y());
    const WedgeSplit sr = fit_wedge_2d(mirrored);
    ASSERT_TRUE(sr.valid);
    for (std::size_t k = 0; k < perm.size(); ++k) EXPECT_EQ(sr.group[k], 1 - s.group[k]);
    if (HasFailure()) return;
  }
}

TEST(FitWedge2d, WeightsScaleAndZeroWeightsAreIgnored) {
  Rng rng(14);
  Wedge2 w = make_wedge(rng, 10, 10, 0.3, kPi / 2, 0.0);
  std::vector<double> weights(w.points.size(), 1.0);
  // Zero-weight outliers do not bend the exact lines.
  for (int k = 0; k < 5; ++k) {
    w.points.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1));
    weights.push_back(0.0);
  }
  const WedgeSplit s = fit_wedge_2d(w.points, &weights);
  ASSERT_TRUE(s.valid);
  EXPECT_LE(s.residual, 1e-15 * energy(w.points));
  EXPECT_LE((s.line_a - w.ray_a).norm(), 1e-14);
  EXPECT_LE((s.line_b - w.ray_b).norm(), 1e-14);
  for (std::size_t i = 0; i < w.truth.size(); ++i) EXPECT_EQ(s.group[i], w.truth[i]);
  // Scaling the weights scales the residual only.
  const Wedge2 noisy = make_wedge(rng, 10, 10, 1.0, 2.0, 0.02);
  std::vector<double> ones(noisy.points.size(), 1.0), sevens(noisy.points.size(), 7.0);
  const WedgeSplit s1 = fit_wedge_2d(noisy.points, &ones), s7 = fit_wedge_2d(noisy.points, &sevens);
  const WedgeSplit s0 = fit_wedge_2d(noisy.points);
  EXPECT_EQ(s1.group, s0.group);
  EXPECT_EQ(s7.group, s0.group);
  EXPECT_NEAR(s7.residual, 7 * s0.residual, 1e-12);
  EXPECT_THROW(fit_wedge_2d(noisy.points, &weights), std::invalid_argument);
}

void expect_sane(const WedgeSplit& s, std::size_t n) {
  EXPECT_TRUE(std::isfinite(s.residual));
  EXPECT_TRUE(s.line_a.allFinite());
  EXPECT_TRUE(s.line_b.allFinite());
  if (s.valid) {
    EXPECT_EQ(s.group.size(), n);
    EXPECT_GE(s.residual, 0.0);
    EXPECT_NEAR(s.line_a.norm(), 1.0, 1e-14);
    EXPECT_NEAR(s.line_b.norm(), 1.0, 1e-14);
  }
}

TEST(FitWedge2d, DegenerateInputs) {
  using P = std::vector<Eigen::Vector2d>;
  for (const P& p : {P{}, P{{1, 0}}, P{{1, 0}, {0, 1}}, P{{1, 0}, {0, 1}, {-1, 0.5}}}) {
    const WedgeSplit s = fit_wedge_2d(p);
    EXPECT_FALSE(s.valid) << p.size() << " points";
    expect_sane(s, p.size());
  }
  // All at the origin, or all but three.
  const WedgeSplit origin = fit_wedge_2d(P(10, Eigen::Vector2d::Zero()));
  EXPECT_FALSE(origin.valid);
  expect_sane(origin, 10);
  P three(10, Eigen::Vector2d::Zero());
  three.insert(three.end(), {{1, 0}, {0, 1}, {-1, -1}});
  EXPECT_FALSE(fit_wedge_2d(three).valid);
  // All on one ray: no line splits them 2 + 2.
  const WedgeSplit ray = fit_wedge_2d(P{{1, 1}, {2, 2}, {3, 3}, {4, 4}});
  EXPECT_FALSE(ray.valid);
  expect_sane(ray, 4);
  // One line through the origin, both sides: the two rays, exactly.
  const P line{{1, 2}, {2, 4}, {-1, -2}, {-3, -6}, {-0.5, -1}};
  const WedgeSplit sl = fit_wedge_2d(line);
  ASSERT_TRUE(sl.valid);
  expect_sane(sl, line.size());
  EXPECT_LE(sl.residual, 1e-15 * energy(line));
  EXPECT_EQ(sl.group[0], sl.group[1]);
  EXPECT_EQ(sl.group[2], sl.group[3]);
  EXPECT_EQ(sl.group[2], sl.group[4]);
  EXPECT_NE(sl.group[0], sl.group[2]);
  // Collinear points on a line off the origin: a sane answer.
  P off;
  for (int i = -5; i <= 5; ++i) off.emplace_back(0.1 * i, 1.0);
  const WedgeSplit so = fit_wedge_2d(off);
  EXPECT_TRUE(so.valid);
  expect_sane(so, off.size());
  // Points at the apex belong to neither group: label 0, no influence.
  Rng rng(15);
  Wedge2 w = make_wedge(rng, 6, 6, 2.0, 1.0, 0.0);
  w.points.insert(w.points.begin(), 3, Eigen::Vector2d::Zero());
  const WedgeSplit sa = fit_wedge_2d(w.points);
  ASSERT_TRUE(sa.valid);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(sa.group[i], 0);
  for (std::size_t i = 0; i < w.truth.size(); ++i) EXPECT_EQ(sa.group[i + 3], w.truth[i]);
  // Exactly four points in general position.
  EXPECT_TRUE(fit_wedge_2d(P{{1, 0}, {2, 0.1}, {0, 1}, {0.1, 2}}).valid);
}

// ---------------------------------------------------------------- fit_plane

/// n points on the plane through `center` with unit normal `normal`, within
/// `extent`, displaced along the normal by Gaussian noise of sigma `noise`.
Points plane_points(Rng& rng, int n, const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double extent,
                    double noise) {
  Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
  Points p(n, 3);
  for (int i = 0; i < n; ++i)
    p.row(i) = (center + extent * (rng.uniform(-1, 1) * u + rng.uniform(-1, 1) * v) + noise * rng.normal() * normal)
                   .transpose();
  return p;
}

TEST(FitPlane, ExactPlanes) {
  Rng rng(20);
  for (int t = 0; t < 200; ++t) {
    const Eigen::Vector3d normal = rng.unit_vector();
    const Eigen::Vector3d center(rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-10, 10));
    const Points p = plane_points(rng, 3 + static_cast<int>(rng.index(50)), center, normal, 1.0, 0.0);
    Plane plane;
    double rms = -1;
    ASSERT_TRUE(fit_plane(p, nullptr, p.rows(), plane, &rms));
    const double sign = plane.normal.dot(normal) > 0 ? 1 : -1;
    EXPECT_LE((sign * plane.normal - normal).norm(), 1e-12);
    EXPECT_NEAR(sign * plane.offset, normal.dot(center), 1e-11);
    EXPECT_NEAR(plane.normal.norm(), 1.0, 1e-15);
    EXPECT_LE(rms, 1e-12);
    if (HasFailure()) return;
  }
}

TEST(FitPlane, IdsSubsetAndWeights) {
  Rng rng(21);
  const Eigen::Vector3d normal = Eigen::Vector3d(1, 2, 3).normalized(), center(1, -2, 0.5);
  Points good = plane_points(rng, 30, center, normal, 1.0, 0.0);
  Points all(60, 3);
  all.topRows(30) = good;
  for (int i = 30; i < 60; ++i)
    all.row(i) = Eigen::RowVector3d(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
  // Rows 0..29 on the plane, 30..59 random: fit the first ones only.
  std::vector<std::int32_t> ids;
  for (int i = 0; i < 30; ++i) ids.push_back(i);
  Plane plane;
  double rms = -1;
  ASSERT_TRUE(fit_plane(all, ids.data(), ids.size(), plane, &rms));
  EXPECT_NEAR(std::abs(plane.normal.dot(normal)), 1.0, 1e-12);
  EXPECT_LE(rms, 1e-12);
  // All ids, the outliers weighted 0.
  std::vector<std::int32_t> every(60);
  std::iota(every.begin(), every.end(), 0);
  std::vector<double> weights(60, 0.0);
  for (int i = 0; i < 30; ++i) weights[i] = rng.uniform(0.5, 2.0);
  ASSERT_TRUE(fit_plane(all, every.data(), every.size(), plane, &rms, weights.data()));
  EXPECT_NEAR(std::abs(plane.normal.dot(normal)), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(plane.signed_distance(center)), 0.0, 1e-12);
  EXPECT_LE(rms, 1e-12);
}

TEST(FitPlane, NoisyPlane) {
  Rng rng(22);
  const double noise = 0.01;
  for (int t = 0; t < 20; ++t) {
    const Eigen::Vector3d normal = rng.unit_vector(), center(rng.uniform(-1, 1), 0, 3);
    const Points p = plane_points(rng, 2000, center, normal, 1.0, noise);
    Plane plane;
    double rms = -1;
    ASSERT_TRUE(fit_plane(p, nullptr, p.rows(), plane, &rms));
    // Normal error ~ noise / (extent sqrt(n / 3)) ~ 4e-4.
    EXPECT_LT(std::acos(std::min(1.0, std::abs(plane.normal.dot(normal)))), 3e-3);
    EXPECT_LT(std::abs(plane.signed_distance(center)), 3 * noise / std::sqrt(2000.0) * 3);
    EXPECT_NEAR(rms, noise, 0.1 * noise);
  }
}

TEST(FitPlane, DegenerateInputsFail) {
  Points p(4, 3);
  p << 0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3;
  Plane plane;
  plane.offset = 42;
  EXPECT_FALSE(fit_plane(p, nullptr, 0, plane));
  EXPECT_FALSE(fit_plane(p, nullptr, 2, plane));
  EXPECT_FALSE(fit_plane(p, nullptr, 4, plane));  // collinear
  Points same = Points::Constant(5, 3, 1.5);
  EXPECT_FALSE(fit_plane(same, nullptr, 5, plane));  // coincident
  EXPECT_EQ(plane.offset, 42);                       // unchanged on failure
  // Three points, one with zero weight.
  Points tri(3, 3);
  tri << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  const double w[3] = {1, 1, 0};
  EXPECT_FALSE(fit_plane(tri, nullptr, 3, plane, nullptr, w));
  ASSERT_TRUE(fit_plane(tri, nullptr, 3, plane));
  EXPECT_NEAR(std::abs(plane.normal.z()), 1.0, 1e-15);
  EXPECT_NEAR(plane.offset, 0.0, 1e-15);
  EXPECT_THROW(fit_plane(tri, nullptr, 4, plane), std::invalid_argument);
}

// ---------------------------------------------------------------- intersect_planes

TEST(IntersectPlanes, ExactLine) {
  Rng rng(30);
  for (int t = 0; t < 500; ++t) {
    const Eigen::Vector3d p0(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
    const Eigen::Vector3d u = rng.unit_vector();
    const Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
    const double angle = rng.uniform(0.01, kPi - 0.01), phase = rng.uniform(0, 2 * kPi);
    Plane a, b;
    a.normal = std::cos(phase) * e1 + std::sin(phase) * e2;
    b.normal = std::cos(phase + angle) * e1 + std::sin(phase + angle) * e2;
    a.offset = a.normal.dot(p0);
    b.offset = b.normal.dot(p0);
    const Eigen::Vector3d reference(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
    Eigen::Vector3d point, direction;
    ASSERT_TRUE(intersect_planes(a, b, reference, point, direction));
    const Eigen::Vector3d expected = p0 + (reference - p0).dot(u) * u;
    // Conditioning ~ 1 / sin(angle).
    EXPECT_LE((point - expected).norm(), 1e-13 / std::sin(angle));
    EXPECT_LE((direction - a.normal.cross(b.normal).normalized()).norm(), 1e-14);
    EXPECT_NEAR(std::abs(direction.dot(u)), 1.0, 1e-14);
    EXPECT_NEAR(a.signed_distance(point), 0.0, 1e-13 / std::sin(angle));
    EXPECT_NEAR(b.signed_distance(point), 0.0, 1e-13 / std::sin(angle));
    if (HasFailure()) return;
  }
}

TEST(IntersectPlanes, ParallelPlanesFail) {
  Plane a, b;
  a.normal = Eigen::Vector3d(0, 0, 1);
  a.offset = 0;
  b.normal = Eigen::Vector3d(0, 0, 1);
  b.offset = 1;
  Eigen::Vector3d point(7, 7, 7), direction(7, 7, 7);
  EXPECT_FALSE(intersect_planes(a, b, Eigen::Vector3d::Zero(), point, direction));
  b.normal = -a.normal;
  EXPECT_FALSE(intersect_planes(a, b, Eigen::Vector3d::Zero(), point, direction));
  EXPECT_EQ(point, Eigen::Vector3d(7, 7, 7));
  EXPECT_EQ(direction, Eigen::Vector3d(7, 7, 7));
  // 1e-4 rad apart: parallel by default, a line with a smaller min_angle.
  b.normal = Eigen::Vector3d(std::sin(1e-4), 0, std::cos(1e-4));
  b.offset = 0;
  EXPECT_FALSE(intersect_planes(a, b, Eigen::Vector3d::Zero(), point, direction));
  b.normal = -b.normal;
  EXPECT_FALSE(intersect_planes(a, b, Eigen::Vector3d::Zero(), point, direction));
  ASSERT_TRUE(intersect_planes(a, b, Eigen::Vector3d(1, 2, 3), point, direction, 1e-5));
  EXPECT_LE((point - Eigen::Vector3d(0, 2, 0)).norm(), 1e-11);  // conditioning ~ 1e4
  EXPECT_NEAR(std::abs(direction.y()), 1.0, 1e-15);
}

}  // namespace
}  // namespace featline
