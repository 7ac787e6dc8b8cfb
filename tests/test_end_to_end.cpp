/// @file test_end_to_end.cpp
/// Feature detection end to end (extract_features with default options) on
/// shapes with known features, and its invariance to point order, threads,
/// scale and rigid motion. Tolerances are in units of mu = mean_density.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "featline/io.h"
#include "featline/extract.h"
#include "metrics.h"
#include "shapes.h"

#ifndef FEATLINE_DATA
#error "FEATLINE_DATA must name the data/ directory"
#endif

namespace featline {
/// Readable Edge values in failure messages.
inline void PrintTo(const Edge& e, std::ostream* os) { *os << '(' << e.a << ", " << e.b << ')'; }
}  // namespace featline

namespace featline {
namespace {

using testing::Shape;

/// Crease-pattern degree of every junction point.
std::vector<int> junction_degrees(const FeatureResult& r) {
  const std::vector<int> deg = testing::pattern_degrees(r.num_points(), r.crease_edges);
  std::vector<int> out;
  for (std::size_t i = 0; i < deg.size(); ++i)
    if (r.labels[i] & kLabelJunction) out.push_back(deg[i]);
  return out;
}

struct Outcome {
  FeatureResult result;
  FeatureCounts counts;
  testing::FeatureQuality quality;
  double tol = 0.0;
};

/// Runs the pipeline and prints what the report would show.
Outcome detect(const std::string& name, const Shape& s, const ExtractOptions& opt = {}) {
  Outcome r;
  r.result = extract_features(s.cloud, opt);
  r.counts = count_features(r.result);
  r.tol = 1.5 * r.result.mean_density;
  r.quality = testing::feature_quality(s, r.result.labels, r.tol);
  const auto& c = r.counts;
  const auto& q = r.quality;
  std::cout << std::fixed << std::setprecision(3) << name << ": " << c.points << " points, mu/spacing "
            << r.result.mean_density / s.spacing << ", rho " << r.result.rho << "\n"
            << "  crease points " << c.crease_points << ", strips " << c.crease_strips << ", loops " << c.crease_loops
            << ", junctions " << c.junctions << ", ends " << c.ends << "\n"
            << "  border points " << c.border_points << ", strips " << c.border_strips << ", loops " << c.border_loops
            << "\n"
            << "  crease precision " << q.crease.precision << " recall " << q.crease.recall << " F1 " << q.crease.f1
            << " | border precision " << q.border.precision << " recall " << q.border.recall << " F1 " << q.border.f1
            << " (tol 1.5 mu)\n";
  std::cout << "  junction degrees:";
  for (const int d : junction_degrees(r.result)) std::cout << ' ' << d;
  std::cout << "\n";
  ::testing::Test::RecordProperty(name + "_crease_precision", std::to_string(q.crease.precision));
  ::testing::Test::RecordProperty(name + "_crease_recall", std::to_string(q.crease.recall));
  return r;
}

/// The topology must not hinge on one lucky sample: every shape is drawn
/// with these seeds.
constexpr std::uint64_t kSeeds[] = {1, 2, 3};

std::string seeded(const std::string& name, std::uint64_t seed) {
  return name + " (seed " + std::to_string(seed) + ")";
}

TEST(EndToEnd, CubeSurface) {
  for (const std::uint64_t seed : kSeeds) {
    SCOPED_TRACE(seed);
    const Shape s = testing::sample_cube_surface(20000, seed);
    const Outcome r = detect(seeded("cube", seed), s);
    EXPECT_EQ(r.result.status, Status::Ok);
    EXPECT_EQ(r.counts.crease_strips, 12u);
    EXPECT_EQ(r.counts.crease_loops, 0u);
    EXPECT_EQ(r.counts.junctions, 8u);
    EXPECT_EQ(r.counts.ends, 0u);
    for (const int d : junction_degrees(r.result)) EXPECT_EQ(d, 3);
    EXPECT_GE(r.quality.crease.precision, 0.95);
    EXPECT_GE(r.quality.crease.recall, 0.95);
    const testing::CornerQuality cq =
        testing::corner_quality(s.cloud.points, r.result.labels, s.corners, 3.0 * r.result.mean_density);
    std::cout << "  corners found within 3 mu: " << cq.found << " of " << cq.true_corners << "\n";
    EXPECT_EQ(cq.found, 8u);
    EXPECT_EQ(cq.junctions_near, cq.junction_points);
    EXPECT_EQ(r.counts.border_points, 0u) << "a closed surface has no border";
  }
}

TEST(EndToEnd, ClosedCylinder) {
  for (const std::uint64_t seed : kSeeds) {
    SCOPED_TRACE(seed);
    const Shape s = testing::sample_closed_cylinder(20000, seed);
    const Outcome r = detect(seeded("cylinder", seed), s);
    EXPECT_EQ(r.counts.crease_loops, 2u);
    EXPECT_EQ(r.counts.crease_strips, 0u);
    EXPECT_EQ(r.counts.junctions, 0u);
    EXPECT_EQ(r.counts.ends, 0u);
    EXPECT_GE(r.quality.crease.precision, 0.95);
    EXPECT_GE(r.quality.crease.recall, 0.95);
    EXPECT_EQ(r.counts.border_points, 0u) << "a closed surface has no border";
  }
}

TEST(EndToEnd, OpenBox) {
  for (const std::uint64_t seed : kSeeds) {
    SCOPED_TRACE(seed);
    const Shape s = testing::sample_open_box(20000, seed);
    const Outcome r = detect(seeded("open box", seed), s);
    EXPECT_EQ(r.counts.border_loops, 1u);
    EXPECT_EQ(r.counts.border_strips, 0u);
    EXPECT_EQ(r.counts.crease_strips, 8u);
    EXPECT_EQ(r.counts.crease_loops, 0u);
    EXPECT_EQ(r.counts.junctions, 4u);
    for (const int d : junction_degrees(r.result)) EXPECT_EQ(d, 3);
    EXPECT_GE(r.quality.crease.precision, 0.95);
    EXPECT_GE(r.quality.crease.recall, 0.95);
    // Seeds 1-8: border precision 0.955-1.0, recall 0.980-1.0.
    EXPECT_GE(r.quality.border.precision, 0.92);
    EXPECT_GE(r.quality.border.recall, 0.95);
  }
}

/// A smooth closed surface: no crease (at most a tiny fraction of the
/// points, 0.5%) and no border.
TEST(EndToEnd, SphereHasNoFeatures) {
  const Shape s = testing::sample_sphere(20000, 4);
  const Outcome r = detect("sphere", s);
  EXPECT_LE(r.counts.crease_points, s.cloud.size() / 200);
  EXPECT_EQ(r.counts.crease_strips + r.counts.crease_loops, 0u);
  EXPECT_EQ(r.counts.border_points, 0u);
}

TEST(EndToEnd, PlaneWithHoleHasTwoBorderLoops) {
  for (const std::uint64_t seed : kSeeds) {
    SCOPED_TRACE(seed);
    const Shape s = testing::sample_plane_with_hole(20000, seed);
    const Outcome r = detect(seeded("plane with hole", seed), s);
    EXPECT_EQ(r.counts.border_loops, 2u);
    EXPECT_EQ(r.counts.border_strips, 0u);
    // Seeds 1-8: border precision 0.926-0.978, recall 0.964-0.994.
    EXPECT_GE(r.quality.border.precision, 0.9);
    EXPECT_GE(r.quality.border.recall, 0.93);
    EXPECT_EQ(r.counts.crease_points, 0u) << "a flat sheet has no crease";
  }
}

TEST(EndToEnd, Fandisk) {
  const TriangleMesh mesh = read_triangle_mesh(std::string(FEATLINE_DATA) + "/fandisk.off");
  const Shape s = testing::sample_mesh(mesh, 30000, 6, 0.0, 30.0);
  std::cout << "fandisk truth: " << s.creases.size() << " crease edges (dihedral > 30 deg), " << s.borders.size()
            << " border edges, " << s.corners.size() << " corners\n";
  ASSERT_GT(s.creases.size(), 0u);
  const Outcome r = detect("fandisk", s);
  // Floors about 0.03 below the lowest values of seeds 1-8 with the default
  // options (precision 0.996-1.0, recall 0.948-0.977 at tol 1.5 mu).
  EXPECT_GE(r.quality.crease.precision, 0.97);
  EXPECT_GE(r.quality.crease.recall, 0.92);
}

// ---------------------------------------------------------------- invariance

/// Fraction of points whose labels differ.
double label_difference(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  EXPECT_EQ(a.size(), b.size());
  std::size_t diff = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) diff += a[i] != b[i] ? 1 : 0;
  return a.empty() ? 0.0 : static_cast<double>(diff) / static_cast<double>(a.size());
}

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool same_bytes(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         (a.size() == 0 || std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(double)) == 0);
}

