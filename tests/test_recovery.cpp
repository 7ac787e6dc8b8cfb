/// @file test_recovery.cpp
/// Feature recovery (Sec. 4) end to end: the paper's random cube, a scan-like
/// cube whose samples avoid the edges, fandisk with noise, the grouping of
/// the neighbors by crease side, the noise-adaptive parameters and
/// determinism. Figures before and after recovery are printed.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "detect/delaunay.h"
#include "detect/density.h"
#include "featline/io.h"
#include "detect/neighbor_graph.h"
#include "detect/noise.h"
#include "featline/extract.h"
#include "recover/recovery.h"
#include "metrics.h"
#include "shapes.h"

#ifndef FEATLINE_DATA
#error "FEATLINE_DATA must name the data/ directory"
#endif

namespace featline {
namespace {

using testing::Segment;
using testing::Shape;

double distance_to(const std::vector<Segment>& segs, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& s : segs) best = std::min(best, testing::point_segment_distance(p, s));
  return best;
}

double distance_to_nearest(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& q : points) best = std::min(best, (q - p).norm());
  return best;
}

/// `data/fandisk.off` sampled with n points and `noise` spacings of noise
/// along the normal (1 mu = 1.47 spacings), truth: its edges over 30 degrees.
Shape sampled_fandisk(std::size_t n, std::uint64_t seed, double noise) {
  return testing::sample_mesh(read_triangle_mesh(FEATLINE_DATA "/fandisk.off"), n, seed, noise);
}

/// RMS distance to `truth` of the crease line vertices (junction ends
/// included), at the detected points and at the recovered positions.
struct LineRms {
  double detected = 0, recovered = 0;
  std::size_t vertices = 0;
};

LineRms line_rms(const Shape& s, const FeatureResult& r, const std::vector<Segment>& truth) {
  LineRms out;
  double d2 = 0, r2 = 0;
  for (std::size_t k = 0; k < r.strips.size(); ++k) {
    if (r.strips[k].kind != FeatureKind::Crease) continue;
    for (Eigen::Index i = 0; i < r.recovery.lines[k].rows(); ++i) {
      const std::int32_t v = r.strips[k].vertices[static_cast<std::size_t>(i)];
      const double a = distance_to(truth, s.cloud.points.row(v).transpose());
      const double b = distance_to(truth, r.recovery.lines[k].row(i).transpose());
      d2 += a * a;
      r2 += b * b;
      ++out.vertices;
    }
  }
  if (out.vertices > 0) {
    out.detected = std::sqrt(d2 / static_cast<double>(out.vertices));
    out.recovered = std::sqrt(r2 / static_cast<double>(out.vertices));
  }
  return out;
}

/// Largest distance from a true corner to the nearest recovered corner, and
/// the same for the detected junction points.
std::pair<double, double> corner_errors(const Shape& s, const FeatureResult& r) {
  double det = 0, rec = 0;
  for (const Eigen::Vector3d& c : s.corners) {
    double bd = std::numeric_limits<double>::infinity(), br = bd;
    for (std::size_t j = 0; j < r.recovery.junctions.size(); ++j) {
      bd = std::min(bd, (s.cloud.points.row(r.recovery.junctions[j]).transpose() - c).norm());
      br = std::min(br, (r.recovery.corners[j] - c).norm());
    }
    det = std::max(det, bd);
    rec = std::max(rec, br);
  }
  return {det, rec};
}

// ---------------------------------------------------------------- the paper's cube

TEST(Recovery, PapersRandomCubeWithoutFlags) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(seed);
    const Shape s = testing::sample_random_cube_solid(10000, seed);  // 20% noise, Sec. 4 / Table 1
    const FeatureResult r = extract_features(s.cloud);
    const FeatureCounts c = count_features(r);
    const LineRms rms = line_rms(s, r, s.creases);
    const auto [corner_det, corner_rec] = corner_errors(s, r);
    std::cout << std::fixed << std::setprecision(4) << "random cube seed " << seed << ": noise estimate "
              << r.noise.sigma << " (" << r.parameters.regime << ", rings " << r.parameters.rings << ", tau "
              << r.parameters.tau << "), " << c.crease_strips << " strips, " << c.junctions
              << " junctions; line RMS to the middle cube's edges: detected " << rms.detected << ", recovered "
              << rms.recovered << "; worst corner: detected " << corner_det << ", recovered " << corner_rec << '\n';
    EXPECT_EQ(r.parameters.regime, "very noisy");
    EXPECT_EQ(c.crease_strips, 12u);
    EXPECT_EQ(c.crease_loops, 0u);
    EXPECT_EQ(c.junctions, 8u);
    ASSERT_EQ(r.recovery.corners.size(), 8u);
    EXPECT_LE(corner_rec, 0.05);
    EXPECT_LE(rms.recovered, 0.03);
    EXPECT_LT(rms.recovered, rms.detected);
  }
}

// ---------------------------------------------------------------- scan-like cube

/// A cube surface whose samples avoid a band of `band_mu` mu around every
/// edge, as a scanner that never hits the crease itself.
Shape cube_avoiding_edges(std::size_t n, std::uint64_t seed, double band_mu, double noise, double* mu_out) {
  const Shape dense = testing::sample_cube_surface(n, seed, noise);
  const NeighborGraph g = knn_graph(dense.cloud.points);
  const double mu = sampling_density(dense.cloud.points, g).mean();
  Shape s = dense;
  std::vector<std::int32_t> keep;
  for (Eigen::Index i = 0; i < dense.cloud.points.rows(); ++i)
    if (distance_to(dense.creases, dense.cloud.points.row(i).transpose()) > band_mu * mu)
      keep.push_back(static_cast<std::int32_t>(i));
  s.cloud.points.resize(static_cast<Eigen::Index>(keep.size()), 3);
  for (std::size_t i = 0; i < keep.size(); ++i)
    s.cloud.points.row(static_cast<Eigen::Index>(i)) = dense.cloud.points.row(keep[i]);
  *mu_out = mu;
  return s;
}

TEST(Recovery, ScanLikeCubeLinesStraightenOntoTheEdges) {
  double mu = 0;
  const Shape s = cube_avoiding_edges(60000, 5, 0.3, 0.0, &mu);
  const FeatureResult r = extract_features(s.cloud);
  const LineRms rms = line_rms(s, r, s.creases);
  const FeatureCounts c = count_features(r);
  std::cout << std::fixed << std::setprecision(4) << "scan-like cube (band 0.3 mu): " << c.crease_strips << " strips, "
            << c.junctions << " junctions; line RMS in mu: detected " << rms.detected / mu << ", recovered "
            << rms.recovered / mu << '\n';
  EXPECT_EQ(c.crease_strips, 12u);
  EXPECT_EQ(c.junctions, 8u);
  EXPECT_GT(rms.detected / mu, 0.3);  // no sample on the edge: the detected line zig-zags beside it
  EXPECT_LT(rms.recovered / mu, 0.1);
}

