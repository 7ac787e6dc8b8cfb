/// @file test_recovery_guard.cpp
/// The final guard of the feature recovery (recover/guard.cpp): recovered
/// strip vertices thrown off their neighbors' line, and corners thrown far
/// from their junction point, fall back to a safe position, the lines stay
/// consistent with the corners, and good recoveries are left alone.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "featline/extract.h"
#include "metrics.h"
#include "recover/context.h"
#include "recover/steps.h"
#include "shapes.h"

namespace featline {
namespace {

using recover::Context;
using recover::JunctionPlaces;

/// Three straight crease strips of `m` vertices about 1 apart along +x, +y
/// and +z from a junction at the origin, their detected points zig-zagging
/// 0.4 off the crease (mu = 1 everywhere), recovered exactly onto it.
struct Star {
  static constexpr std::size_t m = 16;
  Points points;
  NeighborGraph graph;
  Eigen::VectorXd density;
  std::vector<Strip> strips;
  std::vector<std::uint8_t> labels;
  RecoveryOptions opt;

  Star() {
    const std::size_t n = 1 + 3 * (m - 1);
    points.resize(static_cast<Eigen::Index>(n), 3);
    points.row(0) = Eigen::RowVector3d(0.3, -0.2, 0.1);  // the detected junction point
    labels.assign(n, kLabelCrease);
    labels[0] |= kLabelJunction;
    for (int axis = 0; axis < 3; ++axis) {
      Strip st;
      st.vertices.push_back(0);
      for (std::size_t i = 1; i < m; ++i) {
        const auto id = static_cast<std::int32_t>(1 + static_cast<std::size_t>(axis) * (m - 1) + (i - 1));
        Eigen::Vector3d x = crease(axis, i);
        x[(axis + 1) % 3] += (i % 2 == 0 ? 0.4 : -0.4);
        points.row(id) = x.transpose();
        st.vertices.push_back(id);
      }
      strips.push_back(st);
    }
    density = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(n));
    opt.noise = 0.1;
  }
  static Eigen::Vector3d crease(int axis, std::size_t i) {
    return Eigen::Vector3d::Unit(axis) * static_cast<double>(i);
  }
};

/// The state the guard sees at the end of a recovery of Star: every strip
/// vertex on its crease (spline positions too), the junction fitted at the
/// true corner.
struct Recovered {
  Context ctx;
  JunctionPlaces places;
  RecoveryResult out;

  explicit Recovered(const Star& s) : ctx(s.points, s.graph, s.density, s.strips, s.labels, s.opt, 1) {
    for (std::size_t k = 0; k < s.strips.size(); ++k) {
      recover::StripWork& w = ctx.work[k];
      w.crease = true;
      w.v.resize(Star::m);
      w.recovered.resize(Star::m);
      for (std::size_t i = 0; i < Star::m; ++i) {
        w.v[i].smooth = Star::crease(static_cast<int>(k), i);
        w.recovered[i] = w.v[i].smooth;
      }
    }
    recover::JunctionWork jn;
    jn.point = 0;
    jn.fitted = true;
    jn.corner = Eigen::Vector3d::Zero();
    jn.radius = 4.0;
    for (std::size_t k = 0; k < s.strips.size(); ++k) jn.incident.emplace_back(static_cast<std::int32_t>(k), true);
    ctx.jw.push_back(jn);
    places.index[0] = 0;
    places.position.push_back(jn.corner);
    out.positions = s.points;
    out.corners.push_back(jn.corner);
    out.corner_planes.emplace_back();
    out.split_corners.emplace_back();
    out.passing_points.emplace_back();
  }
  void guard_and_gather() {
    recover::guard_positions(ctx, places, out);
    recover::gather_lines(ctx, places, out);
  }
};

double distance_to_crease(int axis, const Eigen::Vector3d& x) {
  Eigen::Vector3d off = x;
  off[axis] = 0;
  return off.norm();
}

TEST(RecoveryGuard, GoodRecoveryIsKept) {
  const Star s;
  Recovered r(s);
  r.guard_and_gather();
  EXPECT_EQ(r.out.stats.rejected, 0u);
  EXPECT_EQ(r.out.stats.corners_rejected, 0u);
  for (int axis = 0; axis < 3; ++axis)
    for (std::size_t i = 0; i < Star::m; ++i)
      EXPECT_LT((r.out.lines[static_cast<std::size_t>(axis)].row(static_cast<Eigen::Index>(i)).transpose() -
                 Star::crease(axis, i))
                    .norm(),
                1e-12);
}

TEST(RecoveryGuard, ThrownVerticesFallBack) {
  const Star s;
  Recovered r(s);
  // Vertex 6 of the x strip thrown 3 mu off the crease (within max_move of
  // its detected point), its spline position on the crease: back to that.
  r.ctx.work[0].recovered[6] += Eigen::Vector3d(0, 3.0, 0);
  // Vertex 10 of the y strip thrown 2.5 mu, its spline position too: back
  // to its detected point, 0.4 mu off.
  r.ctx.work[1].recovered[10] += Eigen::Vector3d(0, 0, 2.5);
  r.ctx.work[1].v[10].smooth = r.ctx.work[1].recovered[10];
  r.guard_and_gather();
  EXPECT_EQ(r.out.stats.rejected, 2u);
  EXPECT_EQ(r.out.stats.corners_rejected, 0u);
  double worst = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const Points& line = r.out.lines[static_cast<std::size_t>(axis)];
    for (Eigen::Index i = 0; i < line.rows(); ++i)
      worst = std::max(worst, distance_to_crease(axis, line.row(i).transpose()));
  }
  EXPECT_LE(worst, 0.4 + 1e-12);  // the detected zig-zag, not the throws
  EXPECT_LT((r.out.lines[0].row(6).transpose() - Star::crease(0, 6)).norm(), 1e-12);
  EXPECT_LT((r.out.lines[1].row(10) - s.points.row(s.strips[1].vertices[10])).norm(), 1e-12);
  // RecoveryResult::positions agrees with the lines.
  EXPECT_LT((r.out.positions.row(s.strips[0].vertices[6]) - r.out.lines[0].row(6)).norm(), 1e-12);
}