bool same_strips(const std::vector<Strip>& a, const std::vector<Strip>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].kind != b[i].kind || a[i].closed != b[i].closed || a[i].vertices != b[i].vertices) return false;
  return true;
}

TEST(EndToEnd, IndependentOfThreads) {
  const Shape s = testing::sample_open_box(20000, 7, 0.1);
  ExtractOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const FeatureResult a = extract_features(s.cloud, one);
  const FeatureResult b = extract_features(s.cloud, two);
  EXPECT_TRUE(same_bytes(a.labels, b.labels));
  EXPECT_TRUE(same_bytes(a.density, b.density));
  EXPECT_TRUE(same_bytes(a.curvature, b.curvature));
  EXPECT_TRUE(same_bytes(a.crease_penalty, b.crease_penalty));
  EXPECT_TRUE(same_bytes(a.border_penalty, b.border_penalty));
  EXPECT_TRUE(same_bytes(a.corner_penalty, b.corner_penalty));
  EXPECT_TRUE(a.normals == b.normals);
  EXPECT_TRUE(a.crease_edges == b.crease_edges);
  EXPECT_TRUE(a.border_edges == b.border_edges);
  EXPECT_TRUE(same_strips(a.strips, b.strips));
}

TEST(EndToEnd, IndependentOfPointOrder) {
  const Shape s = testing::sample_cube_surface(20000, 8, 0.05);
  std::vector<std::int32_t> perm;
  const PointCloud shuffled = testing::shuffle_cloud(s.cloud, 99, &perm);  // shuffled[i] = s[perm[i]]
  const FeatureResult a = extract_features(s.cloud);
  const FeatureResult b = extract_features(shuffled);
  std::vector<std::uint8_t> mapped(a.labels.size());
  Eigen::VectorXd crease(a.crease_penalty.size());
  for (std::size_t i = 0; i < perm.size(); ++i) {
    mapped[static_cast<std::size_t>(perm[i])] = b.labels[i];
    crease[perm[i]] = b.crease_penalty[static_cast<Eigen::Index>(i)];
  }
  const double diff = label_difference(a.labels, mapped);
  std::cout << "permuted input: label difference " << diff << "\n";
  EXPECT_EQ(diff, 0.0);
  EXPECT_TRUE(same_bytes(a.crease_penalty, crease));
  std::vector<Edge> edges;
  for (const Edge& e : b.crease_edges) {
    const std::int32_t x = perm[static_cast<std::size_t>(e.a)], y = perm[static_cast<std::size_t>(e.b)];
    edges.push_back({std::min(x, y), std::max(x, y)});
  }
  std::sort(edges.begin(), edges.end());
  EXPECT_TRUE(edges == a.crease_edges);
}