/// Noise of a whole spacing along the normal: the wedge regrouping by the
/// planes' bisector keeps the lines on the edges (by the nearer plane
/// alone, the points about each edge are sorted by their noise and the line
/// ends about 0.35 mu off).
TEST(Recovery, VeryNoisyCubeLinesStayOnTheEdges) {
  const Shape s = testing::sample_cube_surface(50000, 3, 1.0);
  const FeatureResult r = extract_features(s.cloud);
  const double mu = r.mean_density;
  const testing::RecoveryQuality q = testing::recovery_quality(s, r, 1.5 * mu);
  std::cout << std::fixed << std::setprecision(4) << "cube 50k, noise 1: " << q.measured << " of " << q.vertices
            << " vertices measured; RMS in mu: detected " << q.rms_detected / mu << ", recovered "
            << q.rms_recovered / mu << '\n';
  ASSERT_GT(q.measured, q.vertices / 2);
  EXPECT_LT(q.rms_recovered / mu, 0.28);
  EXPECT_LT(q.rms_recovered, 0.4 * q.rms_detected);
  // Every vertex and junction, the far ones included (seeds 1-4: lines
  // 0.07-0.19 mu, corners 0.05-0.08 mu).
  std::cout << "  over all " << q.vertices << " vertices: detected " << q.rms_detected_all / mu << ", recovered "
            << q.rms_recovered_all / mu << "; all " << q.junctions << " corners " << q.corner_recovered_all / mu << '\n';
  EXPECT_LT(q.rms_recovered_all / mu, 0.3);
  EXPECT_LT(q.rms_recovered_all, 0.5 * q.rms_detected_all);
  EXPECT_LT(q.corner_recovered_all / mu, 0.2);
}

/// Noise of half a mu (0.73 spacings; mu of the clean sample is 1.47
/// spacings): the wedge fits grow to 8 rings, and on to 12, where both
/// faces stay planar, which keeps the lines within the 0.15 mu
/// (0.053 mu; 0.144 with the 4-ring fits alone).
TEST(Recovery, NoisyCubeWideFitsKeepTheLinesWithinTheTarget) {
  const Shape s = testing::sample_cube_surface(60000, 7, 0.73);
  const FeatureResult grown = extract_features(s.cloud);
  ExtractOptions o;
  o.tuning.grow_rings = 0;
  const FeatureResult narrow = extract_features(s.cloud, o);
  const double mu = grown.mean_density;
  const testing::RecoveryQuality q = testing::recovery_quality(s, grown, 1.5 * mu);
  const testing::RecoveryQuality q0 = testing::recovery_quality(s, narrow, 1.5 * mu);
  std::cout << std::fixed << std::setprecision(4) << "cube 60k, noise 0.5 mu: " << grown.recovery.stats.wedges_grown
            << " of " << grown.recovery.stats.wedges << " wedge fits grown to " << grown.parameters.grow_rings
            << " rings; line RMS in mu: grown " << q.rms_recovered / mu << ", 4 rings only " << q0.rms_recovered / mu
            << '\n';
  EXPECT_EQ(grown.parameters.regime, "noisy");
  EXPECT_EQ(grown.parameters.grow_rings, 8);
  // A third or more of the fits (the vertices not placed between fits) grew.
  const std::size_t fits = grown.recovery.stats.wedges - grown.recovery.stats.wedges_interpolated;
  EXPECT_GT(grown.recovery.stats.wedges_grown, fits / 3);
  EXPECT_EQ(narrow.recovery.stats.wedges_grown, 0u);
  ASSERT_GT(q.measured, q.vertices / 2);
  EXPECT_LT(q.rms_recovered / mu, 0.15);
  EXPECT_LT(q.rms_recovered, 0.85 * q0.rms_recovered);
  // Every vertex and junction (seeds 1-4: lines 0.053-0.074 mu, corners 0.09-0.13 mu).
  std::cout << "  over all " << q.vertices << " vertices: recovered " << q.rms_recovered_all / mu << " mu; all "
            << q.junctions << " corners " << q.corner_recovered_all / mu << " mu\n";
  EXPECT_LT(q.rms_recovered_all / mu, 0.12);
  EXPECT_LT(q.corner_recovered_all / mu, 0.2);
}

/// Mean offset of the recovered corners of a cube centered at the origin
/// along their outward diagonals (negative: inside), in length units.
double mean_corner_offset(const Shape& s, const FeatureResult& r) {
  double sum = 0;
  int count = 0;
  for (const Eigen::Vector3d& c : s.corners) {
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d nearest = c;
    for (const Eigen::Vector3d& x : r.recovery.corners)
      if ((x - c).norm() < best) {
        best = (x - c).norm();
        nearest = x;
      }
    if (!(best < 4.5 * r.mean_density)) continue;
    sum += (nearest - c).dot(c.normalized());
    ++count;
  }
  return count > 0 ? sum / count : std::numeric_limits<double>::quiet_NaN();
}

/// Hard groups (each point to one face) let the noise carry points across
/// the crease, where they pull both planes toward each other: on the noisy
/// cube the corners come out 0.15 mu inside on average (0.005 with the
/// mixture). The mixture fits weigh such points by their distances and lose
/// that bias.
TEST(Recovery, MixtureFitsRemoveTheInwardPullOfTheNoise) {
  double hard_offset = 0, soft_offset = 0, hard_rms = 0, soft_rms = 0;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    const Shape s = testing::sample_cube_surface(60000, seed, 0.73);  // 0.5 mu
    const FeatureResult soft = extract_features(s.cloud);
    ExtractOptions o;
    o.tuning.mixture_iterations = 0;
    const FeatureResult hard = extract_features(s.cloud, o);
    ASSERT_EQ(soft.parameters.mixture_iterations, 3);
    ASSERT_EQ(hard.parameters.mixture_iterations, 0);
    const double mu = soft.mean_density;
    hard_offset += mean_corner_offset(s, hard) / mu / 2;
    soft_offset += mean_corner_offset(s, soft) / mu / 2;
    hard_rms += testing::recovery_quality(s, hard, 1.5 * mu).rms_recovered / mu / 2;
    soft_rms += testing::recovery_quality(s, soft, 1.5 * mu).rms_recovered / mu / 2;
  }
  std::cout << std::fixed << std::setprecision(4) << "cube 60k, noise 0.5 mu, 2 seeds: mean corner offset along "
            << "the diagonal in mu: hard groups " << hard_offset << ", mixture " << soft_offset
            << "; line RMS in mu: hard " << hard_rms << ", mixture " << soft_rms << '\n';
  EXPECT_LT(hard_offset, -0.1);
  EXPECT_LT(std::abs(soft_offset), 0.25 * std::abs(hard_offset));
  EXPECT_LT(soft_rms, 0.85 * hard_rms);
}

