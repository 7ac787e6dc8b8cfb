/// @file test_splines.cpp
/// Least-squares B-spline smoothing of strips and loops (paper Sec. 4.1):
/// reproduction of smooth curves, noise reduction, periodicity, derivatives,
/// resampling, degenerate input and argument checks.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "recover/splines.h"
#include "shapes.h"

namespace featline {
namespace {

using testing::Rng;

constexpr double kPi = 3.14159265358979323846;

// Points on the circle of radius r about the origin in z = 0 at angles
// 2 pi i / n (plus `jitter` times a uniform angle offset per point).
Points circle_points(int n, double r, Rng* rng = nullptr, double jitter = 0.0) {
  Points p(n, 3);
  for (int i = 0; i < n; ++i) {
    double a = 2 * kPi * i / n;
    if (rng) a += jitter * rng->uniform(-0.5, 0.5) * 2 * kPi / n;
    p.row(i) << r * std::cos(a), r * std::sin(a), 0.0;
  }
  return p;
}

// The test cubic c(u) = (u, u^2, u^3 / 2), u in [-1, 1].
Eigen::Vector3d cubic(double u) { return {u, u * u, 0.5 * u * u * u}; }

// Distance of x to the cubic, by a fine search and Newton steps.
double distance_to_cubic(const Eigen::Vector3d& x) {
  double best_u = -1, best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 2000; ++k) {
    const double u = -1.0 + 2.0 * k / 2000;
    const double d = (cubic(u) - x).squaredNorm();
    if (d < best) best = d, best_u = u;
  }
  double u = best_u;
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector3d c = cubic(u) - x, d1(1, 2 * u, 1.5 * u * u), d2(0, 2, 3 * u);
    const double g = c.dot(d1), h = d1.dot(d1) + c.dot(d2);
    u = std::min(1.0, std::max(-1.0, u - g / h));
  }
  return (cubic(u) - x).norm();
}

double distance_to_line(const Eigen::Vector3d& x, const Eigen::Vector3d& a, const Eigen::Vector3d& dir) {
  const Eigen::Vector3d d = x - a;
  return (d - dir * dir.dot(d)).norm();
}

double distance_to_circle(const Eigen::Vector3d& x, double r) {
  return std::hypot(std::hypot(x.x(), x.y()) - r, x.z());
}

void expect_finite(const SplineFit& fit) {
  EXPECT_TRUE(std::isfinite(fit.rms));
  EXPECT_TRUE(fit.spline.control.allFinite());
  EXPECT_GE(fit.spline.control.rows(), 1);
  for (double t : fit.params) EXPECT_TRUE(std::isfinite(t));
  const Spline& s = fit.spline;
  for (int k = -5; k <= 25; ++k) {
    const double t = s.t_begin + (s.t_end - s.t_begin) * k / 20.0;
    EXPECT_TRUE(s.position(t).allFinite());
    EXPECT_TRUE(s.derivative(t).allFinite());
  }
  EXPECT_TRUE(sample_spline(s, 0.1).allFinite());
}

// ---------------------------------------------------------------- arguments

TEST(SplineOptions, DefaultsAreValid) { EXPECT_NO_THROW(SplineOptions{}.validate()); }

TEST(SplineOptions, InvalidValuesThrow) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (int degree : {0, -1, 8}) {
    SplineOptions o;
    o.degree = degree;
    EXPECT_THROW(o.validate(), std::invalid_argument) << degree;
  }
  for (double v : {0.0, -1.0, nan, inf}) {
    SplineOptions o;
    o.knot_spacing = v;
    EXPECT_THROW(o.validate(), std::invalid_argument) << v;
  }
  for (double v : {-1e-6, nan, inf}) {
    SplineOptions o;
    o.smoothing = v;
    EXPECT_THROW(o.validate(), std::invalid_argument) << v;
  }
  SplineOptions zero;
  zero.smoothing = 0.0;
  EXPECT_NO_THROW(zero.validate());
}

