/// @file test_penalties.cpp
/// The 3x3 eigen-solver, the angular gap of Eq. (7) and the point
/// penalties (1)-(8) on shapes with known features (paper Sec. 3.1).

#include "detect/density.h"
#include "detect/neighbor_graph.h"
#include "detect/penalties.h"
#include "shapes.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace featline {
namespace {

using testing::Rng;
using testing::Shape;

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------- eigen_symmetric3

/// Checks the contract of eigen_symmetric3 on m: ascending values, unit
/// orthogonal columns, small residual, values equal to Eigen's iterative
/// solver.
void expect_valid_decomposition(const Eigen::Matrix3d& m, const std::string& what) {
  SCOPED_TRACE(what);
  Eigen::Vector3d values;
  Eigen::Matrix3d vectors;
  eigen_symmetric3(m, values, vectors);
  const double scale = std::max(m.cwiseAbs().maxCoeff(), 1e-300);
  EXPECT_LE(values[0], values[1]);
  EXPECT_LE(values[1], values[2]);
  EXPECT_LE((vectors.transpose() * vectors - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LE((m * vectors - vectors * values.asDiagonal()).cwiseAbs().maxCoeff(), 1e-9 * scale);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ref(m);
  EXPECT_LE((values - ref.eigenvalues()).cwiseAbs().maxCoeff(), 1e-9 * scale);
}

Eigen::Matrix3d rotated(const Eigen::Matrix3d& r, const Eigen::Vector3d& diag) {
  return r * diag.asDiagonal() * r.transpose();
}

TEST(EigenSymmetric3, DiagonalSortsAscendingWithColumns) {
  Eigen::Matrix3d m = Eigen::Vector3d(3.0, 1.0, 2.0).asDiagonal();
  Eigen::Vector3d values;
  Eigen::Matrix3d vectors;
  eigen_symmetric3(m, values, vectors);
  EXPECT_NEAR(values[0], 1.0, 1e-14);
  EXPECT_NEAR(values[1], 2.0, 1e-14);
  EXPECT_NEAR(values[2], 3.0, 1e-14);
  // Eigenvectors are the columns: value 1 belongs to the y axis, 3 to x.
  EXPECT_NEAR(std::abs(vectors(1, 0)), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(vectors(2, 1)), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(vectors(0, 2)), 1.0, 1e-12);
  expect_valid_decomposition(m, "diag(3,1,2)");
}

TEST(EigenSymmetric3, RotatedDiagonalRecoversAxes) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Eigen::Matrix3d r = testing::random_rotation(seed);
    const Eigen::Matrix3d m = rotated(r, {1.0, 2.0, 3.0});
    Eigen::Vector3d values;
    Eigen::Matrix3d vectors;
    eigen_symmetric3(m, values, vectors);
    EXPECT_NEAR(values[0], 1.0, 1e-12);
    EXPECT_NEAR(values[1], 2.0, 1e-12);
    EXPECT_NEAR(values[2], 3.0, 1e-12);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(std::abs(vectors.col(c).dot(r.col(c))), 1.0, 1e-9) << seed;
    expect_valid_decomposition(m, "rotated diag(1,2,3) seed " + std::to_string(seed));
  }
}

TEST(EigenSymmetric3, RepeatedAndNearlyRepeatedEigenvalues) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Eigen::Matrix3d r = testing::random_rotation(100 + seed);
    const std::string s = std::to_string(seed);
    {
      const Eigen::Matrix3d m = rotated(r, {1.0, 1.0, 3.0});
      expect_valid_decomposition(m, "diag(1,1,3) " + s);
      Eigen::Vector3d values;
      Eigen::Matrix3d vectors;
      eigen_symmetric3(m, values, vectors);
      EXPECT_NEAR(std::abs(vectors.col(2).dot(r.col(2))), 1.0, 1e-9);
    }
    {
      const Eigen::Matrix3d m = rotated(r, {0.0, 2.0, 2.0});
      expect_valid_decomposition(m, "diag(0,2,2) " + s);
      Eigen::Vector3d values;
      Eigen::Matrix3d vectors;
      eigen_symmetric3(m, values, vectors);
      EXPECT_NEAR(std::abs(vectors.col(0).dot(r.col(0))), 1.0, 1e-9);
    }
    expect_valid_decomposition(rotated(r, {1.0, 1.0, 1.0 + 1e-9}), "diag(1,1,1+1e-9) " + s);
    expect_valid_decomposition(rotated(r, {1.0, 1.0 + 1e-9, 1.0 + 2e-9}), "three near " + s);
    expect_valid_decomposition(rotated(r, {0.0, 1e-12, 1.0}), "near-rank-1 " + s);
    expect_valid_decomposition(rotated(r, {2.0, 2.0, 2.0}), "isotropic " + s);
  }
}

