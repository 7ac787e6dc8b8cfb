/// @file test_patches.cpp
/// Quadratic side patches and their intersection (recovery/patches.h), and
/// the curved-side step of recovery on shapes whose creases border curved
/// faces.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <vector>

#include "featline/extract.h"
#include "geometry/plane.h"
#include "geometry/quadratic_patch.h"
#include "metrics.h"
#include "shapes.h"

namespace featline {
namespace {

using testing::Rng;

Points to_points(const std::vector<Eigen::Vector3d>& v) {
  Points p(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) p.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  return p;
}

std::vector<std::int32_t> iota_ids(std::size_t n) {
  std::vector<std::int32_t> ids(n);
  for (std::size_t i = 0; i < n; ++i) ids[i] = static_cast<std::int32_t>(i);
  return ids;
}

TEST(QuadraticPatch, ExactQuadraticIsRecovered) {
  Rng rng(1);
  Eigen::Matrix<double, 6, 1> c;
  c << 0.01, 0.2, -0.1, 0.3, -0.2, 0.5;
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 60; ++i) {
    const double a = rng.uniform(-0.5, 0.5), b = rng.uniform(0.0, 0.5);
    v.emplace_back(a, b, c[0] + c[1] * a + c[2] * b + c[3] * a * a + c[4] * a * b + c[5] * b * b);
  }
  const Points p = to_points(v);
  const auto ids = iota_ids(v.size());
  Plane plane;  // z = 0
  QuadraticPatch q;
  ASSERT_TRUE(
      fit_quadratic_patch(p, ids.data(), ids.size(), plane, Eigen::Vector3d(0, 0, 0.3), Eigen::Vector3d(2, 0, 0.1), q));
  EXPECT_NEAR(q.u.x(), 1.0, 1e-12);
  EXPECT_NEAR(q.w.y(), 1.0, 1e-12);
  EXPECT_NEAR(q.origin.norm(), 0.0, 1e-12);  // the projection of the origin onto the plane
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(q.c[k], c[k], 1e-9) << "coefficient " << k;
  EXPECT_LT(q.rms, 1e-10);
  for (const auto& x : v) EXPECT_NEAR(q.value(x), 0.0, 1e-10);
}

// Weights: 2 counts like two copies of a point, 0 like no point; with a
// far outlier at weight 0 the patch is the exact quadratic again.
TEST(QuadraticPatch, WeightsCountLikeRepeatedPoints) {
  Rng rng(2);
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 80; ++i) {
    const double a = rng.uniform(-0.5, 0.5), b = rng.uniform(0.0, 0.5);
    v.emplace_back(a, b, 0.2 * a * a - 0.1 * a * b + 0.3 * b * b + 0.01 * rng.normal());
  }
  v.emplace_back(0.1, 0.2, 3.0);  // far off the surface
  const Points p = to_points(v);
  const auto ids = iota_ids(v.size());
  std::vector<double> w(v.size());
  std::vector<std::int32_t> repeated;
  for (std::size_t i = 0; i < v.size(); ++i) {
    w[i] = i + 1 == v.size() ? 0.0 : (i % 3 == 0 ? 2.0 : 1.0);
    for (int r = 0; r < static_cast<int>(w[i]); ++r) repeated.push_back(static_cast<std::int32_t>(i));
  }
  const Eigen::Vector3d origin(0, 0, 0.1), dir(1, 0.1, 0);
  QuadraticPatch qw, qr;
  ASSERT_TRUE(fit_quadratic_patch(p, ids.data(), ids.size(), Plane{}, origin, dir, qw, w.data()));
  ASSERT_TRUE(fit_quadratic_patch(p, repeated.data(), repeated.size(), Plane{}, origin, dir, qr));
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(qw.c[k], qr.c[k], 1e-9) << "coefficient " << k;
  EXPECT_NEAR(qw.rms, qr.rms, 1e-12);
  EXPECT_LT(qw.rms, 0.02);
  // Fewer than 12 points of positive weight: no patch.
  std::vector<double> few(v.size(), 0.0);
  for (int i = 0; i < 11; ++i) few[static_cast<std::size_t>(7 * i)] = 1.0;
  EXPECT_FALSE(fit_quadratic_patch(p, ids.data(), ids.size(), Plane{}, origin, dir, qw, few.data()));
}