TEST(Recovery, MixtureOptionsAreChecked) {
  RecoveryOptions r;
  EXPECT_NO_THROW(r.validate());
  for (const int bad : {-1, 101}) {
    r.mixture_iterations = bad;
    EXPECT_THROW(r.validate(), std::invalid_argument) << bad;
  }
  r.mixture_iterations = 0;
  EXPECT_NO_THROW(r.validate());
  for (const double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    r.mixture_outlier = bad;
    EXPECT_THROW(r.validate(), std::invalid_argument) << bad;
  }
  ExtractOptions o;
  EXPECT_FALSE(o.tuning.mixture_iterations);  // automatic
  EXPECT_NO_THROW(o.validate());
  o.tuning.mixture_iterations = -1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

// ---------------------------------------------------------------- fandisk

TEST(Recovery, FandiskWithNoiseRecoveredLinesAreCloser) {
  const Shape s = sampled_fandisk(50000, 2, 0.29);  // 0.2 mu (1 mu = 1.47 spacings)
  const FeatureResult r = extract_features(s.cloud);
  const double mu = r.mean_density;
  const testing::RecoveryQuality q = testing::recovery_quality(s, r, 1.5 * mu);
  std::cout << std::fixed << std::setprecision(4) << "fandisk 50k, noise 0.2 mu: " << q.measured << " of " << q.vertices
            << " vertices measured; RMS in mu: detected " << q.rms_detected / mu << ", splines " << q.rms_smoothed / mu
            << ", recovered " << q.rms_recovered / mu << "; corners (" << q.corners << "): detected "
            << q.corner_detected / mu << ", recovered " << q.corner_recovered / mu << '\n';
  ASSERT_GT(q.measured, q.vertices / 2);
  EXPECT_LT(q.rms_recovered, 0.75 * q.rms_detected);
  EXPECT_LT(q.rms_smoothed, q.rms_detected);
  EXPECT_LT(q.corner_recovered, q.corner_detected);
  // Every vertex (seeds 1-4: 0.12-0.18 mu). The junctions far from a true
  // corner (seeds 1 and 4) put the RMS over all corners at 0.2-5.4 mu: printed, not bounded.
  std::cout << "  over all " << q.vertices << " vertices: detected " << q.rms_detected_all / mu << ", recovered "
            << q.rms_recovered_all / mu << "; all " << q.junctions << " corners " << q.corner_recovered_all / mu << '\n';
  EXPECT_LT(q.rms_recovered_all / mu, 0.3);
  EXPECT_LT(q.rms_recovered_all, 0.75 * q.rms_detected_all);
}

/// The noise of 0.5 mu on fandisk: the mixture fits against hard
/// groups (linear fits, without the Ceres refinement, to keep the test short).
TEST(Recovery, FandiskAtHalfAMuOfNoiseMixtureFitsAreCloser) {
  const Shape s = sampled_fandisk(100000, 2, 0.73);  // 0.5 mu
  ExtractOptions o;
  o.refine = RefineMethod::None;
  const FeatureResult soft = extract_features(s.cloud, o);
  o.tuning.mixture_iterations = 0;
  const FeatureResult hard = extract_features(s.cloud, o);
  const double mu = soft.mean_density;
  const testing::RecoveryQuality qs = testing::recovery_quality(s, soft, 1.5 * mu);
  const testing::RecoveryQuality qh = testing::recovery_quality(s, hard, 1.5 * mu);
  std::cout << std::fixed << std::setprecision(4) << "fandisk 100k, noise 0.5 mu: " << qs.measured << " of "
            << qs.vertices << " vertices measured; line RMS in mu: detected " << qs.rms_detected / mu
            << ", hard groups " << qh.rms_recovered / mu << ", mixture " << qs.rms_recovered / mu << '\n';
  ASSERT_GT(qs.measured, qs.vertices / 2);
  EXPECT_LT(qs.rms_recovered / mu, 0.25);
  EXPECT_LT(qs.rms_recovered, 0.85 * qh.rms_recovered);
  // Every vertex: the 5-8% left out above lie on crease strips away from
  // the true creases and dominate (seeds 1-4: 1.13-2.48 mu).
  std::cout << "  over all " << qs.vertices << " vertices: detected " << qs.rms_detected_all / mu << ", mixture "
            << qs.rms_recovered_all / mu << '\n';
  EXPECT_LT(qs.rms_recovered_all / mu, 3.5);
}

/// Two extractions of one cloud, options `a` and `b`, and their line quality.
struct TwoRuns {
  FeatureResult a, b;
  testing::RecoveryQuality qa, qb;
  double mu = 0;
};

TwoRuns two_runs(const Shape& s, const ExtractOptions& a, const ExtractOptions& b) {
  TwoRuns r;
  r.a = extract_features(s.cloud, a);
  r.b = extract_features(s.cloud, b);
  r.mu = r.a.mean_density;
  r.qa = testing::recovery_quality(s, r.a, 1.5 * r.mu);
  r.qb = testing::recovery_quality(s, r.b, 1.5 * r.mu);
  return r;
}

TEST(Recovery, FitStrideKeepsTheLinesOfFittingEveryVertex) {
  // Fandisk at 0.5 mu (curved creases and sides, junctions): fits at every
  // 8th strip vertex, the vertices between placed between the fits' lines.
  const Shape s = sampled_fandisk(60000, 3, 0.73);
  ExtractOptions strided;
  strided.refine = RefineMethod::None;
  ExtractOptions every = strided;
  every.tuning.fit_stride = 1;
  const TwoRuns r = two_runs(s, strided, every);
  const RecoveryStats& st = r.a.recovery.stats;
  std::cout << std::fixed << std::setprecision(4) << "fandisk 60k, noise 0.5 mu: " << st.wedges_interpolated << " of "
            << st.wedges << " crease points placed between fits; line RMS in mu: every vertex fitted "
            << r.qb.rms_recovered / r.mu << ", every 8th " << r.qa.rms_recovered / r.mu << "; " << st.wedges_borrowed
            << " on a neighbor's line, their own fit having failed\n";
  EXPECT_EQ(r.a.parameters.fit_stride, 8);  // the noisy regime's
  EXPECT_EQ(r.b.recovery.stats.wedges_interpolated, 0u);
  // At most 7 of 8 can be placed; many are, where the fits agree.
  EXPECT_GT(st.wedges_interpolated, st.wedges / 3);
  EXPECT_LT(st.wedges_interpolated, 7 * st.wedges / 8 + 1);
  EXPECT_GT(st.wedges_borrowed, 0u);
  EXPECT_LT(st.wedges_borrowed, st.wedges / 10);
  ASSERT_GT(r.qa.measured, r.qa.vertices / 2);
  EXPECT_LT(r.qa.rms_recovered, 1.05 * r.qb.rms_recovered);
  EXPECT_LT(r.qa.rms_recovered / r.mu, 0.35);  // 60k points: 0.20
  // Every vertex, the ones on strips away from the true creases included
  // (seeds 1-4: 2.25-2.53 mu).
  std::cout << "  over all " << r.qa.vertices << " vertices: every 8th " << r.qa.rms_recovered_all / r.mu << " mu\n";
  EXPECT_LT(r.qa.rms_recovered_all / r.mu, 3.5);
}

TEST(Recovery, LineSmoothingBringsTheNoisyLinesCloser) {
  // Fandisk at 0.5 mu: the crease points of neighboring fits scatter about
  // the line; local regression along the strips averages that out (0.234
  // -> 0.209 mu; 0.248 -> 0.228 before the junction vertices' own fits of
  // choice 27 took some of that scatter).
  const Shape s = sampled_fandisk(60000, 4, 0.73);
  ExtractOptions smooth;
  smooth.refine = RefineMethod::None;
  ExtractOptions raw = smooth;
  raw.tuning.line_window = 0;
  const TwoRuns r = two_runs(s, smooth, raw);
  std::cout << std::fixed << std::setprecision(4) << "fandisk 60k, noise 0.5 mu: line RMS in mu "
            << r.qb.rms_recovered / r.mu << " as fitted, " << r.qa.rms_recovered / r.mu
            << " smoothed along the strips\n";
  EXPECT_DOUBLE_EQ(*with_defaults().line_window, 8.0);
  ASSERT_GT(r.qa.measured, r.qa.vertices / 2);
  EXPECT_LT(r.qa.rms_recovered, 0.97 * r.qb.rms_recovered);
  // Junctions keep their corners.
  ASSERT_EQ(r.a.recovery.corners.size(), r.b.recovery.corners.size());
  for (std::size_t j = 0; j < r.a.recovery.corners.size(); ++j)
    EXPECT_EQ(r.a.recovery.corners[j], r.b.recovery.corners[j]) << j;
  RecoveryOptions bad;
  bad.line_window = -1;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad.line_window = 8;
  bad.line_robust = 101;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

/// Fandisk at 60k points and 0.5 mu, linear fits, with the merged junctions
/// recovered apart (a) and kept whole (b): run once, shared by two tests.
struct SplitRuns {
  Shape s;
  TwoRuns r;
};
const SplitRuns& fandisk_split_runs() {
  static const SplitRuns runs = [] {
    SplitRuns out;
    out.s = sampled_fandisk(60000, 2, 0.73);
    ExtractOptions split;
    split.refine = RefineMethod::None;
    ExtractOptions merged = split;
    merged.tuning.split_junctions = false;
    out.r = two_runs(out.s, split, merged);
    return out;
  }();
  return runs;
}

TEST(Recovery, JunctionOfTwoCornersIsSplit) {
  // Fandisk at 60k points has pairs of corners about 5 mu apart, joined by a
  // short crease (the bridge), that the detection merges into one junction
  // of 4 strips. Split, each pair's corners are recovered apart and every
  // strip ends at its own.
  EXPECT_TRUE(RecoveryOptions().split_junctions);
  const Shape& s = fandisk_split_runs().s;
  const TwoRuns& r = fandisk_split_runs().r;
  const RecoveryResult& ra = r.a.recovery;
  const RecoveryResult& rb = r.b.recovery;
  ASSERT_EQ(ra.junctions, rb.junctions);  // the same detection
  ASSERT_EQ(ra.split_corners.size(), ra.junctions.size());
  EXPECT_GE(ra.stats.corners_split, 1u);
  EXPECT_EQ(rb.stats.corners_split, 0u);
  const auto nearest = [&](const Eigen::Vector3d& p, std::size_t* which) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < s.corners.size(); ++c)
      if ((s.corners[c] - p).norm() < best) {
        best = (s.corners[c] - p).norm();
        *which = c;
      }
    return best;
  };
  std::size_t splits = 0;
  ASSERT_EQ(ra.passing_points.size(), ra.junctions.size());
  for (std::size_t j = 0; j < ra.junctions.size(); ++j) {
    if (ra.split_corners[j].empty()) {
      if (ra.passing_points[j].empty()) {
        EXPECT_EQ(ra.corners[j], rb.corners[j]) << j;
      }
      continue;
    }
    EXPECT_TRUE(ra.passing_points[j].empty()) << j;
    ++splits;
    ASSERT_EQ(ra.split_corners[j].size(), 2u);
    ASSERT_EQ(ra.corner_planes[j].size(), 4u);
    std::size_t c0 = 0, c1 = 0, cm = 0;
    const double e0 = nearest(ra.split_corners[j][0], &c0), e1 = nearest(ra.split_corners[j][1], &c1);
    const double em = nearest(rb.corners[j], &cm);
    std::cout << std::fixed << std::setprecision(2) << "junction " << j << ": split corners " << e0 / r.mu << " and "
              << e1 / r.mu << " mu from true corners " << (s.corners[c0] - s.corners[c1]).norm() / r.mu
              << " mu apart; one corner " << em / r.mu << " mu off\n";
    EXPECT_NE(c0, c1);  // two true corners
    EXPECT_LT(std::max(e0, e1), 1.5 * r.mu);
    EXPECT_GT(em, 2.0 * std::max(e0, e1));
    // The junction sits mid-bridge, on the true crease between the two.
    EXPECT_EQ(ra.corners[j], 0.5 * (ra.split_corners[j][0] + ra.split_corners[j][1]));
    EXPECT_LT(distance_to(s.creases, ra.corners[j]), r.mu);
  }
  EXPECT_EQ(splits, ra.stats.corners_split);
  std::cout << std::setprecision(4) << "fandisk 60k, noise 0.5 mu: " << splits << " junctions split; line RMS in mu "
            << r.qb.rms_recovered / r.mu << " -> " << r.qa.rms_recovered / r.mu << ", corners "
            << r.qb.corner_recovered / r.mu << " -> " << r.qa.corner_recovered / r.mu << '\n';
  EXPECT_LT(r.qa.rms_recovered, r.qb.rms_recovered);
  EXPECT_LT(r.qa.corner_recovered, 0.8 * r.qb.corner_recovered);
}