TEST(EigenSymmetric3, ZeroAndRankOneMatrices) {
  Eigen::Vector3d values;
  Eigen::Matrix3d vectors;
  eigen_symmetric3(Eigen::Matrix3d::Zero(), values, vectors);
  EXPECT_EQ(values.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LE((vectors.transpose() * vectors - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::Vector3d u(0.3, -1.2, 0.7);
  const Eigen::Matrix3d m = u * u.transpose();
  eigen_symmetric3(m, values, vectors);
  EXPECT_NEAR(values[2], u.squaredNorm(), 1e-12);
  EXPECT_NEAR(values[0], 0.0, 1e-12);
  EXPECT_NEAR(values[1], 0.0, 1e-12);
  EXPECT_NEAR(std::abs(vectors.col(2).dot(u.normalized())), 1.0, 1e-12);
  expect_valid_decomposition(m, "rank 1");
}

/// Covariances of small random point sets: general, planar, colinear, at
/// scales 1e-8 .. 1e8 and offset far from the origin.
TEST(EigenSymmetric3, RandomCovariancesMatchIterativeSolver) {
  Rng rng(77);
  for (int trial = 0; trial < 3000; ++trial) {
    const int kind = trial % 3;  // 0 general, 1 planar, 2 colinear
    const double scale = std::pow(10.0, rng.uniform(-8.0, 8.0));
    const Eigen::Matrix3d r = testing::random_rotation(static_cast<std::uint64_t>(trial) + 1000);
    std::vector<Eigen::Vector3d> q(14);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (auto& p : q) {
      const double x = rng.uniform(-1, 1), y = rng.uniform(-1, 1), z = rng.uniform(-1, 1);
      p = scale * (r * Eigen::Vector3d(x, kind == 2 ? 0.0 : y, kind >= 1 ? 0.0 : z));
      c += p;
    }
    c /= 14.0;
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    for (const auto& p : q) m += (p - c) * (p - c).transpose();
    m /= 14.0;
    expect_valid_decomposition(m, "trial " + std::to_string(trial));
    if (::testing::Test::HasFailure()) break;
  }
}

// ---------------------------------------------------------------- largest_angular_gap

/// Points around the origin at the given angles (radians) in the plane
/// spanned by r.col(0), r.col(1), with an out-of-plane offset along r.col(2).
Points ring_points(const std::vector<double>& angles, const Eigen::Matrix3d& r, double lift) {
  Points p(static_cast<Eigen::Index>(angles.size()) + 1, 3);
  p.row(0).setZero();  // the center itself
  for (std::size_t j = 0; j < angles.size(); ++j) {
    const double rad = 1.0 + 0.1 * static_cast<double>(j % 3);
    const Eigen::Vector3d v = r * Eigen::Vector3d(rad * std::cos(angles[j]), rad * std::sin(angles[j]),
                                                  lift * (j % 2 ? 1.0 : -1.0));
    p.row(static_cast<Eigen::Index>(j) + 1) = v.transpose();
  }
  return p;
}

double gap_of(const std::vector<double>& angles, const Eigen::Matrix3d& r, double lift,
              bool include_center) {
  const Points p = ring_points(angles, r, lift);
  std::vector<std::int32_t> ids;
  if (include_center) ids.push_back(0);
  for (std::size_t j = 0; j < angles.size(); ++j) ids.push_back(static_cast<std::int32_t>(j) + 1);
  return largest_angular_gap(Eigen::Vector3d::Zero(), r.col(2), p, ids.data(), ids.size());
}

// The gap comes from a polynomial arctangent accurate to 2e-6 rad.
constexpr double kGapTol = 4e-6;

TEST(LargestAngularGap, HandMadeConfigurations) {
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    SCOPED_TRACE(seed);
    const Eigen::Matrix3d r = seed == 0 ? Eigen::Matrix3d::Identity() : testing::random_rotation(seed);
    std::vector<double> full, half;
    for (int j = 0; j < 12; ++j) full.push_back(2.0 * kPi * j / 12.0);
    for (int j = 0; j <= 6; ++j) half.push_back(kPi * j / 6.0);
    EXPECT_NEAR(gap_of(full, r, 0.0, false), 2.0 * kPi / 12.0, kGapTol);
    EXPECT_NEAR(gap_of(full, r, 0.3, true), 2.0 * kPi / 12.0, kGapTol);  // lifted, center listed
    EXPECT_NEAR(gap_of(half, r, 0.0, false), kPi, kGapTol);
    EXPECT_NEAR(gap_of(half, r, 0.5, true), kPi, kGapTol);
    EXPECT_NEAR(gap_of({0.3, 0.3 + kPi}, r, 0.0, false), kPi, kGapTol);
    EXPECT_NEAR(gap_of({0.0, 0.5 * kPi}, r, 0.0, false), 1.5 * kPi, kGapTol);
    EXPECT_NEAR(gap_of({1.0}, r, 0.0, true), 2.0 * kPi, 1e-12);  // one direction
    EXPECT_NEAR(gap_of({}, r, 0.0, true), 2.0 * kPi, 1e-12);     // only the center
    // Unsorted input, a gap spanning the angle wrap-around.
    EXPECT_NEAR(gap_of({0.5, -0.5, 0.2, -0.1}, r, 0.0, false), 2.0 * kPi - 1.0, kGapTol);
  }
}

TEST(LargestAngularGap, MatchesSortedAtan2OnRandomDirections) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const std::size_t m = 2 + static_cast<std::size_t>(trial % 60);
    Points p(static_cast<Eigen::Index>(m), 3);
    std::vector<double> angles;
    // Directions clustered into a random arc so that large gaps occur too.
    const double arc = 0.2 + 6.0 * (0.5 + 0.5 * uni(rng));
    for (std::size_t j = 0; j < m; ++j) {
      const double a = arc * (0.5 + 0.5 * uni(rng)), rad = 0.5 + 0.5 * (1.0 + uni(rng));
      p.row(static_cast<Eigen::Index>(j)) << rad * std::cos(a), rad * std::sin(a), 0.1 * uni(rng);
      angles.push_back(std::atan2(p(static_cast<Eigen::Index>(j), 1), p(static_cast<Eigen::Index>(j), 0)));
    }
    std::sort(angles.begin(), angles.end());
    double expected = angles.front() + 2.0 * kPi - angles.back();
    for (std::size_t j = 1; j < m; ++j) expected = std::max(expected, angles[j] - angles[j - 1]);
    std::vector<std::int32_t> ids(m);
    std::iota(ids.begin(), ids.end(), 0);
    ASSERT_NEAR(largest_angular_gap(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), p, ids.data(), m), expected,
                kGapTol)
        << "trial " << trial;
  }
}