TEST(QuadraticPatch, ProjectionAndCurvaturesOfASphereCap) {
  // The cap of a sphere of radius 4 about its lowest point.
  const double R = 4.0;
  Rng rng(4);
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 200; ++i) {
    const double a = rng.uniform(-0.3, 0.3), b = rng.uniform(-0.3, 0.3);
    v.emplace_back(a, b, R - std::sqrt(R * R - a * a - b * b));
  }
  const Points p = to_points(v);
  const auto ids = iota_ids(v.size());
  QuadraticPatch q;
  ASSERT_TRUE(
      fit_quadratic_patch(p, ids.data(), ids.size(), Plane{}, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), q));
  const Eigen::Vector2d k = q.principal_curvatures();
  EXPECT_NEAR(k[0], 1.0 / R, 2e-3);
  EXPECT_NEAR(k[1], 1.0 / R, 2e-3);
  const Eigen::Vector3d x = q.project(Eigen::Vector3d(0.1, -0.2, 5.0));
  EXPECT_NEAR(x.x(), 0.1, 1e-12);
  EXPECT_NEAR(x.y(), -0.2, 1e-12);
  EXPECT_NEAR(x.z(), R - std::sqrt(R * R - 0.05), 1e-4);
  // A cylinder: curvatures 0 and 1 / R, in either order of the axes.
  v.clear();
  for (int i = 0; i < 200; ++i) {
    const double a = rng.uniform(-0.3, 0.3), b = rng.uniform(-0.3, 0.3);
    v.emplace_back(a, b, R - std::sqrt(R * R - b * b));
  }
  const Points pc = to_points(v);
  ASSERT_TRUE(
      fit_quadratic_patch(pc, ids.data(), ids.size(), Plane{}, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 1, 0), q));
  const Eigen::Vector2d kc = q.principal_curvatures();
  EXPECT_NEAR(kc[0], 0.0, 2e-3);
  EXPECT_NEAR(kc[1], 1.0 / R, 2e-3);
}

TEST(QuadraticPatch, PlaneGivesNoQuadraticTerms) {
  Rng rng(2);
  const Eigen::Vector3d n = Eigen::Vector3d(1, 2, 3).normalized();
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  Plane plane;
  plane.normal = n;
  plane.offset = 0.7;
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 40; ++i) v.push_back(0.7 * n + rng.uniform(-1, 1) * e1 + rng.uniform(-1, 1) * e2);
  const Points p = to_points(v);
  const auto ids = iota_ids(v.size());
  QuadraticPatch q;
  ASSERT_TRUE(fit_quadratic_patch(p, ids.data(), ids.size(), plane, Eigen::Vector3d(1, 1, 1), e1, q));
  EXPECT_LT(q.c.cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT(q.rms, 1e-12);
  EXPECT_NEAR(q.gradient(Eigen::Vector3d(3, -2, 5)).dot(n), 1.0, 1e-10);
}

TEST(QuadraticPatch, TooFewOrDegeneratePointsFail) {
  Plane plane;
  QuadraticPatch q;
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 11; ++i) v.emplace_back(0.1 * i, 0.05 * (i % 3), 0.0);
  Points p = to_points(v);
  auto ids = iota_ids(v.size());
  EXPECT_FALSE(
      fit_quadratic_patch(p, ids.data(), ids.size(), plane, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), q));
  v.clear();
  for (int i = 0; i < 30; ++i) v.emplace_back(0.1 * i, 0.0, 0.0);  // collinear
  p = to_points(v);
  ids = iota_ids(v.size());
  EXPECT_FALSE(
      fit_quadratic_patch(p, ids.data(), ids.size(), plane, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), q));
  v.clear();
  for (int i = 0; i < 30; ++i) v.emplace_back(0.1 * (i % 6), 0.1 * (i / 6), 0.0);
  p = to_points(v);
  ids = iota_ids(v.size());
  // The crease direction along the plane's normal has no projection.
  EXPECT_FALSE(
      fit_quadratic_patch(p, ids.data(), ids.size(), plane, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), q));
}

// A cylinder of radius R (axis along x, touching the plane z = 0 along the
// x axis, side y > 0) meets the plane y = 0 (side z < 0) along the x axis.
// The plane fitted to the cylinder side is off the crease; the patches meet
// on it.
TEST(QuadraticPatch, CylinderMeetsPlaneOnTheCrease) {
  Rng rng(3);
  const double R = 10.0, h = 1.0;  // radius 10 spacings, neighborhood 5 spacings
  std::vector<Eigen::Vector3d> cyl, flat;
  for (int i = 0; i < 80; ++i) {
    const double a = rng.uniform(-5 * h, 5 * h), y = rng.uniform(0.0, 5 * h);
    cyl.emplace_back(a, y, R - std::sqrt(R * R - y * y));
    flat.emplace_back(rng.uniform(-5 * h, 5 * h), 0.0, -rng.uniform(0.0, 5 * h));
  }
  const Points pa = to_points(cyl), pb = to_points(flat);
  const auto ids = iota_ids(80);
  Plane plane_a, plane_b;
  ASSERT_TRUE(fit_plane(pa, ids.data(), ids.size(), plane_a));
  ASSERT_TRUE(fit_plane(pb, ids.data(), ids.size(), plane_b));
  Eigen::Vector3d line_point, dir;
  ASSERT_TRUE(intersect_planes(plane_a, plane_b, Eigen::Vector3d::Zero(), line_point, dir, 0.3));
  const double plane_error = std::hypot(line_point.y(), line_point.z());
  QuadraticPatch qa, qb;
  ASSERT_TRUE(fit_quadratic_patch(pa, ids.data(), ids.size(), plane_a, line_point, dir, qa));
  ASSERT_TRUE(fit_quadratic_patch(pb, ids.data(), ids.size(), plane_b, line_point, dir, qb));
  Eigen::Vector3d x;
  ASSERT_TRUE(intersect_patches(qa, qb, line_point, dir, 2.0 * h, 0.3, x));
  const double patch_error = std::hypot(x.y(), x.z());
  std::cout << "cylinder meets plane: crease error " << plane_error / h << " spacings from the planes, "
            << patch_error / h << " from the patches\n";
  EXPECT_GT(plane_error, 0.05 * h);
  EXPECT_LT(patch_error, 0.02 * h);
  EXPECT_NEAR((x - line_point).dot(dir), 0.0, 1e-9);  // stays in the plane normal to the line
}