/// Scaling by a power of two is exact in floating point, so every
/// dimensionless quantity, every comparison and hence the labels must agree
/// bit for bit. A factor of 100 (and a rigid motion) changes the rounding of
/// the penalties and float edge weights: near-ties between edges of a
/// spanning graph can then resolve differently, so we ask for the same
/// counts and labels that agree on all but a tiny fraction of points.
TEST(EndToEnd, ScaleByPowerOfTwoGivesIdenticalLabels) {
  const Shape s = testing::sample_cube_surface(20000, 9, 0.05);
  const FeatureResult a = extract_features(s.cloud);
  PointCloud big = s.cloud;
  big.points *= 128.0;
  const FeatureResult b = extract_features(big);
  EXPECT_TRUE(same_bytes(a.labels, b.labels));
  EXPECT_TRUE(a.crease_edges == b.crease_edges);
  EXPECT_DOUBLE_EQ(b.mean_density, 128.0 * a.mean_density);
}

void expect_similar(const FeatureResult& a, const FeatureResult& b, const std::string& what) {
  const double diff = label_difference(a.labels, b.labels);
  const FeatureCounts ca = count_features(a), cb = count_features(b);
  std::cout << what << ": label difference " << diff << "; crease points " << ca.crease_points << " vs "
            << cb.crease_points << ", strips " << ca.crease_strips << " vs " << cb.crease_strips << ", junctions "
            << ca.junctions << " vs " << cb.junctions << "\n";
  EXPECT_LE(diff, 0.002) << what;
  EXPECT_EQ(ca.crease_strips, cb.crease_strips) << what;
  EXPECT_EQ(ca.crease_loops, cb.crease_loops) << what;
  EXPECT_EQ(ca.junctions, cb.junctions) << what;
  EXPECT_EQ(ca.border_loops, cb.border_loops) << what;
}