TEST(Recovery, WiderJunctionFitsPlaceTheCornersCloser) {
  // The noisy cube (0.5 mu): each corner's three sectors are fitted on the
  // grow_rings neighborhood (8 rings), where they stay planar, instead of
  // the junction's own 6 rings; the corner's error falls with the points.
  const Shape s = testing::sample_cube_surface(60000, 1, 0.73);
  ExtractOptions wide;
  wide.refine = RefineMethod::None;
  ExtractOptions narrow = wide;
  narrow.tuning.grow_rings = 6;  // the junctions' rings: no junction grows (the wedges still do)
  const TwoRuns r = two_runs(s, wide, narrow);
  const RecoveryStats& sa = r.a.recovery.stats;
  const RecoveryStats& sb = r.b.recovery.stats;
  EXPECT_EQ(r.a.parameters.junction_rings, 6);
  EXPECT_EQ(r.a.parameters.grow_rings, 8);
  EXPECT_EQ(sa.corners, 8u);
  EXPECT_GE(sa.corners_grown, 6u);
  EXPECT_EQ(sb.corners_grown, 0u);
  std::cout << std::fixed << std::setprecision(3) << "cube 60k, noise 0.5 mu: " << sa.corners_grown
            << " of 8 corners fitted wider; corner RMS " << r.qb.corner_recovered / r.mu << " -> "
            << r.qa.corner_recovered / r.mu << " mu\n";
  EXPECT_LT(r.qa.corner_recovered, 0.85 * r.qb.corner_recovered);
  EXPECT_LT(r.qa.corner_recovered, 0.25 * r.mu);
}

TEST(Recovery, WidestFitsOnLargeFacesPlaceLinesAndCornersCloser) {
  // The noisy cube (0.5 mu): its faces stay planar far beyond the grown
  // fits' 8 rings, and the fits grown there grow on to 12 (widest_rings),
  // wedges and corners alike.
  const Shape s = testing::sample_cube_surface(60000, 1, 0.73);
  ExtractOptions widest;
  widest.refine = RefineMethod::None;
  ExtractOptions grown = widest;
  grown.tuning.widest_rings = 0;
  const TwoRuns r = two_runs(s, widest, grown);
  const RecoveryStats& sa = r.a.recovery.stats;
  const RecoveryStats& sb = r.b.recovery.stats;
  EXPECT_EQ(r.a.parameters.widest_rings, 12);
  EXPECT_EQ(r.b.parameters.widest_rings, 0);
  EXPECT_GT(sa.wedges_widest, sa.wedges_grown / 2);
  EXPECT_LE(sa.wedges_widest, sa.wedges_grown);
  EXPECT_GE(sa.corners_widest, 4u);
  EXPECT_EQ(sb.wedges_widest, 0u);
  EXPECT_EQ(sb.corners_widest, 0u);
  std::cout << std::fixed << std::setprecision(3) << "cube 60k, noise 0.5 mu: " << sa.wedges_widest << " of "
            << sa.wedges_grown << " grown wedge fits and " << sa.corners_widest
            << " of 8 corners grown on to 12 rings; line RMS " << r.qb.rms_recovered / r.mu << " -> "
            << r.qa.rms_recovered / r.mu << " mu, corner RMS " << r.qb.corner_recovered / r.mu << " -> "
            << r.qa.corner_recovered / r.mu << " mu\n";
  ASSERT_GT(r.qa.measured, r.qa.vertices / 2);
  EXPECT_LT(r.qa.rms_recovered, 0.9 * r.qb.rms_recovered);
  EXPECT_LT(r.qa.corner_recovered, r.qb.corner_recovered);
}