TEST(FitSpline, InvalidArgumentsThrow) {
  const Points line = (Points(3, 3) << 0, 0, 0, 1, 0, 0, 2, 0, 0).finished();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double unit : {0.0, -1.0, nan, std::numeric_limits<double>::infinity()})
    EXPECT_THROW(fit_spline(line, false, unit), std::invalid_argument) << unit;
  EXPECT_THROW(fit_spline(Points(0, 3), false, 1.0), std::invalid_argument);
  Points bad = line;
  bad(1, 2) = nan;
  EXPECT_THROW(fit_spline(bad, true, 1.0), std::invalid_argument);
  SplineOptions o;
  o.degree = 0;
  EXPECT_THROW(fit_spline(line, false, 1.0, o), std::invalid_argument);
}

TEST(SampleSpline, InvalidArgumentsThrow) {
  const Points line = (Points(3, 3) << 0, 0, 0, 1, 0, 0, 2, 0, 0).finished();
  const Spline s = fit_spline(line, false, 1.0).spline;
  for (double step : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()})
    EXPECT_THROW(sample_spline(s, step), std::invalid_argument) << step;
  EXPECT_THROW(sample_spline(Spline{}, 1.0), std::invalid_argument);  // no knots
  Spline wrong = s;
  wrong.control.conservativeResize(wrong.control.rows() + 1, 3);
  EXPECT_THROW(sample_spline(wrong, 1.0), std::invalid_argument);
}

// ---------------------------------------------------------------- structure

TEST(FitSpline, OpenKnotVectorIsClampedUniform) {
  Points p(101, 3);
  for (int i = 0; i <= 100; ++i) p.row(i) << i, 0.5 * i, 0;
  const double length = 100 * std::sqrt(1.25);
  const SplineFit fit = fit_spline(p, false, 1.0);  // knot distance 4
  const Spline& s = fit.spline;
  const int m = s.spans(), deg = s.degree;
  EXPECT_EQ(deg, 3);
  EXPECT_EQ(m, static_cast<int>(std::round(length / 4.0)));
  ASSERT_EQ(static_cast<int>(s.knots.size()), m + 2 * deg + 1);
  EXPECT_EQ(s.control.rows(), m + deg);
  EXPECT_DOUBLE_EQ(s.t_begin, 0.0);
  EXPECT_NEAR(s.t_end, length, 1e-9);
  for (int j = 0; j <= deg; ++j) {
    EXPECT_EQ(s.knots[j], s.t_begin);
    EXPECT_EQ(s.knots[s.knots.size() - 1 - j], s.t_end);
  }
  for (int j = deg; j < deg + m; ++j) EXPECT_NEAR(s.knots[j + 1] - s.knots[j], length / m, 1e-9);
}

TEST(FitSpline, ClosedKnotVectorIsPeriodicUniform) {
  const Points p = circle_points(100, 10.0);
  const SplineFit fit = fit_spline(p, true, 2 * kPi * 10 / 100);
  const Spline& s = fit.spline;
  const int m = s.spans();
  EXPECT_TRUE(s.closed);
  EXPECT_EQ(m, 25);
  EXPECT_EQ(s.control.rows(), m);
  ASSERT_EQ(static_cast<int>(s.knots.size()), m + 2 * s.degree + 1);
  const double h = (s.t_end - s.t_begin) / m;
  for (std::size_t j = 0; j + 1 < s.knots.size(); ++j) EXPECT_NEAR(s.knots[j + 1] - s.knots[j], h, 1e-12);
  EXPECT_NEAR(s.knots[s.degree], s.t_begin, 1e-12);
  EXPECT_NEAR(s.knots[s.degree + m], s.t_end, 1e-12);
  // L_total includes the closing chord: 100 equal chords.
  EXPECT_NEAR(s.t_end, 100 * 2 * 10 * std::sin(kPi / 100), 1e-9);
}