TEST(EndToEnd, ScaleByHundredGivesSameLabels) {
  const Shape s = testing::sample_cube_surface(20000, 10, 0.05);
  const FeatureResult a = extract_features(s.cloud);
  PointCloud big = s.cloud;
  big.points *= 100.0;
  const FeatureResult b = extract_features(big);
  expect_similar(a, b, "scale x100");
}

TEST(EndToEnd, RigidMotionGivesSameLabels) {
  const Shape s = testing::sample_open_box(20000, 11, 0.05);
  const Shape moved = testing::transform_shape(s, 1.0, testing::random_rotation(5), Eigen::Vector3d(3.0, -7.0, 11.0));
  const FeatureResult a = extract_features(s.cloud);
  const FeatureResult b = extract_features(moved.cloud);
  expect_similar(a, b, "rigid motion");
}

bool all_finite(const FeatureResult& r) {
  return r.normals.allFinite() && r.density.allFinite() && r.curvature.allFinite() && r.crease_penalty.allFinite() &&
         r.border_penalty.allFinite() && r.corner_penalty.allFinite();
}

/// Exact duplicates and a coincident cluster change nothing essential and
/// divide by nothing.
TEST(EndToEnd, DuplicatesAndCoincidentClusters) {
  Shape s = testing::sample_cube_surface(20000, 21);
  const Eigen::Index n = s.cloud.points.rows();
  Points pts(n + n / 10 + 40, 3);
  pts.topRows(n) = s.cloud.points;
  for (Eigen::Index i = 0; i < n / 10; ++i) pts.row(n + i) = s.cloud.points.row(10 * i);  // every 10th twice
  for (Eigen::Index i = 0; i < 40; ++i) pts.row(n + n / 10 + i) = Eigen::RowVector3d(0.3, -0.2, 1.0);  // on a face
  s.cloud.points = pts;
  const Outcome r = detect("cube with duplicates", s);
  EXPECT_TRUE(all_finite(r.result));
  EXPECT_EQ(r.counts.junctions, 8u);
  EXPECT_GE(r.quality.crease.precision, 0.95);
  EXPECT_GE(r.quality.crease.recall, 0.95);
}

TEST(EndToEnd, AllPointsCoincide) {
  PointCloud c;
  c.points = Points::Constant(50, 3, 2.5);
  const FeatureResult r = extract_features(c);
  EXPECT_EQ(r.status, Status::Degenerate);
  EXPECT_TRUE(all_finite(r));
  EXPECT_EQ(count_features(r).crease_points + count_features(r).border_points, 0u);
}

/// A cloud a few subnormal units wide (found by fuzz_extract: the spatial
/// order's scale was infinite and cast NaN to an integer) still gives a
/// finite result; beyond kMaxCoordinate, where squared distances would
/// overflow, the cloud is rejected.
TEST(EndToEnd, ExtremeScales) {
  const Shape s = testing::sample_cube_surface(2000, 31);
  PointCloud tiny = s.cloud;
  tiny.points *= std::ldexp(1.0, -1060);
  const FeatureResult r = extract_features(tiny);
  EXPECT_EQ(r.labels.size(), tiny.size());
  EXPECT_TRUE(all_finite(r));
  PointCloud big = s.cloud;
  big.points *= 0.5 * kMaxCoordinate;
  const FeatureResult b = extract_features(big);
  EXPECT_TRUE(all_finite(b));
  EXPECT_EQ(count_features(b).junctions, 8u);
  big.points *= 4.0;
  EXPECT_THROW(extract_features(big), std::invalid_argument);
}

