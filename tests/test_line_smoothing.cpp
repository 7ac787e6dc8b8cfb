/// @file test_line_smoothing.cpp
/// Local regression of the recovered crease lines along their strips
/// (recovery/line_smoothing.h): exact on quadratics, averages noise, drops
/// a far-off vertex, wraps around loops, keeps fixed vertices.

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "recover/line_smoothing.h"

using featline::LineSmoothingOptions;
using featline::Points;
using featline::smooth_polyline;

namespace {

// m vertices at parameters 0, 1, ..., m - 1 of the curve f.
template <typename F>
Points sample(std::size_t m, F f, std::vector<double>& t) {
  Points p(static_cast<Eigen::Index>(m), 3);
  t.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    t[i] = static_cast<double>(i);
    p.row(static_cast<Eigen::Index>(i)) = f(t[i]).transpose();
  }
  return p;
}

LineSmoothingOptions width(double h, int robust = 2) {
  LineSmoothingOptions o;
  o.half_width = h;
  o.robust_iterations = robust;
  return o;
}

}  // namespace

TEST(LineSmoothing, QuadraticCurvesStayExact) {
  std::vector<double> t;
  const Points p = sample(
      40, [](double s) { return Eigen::Vector3d(s, 0.02 * s * s - 1.0, 3.0 - 0.5 * s); }, t);
  // With uneven parameters too: the local quadratic reproduces any quadratic.
  std::vector<double> uneven = t;
  for (std::size_t i = 0; i < uneven.size(); ++i) uneven[i] += 0.3 * std::sin(3.0 * static_cast<double>(i));
  Points q(p.rows(), 3);
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    const double s = uneven[static_cast<std::size_t>(i)];
    q.row(i) << s, 0.02 * s * s - 1.0, 3.0 - 0.5 * s;
  }
  EXPECT_LT((smooth_polyline(p, t, false, 0, {}, width(6)) - p).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((smooth_polyline(q, uneven, false, 0, {}, width(6)) - q).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(LineSmoothing, NoiseAveragesOut) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::vector<double> t;
  const std::size_t m = 400;
  Points truth = sample(
      m, [](double s) { return Eigen::Vector3d(s, 0.0, 0.0); }, t);
  Points noisy = truth;
  for (Eigen::Index i = 0; i < noisy.rows(); ++i) {
    noisy(i, 1) += noise(rng);
    noisy(i, 2) += noise(rng);
  }
  const Points s = smooth_polyline(noisy, t, false, 0, {}, width(8));
  const double before = std::sqrt((noisy - truth).rowwise().squaredNorm().mean());
  const double after = std::sqrt((s - truth).rowwise().squaredNorm().mean());
  // About 11 effective vertices in a window of +-8 (tricube): the error of
  // a local quadratic's value falls by about 2.5 inside, less at the ends.
  EXPECT_NEAR(before, 0.1 * std::sqrt(2.0), 0.02);
  EXPECT_LT(after, before / 2.0);
}

TEST(LineSmoothing, AFarOffVertexDropsOut) {
  std::vector<double> t;
  Points p = sample(
      60, [](double s) { return Eigen::Vector3d(s, 0.0, 0.0); }, t);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (Eigen::Index i = 0; i < p.rows(); ++i) p(i, 1) = noise(rng);
  p(30, 1) = 5.0;  // 100 noise deviations off
  const Points robust = smooth_polyline(p, t, false, 0, {}, width(6, 2));
  const Points plain = smooth_polyline(p, t, false, 0, {}, width(6, 0));
  // Without reweighting the neighbors are pulled toward it; with it they
  // are not, and the vertex itself moves back onto the line.
  EXPECT_GT(std::abs(plain(28, 1)), 0.5);
  EXPECT_LT(std::abs(robust(28, 1)), 0.1);
  EXPECT_LT(std::abs(robust(30, 1)), 0.1);
}

TEST(LineSmoothing, LoopsWrapAroundAndFixedVerticesStay) {
  // A circle of radius 10, 63 vertices: smoothing keeps it a circle (the
  // local quadratic's bias is about R (h / R)^4 / 24 here) and treats the
  // first and last vertices like any other.
  const double r = 10.0;
  const std::size_t m = 63;
  const double step = 2.0 * M_PI * r / static_cast<double>(m);
  std::vector<double> t(m);
  Points p(static_cast<Eigen::Index>(m), 3);
  for (std::size_t i = 0; i < m; ++i) {
    t[i] = step * static_cast<double>(i);
    p.row(static_cast<Eigen::Index>(i)) << r * std::cos(t[i] / r), r * std::sin(t[i] / r), 1.0;
  }
  const double period = t.back() + (p.row(0) - p.row(static_cast<Eigen::Index>(m) - 1)).norm();
  std::vector<char> fixed(m, 0);
  fixed[10] = 1;
  Points moved = p;
  moved(10, 0) += 0.5;  // a fixed vertex off the circle stays where it is
  const Points s = smooth_polyline(moved, t, true, period, fixed, width(3.0, 0));
  const Points open = smooth_polyline(p, t, false, 0, {}, width(3.0, 0));
  EXPECT_EQ(s.row(10), moved.row(10));
  double worst = 0, ends = 0;
  for (std::size_t i = 0; i < m; ++i) {
    if (i >= 7 && i <= 13) continue;  // near the displaced fixed vertex
    const double e = std::abs(s.row(static_cast<Eigen::Index>(i)).head<2>().norm() - r);
    worst = std::max(worst, e);
    if (i == 0 || i == m - 1) ends = std::max(ends, e);
  }
  std::cout << "circle of radius 10: worst radial error " << worst << ", at the first and last vertex " << ends << '\n';
  EXPECT_LT(worst, 2e-3);
  EXPECT_LT(ends, 2e-3);
  // A noisy loop started at another vertex gives the same points: no vertex
  // is an end.
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.05);
  Points noisy = p;
  for (Eigen::Index i = 0; i < noisy.rows(); ++i) noisy.row(i) += Eigen::RowVector3d(noise(rng), noise(rng), 0.0);
  const std::size_t shift = 20;
  Points rotated(noisy.rows(), 3);
  std::vector<double> tr(m, 0.0);
  for (std::size_t i = 0; i < m; ++i) {
    rotated.row(static_cast<Eigen::Index>(i)) = noisy.row(static_cast<Eigen::Index>((i + shift) % m));
    if (i > 0)
      tr[i] = tr[i - 1] +
              (rotated.row(static_cast<Eigen::Index>(i)) - rotated.row(static_cast<Eigen::Index>(i - 1))).norm();
  }
  std::vector<double> tn(m, 0.0);
  for (std::size_t i = 1; i < m; ++i)
    tn[i] = tn[i - 1] + (noisy.row(static_cast<Eigen::Index>(i)) - noisy.row(static_cast<Eigen::Index>(i - 1))).norm();
  const double pn = tn.back() + (noisy.row(0) - noisy.row(static_cast<Eigen::Index>(m) - 1)).norm();
  const double pr = tr.back() + (rotated.row(0) - rotated.row(static_cast<Eigen::Index>(m) - 1)).norm();
  const Points a = smooth_polyline(noisy, tn, true, pn, {}, width(3.0));
  const Points b = smooth_polyline(rotated, tr, true, pr, {}, width(3.0));
  double gap = 0;
  for (std::size_t i = 0; i < m; ++i)
    gap =
        std::max(gap, (b.row(static_cast<Eigen::Index>(i)) - a.row(static_cast<Eigen::Index>((i + shift) % m))).norm());
  EXPECT_LT(gap, 1e-9);
  EXPECT_GT((a - noisy).cwiseAbs().maxCoeff(), 1e-3);  // it did smooth
  EXPECT_NEAR(s(0, 2), 1.0, 1e-12);
}