TEST(FitSpline, ParamsAreCumulativeChordLengthsWithinDomain) {
  Rng rng(7);
  Points p(60, 3);
  for (int i = 0; i < 60; ++i) {
    const double u = i / 10.0;
    p.row(i) << std::cos(u), std::sin(u), 0.1 * u;
    if (i % 7 == 3) p.row(i) = p.row(i - 1);  // zero chords
    p.row(i) += 1e-3 * Eigen::RowVector3d(rng.normal(), rng.normal(), rng.normal());
  }
  for (bool closed : {false, true}) {
    SCOPED_TRACE(closed ? "closed" : "open");
    const SplineFit fit = fit_spline(p, closed, 0.1);
    ASSERT_EQ(fit.params.size(), 60u);
    EXPECT_EQ(fit.params[0], 0.0);
    double t = 0.0;
    for (int i = 1; i < 60; ++i) {
      t += (p.row(i) - p.row(i - 1)).norm();
      EXPECT_NEAR(fit.params[i], t, 1e-12);
      EXPECT_GE(fit.params[i], fit.params[i - 1]);
    }
    EXPECT_EQ(fit.spline.t_begin, 0.0);
    if (closed) {
      EXPECT_LT(fit.params.back(), fit.spline.t_end);
      EXPECT_NEAR(fit.spline.t_end, t + (p.row(0) - p.row(59)).norm(), 1e-12);
    } else {
      EXPECT_DOUBLE_EQ(fit.params.back(), fit.spline.t_end);
    }
  }
}

// ---------------------------------------------------------------- accuracy

TEST(FitSpline, StraightLineIsReproducedExactly) {
  Rng rng(11);
  const Eigen::Vector3d a(1000.0, -2000.0, 500.0), dir = Eigen::Vector3d(1, 2, -2).normalized();
  Points p(101, 3);
  double u = 0.0;
  for (int i = 0; i <= 100; ++i) {
    p.row(i) = (a + u * dir).transpose();
    u += rng.uniform(0.5, 1.5);  // uneven spacing
  }
  const SplineFit fit = fit_spline(p, false, 1.0);
  EXPECT_LT(fit.rms, 1e-9);
  const Spline& s = fit.spline;
  for (int k = 0; k <= 400; ++k) {
    const double t = s.t_end * k / 400;
    EXPECT_LT((s.position(t) - (a + t * dir)).norm(), 1e-9);
    EXPECT_LT((s.derivative(t) - dir).norm(), 1e-9);
  }
}

TEST(FitSpline, LineWithEveryVertexRepeatedIsReproduced) {
  Points p(40, 3);
  for (int i = 0; i < 40; ++i) p.row(i) << i / 2, 0, 0;  // 0 0 1 1 2 2 ...
  const SplineFit fit = fit_spline(p, false, 1.0);
  EXPECT_LT(fit.rms, 1e-12);
  for (int k = 0; k <= 50; ++k) {
    const double t = 19.0 * k / 50;
    EXPECT_LT((fit.spline.position(t) - Eigen::Vector3d(t, 0, 0)).norm(), 1e-12);
  }
}

TEST(FitSpline, DenseCubicIsReproduced) {
  const int n = 400;
  Points p(n, 3);
  for (int i = 0; i < n; ++i) p.row(i) = cubic(-1.0 + 2.0 * i / (n - 1)).transpose();
  const double mu = 2.0 / (n - 1);  // roughly the spacing
  const SplineFit fit = fit_spline(p, false, mu);
  const Spline& s = fit.spline;
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    worst = std::max(worst, (s.position(fit.params[i]) - p.row(i).transpose()).norm());
    if (i + 1 < n) worst = std::max(worst, distance_to_cubic(s.position(0.5 * (fit.params[i] + fit.params[i + 1]))));
  }
  EXPECT_LT(worst, 0.02 * mu);
  EXPECT_LT(fit.rms, 0.005 * mu);
}