TEST(Recovery, JunctionVerticesTakeTheirOwnFitsToo) {
  // Fandisk at 0.5 mu: its faces at corners are small or curved, and a
  // vertex near a corner goes between the junction's line and a wedge fit
  // of its own (without the points of the junction's other faces); the
  // noisy cube, whose corners' sectors hold many more points than such a
  // fit, keeps nearly the junction's place.
  const Shape f = sampled_fandisk(60000, 1, 0.73);
  const Shape c = testing::sample_cube_surface(60000, 1, 0.73);
  ExtractOptions both;
  both.refine = RefineMethod::None;
  ExtractOptions junction = both;
  junction.tuning.junction_wedges = false;
  const TwoRuns rf = two_runs(f, both, junction);
  const TwoRuns rc = two_runs(c, both, junction);
  EXPECT_GT(rf.a.recovery.stats.wedges_beside_junctions, 100u);
  EXPECT_EQ(rf.b.recovery.stats.wedges_beside_junctions, 0u);
  EXPECT_GT(rc.a.recovery.stats.wedges_beside_junctions, 0u);
  std::cout << std::fixed << std::setprecision(3) << "60k points, noise 0.5 mu, line RMS in mu: fandisk "
            << rf.qb.rms_recovered / rf.mu << " -> " << rf.qa.rms_recovered / rf.mu << " ("
            << rf.a.recovery.stats.wedges_beside_junctions << " vertices), cube " << rc.qb.rms_recovered / rc.mu
            << " -> " << rc.qa.rms_recovered / rc.mu << " (" << rc.a.recovery.stats.wedges_beside_junctions << ")\n";
  ASSERT_GT(rf.qa.measured, rf.qa.vertices / 2);
  EXPECT_LT(rf.qa.rms_recovered, 0.97 * rf.qb.rms_recovered);
  EXPECT_LT(rc.qa.rms_recovered, 1.03 * rc.qb.rms_recovered);
}

TEST(Recovery, CreasePassingByACornerIsSeparated) {
  // Fandisk's rib: a crease passes 3-4 mu from a corner, and the detection
  // merges the two into one junction of 5 strips, two of them that crease.
  // One corner through all 5 sector planes lies between the rib's two
  // parallel sides; the corner of the other planes is the true one.
  const Shape& s = fandisk_split_runs().s;
  const TwoRuns& r = fandisk_split_runs().r;
  const RecoveryResult& ra = r.a.recovery;
  const RecoveryResult& rb = r.b.recovery;
  ASSERT_EQ(ra.junctions, rb.junctions);
  ASSERT_EQ(ra.passing_points.size(), ra.junctions.size());
  EXPECT_GE(ra.stats.corners_passing, 1u);
  EXPECT_EQ(rb.stats.corners_passing, 0u);
  std::size_t passing = 0;
  for (std::size_t j = 0; j < ra.junctions.size(); ++j) {
    EXPECT_TRUE(rb.passing_points[j].empty());
    if (ra.passing_points[j].empty()) continue;
    ++passing;
    ASSERT_EQ(ra.passing_points[j].size(), 1u);
    EXPECT_GE(ra.corner_planes[j].size(), 5u);
    EXPECT_TRUE(ra.split_corners[j].empty());
    const double ea = distance_to_nearest(s.corners, ra.corners[j]);
    const double eb = distance_to_nearest(s.corners, rb.corners[j]);
    const Eigen::Vector3d& foot = ra.passing_points[j][0];
    std::cout << std::fixed << std::setprecision(2) << "junction " << j << " of " << ra.corner_planes[j].size()
              << " strips: corner " << ea / r.mu << " mu off (all planes: " << eb / r.mu
              << "); the passing crease's point " << (foot - ra.corners[j]).norm() / r.mu << " mu from it, "
              << distance_to(s.creases, foot) / r.mu << " mu off a true crease\n";
    EXPECT_LT(ea, r.mu);
    EXPECT_GT(eb, 2.0 * ea);
    EXPECT_LT(distance_to(s.creases, foot), r.mu);
    EXPECT_GT((foot - ra.corners[j]).norm(), 2.0 * r.mu);  // a crease apart, not through the corner
  }
  EXPECT_EQ(passing, ra.stats.corners_passing);
}

TEST(Recovery, FourFacedApexStaysOneCorner) {
  // A square pyramid's apex is one corner of 4 faces: its junction of 4
  // strips is not split, and its corner is the apex.
  TriangleMesh pyramid;
  pyramid.vertices.resize(5, 3);
  pyramid.vertices << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5, 0.5, 0.7;
  pyramid.faces.resize(6, 3);
  pyramid.faces << 0, 2, 1, 0, 3, 2, 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4;
  const Shape s = testing::sample_mesh(pyramid, 60000, 1, 0.73);  // 0.5 mu
  ASSERT_EQ(s.corners.size(), 5u);
  const FeatureResult r = extract_features(s.cloud);
  const Eigen::Vector3d apex(0.5, 0.5, 0.7);
  const double mu = r.mean_density;
  std::size_t found = 0;
  for (std::size_t j = 0; j < r.recovery.junctions.size(); ++j) {
    if ((s.cloud.points.row(r.recovery.junctions[j]).transpose() - apex).norm() > 3 * mu) continue;
    ++found;
    std::cout << std::fixed << std::setprecision(2) << "pyramid apex: " << r.recovery.corner_planes[j].size()
              << " planes, corner " << (r.recovery.corners[j] - apex).norm() / mu << " mu off\n";
    EXPECT_EQ(r.recovery.corner_planes[j].size(), 4u);
    EXPECT_TRUE(r.recovery.split_corners[j].empty());
    EXPECT_LT((r.recovery.corners[j] - apex).norm(), mu);
  }
  EXPECT_EQ(found, 1u);
  EXPECT_EQ(r.recovery.stats.corners_split, 0u);
}

TEST(Recovery, FitStrideWithoutAgreementFitsEveryVertexAlike) {
  // Lines of noisy fits never coincide: with fit_agreement 0 every vertex
  // gets its own fit, and the result is that of fitting every vertex.
  const Shape s = testing::sample_cube_surface(20000, 5, 0.73);
  ExtractOptions o;
  o.tuning.fit_agreement = 0.0;
  const FeatureResult none = extract_features(s.cloud, o);
  o.tuning.fit_stride = 1;
  const FeatureResult every = extract_features(s.cloud, o);
  EXPECT_EQ(none.recovery.stats.wedges_interpolated, 0u);
  EXPECT_EQ(none.recovery.stats.wedges, every.recovery.stats.wedges);
  ASSERT_EQ(none.recovery.positions.rows(), every.recovery.positions.rows());
  EXPECT_TRUE((none.recovery.positions.array() == every.recovery.positions.array()).all());
  EXPECT_EQ(none.recovery.side, every.recovery.side);
}