// ---------------------------------------------------------------- compute_penalties

struct Analysis {
  Shape shape;
  NeighborGraph graph;
  Eigen::VectorXd density;
  PointPenalties pen;
};

Analysis analyze(Shape s, int rings = 1, int k = 13, int threads = 0) {
  Analysis a;
  a.shape = std::move(s);
  KnnOptions ko;
  ko.k = k;
  a.graph = knn_graph(a.shape.cloud.points, ko);
  a.density = sampling_density(a.shape.cloud.points, a.graph);
  PenaltyOptions po;
  po.rings = rings;
  po.threads = threads;
  po.curvature_scale = CurvatureScale::Max;  // Eq. (4) as printed; Spacing is tested on its own
  a.pen = compute_penalties(a.shape.cloud.points, a.graph, a.density, po);
  return a;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

std::vector<double> select(const Eigen::VectorXd& values, const std::vector<std::size_t>& ids) {
  std::vector<double> out;
  for (const std::size_t i : ids) out.push_back(values[static_cast<Eigen::Index>(i)]);
  return out;
}

template <class Pred>
std::vector<std::size_t> points_where(const Points& p, Pred pred) {
  std::vector<std::size_t> ids;
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    if (pred(Eigen::Vector3d(p.row(i).transpose()))) ids.push_back(static_cast<std::size_t>(i));
  return ids;
}

void report(const std::string& what, const std::vector<double>& v) {
  std::cout << std::fixed << std::setprecision(3) << "  " << std::left << std::setw(34) << what
            << " n=" << std::setw(5) << v.size() << " q10=" << quantile(v, 0.1)
            << " median=" << quantile(v, 0.5) << " q90=" << quantile(v, 0.9) << "\n";
}

void expect_ranges(const PointPenalties& pen, Eigen::Index n) {
  ASSERT_EQ(pen.normal.rows(), n);
  ASSERT_EQ(pen.direction.rows(), n);
  for (const Eigen::VectorXd* v : {&pen.w_kappa, &pen.crease, &pen.border1, &pen.border2, &pen.corner}) {
    ASSERT_EQ(v->size(), n);
    EXPECT_GE(v->minCoeff(), 0.0);
    EXPECT_LE(v->maxCoeff(), 1.0);
  }
  EXPECT_GE(pen.curvature.minCoeff(), 0.0);
  if (pen.curvature.maxCoeff() > 0.0) {
    EXPECT_NEAR(pen.w_kappa.minCoeff(), 0.0, 1e-12);  // at the point of largest kappa, Eq. (4)
  } else {
    EXPECT_EQ(pen.w_kappa.minCoeff(), 1.0);  // flat: no curvature anywhere
  }
  EXPECT_LT((pen.normal.rowwise().norm().array() - 1.0).abs().maxCoeff(), 1e-9);
  EXPECT_LT((pen.direction.rowwise().norm().array() - 1.0).abs().maxCoeff(), 1e-9);
  EXPECT_LT(pen.normal.cwiseProduct(pen.direction).rowwise().sum().cwiseAbs().maxCoeff(), 1e-9);
}

/// Recomputes Eq. (1)-(8) for point i from scratch (BFS neighborhood,
/// Eigen's iterative solver) and compares with the library.
void expect_matches_reference(const Analysis& a, std::size_t i, int rings) {
  const Points& pts = a.shape.cloud.points;
  std::vector<std::int32_t> hood{static_cast<std::int32_t>(i)};
  std::vector<int> dist(a.graph.num_vertices(), -1);
  dist[i] = 0;
  for (std::size_t h = 0; h < hood.size(); ++h) {
    const auto v = static_cast<std::size_t>(hood[h]);
    if (dist[v] == rings) continue;
    for (const std::int32_t* w = a.graph.begin(v); w != a.graph.end(v); ++w)
      if (dist[static_cast<std::size_t>(*w)] < 0) {
        dist[static_cast<std::size_t>(*w)] = dist[v] + 1;
        hood.push_back(*w);
      }
  }
  const Eigen::Vector3d p = pts.row(static_cast<Eigen::Index>(i)).transpose();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const std::int32_t q : hood) c += pts.row(q).transpose();
  c /= static_cast<double>(hood.size());  // Eq. (1)
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (const std::int32_t q : hood) {
    const Eigen::Vector3d d = pts.row(q).transpose() - c;
    m += d * d.transpose();
  }
  m /= static_cast<double>(hood.size());  // Eq. (2)
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m);
  const Eigen::Vector3d l = es.eigenvalues().cwiseMax(0.0);
  const Eigen::Matrix3d e = es.eigenvectors();
  const auto ii = static_cast<Eigen::Index>(i);
  const double mu = a.density[ii];
  SCOPED_TRACE("point " + std::to_string(i));
  const double tol = 1e-7;
  if (l[1] - l[0] > 1e-3 * l[2]) {
    EXPECT_NEAR(a.pen.curvature[ii] * mu, 2.0 * std::abs(e.col(0).dot(p - c)) / mu, tol);  // Eq. (3)
  }
  EXPECT_NEAR(a.pen.crease[ii], std::max(l[1] - l[0], std::abs(l[2] - (l[0] + l[1]))) / l[2], tol);  // Eq. (5)
  // Eq. (6), raised where the centroid lies within a third of a half-disc's
  // offset 4R/(3 pi), R = 2 sqrt(l2), of p (docs/design.md#border-centroid).
  const Eigen::Vector3d shift = (c - p) - e.col(0) * e.col(0).dot(c - p);
  const double centered = std::clamp(1.0 - 3.0 * shift.norm() / (8.0 / (3.0 * kPi) * std::sqrt(l[2])), 0.0, 1.0);
  EXPECT_NEAR(a.pen.border1[ii], std::max(std::min(1.0, std::abs(l[2] - 2.0 * l[1]) / l[2]), centered), tol);
  EXPECT_NEAR(a.pen.corner[ii], (l[2] - l[0]) / l[2], tol);                // Eq. (8)
  // Vectors are the solver's columns (up to sign) when the values are apart.
  if (l[1] - l[0] > 1e-3 * l[2]) {
    EXPECT_NEAR(std::abs(a.pen.normal.row(ii).dot(e.col(0).transpose())), 1.0, 1e-6);
  }
  if (l[2] - l[1] > 1e-3 * l[2]) {
    EXPECT_NEAR(std::abs(a.pen.direction.row(ii).dot(e.col(2).transpose())), 1.0, 1e-6);
  }
  // Eq. (7) with the library's own gap function on the reference normal.
  const double beta = largest_angular_gap(p, e.col(0), pts, hood.data() + 1, hood.size() - 1);
  if (l[1] - l[0] > 1e-3 * l[2]) {
    EXPECT_NEAR(a.pen.border2[ii], 1.0 - beta / (2.0 * kPi), 1e-6);
  }
}