TEST(RecoveryGuard, ThrownCornerFallsBackAndLinesFollow) {
  const Star s;
  Recovered r(s);
  // A corner 8 mu off: beyond max(max_move, radius) + 2 mu + the noise.
  const Eigen::Vector3d thrown(-5.0, -5.0, -4.0);
  r.ctx.jw[0].corner = thrown;
  r.places.position[0] = thrown;
  r.out.corners[0] = thrown;
  r.guard_and_gather();
  EXPECT_EQ(r.out.stats.corners_rejected, 1u);
  const Eigen::Vector3d detected = s.points.row(0).transpose();
  EXPECT_LT((r.out.corners[0] - detected).norm(), 1e-12);
  for (const Points& line : r.out.lines) EXPECT_LT((line.row(0).transpose() - r.out.corners[0]).norm(), 1e-12);
  EXPECT_LT((r.out.positions.row(0).transpose() - r.out.corners[0]).norm(), 1e-12);
}

TEST(RecoveryGuard, FarCornerWithinItsFitsBoundIsKept) {
  // Corners legitimately move several mu from a detected junction point.
  const Star s;
  Recovered r(s);
  const Eigen::Vector3d moved(0.3 + 4.5, -0.2, 0.1);  // 4.5 mu from the junction point
  r.ctx.jw[0].corner = moved;
  r.places.position[0] = moved;
  r.out.corners[0] = moved;
  r.guard_and_gather();
  EXPECT_EQ(r.out.stats.corners_rejected, 0u);
  EXPECT_LT((r.out.corners[0] - moved).norm(), 1e-12);
}

double worst_line_distance(const testing::Shape& s, const FeatureResult& r) {
  double worst = 0;
  for (std::size_t k = 0; k < r.strips.size(); ++k) {
    if (r.strips[k].kind != FeatureKind::Crease) continue;
    for (Eigen::Index i = 0; i < r.recovery.lines[k].rows(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (const testing::Segment& seg : s.creases)
        best = std::min(best, testing::point_segment_distance(r.recovery.lines[k].row(i).transpose(), seg));
      worst = std::max(worst, best);
    }
  }
  return worst;
}

TEST(RecoveryGuard, LeavesGoodRecoveriesOfShapesAlone) {
  // A clean cube and a cylinder with isotropic noise of 0.18 spacings: no
  // fit goes wrong there, so the guard rejects nothing and every line
  // vertex stays within a fraction of mu of the creases.
  const testing::Shape cube = testing::sample_cube_surface(20000, 1);
  const FeatureResult rc = extract_features(cube.cloud);
  ASSERT_TRUE(rc.recovered);
  EXPECT_EQ(rc.recovery.stats.rejected, 0u);
  EXPECT_EQ(rc.recovery.stats.corners_rejected, 0u);
  EXPECT_LT(worst_line_distance(cube, rc), 0.05 * rc.mean_density);
  testing::SampleOptions so;
  so.noise_model = testing::NoiseModel::Isotropic;
  const testing::Shape cyl = testing::sample_closed_cylinder(20000, 3, 0.18, 1.0, 2.0, so);
  const FeatureResult ry = extract_features(cyl.cloud);
  ASSERT_TRUE(ry.recovered);
  EXPECT_EQ(ry.recovery.stats.rejected, 0u);
  EXPECT_LT(worst_line_distance(cyl, ry), 0.5 * ry.mean_density);
}

}  // namespace
}  // namespace featline