TEST(Recovery, FitStrideOptionsAreChecked) {
  RecoveryOptions r;
  EXPECT_NO_THROW(r.validate());
  for (const int bad : {0, -1, 65}) {
    r.fit_stride = bad;
    EXPECT_THROW(r.validate(), std::invalid_argument) << bad;
  }
  r.fit_stride = 1;
  EXPECT_NO_THROW(r.validate());
  for (const double bad : {-0.1, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    r.fit_agreement = bad;
    EXPECT_THROW(r.validate(), std::invalid_argument) << bad;
  }
}

// ---------------------------------------------------------------- clean cube

TEST(Recovery, CleanCubeIsExactAndSidesFollowTheFaces) {
  const Shape s = testing::sample_cube_surface(40000, 3, 0.0);
  const FeatureResult r = extract_features(s.cloud);
  ASSERT_TRUE(r.recovered);
  const LineRms rms = line_rms(s, r, s.creases);
  EXPECT_LT(rms.recovered, 1e-6);  // exact planes: exact intersection lines
  const auto [corner_det, corner_rec] = corner_errors(s, r);
  EXPECT_LT(corner_rec, 1e-6);
  EXPECT_GT(corner_det, 1e-3);
  // A side label names one face: all points with it have the same face.
  const auto face_of = [&](std::int32_t i) {
    Eigen::Index axis = 0;
    const Eigen::Vector3d p = s.cloud.points.row(i).transpose();
    p.cwiseAbs().maxCoeff(&axis);
    return static_cast<int>(2 * axis + (p[axis] > 0 ? 1 : 0));
  };
  std::vector<int> face_of_side;
  std::size_t labelled = 0, near_edge = 0, near_edge_labelled = 0;
  const double mu = r.mean_density;
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(s.cloud.size()); ++i) {
    const int side = r.recovery.side[static_cast<std::size_t>(i)];
    const Eigen::Vector3d p = s.cloud.points.row(i).transpose();
    const double d = distance_to(s.creases, p);
    // On an edge itself the face is ambiguous.
    if (d > 0.5 * mu && d < 2.0 * mu) {
      ++near_edge;
      near_edge_labelled += side >= 0 ? 1 : 0;
    }
    if (side < 0 || d < 0.5 * mu) continue;
    ++labelled;
    if (static_cast<std::size_t>(side) >= face_of_side.size())
      face_of_side.resize(static_cast<std::size_t>(side) + 1, -1);
    int& f = face_of_side[static_cast<std::size_t>(side)];
    if (f < 0) f = face_of(i);
    EXPECT_EQ(f, face_of(i)) << "point " << i << " side " << side;
  }
  EXPECT_GT(labelled, 1000u);
  EXPECT_GT(static_cast<double>(near_edge_labelled), 0.95 * static_cast<double>(near_edge));
  // Junctions in ascending point id; sector j runs from sector_base[j] for
  // its degree (3 on a cube), and a point with sector j lies near junction j.
  const auto& rec = r.recovery;
  ASSERT_EQ(rec.junctions.size(), 8u);
  EXPECT_TRUE(std::is_sorted(rec.junctions.begin(), rec.junctions.end()));
  for (std::size_t j = 0; j < 8; ++j)
    EXPECT_EQ(rec.sector_base[j], static_cast<std::int32_t>(2 * r.strips.size() + 3 * j));
  std::size_t in_sectors = 0;
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(s.cloud.size()); ++i) {
    const int side = rec.side[static_cast<std::size_t>(i)];
    if (side < rec.sector_base[0]) continue;
    ++in_sectors;
    const auto j = static_cast<std::size_t>((side - rec.sector_base[0]) / 3);
    ASSERT_LT(j, 8u);
    EXPECT_LT((s.cloud.points.row(i) - s.cloud.points.row(rec.junctions[j])).norm(), 10.0 * mu);
  }
  EXPECT_GT(in_sectors, 100u);
}

// ---------------------------------------------------------------- options and determinism

TEST(Recovery, NoRecoverSkipsTheStage) {
  const Shape s = testing::sample_cube_surface(5000, 1, 0.0);
  ExtractOptions o;
  o.recover = false;
  const FeatureResult r = extract_features(s.cloud, o);
  EXPECT_FALSE(r.recovered);
  EXPECT_EQ(r.recovery.positions.rows(), 0);
  for (const StageTime& t : r.timings) EXPECT_NE(t.name, "splines");
}

TEST(Recovery, SameBytesForOneAndTwoThreads) {
  // Clean and noisy (hard groups and mixture fits).
  for (const double noise : {0.0, 0.73}) {
    SCOPED_TRACE(noise);
    const Shape s = testing::sample_cube_surface(20000, 4, noise);
    ExtractOptions o1, o2;
    o1.threads = 1;
    o2.threads = 2;
    const FeatureResult a = extract_features(s.cloud, o1), b = extract_features(s.cloud, o2);
    ASSERT_TRUE(a.recovered && b.recovered);
    EXPECT_EQ(a.parameters.mixture_iterations, noise > 0.5 ? 3 : 0);
    EXPECT_TRUE(a.recovery.positions == b.recovery.positions);
    EXPECT_EQ(a.recovery.side, b.recovery.side);
    ASSERT_EQ(a.recovery.corners.size(), b.recovery.corners.size());
    for (std::size_t j = 0; j < a.recovery.corners.size(); ++j)
      EXPECT_TRUE(a.recovery.corners[j] == b.recovery.corners[j]);
    EXPECT_EQ(a.recovery.stats.refined, b.recovery.stats.refined);
    EXPECT_EQ(a.recovery.stats.refine_final_cost, b.recovery.stats.refine_final_cost);
  }
}

TEST(Recovery, CeresRefinementChangesSomeFitsOnNoisyData) {
  const Shape s = testing::sample_cube_surface(30000, 6, 0.5);
  ExtractOptions lin;
  lin.refine = RefineMethod::None;
  const FeatureResult a = extract_features(s.cloud, lin);
  const FeatureResult b = extract_features(s.cloud);
  EXPECT_EQ(a.recovery.stats.refined, 0u);
  EXPECT_GT(b.recovery.stats.refined, 0u);
  EXPECT_GT(b.recovery.stats.refine_changed, 0u);
  EXPECT_LE(b.recovery.stats.refine_final_cost, b.recovery.stats.refine_initial_cost);
  const LineRms ra = line_rms(s, a, s.creases), rb = line_rms(s, b, s.creases);
  std::cout << std::fixed << std::setprecision(5) << "cube 30k noise 0.5: line RMS linear " << ra.recovered
            << ", refined " << rb.recovered << ", detected " << ra.detected << '\n';
  EXPECT_LT(rb.recovered, ra.detected);
}

// ---------------------------------------------------------------- hand-made strips

/// recover_features on strips laid by hand over a sampled shape, with the
/// graph, density, noise and options that extract_features would use.
struct HandMade {
  Shape s;
  NeighborGraph graph;
  Eigen::VectorXd density;
  double mu = 0;
  RecoveryOptions options;
  std::vector<Strip> strips;
  std::vector<std::uint8_t> labels;