/// A noisy cloud near the bottom of the double range (found by
/// fuzz_extract): the mixture fits' noise deviation squared underflows, and
/// they must fall back to the hard fits instead of weighting by NaN (which
/// tripped fit_plane's check on its weights in the sanitizer build).
TEST(EndToEnd, MixtureFitsAtSubnormalScale) {
  const Shape s = testing::sample_cube_surface(4000, 32, 0.73);
  const double scale = std::ldexp(1.0, -530);  // mu about 4e-161: sigma^2 is subnormal, 1 / (2 sigma^2) infinite
  PointCloud tiny = s.cloud;
  tiny.points *= scale;
  const FeatureResult r = extract_features(tiny);
  ASSERT_TRUE(r.recovered);
  EXPECT_EQ(r.parameters.mixture_iterations, 3);
  EXPECT_TRUE(all_finite(r));
  EXPECT_TRUE(r.recovery.positions.allFinite());
  // The cube's corners with a junction within 2 mu: as many as the same
  // cloud gives at its own scale. At this noise (0.73 spacing) that is 6
  // of 8, and the count of junctions, spurious ones included, moves with
  // any change to the pattern.
  const auto corners_found = [&](const FeatureResult& f, double unit) {
    std::size_t hit = 0;
    for (const Eigen::Vector3d& c : s.corners) {
      bool near = false;
      for (std::size_t i = 0; i < f.labels.size() && !near; ++i)
        near = (f.labels[i] & kLabelJunction) &&
               (s.cloud.points.row(static_cast<Eigen::Index>(i)).transpose() - c).norm() < 2 * f.mean_density / unit;
      hit += near ? 1 : 0;
    }
    return hit;
  };
  const std::size_t at_scale = corners_found(r, scale);
  EXPECT_GE(at_scale, 6u);
  EXPECT_EQ(at_scale, corners_found(extract_features(s.cloud), 1.0));
}

/// Without input normals, e0 is oriented outward over a closed surface,
/// across its creases too; given normals are passed through.
TEST(EndToEnd, NormalsOrientedOrPassedThrough) {
  testing::SampleOptions with_normals;
  with_normals.normals = true;
  for (const bool sphere : {true, false}) {
    const Shape truth = sphere ? testing::sample_sphere(20000, 22, 0.0, 1.0, with_normals)
                               : testing::sample_cube_surface(20000, 22, 0.0, 2.0, with_normals);
    PointCloud bare = truth.cloud;
    bare.normals.resize(0, 3);
    const FeatureResult r = extract_features(bare);
    std::size_t outward = 0;
    for (Eigen::Index i = 0; i < r.normals.rows(); ++i) outward += r.normals.row(i).dot(truth.cloud.normals.row(i)) > 0;
    std::cout << (sphere ? "sphere" : "cube") << ": " << outward << " of " << r.normals.rows() << " normals outward\n";
    EXPECT_GE(outward, static_cast<std::size_t>(0.999 * static_cast<double>(r.normals.rows())));

    const FeatureResult given = extract_features(truth.cloud);
    EXPECT_LT((given.normals - truth.cloud.normals).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(given.labels, r.labels) << "normals only affect the output normals";
  }
}

/// Several components (three spheres far apart, the cloud shuffled): each
/// is oriented from its own top, outward.
TEST(EndToEnd, NormalsOrientedPerComponent) {
  testing::SampleOptions with_normals;
  with_normals.normals = true;
  PointCloud cloud;
  Points truth;
  const Eigen::RowVector3d centers[3] = {{0, 0, 0}, {10, 0, -5}, {-10, 3, 8}};
  for (int c = 0; c < 3; ++c) {
    const Shape s = testing::sample_sphere(6000, 30 + static_cast<std::uint64_t>(c), 0.0, 1.0, with_normals);
    const Eigen::Index at = cloud.points.rows();
    cloud.points.conservativeResize(at + s.cloud.points.rows(), 3);
    truth.conservativeResize(at + s.cloud.points.rows(), 3);
    cloud.points.bottomRows(s.cloud.points.rows()) = s.cloud.points.rowwise() + centers[c];
    truth.bottomRows(s.cloud.points.rows()) = s.cloud.normals;
  }
  std::vector<Eigen::Index> perm(static_cast<std::size_t>(cloud.points.rows()));
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = static_cast<Eigen::Index>(i);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(5));
  PointCloud shuffled;
  shuffled.points.resize(cloud.points.rows(), 3);
  Points shuffled_truth(cloud.points.rows(), 3);
  for (std::size_t i = 0; i < perm.size(); ++i) {
    shuffled.points.row(static_cast<Eigen::Index>(i)) = cloud.points.row(perm[i]);
    shuffled_truth.row(static_cast<Eigen::Index>(i)) = truth.row(perm[i]);
  }
  ExtractOptions opt;
  opt.recover = false;
  const FeatureResult r = extract_features(shuffled, opt);
  std::size_t outward = 0;
  for (Eigen::Index i = 0; i < r.normals.rows(); ++i) outward += r.normals.row(i).dot(shuffled_truth.row(i)) > 0;
  EXPECT_GE(outward, static_cast<std::size_t>(0.999 * static_cast<double>(r.normals.rows())));
}