TEST(QuadraticPatch, ParallelPatchesDoNotMeet) {
  QuadraticPatch a, b;
  b.origin = Eigen::Vector3d(0, 0, 1);  // z = 0 and z = 1
  Eigen::Vector3d x;
  EXPECT_FALSE(intersect_patches(a, b, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), 5.0, 0.3, x));
  b.origin.setZero();
  b.n = Eigen::Vector3d(0, std::sin(0.1), std::cos(0.1));  // 0.1 rad apart: under the minimum angle
  b.w = b.n.cross(b.u);
  EXPECT_FALSE(intersect_patches(a, b, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), 5.0, 0.3, x));
}

// End to end: the closed cylinder's two crease loops border its curved
// side; on clean samples the curved-side step puts them on the true
// circles, and it leaves the cube, whose faces are planes, as it was.
TEST(CurvedSides, CylinderLoopsCloserAndCubeUnchanged) {
  for (const double noise : {0.0, 0.2}) {
    SCOPED_TRACE(noise);
    const testing::Shape s = testing::sample_closed_cylinder(40000, 4, noise, 1.0, 2.0);
    ExtractOptions on, off;
    off.tuning.curved = false;
    on.tuning.line_window = off.tuning.line_window = 0;  // the patches alone
    const FeatureResult a = extract_features(s.cloud, on);
    const FeatureResult b = extract_features(s.cloud, off);
    const double mu = a.mean_density;
    const testing::RecoveryQuality qa = testing::recovery_quality(s, a, 1.5 * mu);
    const testing::RecoveryQuality qb = testing::recovery_quality(s, b, 1.5 * mu);
    std::cout << "closed cylinder, noise " << noise << ": recovered line RMS " << qa.rms_recovered / mu
              << " mu with curved sides, " << qb.rms_recovered / mu << " with planes ("
              << a.recovery.stats.wedges_curved << " points on patches)\n";
    ASSERT_GT(qa.measured, qa.vertices / 2);
    if (noise == 0.0) {
      EXPECT_GT(a.recovery.stats.wedges_curved, qa.measured / 2);
      EXPECT_LT(qa.rms_recovered, 0.1 * qb.rms_recovered);
      EXPECT_LT(qa.rms_recovered, 0.01 * mu);
    } else {
      // The offset of the planes (0.08 mu) is below what the noise lets the
      // F test see: most sides keep their planes, and nothing gets worse.
      EXPECT_LE(qa.rms_recovered, qb.rms_recovered + 0.005 * mu);
    }
    // Every vertex, none left out (seeds 1-5: 0.006-0.007 mu clean, 0.074-0.085 mu with noise).
    std::cout << "  over all " << qa.vertices << " vertices: " << qa.rms_recovered_all / mu << " mu\n";
    EXPECT_LT(qa.rms_recovered_all / mu, noise == 0.0 ? 0.012 : 0.12);
  }
  const testing::Shape c = testing::sample_cube_surface(30000, 5, 0.2);
  ExtractOptions on, off;
  off.tuning.curved = false;
  const FeatureResult a = extract_features(c.cloud, on);
  const FeatureResult b = extract_features(c.cloud, off);
  const double mu = a.mean_density;
  const testing::RecoveryQuality qc = testing::recovery_quality(c, a, 1.5 * mu);
  const double ra = qc.rms_recovered;
  const double rb = testing::recovery_quality(c, b, 1.5 * mu).rms_recovered;
  std::cout << "cube, noise 0.2: " << a.recovery.stats.wedges_curved << " points on patches; RMS " << ra / mu
            << " against " << rb / mu << " mu\n";
  EXPECT_LT(a.recovery.stats.wedges_curved, a.recovery.stats.wedges / 20);
  EXPECT_NEAR(ra, rb, 0.01 * mu);
  // Every vertex of the cube (seeds 1-5: 0.059-0.067 mu).
  EXPECT_LT(qc.rms_recovered_all / mu, 0.1);
}

}  // namespace
}  // namespace featline
