/// @file test_enrich.cpp
/// Point-cloud enrichment along the recovered features (Sec. 5.2): where the
/// new points go, and that the Delaunay-filtered triangulation of the
/// enriched cloud keeps the sharp edges better than that of the raw cloud.

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <vector>

#include "detect/delaunay.h"
#include "featline/enrich.h"
#include "featline/io.h"
#include "featline/extract.h"
#include "mesh_metrics.h"
#include "metrics.h"
#include "shapes.h"
#include "temp_dir.h"

namespace featline {
namespace {

using Vec3 = Eigen::Vector3d;

Vec3 row(const Points& p, Eigen::Index i) { return p.row(i).transpose(); }

double distance_to(const std::vector<testing::Segment>& segs, const Vec3& p) {
  double best = 1e300;
  for (const auto& s : segs) best = std::min(best, testing::point_segment_distance(p, s));
  return best;
}

// The q-quantile of v (0 <= q <= 1).
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

// Share of the true sharp-edge length along sharp (dihedral > 30 degrees)
// edges of the Delaunay-filtered triangles of `points`.
double delaunay_share(const Points& points, const std::vector<testing::Segment>& creases, double mu, double tol_mu) {
  const DelaunayResult d = delaunay_graph(points);
  return testing::sharp_edge_share(points, d.triangles, creases, mu, 30.0, tol_mu);
}

struct Case {
  testing::Shape shape;
  FeatureResult features;
  double mu = 0;
};

Case cube(std::size_t n, double noise) {
  Case c;
  c.shape = testing::sample_cube_surface(n, 5, noise);
  c.features = extract_features(c.shape.cloud);
  c.mu = c.features.mean_density;
  return c;
}

const TriangleMesh& fandisk_mesh() {
  static const TriangleMesh mesh = read_triangle_mesh(FEATLINE_DATA "/fandisk.off");
  return mesh;
}

// Cube: the true face normal at p (the axis of its largest coordinate).
Vec3 cube_normal(const Vec3& p) {
  int a = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(p[k]) > std::abs(p[a])) a = k;
  Vec3 n = Vec3::Zero();
  n[a] = p[a] > 0 ? 1 : -1;
  return n;
}

double cube_distance(const Vec3& p) {
  // Distance to the surface of the cube [-1, 1]^3.
  const Vec3 q = p.cwiseAbs() - Vec3::Ones();
  const double outside = q.cwiseMax(0.0).norm();
  return outside > 0 ? outside : -q.maxCoeff();
}

TEST(Enrich, CubeLayoutAndPlacement) {
  const Case c = cube(20000, 0.0);
  ASSERT_TRUE(c.features.recovered);
  const EnrichResult e = enrich_point_cloud(c.shape.cloud, c.features);
  const auto n = static_cast<Eigen::Index>(c.shape.cloud.size());
  ASSERT_EQ(e.points.rows(), n + static_cast<Eigen::Index>(e.num_added()));
  ASSERT_EQ(e.normals.rows(), e.points.rows());
  ASSERT_EQ(e.added.size(), static_cast<std::size_t>(e.points.rows()));
  // Half the density of the crease points, which is about the mean's.
  EXPECT_GT(e.spacing, 0.4 * c.mu);
  EXPECT_LT(e.spacing, 0.6 * c.mu);
  std::cout << "cube 20k: " << e.line_points << " line, " << e.crease_plane_points << " crease plane, "
            << e.corner_plane_points << " corner plane points, spacing " << e.spacing / c.mu << " mu\n";
  // The input first, unchanged and in order.
  EXPECT_TRUE(e.points.topRows(n) == c.shape.cloud.points);
  for (Eigen::Index i = 0; i < n; ++i) ASSERT_EQ(e.added[static_cast<std::size_t>(i)], 0);
  // The lines: 12 edges of length 2 at about mu / 2.
  const double expected_line = 12 * 2.0 / e.spacing;
  EXPECT_GT(static_cast<double>(e.line_points), 0.9 * expected_line);
  EXPECT_LT(static_cast<double>(e.line_points), 1.15 * expected_line);
  // Both sides of every edge out to the band: about 2 * 4 rows per line point
  // less those an input point already occupies.
  EXPECT_GT(e.crease_plane_points, 2 * e.line_points);
  EXPECT_GT(e.corner_plane_points, 8u * 4u);
  std::vector<double> line_off, surface_off;
  int wrong_normal = 0, far_from_line = 0;
  for (Eigen::Index i = n; i < e.points.rows(); ++i) {
    const Vec3 p = row(e.points, i);
    const Added kind = static_cast<Added>(e.added[static_cast<std::size_t>(i)]);
    ASSERT_NEAR(row(e.normals, i).norm(), 1.0, 1e-9);
    surface_off.push_back(std::abs(cube_distance(p)) / c.mu);
    const double to_line = distance_to(c.shape.creases, p) / c.mu;
    if (kind == Added::Line) {
      line_off.push_back(to_line);
    } else {
      // Within the band of an edge, on its own face.
      far_from_line += to_line > 2.0 + 0.3;
      wrong_normal += row(e.normals, i).dot(cube_normal(p)) < std::cos(10.0 * M_PI / 180.0);
    }
  }
  std::cout << "  line to edge: median " << quantile(line_off, 0.5) << ", 95% " << quantile(line_off, 0.95)
            << " mu; to the surface: 95% " << quantile(surface_off, 0.95) << ", max " << quantile(surface_off, 1.0)
            << " mu\n";
  // A line point away from the corners lies 0.1 spacing into the wedge of
  // its right-angle edge (wedge_offset in enrich.cpp), off the edge by that.
  EXPECT_NEAR(quantile(line_off, 0.5), 0.1 * e.spacing / c.mu, 0.01);
  EXPECT_LT(quantile(line_off, 0.95), 0.3);
  EXPECT_LT(quantile(surface_off, 0.95), 0.1);
  EXPECT_LT(quantile(surface_off, 1.0), 1.0);
  EXPECT_EQ(far_from_line, 0);
  EXPECT_LT(wrong_normal, static_cast<int>(e.num_added() / 100));
  // Each corner has corner-plane points around it.
  for (const Vec3& corner : c.shape.corners) {
    int near = 0;
    for (Eigen::Index i = n; i < e.points.rows(); ++i)
      near += e.added[static_cast<std::size_t>(i)] == static_cast<std::uint8_t>(Added::CornerPlane) &&
              (row(e.points, i) - corner).norm() < 2.5 * c.mu;
    EXPECT_GE(near, 3) << corner.transpose();
  }
}

TEST(Enrich, CubeDelaunayKeepsTheEdges) {
  for (const double noise : {0.0, 0.2}) {
    SCOPED_TRACE(noise);
    const Case c = cube(20000, noise);
    const EnrichResult e = enrich_point_cloud(c.shape.cloud, c.features);
    const double raw = delaunay_share(c.shape.cloud.points, c.shape.creases, c.mu, 0.5);
    const double enriched = delaunay_share(e.points, c.shape.creases, c.mu, 0.5);
    std::cout << "cube 20k noise " << noise << ": sharp-edge share raw " << raw << ", enriched " << enriched << '\n';
    EXPECT_GT(enriched, 0.97);
    EXPECT_GT(enriched, raw + 0.1);
  }
}

TEST(Enrich, FandiskDelaunayKeepsTheEdges) {
  for (const double noise : {0.0, 0.2}) {
    SCOPED_TRACE(noise);
    const testing::Shape s = testing::sample_mesh(fandisk_mesh(), 30000, 2, noise);
    const FeatureResult f = extract_features(s.cloud);
    const double mu = f.mean_density;
    const EnrichResult e = enrich_point_cloud(s.cloud, f);
    const double raw = delaunay_share(s.cloud.points, s.creases, mu, 0.5);
    const double enriched = delaunay_share(e.points, s.creases, mu, 0.5);
    std::cout << "fandisk 30k noise " << noise << ": sharp-edge share raw " << raw << ", enriched " << enriched << " ("
              << e.num_added() << " points added)\n";
    EXPECT_GT(enriched, 0.93);
    EXPECT_GT(enriched, raw + 0.08);
  }
}

// A closed L-shaped block: the L polygon (0,0) (2,0) (2,1) (1,1) (1,2) (0,2)
// extruded over z in [0, 1]. Its edge at (1, 1) is a concave right-angle
// crease, and several of its convex edges lie off the convex hull, where
// the Delaunay poles of points on the crease are not the faces' bisector.
TriangleMesh l_block_mesh() {
  const double poly[6][2] = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  TriangleMesh m;
  m.vertices.resize(12, 3);
  for (int i = 0; i < 6; ++i) {
    m.vertices.row(i) << poly[i][0], poly[i][1], 0.0;
    m.vertices.row(6 + i) << poly[i][0], poly[i][1], 1.0;
  }
  std::vector<std::array<int, 3>> f;
  // Bottom (normal -z) and top (+z): the L as the two rectangles' triangles.
  for (const auto& t : std::vector<std::array<int, 3>>{{0, 3, 1}, {1, 3, 2}, {0, 5, 3}, {5, 4, 3}}) {
    f.push_back({t[0], t[1], t[2]});
    f.push_back({6 + t[0], 6 + t[2], 6 + t[1]});
  }
  for (int i = 0; i < 6; ++i) {  // the sides, outward
    const int j = (i + 1) % 6;
    f.push_back({i, j, 6 + j});
    f.push_back({i, 6 + j, 6 + i});
  }
  m.faces.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t k = 0; k < f.size(); ++k) m.faces.row(static_cast<Eigen::Index>(k)) << f[k][0], f[k][1], f[k][2];
  return m;
}