TEST(ComputePenalties, MatchesFormulasOnRandomPoints) {
  for (const int rings : {1, 2}) {
    SCOPED_TRACE(rings);
    const Analysis a = analyze(testing::sample_wedge(3000, 5, 120.0, 0.2), rings);
    expect_ranges(a.pen, 3000);
    for (std::size_t i = 0; i < 3000; i += 97) expect_matches_reference(a, i, rings);
  }
}

TEST(ComputePenalties, PlaneInterior) {
  const Analysis a = analyze(testing::sample_plane(4000, 11, 0.0, 2.0));
  expect_ranges(a.pen, 4000);
  const double m = 4.0 * a.shape.spacing;
  const auto interior = points_where(a.shape.cloud.points, [&](const Eigen::Vector3d& p) {
    return std::abs(p.x()) < 1.0 - m && std::abs(p.y()) < 1.0 - m;
  });
  const std::vector<double> crease = select(a.pen.crease, interior);
  const std::vector<double> border2 = select(a.pen.border2, interior);
  const std::vector<double> corner = select(a.pen.corner, interior);
  std::cout << "plane, interior points:\n";
  report("crease (5)", crease);
  report("border1 (6)", select(a.pen.border1, interior));
  report("border2 (7)", border2);
  report("corner (8)", corner);
  report("curvature * spacing", select(a.pen.curvature * a.shape.spacing, interior));
  // On a plane l0 = 0, so the crease penalty is max(l1, l2 - l1) / l2 >= 1/2.
  EXPECT_GE(quantile(crease, 0.0), 0.5 - 1e-9);
  EXPECT_GT(quantile(crease, 0.5), 0.58);
  EXPECT_GT(quantile(border2, 0.1), 0.65);
  EXPECT_GT(quantile(corner, 0.0), 1.0 - 1e-9);
  EXPECT_LT(a.pen.curvature.cwiseAbs().maxCoeff() * a.shape.spacing, 1e-9);
  for (const std::size_t i : interior) ASSERT_NEAR(std::abs(a.pen.normal(static_cast<Eigen::Index>(i), 2)), 1.0, 1e-9);
}

