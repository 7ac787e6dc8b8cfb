/// @file test_corners.cpp
/// The corner point of a junction by the quadric error metric (paper Sec. 4.2).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "recover/corners.h"
#include "recover/wedges.h"
#include "shapes.h"

namespace featline {
namespace {

using testing::Rng;

Plane plane_through(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
  Plane p;
  p.normal = normal.normalized();
  p.offset = p.normal.dot(point);
  return p;
}

Eigen::Vector3d random_point(Rng& rng, double extent) {
  return Eigen::Vector3d(rng.uniform(-extent, extent), rng.uniform(-extent, extent), rng.uniform(-extent, extent));
}

/// k unit normals, the first three at least ~35 degrees from each other's
/// plane (|det| > 0.3), so that the corner is well-conditioned.
std::vector<Eigen::Vector3d> spread_normals(Rng& rng, int k) {
  std::vector<Eigen::Vector3d> n;
  do {
    n = {rng.unit_vector(), rng.unit_vector(), rng.unit_vector()};
  } while (std::abs(n[0].cross(n[1]).dot(n[2])) < 0.3);
  while (static_cast<int>(n.size()) < k) n.push_back(rng.unit_vector());
  return n;
}

TEST(QuadricCorner, ExactPlanesGiveTheExactCorner) {
  Rng rng(1);
  for (int t = 0; t < 500; ++t) {
    const int k = 3 + static_cast<int>(rng.index(5));
    const Eigen::Vector3d corner = random_point(rng, 10);
    std::vector<Plane> planes;
    for (const Eigen::Vector3d& n : spread_normals(rng, k)) planes.push_back(plane_through(corner, n));
    const Eigen::Vector3d reference = corner + random_point(rng, 1);
    const CornerFit fit = quadric_corner(planes, reference);
    SCOPED_TRACE("trial " + std::to_string(t) + ", k = " + std::to_string(k));
    EXPECT_EQ(fit.rank, 3);
    EXPECT_LE((fit.position - corner).norm(), 1e-9);
    EXPECT_LE(fit.rms, 1e-9);
    if (HasFailure()) return;
  }
  // A cube corner.
  const std::vector<Plane> cube = {plane_through({1, 1, 1}, Eigen::Vector3d::UnitX()),
                                   plane_through({1, 1, 1}, Eigen::Vector3d::UnitY()),
                                   plane_through({1, 1, 1}, -Eigen::Vector3d::UnitZ())};
  const CornerFit fit = quadric_corner(cube, Eigen::Vector3d(0.9, 1.2, 0.8));
  EXPECT_EQ(fit.rank, 3);
  EXPECT_LE((fit.position - Eigen::Vector3d(1, 1, 1)).norm(), 1e-15);
  EXPECT_LE(fit.rms, 1e-15);
}

TEST(QuadricCorner, NoisyPlanesWithinTheNoise) {
  Rng rng(2);
  const double sigma = 1e-3;
  for (int t = 0; t < 200; ++t) {
    const Eigen::Vector3d corner = random_point(rng, 10);
    // Three nearly orthogonal faces plus three more; offsets and normals noisy.
    const Eigen::Matrix3d r = testing::random_rotation(1000 + t);
    std::vector<Eigen::Vector3d> normals = {r.col(0),          r.col(1),          r.col(2),
                                            rng.unit_vector(), rng.unit_vector(), rng.unit_vector()};
    std::vector<Plane> planes;
    for (Eigen::Vector3d n : normals) {
      n = (n + sigma * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal())).normalized();
      Plane p = plane_through(corner, n);
      p.offset += sigma * rng.normal();
      planes.push_back(p);
    }
    const CornerFit fit = quadric_corner(planes, corner + random_point(rng, 0.5));
    EXPECT_EQ(fit.rank, 3);
    // Normal noise sigma moves each plane by ~ sigma at unit distance; the
    // corner's error is a few sigma.
    EXPECT_LE((fit.position - corner).norm(), 6 * sigma);
    EXPECT_LE(fit.rms, 4 * sigma);
    EXPECT_GT(fit.rms, 0.0);
  }
}

TEST(QuadricCorner, TwoPlanesGiveTheLinePointClosestToReference) {
  Rng rng(3);
  for (int t = 0; t < 200; ++t) {
    const Eigen::Vector3d p0 = random_point(rng, 5);
    std::vector<Plane> planes = {plane_through(p0, rng.unit_vector()), plane_through(p0, rng.unit_vector())};
    const Eigen::Vector3d reference = random_point(rng, 5);
    Eigen::Vector3d point, direction;
    if (!intersect_planes(planes[0], planes[1], reference, point, direction, 0.1)) continue;
    const CornerFit fit = quadric_corner(planes, reference);
    EXPECT_EQ(fit.rank, 2);
    EXPECT_LE((fit.position - point).norm(), 1e-10);
    EXPECT_LE(fit.rms, 1e-10);
    // Closest: the offset from reference is orthogonal to the line.
    EXPECT_NEAR((fit.position - reference).dot(direction), 0.0, 1e-10);
    // Several planes through one line behave the same way.
    const Eigen::Vector3d third_normal = planes[0].normal + 0.7 * planes[1].normal;
    planes.push_back(plane_through(p0, third_normal));
    const CornerFit fit3 = quadric_corner(planes, reference);
    EXPECT_EQ(fit3.rank, 2);
    EXPECT_LE((fit3.position - point).norm(), 1e-10);
    if (HasFailure()) return;
  }
}

TEST(QuadricCorner, OnePlaneProjectsTheReference) {
  Rng rng(4);
  for (int t = 0; t < 100; ++t) {
    const Plane p = plane_through(random_point(rng, 5), rng.unit_vector());
    const Eigen::Vector3d reference = random_point(rng, 5);
    const CornerFit fit = quadric_corner({p}, reference);
    EXPECT_EQ(fit.rank, 1);
    EXPECT_LE((fit.position - (reference - p.signed_distance(reference) * p.normal)).norm(), 1e-13);
    EXPECT_LE(fit.rms, 1e-13);
    // The same plane twice, with weights.
    const std::vector<double> w = {0.3, 2.0};
    const CornerFit fit2 = quadric_corner({p, p}, reference, &w);
    EXPECT_EQ(fit2.rank, 1);
    EXPECT_LE((fit2.position - fit.position).norm(), 1e-13);
  }
}

TEST(QuadricCorner, NoPlanesOrZeroWeightsKeepTheReference) {
  const Eigen::Vector3d reference(1, 2, 3);
  CornerFit fit = quadric_corner({}, reference);
  EXPECT_EQ(fit.rank, 0);
  EXPECT_EQ(fit.position, reference);
  EXPECT_EQ(fit.rms, 0.0);
  const std::vector<Plane> planes = {plane_through({0, 0, 0}, {1, 0, 0}), plane_through({0, 0, 0}, {0, 1, 0})};
  const std::vector<double> zero = {0.0, 0.0};
  fit = quadric_corner(planes, reference, &zero);
  EXPECT_EQ(fit.rank, 0);
  EXPECT_EQ(fit.position, reference);
  EXPECT_TRUE(std::isfinite(fit.rms));
  const std::vector<double> one = {1.0};
  EXPECT_THROW(quadric_corner(planes, reference, &one), std::invalid_argument);
}

TEST(QuadricCorner, WeightsOrderAndTranslation) {
  Rng rng(5);
  const Eigen::Vector3d corner(0.5, -1, 2);
  std::vector<Plane> planes;
  for (const Eigen::Vector3d& n : spread_normals(rng, 4)) planes.push_back(plane_through(corner, n));
  // A wrong plane with zero weight is ignored.
  planes.push_back(plane_through(corner + Eigen::Vector3d(3, 3, 3), rng.unit_vector()));
  std::vector<double> w = {1.0, 2.0, 0.5, 1.5, 0.0};
  const Eigen::Vector3d reference(0, 0, 0);
  const CornerFit fit = quadric_corner(planes, reference, &w);
  EXPECT_EQ(fit.rank, 3);
  EXPECT_LE((fit.position - corner).norm(), 1e-12);
  // With the wrong plane weighted in, the planes' order does not matter.
  w.back() = 1.0;
  const CornerFit a = quadric_corner(planes, reference, &w);
  std::vector<Plane> reversed(planes.rbegin(), planes.rend());
  std::vector<double> w_reversed(w.rbegin(), w.rend());
  const CornerFit b = quadric_corner(reversed, reference, &w_reversed);
  EXPECT_LE((a.position - b.position).norm(), 1e-12);
  EXPECT_NEAR(a.rms, b.rms, 1e-12);
  EXPECT_GT(a.rms, 0.1);
  // Translating planes and reference translates the result.
  const Eigen::Vector3d shift(10, -20, 30);
  std::vector<Plane> moved = planes;
  for (Plane& p : moved) p.offset += p.normal.dot(shift);
  const CornerFit c = quadric_corner(moved, reference + shift, &w);
  EXPECT_LE((c.position - (a.position + shift)).norm(), 1e-10);
  EXPECT_NEAR(c.rms, a.rms, 1e-10);
}

}  // namespace
}  // namespace featline