  explicit HandMade(Shape shape) : s(std::move(shape)) {
    graph = knn_graph(s.cloud.points, KnnOptions{});
    density = sampling_density(s.cloud.points, graph, 0);
    mu = density.mean();
    const NoiseEstimate noise = estimate_noise(s.cloud.points, graph, density);
    const AutoParameters a = choose_parameters(noise);
    options.rings = a.recovery_rings;
    options.junction_rings = a.junction_rings;
    options.grow_rings = a.grow_rings;
    options.widest_rings = a.widest_rings;
    options.fit_stride = a.fit_stride;
    options.grow_tolerance = a.grow_tolerance;
    options.mixture_iterations = a.mixture_iterations;
    options.refine_options.scale = a.loss_scale;
    options.noise = noise.sigma;
    labels.assign(static_cast<std::size_t>(s.cloud.points.rows()), 0);
  }
  /// The sample nearest to x.
  std::int32_t nearest(const Eigen::Vector3d& x) const {
    Eigen::Index best = 0;
    (s.cloud.points.rowwise() - x.transpose()).rowwise().squaredNorm().minCoeff(&best);
    return static_cast<std::int32_t>(best);
  }
  /// A crease strip from the point `from` along the segment a -> b, one
  /// sample about every mu.
  void add_strip(std::int32_t from, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    Strip st;
    st.vertices.push_back(from);
    const int steps = static_cast<int>((b - a).norm() / mu);
    for (int i = 1; i <= steps; ++i) {
      const std::int32_t q = nearest(a + (b - a) * (static_cast<double>(i) / steps));
      if (std::find(st.vertices.begin(), st.vertices.end(), q) == st.vertices.end()) st.vertices.push_back(q);
    }
    for (const std::int32_t q : st.vertices) labels[static_cast<std::size_t>(q)] |= kLabelCrease;
    strips.push_back(st);
  }
  RecoveryResult run() {
    for (const Strip& st : strips)
      for (const std::int32_t end : {st.vertices.front(), st.vertices.back()}) {
        int ends = 0;
        for (const Strip& o : strips) ends += (o.vertices.front() == end) + (o.vertices.back() == end);
        if (ends >= 3) labels[static_cast<std::size_t>(end)] |= kLabelJunction;
      }
    return recover_features(s.cloud.points, graph, density, strips, labels, options);
  }
};

TEST(Recovery, StripOffTheCreaseIsFittedFromConsensusPlanes) {
  // A strip 1.6 mu off a shallow crease (faces 40 degrees apart), on one
  // face: split about its own points, each side of the votes may hold both
  // faces, and the planes fitted to them nearly coincide. Started again
  // from the neighborhood's consensus planes, those fits find the faces.
  HandMade h(testing::sample_wedge(40000, 9, 140.0, 0.73));  // 0.5 mu
  ASSERT_GT(h.options.mixture_iterations, 0);
  const double phi = 20.0 * 3.14159265358979323846 / 180.0;  // the faces run along (0, +-cos phi, sin phi)
  const Eigen::Vector3d off = 1.6 * h.mu * Eigen::Vector3d(0, std::cos(phi), std::sin(phi));
  const Eigen::Vector3d a = off - Eigen::Vector3d(0.6, 0, 0), b = off + Eigen::Vector3d(0.6, 0, 0);
  h.add_strip(h.nearest(a), a, b);
  const Strip& st = h.strips[0];
  const auto line_rms = [&](const Points& line) {  // distance to the crease, the x axis
    double sum = 0;
    for (Eigen::Index i = 0; i < line.rows(); ++i) sum += line(i, 1) * line(i, 1) + line(i, 2) * line(i, 2);
    return std::sqrt(sum / static_cast<double>(line.rows())) / h.mu;
  };
  Points detected(static_cast<Eigen::Index>(st.vertices.size()), 3);
  for (std::size_t i = 0; i < st.vertices.size(); ++i)
    detected.row(static_cast<Eigen::Index>(i)) = h.s.cloud.points.row(st.vertices[i]);
  const RecoveryResult r = h.run();
  h.options.wedge_restarts = false;
  const RecoveryResult plain = h.run();
  std::cout << std::fixed << std::setprecision(3)
            << "strip 1.6 mu off a crease of 40 degrees: " << r.stats.wedges_restarted << " of " << st.vertices.size()
            << " fits restarted; line RMS " << line_rms(detected) << " detected, " << line_rms(plain.lines[0])
            << " without restarts, " << line_rms(r.lines[0]) << " with them (mu)\n";
  EXPECT_GT(r.stats.wedges_restarted, 0u);
  EXPECT_EQ(plain.stats.wedges_restarted, 0u);
  EXPECT_LT(line_rms(r.lines[0]), 0.2);
  EXPECT_GT(line_rms(plain.lines[0]), 2.0 * line_rms(r.lines[0]));
}

TEST(Recovery, SpurAtACornerIsLeftOut) {
  // A cube corner's three edges and a fourth strip into the middle of one
  // face (a spur, as the detection leaves them off corners under noise):
  // the two sectors either side of the spur are one face, so the four
  // strips give no corner; without the spur, the three faces give it.
  HandMade h(testing::sample_cube_corner(40000, 3, 0.73));  // 0.5 mu
  ASSERT_GT(h.options.mixture_iterations, 0);               // the noisy regime
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  const std::int32_t c = h.nearest(o);
  const Eigen::Vector3d pc = h.s.cloud.points.row(c).transpose();
  h.add_strip(c, pc, Eigen::Vector3d(0.6, 0, 0));
  h.add_strip(c, pc, Eigen::Vector3d(0, 0.6, 0));
  h.add_strip(c, pc, Eigen::Vector3d(0, 0, 0.6));
  h.add_strip(c, pc, Eigen::Vector3d(0.35, 0.35, 0));  // on the face z = 0
  const RecoveryResult r = h.run();
  ASSERT_EQ(r.junctions.size(), 1u);
  EXPECT_EQ(r.stats.corners, 1u);
  EXPECT_EQ(r.stats.corners_spurs, 1u);
  EXPECT_EQ(r.corner_planes[0].size(), 3u);
  h.options.drop_spurs = false;
  const RecoveryResult kept = h.run();
  EXPECT_EQ(kept.stats.corners_failed, 1u);
  EXPECT_EQ(kept.stats.corners_spurs, 0u);
  const double err = r.corners[0].norm() / h.mu;
  std::cout << std::fixed << std::setprecision(3) << "cube corner with a spur: corner " << err << " mu off, from "
            << r.corner_planes[0].size()
            << " of 4 strips (keeping the spur: no corner fit, its strips' wedge fits place it "
            << kept.corners[0].norm() / h.mu << " mu off)\n";
  EXPECT_LT(err, 0.5);
}