TEST(ComputePenalties, HalfPlaneBorder) {
  const Analysis a = analyze(testing::sample_half_plane(4000, 12, 0.0, 2.0));
  expect_ranges(a.pen, 4000);
  const double h = a.shape.spacing;
  const auto on_border = points_where(a.shape.cloud.points, [&](const Eigen::Vector3d& p) {
    return p.y() < 0.3 * h && std::abs(p.x()) < 1.0 - 4.0 * h;
  });
  const auto inside = points_where(a.shape.cloud.points, [&](const Eigen::Vector3d& p) {
    return p.y() > 4.0 * h && p.y() < 1.0 - 4.0 * h && std::abs(p.x()) < 1.0 - 4.0 * h;
  });
  const std::vector<double> b2_border = select(a.pen.border2, on_border);
  const std::vector<double> b2_inside = select(a.pen.border2, inside);
  std::cout << "half plane:\n";
  report("border2 (7), border points", b2_border);
  report("border2 (7), interior points", b2_inside);
  report("border1 (6), border points", select(a.pen.border1, on_border));
  report("border1 (6), interior points", select(a.pen.border1, inside));
  // The direction e2 at border points runs along the border (x axis).
  std::vector<double> along;
  for (const std::size_t i : on_border) along.push_back(std::abs(a.pen.direction(static_cast<Eigen::Index>(i), 0)));
  report("|e2 . x|, border points", along);
  ASSERT_GE(on_border.size(), 20u);
  EXPECT_LT(quantile(b2_border, 0.9), 0.6);
  EXPECT_GT(quantile(b2_inside, 0.1), 0.65);
  EXPECT_GT(quantile(along, 0.5), std::cos(20.0 * kPi / 180.0));
}