// Sec. 2.1's second graph: detection on the Delaunay-filtered triangles'
// edges reaches at least the crease F1 of the kNN graph.
TEST(EndToEnd, DelaunayGraphReachesTheKnnF1) {
  const TriangleMesh mesh = read_triangle_mesh(FEATLINE_DATA "/fandisk.off");
  const std::vector<std::pair<std::string, Shape>> shapes = {{"cube 30k", testing::sample_cube_surface(30000, 1, 0.0)},
                                                             {"fandisk 30k", testing::sample_mesh(mesh, 30000, 1)}};
  for (const auto& [name, s] : shapes) {
    SCOPED_TRACE(name);
    ExtractOptions knn, del;
    knn.recover = del.recover = false;
    del.graph = GraphKind::Delaunay;
    const Outcome a = detect(name + " knn", s, knn);
    const Outcome b = detect(name + " delaunay", s, del);
    std::cout << name << ": crease F1 knn " << a.quality.crease.f1 << ", delaunay " << b.quality.crease.f1 << " ("
              << a.result.graph_edges << " and " << b.result.graph_edges << " graph edges)\n";
    EXPECT_GE(b.quality.crease.f1, a.quality.crease.f1 - 0.005);  // at least as good, up to sampling noise
    EXPECT_LT(b.result.graph_edges, a.result.graph_edges);
  }
}

// A plate 4.5 spacings (about 3 mu) thick: its rim faces are that narrow,
// so one of each rim's two creases hangs off the other as branches shorter
// than the paper's rho / 2, which pruning removed. Kept as lines of their
// own (Tuning::branch_rings, docs/design.md#detached-branches), they raise
// the recall, at the same precision and with no junction more.
TEST(EndToEnd, NarrowFacesKeepBothCreases) {
  for (const std::uint64_t seed : {1u, 2u}) {
    SCOPED_TRACE(seed);
    const Shape s = testing::sample_slab(50000, seed, 4.5);
    ExtractOptions pieces, paper;
    pieces.recover = paper.recover = false;
    paper.tuning.branch_rings = 0.0;
    const Outcome a = detect(seeded("slab 4.5 pieces", seed), s, pieces);
    const Outcome b = detect(seeded("slab 4.5 paper", seed), s, paper);
    std::cout << "  crease recall " << a.quality.crease.recall << " against " << b.quality.crease.recall
              << ", precision " << a.quality.crease.precision << " against " << b.quality.crease.precision
              << "; junctions " << a.counts.junctions << " against " << b.counts.junctions << "\n";
    EXPECT_GT(a.quality.crease.recall, b.quality.crease.recall + 0.1);
    EXPECT_GE(a.quality.crease.precision, b.quality.crease.precision - 0.02);
    EXPECT_LE(a.counts.junctions, b.counts.junctions);
  }
}

}  // namespace
}  // namespace featline