TEST(FitSpline, ExactCircleIsReproduced) {
  const double r = 1.0;
  const SplineFit fit = fit_spline(circle_points(100, r), true, 2 * kPi * r / 100);
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double t = fit.spline.t_end * k / 1000;
    worst = std::max(worst, distance_to_circle(fit.spline.position(t), r));
    EXPECT_NEAR(fit.spline.derivative(t).norm(), 1.0, 0.01);  // chord-length speed
  }
  EXPECT_LT(worst, 1e-4 * r);
}

TEST(FitSpline, NoisyLineIsSmoothed) {
  Rng rng(3);
  const Eigen::Vector3d a(5, -3, 2), dir = Eigen::Vector3d(2, -1, 1).normalized();
  const Eigen::Vector3d e1 = dir.unitOrthogonal(), e2 = dir.cross(e1);
  const int n = 400;
  const double mu = 1.0, sigma = 0.3 * mu;
  Points p(n, 3);
  for (int i = 0; i < n; ++i)
    p.row(i) =
        (a + (i + 0.3 * rng.uniform(-1, 1)) * mu * dir + sigma * (rng.normal() * e1 + rng.normal() * e2)).transpose();
  const SplineFit fit = fit_spline(p, false, mu);
  double in = 0.0, out = 0.0;
  for (int i = 0; i < n; ++i) {
    in += std::pow(distance_to_line(p.row(i).transpose(), a, dir), 2);
    out += std::pow(distance_to_line(fit.spline.position(fit.params[i]), a, dir), 2);
  }
  in = std::sqrt(in / n);
  out = std::sqrt(out / n);
  EXPECT_NEAR(in, std::sqrt(2.0) * sigma, 0.1 * sigma);
  EXPECT_LT(out, 0.6 * in);
  EXPECT_NEAR(fit.rms, in, 0.35 * in);  // the residual is mostly the noise
}

TEST(FitSpline, NoisyCircleIsSmoothed) {
  Rng rng(5);
  const int n = 126;
  const double mu = 1.0, r = 20.0 * mu, sigma = 0.3 * mu;
  Points p = circle_points(n, r, &rng, 0.5);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d radial = Eigen::Vector3d(p(i, 0), p(i, 1), 0).normalized();
    p.row(i) += (sigma * (rng.normal() * radial + rng.normal() * Eigen::Vector3d::UnitZ())).transpose();
  }
  const SplineFit fit = fit_spline(p, true, mu);
  double in = 0.0, out = 0.0;
  for (int i = 0; i < n; ++i) {
    in += std::pow(distance_to_circle(p.row(i).transpose(), r), 2);
    out += std::pow(distance_to_circle(fit.spline.position(fit.params[i]), r), 2);
  }
  in = std::sqrt(in / n);
  out = std::sqrt(out / n);
  EXPECT_LT(out, 0.6 * in);
}

TEST(FitSpline, ClosedCircleIsPeriodic) {
  const SplineFit fit = fit_spline(circle_points(100, 1.0), true, 2 * kPi / 100);
  const Spline& s = fit.spline;
  const double period = s.t_end - s.t_begin;
  EXPECT_LT((s.position(s.t_begin) - s.position(s.t_end)).norm(), 1e-12);
  EXPECT_LT((s.derivative(s.t_begin) - s.derivative(s.t_end)).norm(), 1e-12);
  // Continuity across the seam from both sides, and the first derivative's
  // difference quotient there (C^2 for cubics).
  const double eps = 1e-6;
  EXPECT_LT((s.position(s.t_end - eps) - s.position(s.t_begin + eps)).norm(), 2.1 * eps);
  EXPECT_LT((s.derivative(s.t_end - eps) - s.derivative(s.t_begin + eps)).norm(), 1e-4);
  const Eigen::Vector3d fd = (s.position(s.t_begin + eps) - s.position(s.t_end - eps)) / (2 * eps);
  EXPECT_LT((fd - s.derivative(s.t_begin)).norm(), 1e-5);
  // Wrapping.
  for (double t : {0.3, 1.7, 5.0}) {
    EXPECT_LT((s.position(t + period) - s.position(t)).norm(), 1e-9);
    EXPECT_LT((s.position(t - 3 * period) - s.position(t)).norm(), 1e-9);
    EXPECT_LT((s.derivative(-t) - s.derivative(period - t)).norm(), 1e-9);
  }
}