/// A 90-degree crease sampled uniformly: for a disc neighborhood centered on
/// the apex, Eq. (2) gives l = (0.035, 0.125, 0.25) R^2, so the crease
/// penalty is 0.36 and the corner penalty 0.86 (on the flat parts they are
/// >= 0.5 and 1). With k = 13 and one ring the neighborhoods are small and
/// skewed, so the measured values scatter around these.
TEST(ComputePenalties, RightAngleWedgeApex) {
  const Shape s = testing::sample_wedge(6000, 13, 90.0, 0.0, 2.0);
  const double h = s.spacing;
  // Distance from the apex line (x axis) and from the outer borders.
  const auto apex = points_where(s.cloud.points, [&](const Eigen::Vector3d& p) {
    return std::hypot(p.y(), p.z()) < 0.5 * h && std::abs(p.x()) < 1.0 - 4.0 * h;
  });
  const auto flat = points_where(s.cloud.points, [&](const Eigen::Vector3d& p) {
    const double t = std::hypot(p.y(), p.z());
    return t > 4.0 * h && t < 1.0 - 4.0 * h && std::abs(p.x()) < 1.0 - 4.0 * h;
  });
  ASSERT_GE(apex.size(), 20u);
  std::cout << "90-degree wedge:\n";
  for (const int rings : {1, 2}) {
    const Analysis a = analyze(s, rings);
    expect_ranges(a.pen, 6000);
    const std::string r = ", rings=" + std::to_string(rings);
    const std::vector<double> cr_apex = select(a.pen.crease, apex);
    const std::vector<double> cr_flat = select(a.pen.crease, flat);
    const std::vector<double> co_apex = select(a.pen.corner, apex);
    const std::vector<double> co_flat = select(a.pen.corner, flat);
    std::vector<double> angle;
    for (const std::size_t i : apex)
      angle.push_back(std::acos(std::min(1.0, std::abs(a.pen.direction(static_cast<Eigen::Index>(i), 0)))) * 180.0 / kPi);
    report("crease (5), apex" + r, cr_apex);
    report("crease (5), flat" + r, cr_flat);
    report("corner (8), apex" + r, co_apex);
    report("corner (8), flat" + r, co_flat);
    report("w_kappa (4), apex" + r, select(a.pen.w_kappa, apex));
    report("w_kappa (4), flat" + r, select(a.pen.w_kappa, flat));
    report("angle(e2, apex line) deg" + r, angle);
    EXPECT_LT(quantile(cr_apex, 0.5), quantile(cr_flat, 0.5) - (rings == 1 ? 0.1 : 0.2));
    EXPECT_LT(quantile(co_apex, 0.9), quantile(co_flat, 0.1) - 0.02);
    EXPECT_LT(quantile(angle, 0.5), rings == 1 ? 20.0 : 15.0);
    if (rings == 2) {
      EXPECT_LT(quantile(cr_apex, 0.9), quantile(cr_flat, 0.1));
      EXPECT_LT(quantile(angle, 0.9), 30.0);
    }
    EXPECT_LT(quantile(select(a.pen.w_kappa, apex), 0.5), quantile(select(a.pen.w_kappa, flat), 0.1));
  }
}

