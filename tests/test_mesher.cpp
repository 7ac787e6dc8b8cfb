/// @file test_mesher.cpp
/// The advancing-front mesher (Sec. 5.1): smooth surfaces from a seed
/// triangle, and creased ones from the walks around their faces.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>

#include "featline/io.h"
#include "featline/mesher/mesher.h"
#include "featline/extract.h"
#include "mesh_metrics.h"
#include "shapes.h"

namespace featline::mesher {
namespace {

void print(const char* name, const MeshResult& r, double ms) {
  const MeshCheck& c = r.check;
  std::cout << name << ": " << c.vertices << " vertices, " << c.triangles << " triangles, euler " << c.euler
            << ", border edges " << c.border_edges << ", open fronts " << r.open_fronts << ", min angle "
            << c.min_angle_deg << ", below 20 degrees " << c.min_angle_below_20 << ", " << ms << " ms";
  for (const std::string& p : c.problems) std::cout << "; " << p;
  std::cout << '\n';
}

TEST(Mesher, SphereIsClosedManifoldAndOnTheSurface) {
  for (const double noise : {0.0, 0.2}) {
    SCOPED_TRACE(noise);
    const testing::Shape s = testing::sample_sphere(20000, 11, noise);
    const auto t0 = std::chrono::steady_clock::now();
    const MeshResult r = mesh_surface(s.cloud.points);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    print(noise == 0 ? "sphere 20k" : "sphere 20k, noise 0.2", r, ms);
    EXPECT_TRUE(r.check.problems.empty());
    EXPECT_TRUE(r.check.closed());
    EXPECT_EQ(r.check.euler, 2);
    EXPECT_EQ(r.check.components, 1u);
    EXPECT_EQ(r.open_fronts, 0u);
    EXPECT_FALSE(r.capped);
    double worst = 0, sum = 0;
    for (Eigen::Index i = 0; i < r.vertices.rows(); ++i) {
      const double d = std::abs(r.vertices.row(i).norm() - 1.0);
      worst = std::max(worst, d);
      sum += d;
    }
    const double mean = sum / static_cast<double>(r.vertices.rows());
    std::cout << "  distance to the sphere in mu: mean " << mean / r.mu << ", max " << worst / r.mu << '\n';
    EXPECT_LT(mean, (noise == 0 ? 0.01 : 0.1) * r.mu);
    EXPECT_LT(worst, (noise == 0 ? 0.05 : 0.5) * r.mu);
    EXPECT_LT(static_cast<double>(r.check.min_angle_below_20), 0.02 * static_cast<double>(r.check.triangles));
    // Outward: positive volume.
    double vol = 0;
    for (const auto& t : r.triangles) vol += r.vertices.row(t[0]).dot(r.vertices.row(t[1]).cross(r.vertices.row(t[2])));
    EXPECT_GT(vol, 0);
  }
}

// Edge lengths follow the option or the curvature.
TEST(Mesher, EdgeLengthsFollowTheSizing) {
  const testing::Shape s = testing::sample_sphere(20000, 12);
  MeshOptions o;
  const MeshResult coarse = mesh_surface(s.cloud.points, o);
  o.edge = 2.0 * coarse.mu;
  const MeshResult fine = mesh_surface(s.cloud.points, o);
  print("sphere 20k, edge 2 mu", fine, 0);
  EXPECT_TRUE(fine.check.problems.empty());
  EXPECT_TRUE(fine.check.closed());
  double sum = 0;
  std::size_t count = 0;
  for (const auto& t : fine.triangles)
    for (int e = 0; e < 3; ++e, ++count) sum += (fine.vertices.row(t[e]) - fine.vertices.row(t[(e + 1) % 3])).norm();
  const double mean = sum / static_cast<double>(count);
  EXPECT_NEAR(mean, o.edge, 0.15 * o.edge);
  EXPECT_GT(fine.check.triangles, 2 * coarse.check.triangles);
  // A tighter chordal error gives more triangles.
  MeshOptions tight;
  tight.max_error = 0.01;
  EXPECT_GT(mesh_surface(s.cloud.points, tight).check.triangles, coarse.check.triangles);
}

// An open surface: the front stops where the samples end and leaves one
// border loop.
TEST(Mesher, DiscHasOneBorderLoop) {
  const testing::Shape s = testing::sample_disc(20000, 13);
  const MeshResult r = mesh_surface(s.cloud.points);
  print("disc 20k", r, 0);
  EXPECT_TRUE(r.check.problems.empty());
  EXPECT_EQ(r.check.border_loops, 1u);
  EXPECT_EQ(r.check.euler, 1);
  EXPECT_EQ(r.open_fronts, 1u);
  for (Eigen::Index i = 0; i < r.vertices.rows(); ++i) {
    EXPECT_NEAR(r.vertices(i, 2), 0.0, 1e-9);
    EXPECT_LT(r.vertices.row(i).head<2>().norm(), 1.0 + 0.5 * MeshOptions{}.max_edge * r.mu);  // the support test
  }
}

TEST(Mesher, DeterministicAndBadInput) {
  const testing::Shape s = testing::sample_sphere(5000, 14, 0.1);
  const MeshResult a = mesh_surface(s.cloud.points), b = mesh_surface(s.cloud.points);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_TRUE(a.vertices == b.vertices);
  EXPECT_THROW(mesh_surface(s.cloud.points.topRows(5)), std::invalid_argument);
  MeshOptions o;
  o.min_edge = 3;
  o.max_edge = 2;
  EXPECT_THROW(mesh_surface(s.cloud.points, o), std::invalid_argument);
  MeshOptions flat;
  flat.gradation = 1.0;
  EXPECT_THROW(mesh_surface(s.cloud.points, flat), std::invalid_argument);
  Points bad = s.cloud.points;
  bad(3, 1) = std::nan("");
  EXPECT_THROW(mesh_surface(bad), std::invalid_argument);
}

// ---- Meshes that keep the features (mesh_point_cloud) ----------------------

enum class Kind { Cube, Cylinder, Box, Sphere, Fandisk };

const TriangleMesh& fandisk_mesh() {
  static const TriangleMesh mesh = read_triangle_mesh(FEATLINE_TEST_DATA "/../../data/fandisk.off");
  return mesh;
}

testing::Shape sample(Kind kind, std::size_t n, std::uint64_t seed, double noise) {
  switch (kind) {
    case Kind::Cube:
      return testing::sample_cube_surface(n, seed, noise);
    case Kind::Cylinder:
      return testing::sample_closed_cylinder(n, seed, noise);
    case Kind::Box:
      return testing::sample_open_box(n, seed, noise);
    case Kind::Sphere:
      return testing::sample_sphere(n, seed, noise);
    case Kind::Fandisk:
      break;
  }
  return testing::sample_mesh(fandisk_mesh(), n, seed, noise);
}

testing::SurfaceDistance truth(Kind kind) {
  switch (kind) {
    case Kind::Cube:
      return testing::SurfaceDistance(testing::true_surface_cube());
    case Kind::Cylinder:
      return testing::SurfaceDistance(testing::closed_cylinder_distance());
    case Kind::Box:
      return testing::SurfaceDistance(testing::true_surface_open_box());
    case Kind::Sphere:
      return testing::SurfaceDistance(testing::sphere_distance());
    case Kind::Fandisk:
      break;
  }
  return testing::SurfaceDistance(fandisk_mesh());
}

struct Meshed {
  MeshResult mesh;
  testing::MeshQuality quality;
};

Meshed mesh_shape(Kind kind, std::size_t n, double noise, const MeshOptions& opt = {}, std::uint64_t seed = 1) {
  const testing::Shape s = sample(kind, n, seed, noise);
  const FeatureResult features = extract_features(s.cloud);
  Meshed m;
  m.mesh = mesh_point_cloud(s.cloud.points, features, opt);
  // Truth samples: a clean sampling with another seed.
  const testing::Shape clean = sample(kind, n / 4, seed + 101, 0.0);
  std::vector<testing::Segment> sharp = s.creases;
  m.quality = testing::mesh_quality(m.mesh.vertices, m.mesh.triangles, truth(kind),
                                    testing::as_vectors(clean.cloud.points), sharp, m.mesh.mu);
  const testing::MeshQuality& q = m.quality;
  std::cout << "  " << m.mesh.check.triangles << " triangles, " << m.mesh.faces << " face walks, holes left "
            << m.mesh.open_fronts << ", Hausdorff " << q.hausdorff_mu << " mu, mean " << q.mean_mu
            << " mu, sharp recall " << q.sharp_recall << ", false sharp " << q.false_sharp_length
            << " mu, below 20 deg " << 100 * q.below20_share << "%, min angle " << q.min_angle_deg;
  for (const std::string& p : m.mesh.check.problems) std::cout << "; " << p;
  std::cout << '\n';
  return m;
}

double signed_volume(const MeshResult& r) {
  double vol = 0;
  for (const auto& t : r.triangles) vol += r.vertices.row(t[0]).dot(r.vertices.row(t[1]).cross(r.vertices.row(t[2])));
  return vol / 6.0;
}

// Closed shapes with creases: a valid closed outward mesh whose sharp
// edges lie on the true creases, its vertices on the true surface.
TEST(FeatureMesher, ClosedCreasedShapes) {
  for (const Kind kind : {Kind::Cube, Kind::Cylinder})
    for (const double noise : {0.0, 0.2}) {
      SCOPED_TRACE(::testing::Message() << (kind == Kind::Cube ? "cube" : "cylinder") << " noise " << noise);
      std::cout << (kind == Kind::Cube ? "cube" : "cylinder") << " 30k, noise " << noise << '\n';
      const Meshed m = mesh_shape(kind, 30000, noise);
      const MeshCheck& c = m.mesh.check;
      EXPECT_TRUE(c.problems.empty());
      EXPECT_TRUE(c.closed());
      EXPECT_EQ(c.euler, 2);
      EXPECT_EQ(c.components, 1u);
      EXPECT_EQ(m.mesh.open_fronts, 0u);
      EXPECT_TRUE(m.mesh.outward);
      EXPECT_GT(signed_volume(m.mesh), 0.0);
      EXPECT_GE(m.quality.sharp_recall, 0.95);
      EXPECT_LT(m.quality.false_sharp_length, 0.02 * m.quality.true_sharp_length);
      EXPECT_LT(m.quality.mean_mu, noise == 0 ? 0.1 : 0.2);
      EXPECT_LT(m.quality.hausdorff_mu, noise == 0 ? 0.5 : 1.5);
      EXPECT_LT(m.quality.below20_share, 0.02);
      // It has feature edges (that they are sharp mesh edges: FeatureEdgesAreMeshEdges).
      EXPECT_FALSE(m.mesh.feature_edges.empty());
    }
}

// The open box: one border loop along the rim, creases kept.
TEST(FeatureMesher, OpenBoxHasOneBorderLoop) {
  for (const double noise : {0.0, 0.2}) {
    SCOPED_TRACE(noise);
    std::cout << "open box 30k, noise " << noise << '\n';
    const Meshed m = mesh_shape(Kind::Box, 30000, noise);
    const MeshCheck& c = m.mesh.check;
    EXPECT_TRUE(c.problems.empty());
    EXPECT_EQ(c.border_loops, 1u);
    EXPECT_EQ(c.euler, 1);
    EXPECT_EQ(c.components, 1u);
    // With noise one stretch of the rim is left to ordinary edges (README).
    EXPECT_LE(m.mesh.open_fronts, noise == 0 ? 0u : 1u);
    EXPECT_GE(m.quality.sharp_recall, 0.95);
    EXPECT_LT(m.quality.mean_mu, noise == 0 ? 0.1 : 0.2);
    EXPECT_LT(m.quality.below20_share, 0.02);
    std::size_t borders = 0;
    for (const FeatureKind k : m.mesh.feature_kind) borders += k == FeatureKind::Border;
    EXPECT_GT(borders, 0u);
  }
}

// A sphere has no feature: no sharp edge, a closed mesh from a seed.
TEST(FeatureMesher, SphereGetsNoSharpEdge) {
  for (const double noise : {0.0, 0.2}) {
    SCOPED_TRACE(noise);
    std::cout << "sphere 30k, noise " << noise << '\n';
    const Meshed m = mesh_shape(Kind::Sphere, 30000, noise);
    EXPECT_TRUE(m.mesh.check.problems.empty());
    EXPECT_TRUE(m.mesh.check.closed());
    EXPECT_EQ(m.mesh.check.euler, 2);
    EXPECT_EQ(m.quality.sharp_edges, 0u);
    EXPECT_LT(m.quality.mean_mu, noise == 0 ? 0.1 : 0.2);
  }
}

// Fandisk: a valid closed outward mesh of genus 0 over several seeds (the
// spots where short creases fade out or meet are cut out and closed again
// when check_mesh finds a problem), its sharp edges on the true ones.
TEST(FeatureMesher, FandiskKeepsItsCreases) {
  for (const double noise : {0.0, 0.2})
    for (const std::uint64_t seed : {1, 2, 3}) {
      SCOPED_TRACE(::testing::Message() << "noise " << noise << " seed " << seed);
      std::cout << "fandisk 30k, noise " << noise << ", seed " << seed << '\n';
      const Meshed m = mesh_shape(Kind::Fandisk, 30000, noise, {}, seed);
      const MeshCheck& c = m.mesh.check;
      EXPECT_TRUE(c.problems.empty());
      EXPECT_TRUE(c.closed());
      EXPECT_EQ(c.components, 1u);
      EXPECT_EQ(c.euler, 2);
      EXPECT_GT(signed_volume(m.mesh), 0.0);
      // At 30k points the mesh is coarse beside fandisk's short creases:
      // seeds 1-8 gave sharp recall 0.952-0.971 without noise, 0.941-0.978
      // with, and 0.2-1.7% of the triangles below 20 degrees.
      EXPECT_GE(m.quality.sharp_recall, noise == 0 ? 0.92 : 0.9);
      EXPECT_LT(m.quality.mean_mu, noise == 0 ? 0.1 : 0.2);
      EXPECT_LT(m.quality.below20_share, 0.03);
    }
}

// Without the feature constraints the cube's edges are cut off: the
// constraints make the difference.
TEST(FeatureMesher, WithoutFeaturesTheCubeIsRounded) {
  MeshOptions off;
  off.features = false;
  std::cout << "cube 30k without features\n";
  const Meshed rounded = mesh_shape(Kind::Cube, 30000, 0.0, off);
  std::cout << "cube 30k with features\n";
  const Meshed sharp = mesh_shape(Kind::Cube, 30000, 0.0);
  EXPECT_LT(rounded.quality.sharp_recall, 0.6);
  EXPECT_GE(sharp.quality.sharp_recall, 0.95);
  EXPECT_GT(rounded.quality.mesh_to_truth_max_mu, 4 * sharp.quality.mesh_to_truth_max_mu + 0.1);
  EXPECT_EQ(rounded.mesh.faces, 0u);
  EXPECT_TRUE(rounded.mesh.feature_edges.empty());
}

// Feature edges are mesh edges with the right number of triangles, and
// the cube's crease edges are sharp.
TEST(FeatureMesher, FeatureEdgesAreMeshEdges) {
  const testing::Shape s = testing::sample_cube_surface(20000, 3);
  const FeatureResult features = extract_features(s.cloud);
  const MeshResult r = mesh_point_cloud(s.cloud.points, features);
  ASSERT_TRUE(r.check.problems.empty());
  std::map<std::pair<std::int32_t, std::int32_t>, std::vector<std::size_t>> tris;
  for (std::size_t t = 0; t < r.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) {
      const std::int32_t a = r.triangles[t][c], b = r.triangles[t][(c + 1) % 3];
      tris[{std::min(a, b), std::max(a, b)}].push_back(t);
    }
  auto normal = [&](std::size_t t) {
    const auto& f = r.triangles[t];
    const Eigen::Vector3d a = r.vertices.row(f[0]), b = r.vertices.row(f[1]), c = r.vertices.row(f[2]);
    return Eigen::Vector3d((b - a).cross(c - a).normalized());
  };
  ASSERT_EQ(r.feature_edges.size(), r.feature_kind.size());
  for (std::size_t e = 0; e < r.feature_edges.size(); ++e) {
    const auto [a, b] = r.feature_edges[e];
    const auto& ts = tris[{std::min(a, b), std::max(a, b)}];
    ASSERT_EQ(ts.size(), 2u);
    EXPECT_EQ(r.feature_kind[e], FeatureKind::Crease);
    EXPECT_LT(normal(ts[0]).dot(normal(ts[1])), std::cos(60.0 * 3.14159265358979 / 180.0));
  }
}

TEST(FeatureMesher, DeterministicForAnyThreadCount) {
  const testing::Shape s = testing::sample_open_box(20000, 4, 0.1);
  ExtractOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const MeshResult a = mesh_point_cloud(s.cloud.points, extract_features(s.cloud, one));
  const MeshResult b = mesh_point_cloud(s.cloud.points, extract_features(s.cloud, two));
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_TRUE(a.vertices == b.vertices);
  EXPECT_EQ(a.feature_edges, b.feature_edges);
  // A result of another cloud is refused.
  EXPECT_THROW(mesh_point_cloud(s.cloud.points.topRows(100), extract_features(s.cloud, one)), std::invalid_argument);
}

}  // namespace
}  // namespace featline::mesher