TEST(FitSpline, LongLoopStaysOnTheCircle) {
  // 250 control points: the banded solver with wrap-around entries.
  const int n = 1000;
  const double r = 50.0, mu = 2 * kPi * r / n;
  Rng rng(9);
  const SplineFit fit = fit_spline(circle_points(n, r, &rng, 0.5), true, mu);
  EXPECT_EQ(fit.spline.control.rows(), 250);
  double worst = 0.0;
  for (int k = 0; k < 4000; ++k)
    worst = std::max(worst, distance_to_circle(fit.spline.position(fit.spline.t_end * k / 4000), r));
  EXPECT_LT(worst, 1e-3 * mu);
  EXPECT_LT(fit.rms, 1e-3 * mu);
}

TEST(FitSpline, DerivativeMatchesFiniteDifferences) {
  Rng rng(13);
  Points open(80, 3);
  for (int i = 0; i < 80; ++i) {
    const double u = 0.1 * i;
    open.row(i) << u, std::sin(u), 0.3 * std::cos(2 * u);
    open.row(i) += 0.02 * Eigen::RowVector3d(rng.normal(), rng.normal(), rng.normal());
  }
  for (bool closed : {false, true}) {
    SCOPED_TRACE(closed ? "closed" : "open");
    for (int degree : {1, 2, 3, 5}) {
      SCOPED_TRACE(degree);
      SplineOptions o;
      o.degree = degree;
      const Spline s = fit_spline(closed ? circle_points(40, 2.0, &rng, 0.5) : open, closed, 0.1, o).spline;
      const double h = 1e-6 * (s.t_end - s.t_begin);
      for (int k = 0; k < 200; ++k) {
        const double t = rng.uniform(s.t_begin + 2 * h, s.t_end - 2 * h);
        const Eigen::Vector3d fd = (s.position(t + h) - s.position(t - h)) / (2 * h);
        EXPECT_LT((fd - s.derivative(t)).norm(), 1e-5 * std::max(1.0, s.derivative(t).norm()));
      }
    }
  }
}

TEST(FitSpline, RigidMotionAndScaleCommute) {
  Rng rng(17);
  Points p(50, 3);
  for (int i = 0; i < 50; ++i) p.row(i) << 0.2 * i, std::sin(0.2 * i), 0.05 * rng.normal();
  const Eigen::Matrix3d rot = testing::random_rotation(21);
  const Eigen::Vector3d shift(100, -50, 7);
  const double scale = 3.5;
  Points q(50, 3);
  for (int i = 0; i < 50; ++i) q.row(i) = (scale * rot * p.row(i).transpose() + shift).transpose();
  for (bool closed : {false, true}) {
    const SplineFit a = fit_spline(p, closed, 0.2), b = fit_spline(q, closed, 0.2 * scale);
    ASSERT_EQ(a.spline.spans(), b.spline.spans());
    EXPECT_NEAR(b.rms, scale * a.rms, 1e-9);
    for (int k = 0; k <= 100; ++k) {
      const double t = a.spline.t_end * k / 100;
      const Eigen::Vector3d expect = scale * rot * a.spline.position(t) + shift;
      EXPECT_LT((b.spline.position(scale * t) - expect).norm(), 1e-9);
    }
  }
}

// ---------------------------------------------------------------- sampling