TEST(Recovery, JunctionWithoutACornerSitsOnItsCrease) {
  // A straight crease split by a spur off it: no corner fits the junction
  // (two of its sectors are one face). Its point, a sample 1.2 mu off the
  // crease, moves onto the crease with its strips' wedge fits.
  HandMade h(testing::sample_wedge(40000, 5, 90.0, 0.73));  // 0.5 mu
  ASSERT_GT(h.options.mixture_iterations, 0);
  const double phi = 0.25 * 3.14159265358979323846;  // the faces run along (0, +-cos phi, sin phi)
  const Eigen::Vector3d face(0, std::cos(phi), std::sin(phi));
  const std::int32_t c = h.nearest(1.2 * h.mu * face);
  const Eigen::Vector3d pc = h.s.cloud.points.row(c).transpose();
  const auto off_crease = [&](const Eigen::Vector3d& x) { return std::hypot(x.y(), x.z()) / h.mu; };
  h.add_strip(c, pc, Eigen::Vector3d(-0.7, 0, 0));
  h.add_strip(c, pc, Eigen::Vector3d(0.7, 0, 0));
  h.add_strip(c, pc, 0.5 * face);
  const RecoveryResult r = h.run();
  ASSERT_EQ(r.junctions.size(), 1u);
  EXPECT_EQ(r.stats.corners_failed, 1u);
  std::cout << std::fixed << std::setprecision(3) << "junction of a crease and a spur: detected " << off_crease(pc)
            << " mu off the crease, placed " << off_crease(r.corners[0]) << " mu off\n";
  EXPECT_GT(off_crease(pc), 0.9);
  EXPECT_LT(off_crease(r.corners[0]), 0.3);
  // The crease strips end where the junction went.
  for (std::size_t k = 0; k < 2; ++k) EXPECT_TRUE(r.lines[k].row(0).transpose() == r.corners[0]);
}

// ---------------------------------------------------------------- noise estimate

TEST(Noise, EstimateGrowsWithNoiseAndPicksTheRegime) {
  double last = -1;
  for (const double noise : {0.0, 0.2, 0.5, 1.0}) {
    const Shape s = testing::sample_cube_surface(30000, 2, noise);
    const NeighborGraph g = knn_graph(s.cloud.points);
    const Eigen::VectorXd mu = sampling_density(s.cloud.points, g);
    const NoiseEstimate e = estimate_noise(s.cloud.points, g, mu, 1);
    std::cout << "cube noise " << noise << ": estimate " << e.sigma << " -> " << choose_parameters(e).regime << '\n';
    EXPECT_GT(e.sigma, last);
    last = e.sigma;
    const std::string regime = choose_parameters(e).regime;
    if (noise == 0.0) {
      EXPECT_LT(e.sigma, 0.01);
      EXPECT_EQ(regime, "clean");
    }
    if (noise == 0.5) {
      EXPECT_EQ(regime, "noisy");
    }
    if (noise == 1.0) {
      EXPECT_EQ(regime, "very noisy");
    }
  }
}

// The Delaunay graph's estimate (2-rings, its smaller mu) picks the same
// regime as the kNN graph's on the same cloud.
// A part made mostly of features: a sawtooth of right-angle folds whose
// faces are about 5 mu wide, where most points' neighborhoods reach a fold. Its noise estimate
// reads that of a plane with the same noise (the lower quartile of the
// points' ratios is still on the faces), not the folds' (the median is not).
TEST(Noise, EstimateIsTheFacesOnAPartMadeOfFeatures) {
  const std::size_t n = 40000;
  // Folds every `pitch` along x, faces at 45 degrees, over [0, 2] x [0, 2].
  const int teeth = 32;
  const double pitch = 2.0 / teeth;
  TriangleMesh saw;
  saw.vertices.resize(2 * (teeth + 1), 3);
  for (int i = 0; i <= teeth; ++i)
    for (int j = 0; j < 2; ++j)
      saw.vertices.row(2 * i + j) << i * pitch, 2.0 * j, (i % 2) * pitch;
  saw.faces.resize(2 * teeth, 3);
  for (int i = 0; i < teeth; ++i) {
    saw.faces.row(2 * i) << 2 * i, 2 * i + 2, 2 * i + 1;
    saw.faces.row(2 * i + 1) << 2 * i + 1, 2 * i + 2, 2 * i + 3;
  }
  for (const double noise : {0.0, 0.1, 0.25}) {
    SCOPED_TRACE(noise);
    const Shape s = testing::sample_mesh(saw, n, 7, noise);
    const Shape flat = testing::sample_plane(n, 7, noise, 2.0 * std::sqrt(std::sqrt(2.0)));
    const NeighborGraph g = knn_graph(s.cloud.points);
    const Eigen::VectorXd mu = sampling_density(s.cloud.points, g);
    const NeighborGraph gf = knn_graph(flat.cloud.points);
    const Eigen::VectorXd muf = sampling_density(flat.cloud.points, gf);
    // Faces about 5 mu wide: a kNN 1-ring (about 1.5 mu) reaches a fold from more than half the points.
    ASSERT_LT(pitch * std::sqrt(2.0) / mu.mean(), 6.0);
    const double e = estimate_noise(s.cloud.points, g, mu, 1).sigma;
    const double f = estimate_noise(flat.cloud.points, gf, muf, 1).sigma;
    std::cout << "sawtooth noise " << noise << ": estimate " << e << ", plane " << f << '\n';
    EXPECT_LT(e, noise == 0.0 ? 0.01 : 1.25 * f);
  }
}

TEST(Noise, DelaunayGraphPicksTheKnnRegime) {
  for (const double noise : {0.0, 0.2, 0.5, 1.0}) {
    SCOPED_TRACE(noise);
    const Shape s = testing::sample_cube_surface(30000, 2, noise);
    const NeighborGraph g = knn_graph(s.cloud.points);
    const NoiseEstimate e = estimate_noise(s.cloud.points, g, sampling_density(s.cloud.points, g), 4);
    const NeighborGraph d = delaunay_graph(s.cloud.points).graph;
    const NoiseEstimate f = estimate_noise(s.cloud.points, d, sampling_density(s.cloud.points, d), 4, 0, 2);
    std::cout << "cube noise " << noise << ": knn " << e.sigma << " " << choose_parameters(e).regime << ", delaunay "
              << f.sigma << " " << choose_parameters(f, GraphKind::Delaunay).regime << '\n';
    EXPECT_EQ(choose_parameters(f, GraphKind::Delaunay).regime, choose_parameters(e).regime);
  }
  NoiseEstimate e;
  e.sigma = 0.18;  // noisy in units of the kNN graph's mu, clean in the Delaunay graph's
  EXPECT_EQ(choose_parameters(e).regime, "noisy");
  EXPECT_EQ(choose_parameters(e, GraphKind::Delaunay).regime, "clean");
  EXPECT_EQ(choose_parameters(e, GraphKind::Delaunay).rings, choose_parameters(NoiseEstimate{}).rings);
  // The Delaunay clean row's tolerance is the higher one; at 0.18, in the
  // upper third of its clean estimates, it falls toward the noisy row's.
  EXPECT_GT(choose_parameters(NoiseEstimate{}, GraphKind::Delaunay).tau, choose_parameters(NoiseEstimate{}).tau);
  EXPECT_LT(choose_parameters(e, GraphKind::Delaunay).tau, choose_parameters(NoiseEstimate{}, GraphKind::Delaunay).tau);
  EXPECT_GT(choose_parameters(e, GraphKind::Delaunay).tau, choose_parameters(e).tau);
}

TEST(Noise, GivenValuesOverrideTheChoice) {
  const Shape s = testing::sample_cube_surface(20000, 2, 0.5);
  ExtractOptions o;
  o.rings = 2;
  o.tau = 1.0;
  const FeatureResult r = extract_features(s.cloud, o);
  EXPECT_EQ(r.parameters.rings, 2);
  EXPECT_EQ(r.parameters.tau, 1.0);
  EXPECT_EQ(r.parameters.recovery_rings, 4);  // still chosen: "noisy"
  EXPECT_EQ(r.parameters.regime, "noisy (some values given)");
}

}  // namespace
}  // namespace featline