// The Delaunay filter's umbrellas (Sec. 2.1) wind around each point's pole;
// on a crease off the convex hull the pole of a point on the line lies
// along one face's normal, so that the line points are moved into the wedge
// between their faces (wedge_offset in enrich.cpp): without that, the
// enriched cloud's triangles kept fewer true sharp edges than the raw one's.
TEST(Enrich, LBlockDelaunayKeepsAtLeastTheRawEdges) {
  const TriangleMesh mesh = l_block_mesh();
  for (const std::uint64_t seed : {1, 2}) {
    SCOPED_TRACE(seed);
    const testing::Shape s = testing::sample_mesh(mesh, 20000, seed, 0.0);
    ASSERT_EQ(s.creases.size(), 18u);  // the 18 edges of the L prism, each one segment
    const FeatureResult f = extract_features(s.cloud);
    const double mu = f.mean_density;
    const EnrichResult e = enrich_point_cloud(s.cloud, f);
    for (const double tol : {1.0, 0.5}) {
      const double raw = delaunay_share(s.cloud.points, s.creases, mu, tol);
      const double enriched = delaunay_share(e.points, s.creases, mu, tol);
      std::cout << "L block 20k seed " << seed << " within " << tol << " mu: sharp-edge share raw " << raw
                << ", enriched " << enriched << '\n';
      EXPECT_GE(enriched, raw) << tol;
      if (tol < 1.0) {
        EXPECT_GT(enriched, 0.99);  // without the offset 0.98
      }
    }
  }
}