TEST(SampleSpline, OpenCurveStepsAreEven) {
  Points p(200, 3);
  for (int i = 0; i < 200; ++i) p.row(i) = cubic(-1.0 + 2.0 * i / 199).transpose();
  const Spline s = fit_spline(p, false, 0.01).spline;
  const double step = 0.05;
  const Points q = sample_spline(s, step);
  ASSERT_GE(q.rows(), 2);
  EXPECT_LT((q.row(0).transpose() - s.position(s.t_begin)).norm(), 1e-12);
  EXPECT_LT((q.row(q.rows() - 1).transpose() - s.position(s.t_end)).norm(), 1e-12);
  double sum = 0.0;
  for (Eigen::Index i = 1; i < q.rows(); ++i) sum += (q.row(i) - q.row(i - 1)).norm();
  const double mean = sum / static_cast<double>(q.rows() - 1);
  EXPECT_NEAR(mean, step, 0.01 * step);
  for (Eigen::Index i = 1; i < q.rows(); ++i) EXPECT_NEAR((q.row(i) - q.row(i - 1)).norm(), mean, 0.01 * mean);
  // The arc length of the cubic is about 3.3.
  EXPECT_NEAR(sum, 3.3, 0.2);
}

TEST(SampleSpline, ClosedCurveDoesNotRepeatTheFirstPoint) {
  const double r = 2.0;
  const Spline s = fit_spline(circle_points(64, r), true, 2 * kPi * r / 64).spline;
  const double step = 0.1;
  const Points q = sample_spline(s, step);
  EXPECT_NEAR(static_cast<double>(q.rows()), 2 * kPi * r / step, 1.0);
  const Eigen::Index k = q.rows();
  for (Eigen::Index i = 0; i < k; ++i) {
    const double d = (q.row((i + 1) % k) - q.row(i)).norm();
    EXPECT_NEAR(d, 2 * r * std::sin(kPi / static_cast<double>(k)),
                1e-3 * step);  // equal chords, the closing one included
    EXPECT_NEAR(distance_to_circle(q.row(i).transpose(), r), 0.0, 1e-3);
  }
}

TEST(SampleSpline, CoarseStepKeepsEndsAndThreeLoopPoints) {
  Points line(3, 3);
  line << 0, 0, 0, 1, 0, 0, 2, 0, 0;
  const Points q = sample_spline(fit_spline(line, false, 1.0).spline, 10.0);
  ASSERT_EQ(q.rows(), 2);
  EXPECT_LT((q.row(1) - Eigen::RowVector3d(2, 0, 0)).norm(), 1e-12);
  EXPECT_EQ(sample_spline(fit_spline(circle_points(10, 1.0), true, 0.5).spline, 100.0).rows(), 3);
}

// ---------------------------------------------------------------- degenerate input

TEST(FitSplineDegenerate, SingleVertex) {
  const Points p = (Points(1, 3) << 1, 2, 3).finished();
  for (bool closed : {false, true}) {
    const SplineFit fit = fit_spline(p, closed, 1.0);
    expect_finite(fit);
    ASSERT_EQ(fit.params.size(), 1u);
    EXPECT_EQ(fit.params[0], 0.0);
    EXPECT_EQ(fit.rms, 0.0);
    EXPECT_EQ(fit.spline.position(5.0), Eigen::Vector3d(1, 2, 3));
    EXPECT_EQ(fit.spline.derivative(0.0), Eigen::Vector3d::Zero());
    EXPECT_EQ(sample_spline(fit.spline, 1.0).rows(), 1);
  }
}

TEST(FitSplineDegenerate, AllVerticesCoincide) {
  Points p(6, 3);
  p.rowwise() = Eigen::RowVector3d(-4, 0.5, 9);
  for (bool closed : {false, true}) {
    const SplineFit fit = fit_spline(p, closed, 1.0);
    expect_finite(fit);
    EXPECT_LT(fit.rms, 1e-12);
    EXPECT_EQ(fit.spline.t_end, 0.0);
    EXPECT_LT((fit.spline.position(0.0) - Eigen::Vector3d(-4, 0.5, 9)).norm(), 1e-12);
  }
}