TEST(ComputePenalties, NoisyWedgeWithTwoRings) {
  const Shape s = testing::sample_wedge(6000, 14, 90.0, 0.2, 2.0);
  const double h = s.spacing;
  const auto apex = points_where(s.cloud.points, [&](const Eigen::Vector3d& p) {
    return std::hypot(p.y(), p.z()) < 0.5 * h && std::abs(p.x()) < 1.0 - 5.0 * h;
  });
  const auto flat = points_where(s.cloud.points, [&](const Eigen::Vector3d& p) {
    const double t = std::hypot(p.y(), p.z());
    return t > 5.0 * h && t < 1.0 - 5.0 * h && std::abs(p.x()) < 1.0 - 5.0 * h;
  });
  std::cout << "90-degree wedge, noise 0.2 spacing along the normal:\n";
  for (const int rings : {1, 2}) {
    const Analysis a = analyze(s, rings);
    const std::vector<double> cr_apex = select(a.pen.crease, apex);
    const std::vector<double> cr_flat = select(a.pen.crease, flat);
    report("crease, apex, rings=" + std::to_string(rings), cr_apex);
    report("crease, flat, rings=" + std::to_string(rings), cr_flat);
    if (rings == 2) { EXPECT_LT(quantile(cr_apex, 0.5), quantile(cr_flat, 0.5) - 0.2); }
  }
}

/// At a cube corner the three faces give, for a ball neighborhood centered
/// on the corner, l = (0.033, 0.114, 0.114) R^2: corner penalty (8) 0.71,
/// against 0.86 on a crease and 1 on a face. So the corner penalty is the
/// smallest at the corner, but not near 0. The exact corner point is added
/// to each cloud so that its neighborhood is centered.
TEST(ComputePenalties, CubeCorner) {
  std::cout << "cube corner (exact corner point added):\n";
  for (const int rings : {1, 2}) {
    std::vector<double> at_corner, co_crease, co_faces;
    for (std::uint64_t seed = 15; seed < 20; ++seed) {
      Shape s = testing::sample_cube_corner(3000, seed, 0.0, 1.0);
      s.cloud.points.conservativeResize(3001, 3);
      s.cloud.points.row(3000).setZero();
      const double h = s.spacing;
      auto sorted_abs = [](const Eigen::Vector3d& p) {
        std::array<double, 3> v{std::abs(p.x()), std::abs(p.y()), std::abs(p.z())};
        std::sort(v.begin(), v.end());  // v[0] = 0 on a face; v[1]: distance to the nearest crease
        return v;
      };
      const auto crease = points_where(s.cloud.points, [&](const Eigen::Vector3d& p) {
        const auto v = sorted_abs(p);
        return v[1] < 0.5 * h && v[2] > 4.0 * h && v[2] < 1.0 - 4.0 * h;
      });
      const auto faces = points_where(s.cloud.points, [&](const Eigen::Vector3d& p) {
        const auto v = sorted_abs(p);
        return v[1] > 4.0 * h && v[2] < 1.0 - 4.0 * h;
      });
      const Analysis a = analyze(std::move(s), rings);
      expect_ranges(a.pen, 3001);
      at_corner.push_back(a.pen.corner[3000]);
      for (const double v : select(a.pen.corner, crease)) co_crease.push_back(v);
      for (const double v : select(a.pen.corner, faces)) co_faces.push_back(v);
    }
    const std::string r = ", rings=" + std::to_string(rings);
    report("corner (8), at the corner" + r, at_corner);
    report("corner (8), crease points" + r, co_crease);
    report("corner (8), face points" + r, co_faces);
    EXPECT_LT(quantile(at_corner, 0.5), quantile(co_crease, 0.5) - 0.03);
    EXPECT_LT(quantile(at_corner, 0.5), 0.85);
    EXPECT_LT(quantile(co_crease, 0.9), quantile(co_faces, 0.1));
  }
}