TEST(Enrich, SnapMovesNoisyPointsOntoTheFaces) {
  const Case c = cube(20000, 0.2);
  EnrichOptions opt;
  opt.snap = true;
  const EnrichResult e = enrich_point_cloud(c.shape.cloud, c.features, opt);
  const EnrichResult plain = enrich_point_cloud(c.shape.cloud, c.features);
  ASSERT_GT(e.snapped, 0u);
  EXPECT_EQ(plain.snapped, 0u);
  // The new points do not depend on snapping.
  EXPECT_EQ(e.num_added(), plain.num_added());
  double before = 0, after = 0;
  std::size_t moved = 0;
  const auto n = static_cast<Eigen::Index>(c.shape.cloud.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec3 p0 = row(c.shape.cloud.points, i), p1 = row(e.points, i);
    if (p0 == p1) continue;
    ++moved;
    before += std::abs(cube_distance(p0));
    after += std::abs(cube_distance(p1));
    // Moved along the normal of its face, within the noise.
    EXPECT_LT((p1 - p0).norm(), 1.5 * c.mu);
  }
  EXPECT_EQ(moved, e.snapped);
  std::cout << "snap: " << moved << " points, mean distance to the cube " << before / static_cast<double>(moved) / c.mu
            << " -> " << after / static_cast<double>(moved) / c.mu << " mu\n";
  EXPECT_LT(after, 0.5 * before);
}

TEST(Enrich, SphereHasNothingToAdd) {
  const testing::Shape s = testing::sample_sphere(10000, 3, 0.0);
  const FeatureResult f = extract_features(s.cloud);
  const EnrichResult e = enrich_point_cloud(s.cloud, f);
  EXPECT_EQ(e.num_added(), 0u);
  EXPECT_EQ(e.points.rows(), s.cloud.points.rows());
}

TEST(Enrich, OpenBoxRimGetsLinePoints) {
  const testing::Shape s = testing::sample_open_box(20000, 4, 0.0);
  const FeatureResult f = extract_features(s.cloud);
  const EnrichResult e = enrich_point_cloud(s.cloud, f);
  const double mu = f.mean_density;
  const auto n = static_cast<Eigen::Index>(s.cloud.size());
  std::size_t on_rim = 0, lines = 0;
  std::vector<double> off;
  for (Eigen::Index i = n; i < e.points.rows(); ++i)
    if (e.added[static_cast<std::size_t>(i)] == static_cast<std::uint8_t>(Added::Line)) {
      const Vec3 p = row(e.points, i);
      ++lines;
      if (p.z() < 1.0 - 3 * mu) continue;
      off.push_back(distance_to(s.borders, p) / mu);
      on_rim += off.back() < 1.5;
    }
  std::cout << "open box: " << lines << " line points, " << on_rim << " on the rim, off it by: median "
            << quantile(off, 0.5) << ", 90% " << quantile(off, 0.9) << " mu\n";
  // The rim: 4 edges of length 2 at the line spacing (the recovered border
  // runs about half a spacing inside the true one, the corners rounded).
  EXPECT_GT(static_cast<double>(on_rim), 0.85 * 8.0 / e.spacing);
  // No plane point beyond the rim.
  for (Eigen::Index i = n; i < e.points.rows(); ++i) EXPECT_LT(e.points(i, 2), 1.0 + 0.3 * mu);
}