TEST(FitSplineDegenerate, TwoVerticesGiveTheSegment) {
  const Points p = (Points(2, 3) << 0, 0, 0, 3, 4, 0).finished();
  const SplineFit fit = fit_spline(p, false, 1.0);
  expect_finite(fit);
  EXPECT_EQ(fit.spline.degree, 1);
  EXPECT_NEAR(fit.spline.t_end, 5.0, 1e-12);
  EXPECT_LT(fit.rms, 1e-12);
  EXPECT_LT((fit.spline.position(2.5) - Eigen::Vector3d(1.5, 2, 0)).norm(), 1e-12);
  EXPECT_LT((fit.spline.derivative(1.0) - Eigen::Vector3d(0.6, 0.8, 0)).norm(), 1e-12);
  // As a loop: there and back, through both vertices.
  const SplineFit loop = fit_spline(p, true, 1.0);
  expect_finite(loop);
  EXPECT_NEAR(loop.spline.t_end, 10.0, 1e-12);
  EXPECT_LT(loop.rms, 1e-9);
}

TEST(FitSplineDegenerate, RepeatedConsecutiveVertices) {
  Points p(7, 3);
  p << 0, 0, 0, 0, 0, 0, 1, 1, 0, 1, 1, 0, 1, 1, 0, 2, 0, 1, 2, 0, 1;
  for (bool closed : {false, true}) {
    SCOPED_TRACE(closed ? "closed" : "open");
    const SplineFit fit = fit_spline(p, closed, 0.1);
    expect_finite(fit);
    EXPECT_LT(fit.rms, 0.2);
    for (std::size_t i = 1; i < fit.params.size(); ++i) EXPECT_GE(fit.params[i], fit.params[i - 1]);
  }
  // Three distinct vertices on an open strip: one quadratic span, which
  // interpolates them without the smoothing penalty.
  SplineOptions none;
  none.smoothing = 0.0;
  const SplineFit exact = fit_spline(p, false, 0.1, none);
  EXPECT_EQ(exact.spline.degree, 2);
  EXPECT_EQ(exact.spline.spans(), 1);
  EXPECT_LT(exact.rms, 1e-6);
}

TEST(FitSplineDegenerate, ThreeVertexLoop) {
  Points p(3, 3);
  p << 0, 0, 0, 1, 0, 0, 0.5, std::sqrt(0.75), 0;
  for (double unit : {1.0, 0.01, 100.0}) {
    SCOPED_TRACE(unit);
    const SplineFit fit = fit_spline(p, true, unit);
    expect_finite(fit);
    EXPECT_TRUE(fit.spline.closed);
    EXPECT_EQ(fit.spline.control.rows(), 3);
    EXPECT_EQ(fit.spline.degree, 2);
    EXPECT_LT(fit.rms, 0.05);
    EXPECT_NEAR(fit.spline.t_end, 3.0, 1e-12);
  }
}

TEST(FitSplineDegenerate, LoopListingTheFirstVertexTwice) {
  Points p = circle_points(30, 1.0);
  Points q(31, 3);
  q << p, p.row(0);  // zero closing chord
  const SplineFit a = fit_spline(p, true, 0.2), b = fit_spline(q, true, 0.2);
  expect_finite(b);
  EXPECT_NEAR(a.spline.t_end, b.spline.t_end, 1e-12);
  EXPECT_LT(b.rms, 1e-3);
  for (int k = 0; k < 50; ++k)
    EXPECT_NEAR(distance_to_circle(b.spline.position(b.spline.t_end * k / 50), 1.0), 0, 1e-3);
}

TEST(FitSplineDegenerate, TinyAndHugeUnits) {
  Points p(20, 3);
  for (int i = 0; i < 20; ++i) p.row(i) << i, 0.1 * i * i, 0;
  for (double unit : {1e-12, 1e12}) {
    for (bool closed : {false, true}) {
      const SplineFit fit = fit_spline(p, closed, unit);
      expect_finite(fit);
      EXPECT_LE(fit.spline.control.rows(), 20);
    }
  }
  SplineOptions none;
  none.smoothing = 0.0;
  expect_finite(fit_spline(p, false, 1.0, none));
  expect_finite(fit_spline(p, true, 1.0, none));
}

}  // namespace
}  // namespace featline