TEST(LineSmoothing, InputsAreChecked) {
  std::vector<double> t;
  const Points p = sample(
      5, [](double s) { return Eigen::Vector3d(s, 0, 0); }, t);
  EXPECT_THROW(smooth_polyline(p, {0, 1, 2}, false, 0, {}, width(2)), std::invalid_argument);
  EXPECT_THROW(smooth_polyline(p, {0, 1, 3, 2, 4}, false, 0, {}, width(2)), std::invalid_argument);
  EXPECT_THROW(smooth_polyline(p, t, false, 0, {0, 1}, width(2)), std::invalid_argument);
  EXPECT_THROW(smooth_polyline(p, t, true, 4.0, {}, width(2)), std::invalid_argument);  // period <= span
  EXPECT_THROW(smooth_polyline(p, t, false, 0, {}, width(0)), std::invalid_argument);
  EXPECT_THROW(smooth_polyline(p, t, false, 0, {}, width(std::numeric_limits<double>::quiet_NaN())),
               std::invalid_argument);
  EXPECT_THROW(smooth_polyline(p, t, false, 0, {}, width(2, -1)), std::invalid_argument);
  // Fewer than 3 distinct parameters in a window: the vertex stays.
  EXPECT_EQ(smooth_polyline(p, t, false, 0, {}, width(0.5)), p);
}