TEST(Enrich, SameResultForAnyThreadCount) {
  const Case c = cube(10000, 0.2);
  EnrichOptions opt;
  opt.snap = true;
  opt.threads = 1;
  const EnrichResult a = enrich_point_cloud(c.shape.cloud, c.features, opt);
  opt.threads = 2;
  const EnrichResult b = enrich_point_cloud(c.shape.cloud, c.features, opt);
  EXPECT_TRUE(a.points == b.points);
  EXPECT_TRUE(a.normals == b.normals);
  EXPECT_EQ(a.added, b.added);
}

TEST(Enrich, PlanesOptionSamplesFlatSides) {
  const testing::Shape s = testing::sample_mesh(fandisk_mesh(), 20000, 3, 0.0);
  const FeatureResult f = extract_features(s.cloud);
  EnrichOptions opt;
  opt.curved = false;
  const EnrichResult flat = enrich_point_cloud(s.cloud, f, opt);
  const EnrichResult curved = enrich_point_cloud(s.cloud, f);
  // Curved patches follow the fandisk's curved faces: their points lie closer to it.
  const testing::SurfaceDistance truth(fandisk_mesh());
  auto mean_off = [&](const EnrichResult& e) {
    double sum = 0;
    std::size_t k = 0;
    for (Eigen::Index i = static_cast<Eigen::Index>(s.cloud.size()); i < e.points.rows(); ++i)
      if (e.added[static_cast<std::size_t>(i)] == static_cast<std::uint8_t>(Added::CreasePlane))
        sum += truth.distance(row(e.points, i)), ++k;
    return sum / static_cast<double>(std::max<std::size_t>(k, 1)) / f.mean_density;
  };
  const double off_flat = mean_off(flat), off_curved = mean_off(curved);
  std::cout << "fandisk 20k: crease-side points off the surface, planes " << off_flat << " mu, curved " << off_curved
            << " mu\n";
  EXPECT_LT(off_curved, off_flat);
  EXPECT_LT(off_curved, 0.05);
}

TEST(Enrich, RejectsBadInput) {
  const Case c = cube(5000, 0.0);
  EnrichOptions bad;
  bad.line_spacing = 0;
  EXPECT_THROW(enrich_point_cloud(c.shape.cloud, c.features, bad), std::invalid_argument);
  bad = {};
  bad.band = 0.25;  // below the spacing
  EXPECT_THROW(enrich_point_cloud(c.shape.cloud, c.features, bad), std::invalid_argument);
  bad = {};
  bad.band = std::nan("");
  EXPECT_THROW(enrich_point_cloud(c.shape.cloud, c.features, bad), std::invalid_argument);
  FeatureResult no_recovery = c.features;
  no_recovery.recovered = false;
  EXPECT_THROW(enrich_point_cloud(c.shape.cloud, no_recovery), std::invalid_argument);
  PointCloud other = c.shape.cloud;
  other.points.conservativeResize(100, 3);
  EXPECT_THROW(enrich_point_cloud(other, c.features), std::invalid_argument);
}

TEST(Enrich, WritesAndReadsBack) {
  const Case c = cube(5000, 0.0);
  const EnrichResult e = enrich_point_cloud(c.shape.cloud, c.features);
  const testing::TempDir dir("featline_test_enrich_");
  const std::string path = dir.file("enriched_roundtrip.ply");
  write_enriched_ply(path, e.points, e.normals, e.added);
  const PointCloud back = read_point_cloud(path);
  ASSERT_EQ(back.points.rows(), e.points.rows());
  ASSERT_TRUE(back.has_normals());
  EXPECT_LT((back.points - e.points).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((back.normals - e.normals).cwiseAbs().maxCoeff(), 1e-6);
  std::filesystem::remove(path);
  std::vector<std::uint8_t> short_added(e.added.begin(), e.added.end() - 1);
  EXPECT_THROW(write_enriched_ply(path, e.points, e.normals, short_added), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_THROW(write_enriched_ply("/nonexistent-dir/x.ply", e.points, e.normals, e.added), IoError);
}

}  // namespace
}  // namespace featline