TEST(ComputePenalties, SphereCurvatureScalesInversely) {
  const Analysis a = analyze(testing::sample_sphere(5000, 16, 0.0, 1.0));
  const Analysis b = analyze(testing::sample_sphere(5000, 16, 0.0, 2.0));  // exactly 2x the points
  expect_ranges(a.pen, 5000);
  std::vector<double> kappa(a.pen.curvature.data(), a.pen.curvature.data() + a.pen.curvature.size());
  std::cout << "sphere of radius 1:\n";
  report("curvature (3) * R", kappa);
  EXPECT_GT(quantile(kappa, 0.5), 0.5);
  EXPECT_LT(quantile(kappa, 0.5), 2.0);
  // Scaling by 2 is exact in floating point: dimensionless values agree,
  // kappa halves.
  EXPECT_LT((b.pen.curvature * 2.0 - a.pen.curvature).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((b.pen.crease - a.pen.crease).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((b.pen.border2 - a.pen.border2).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((b.pen.corner - a.pen.corner).cwiseAbs().maxCoeff(), 1e-9);
}

/// A spacing whose square underflows leaves kappa finite (found by
/// fuzz_extract: 0 / 0). The median mu is about 1e-160 here; the copies of
/// a point have mu 0, floored to 1e-3 of the median, whose square is 0.
TEST(ComputePenalties, TinySpacingStaysFinite) {
  Shape s = testing::sample_sphere(2000, 17);
  Points& p = s.cloud.points;
  p *= std::ldexp(1.0, -526);
  const Eigen::Index n = p.rows();
  p.conservativeResize(n + 20, 3);
  for (Eigen::Index i = n; i < n + 20; ++i) p.row(i) = p.row(0);
  const Analysis a = analyze(std::move(s));
  EXPECT_TRUE(a.pen.curvature.allFinite());
  expect_ranges(a.pen, n + 20);
}

// The scale-free curvature penalty: 1 - min(1, kappa mu / ref). A smooth
// sphere keeps it high everywhere; Eq. (4) would put its minimum at 0.
TEST(ComputePenalties, SpacingCurvatureScaleOnSphereAndCube) {
  for (const bool sphere : {true, false}) {
    const Shape s = sphere ? testing::sample_sphere(5000, 16) : testing::sample_cube_surface(8000, 16);
    const NeighborGraph g = knn_graph(s.cloud.points);
    const Eigen::VectorXd mu = sampling_density(s.cloud.points, g);
    PenaltyOptions po;
    po.rings = 2;
    ASSERT_EQ(po.curvature_scale, CurvatureScale::Spacing);
    const PointPenalties pen = compute_penalties(s.cloud.points, g, mu, po);
    for (Eigen::Index i = 0; i < pen.w_kappa.size(); ++i)
      ASSERT_NEAR(pen.w_kappa[i], std::clamp(1.0 - pen.curvature[i] * mu[i] / po.kappa_mu_ref, 0.0, 1.0), 1e-12);
    std::cout << (sphere ? "sphere" : "cube") << ": w_kappa min " << pen.w_kappa.minCoeff() << "\n";
    if (sphere) EXPECT_GT(pen.w_kappa.minCoeff(), 0.4);
    else EXPECT_LT(pen.w_kappa.minCoeff(), 0.2);  // points on the cube's edges
  }
}

TEST(ComputePenalties, IndependentOfThreads) {
  const Shape s = testing::sample_cube_surface(6000, 17, 0.1);
  const Analysis a = analyze(s, 2, 13, 1);
  const Analysis b = analyze(s, 2, 13, 2);
  EXPECT_TRUE(a.pen.normal == b.pen.normal);
  EXPECT_TRUE(a.pen.direction == b.pen.direction);
  EXPECT_TRUE(a.pen.curvature == b.pen.curvature);
  EXPECT_TRUE(a.pen.w_kappa == b.pen.w_kappa);
  EXPECT_TRUE(a.pen.crease == b.pen.crease);
  EXPECT_TRUE(a.pen.border1 == b.pen.border1);
  EXPECT_TRUE(a.pen.border2 == b.pen.border2);
  EXPECT_TRUE(a.pen.corner == b.pen.corner);
}

TEST(ComputePenalties, InvalidArgumentsThrow) {
  const Shape s = testing::sample_plane(200, 1);
  const NeighborGraph g = knn_graph(s.cloud.points);
  const Eigen::VectorXd mu = sampling_density(s.cloud.points, g);
  PenaltyOptions bad;
  bad.rings = 0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  EXPECT_THROW(compute_penalties(s.cloud.points, g, mu, bad), std::invalid_argument);
  EXPECT_THROW(compute_penalties(s.cloud.points, g, mu.head(199)), std::invalid_argument);
}

}  // namespace
}  // namespace featline
