#include "metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "geometry/kdtree.h"
#include "segment_grid.h"

namespace featline::testing {

namespace {

using Vec3 = Eigen::Vector3d;

using grid::cell_key;
using grid::cell_of;
using grid::PointGrid;
using grid::SegmentGrid;

void finish(LineQuality& q) {
  q.precision = q.detected == 0 ? 1.0 : static_cast<double>(q.detected_near) / static_cast<double>(q.detected);
  q.recall = q.true_length > 0.0 ? q.covered_length / q.true_length : 1.0;
  const double s = q.precision + q.recall;
  q.f1 = s > 0.0 ? 2.0 * q.precision * q.recall / s : 0.0;
}

}  // namespace

double mean_nn_spacing(const Points& points) {
  if (points.rows() < 2) return 0.0;
  const KdTree3 tree(points);
  double sum = 0.0;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Eigen::Vector3d q = points.row(i).transpose();
    std::int32_t ids[2];
    double d2[2];
    if (tree.nearest(q.data(), 2, ids, d2) == 2) sum += std::sqrt(d2[1]);
  }
  return sum / static_cast<double>(points.rows());
}

double point_segment_distance(const Eigen::Vector3d& p, const Segment& s) {
  const Vec3 d = s.b - s.a;
  const double len2 = d.squaredNorm();
  double t = len2 > 0.0 ? (p - s.a).dot(d) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (p - (s.a + t * d)).norm();
}

LineQuality line_quality(const Points& points, const std::vector<bool>& detected, const std::vector<Segment>& truth,
                         double tol) {
  if (!(tol > 0.0)) throw std::invalid_argument("line_quality: tol must be positive");
  if (detected.size() != static_cast<std::size_t>(points.rows()))
    throw std::invalid_argument("line_quality: detected and points differ in size");
  LineQuality q;
  Points hits;
  {
    std::size_t count = 0;
    for (const bool d : detected) count += d ? 1 : 0;
    hits.resize(static_cast<Eigen::Index>(count), 3);
    Eigen::Index row = 0;
    for (std::size_t i = 0; i < detected.size(); ++i)
      if (detected[i]) hits.row(row++) = points.row(static_cast<Eigen::Index>(i));
    q.detected = count;
  }

  // Precision: exact distance to the nearest true segment.
  if (!truth.empty() && q.detected > 0) {
    const SegmentGrid grid(truth, tol);
    for (Eigen::Index i = 0; i < hits.rows(); ++i)
      if (std::isfinite(grid.nearest(hits.row(i).transpose(), tol))) ++q.detected_near;
  }

  // Recall: length-weighted coverage of the truth by detected points.
  for (const Segment& s : truth) q.true_length += (s.b - s.a).norm();
  if (q.detected > 0 && q.true_length > 0.0) {
    const PointGrid near_hits(hits, tol);
    for (const Segment& s : truth) {
      const Vec3 d = s.b - s.a;
      const double len = d.norm();
      if (!(len > 0.0)) continue;
      const auto pieces = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(len / (0.25 * tol))));
      const double piece = len / static_cast<double>(pieces);
      for (std::size_t j = 0; j < pieces; ++j) {
        const Vec3 m = s.a + ((static_cast<double>(j) + 0.5) / static_cast<double>(pieces)) * d;
        if (near_hits.near(m, tol)) q.covered_length += piece;
      }
    }
  }
  finish(q);
  return q;
}

LineQuality line_quality(const Points& points, const std::vector<std::uint8_t>& labels, std::uint8_t mask,
                         const std::vector<Segment>& truth, double tol) {
  std::vector<bool> detected(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) detected[i] = (labels[i] & mask) != 0;
  return line_quality(points, detected, truth, tol);
}

FeatureQuality feature_quality(const Shape& shape, const std::vector<std::uint8_t>& labels, double tol) {
  FeatureQuality f;
  f.crease = line_quality(shape.cloud.points, labels, kLabelCrease, shape.creases, tol);
  f.border = line_quality(shape.cloud.points, labels, kLabelBorder, shape.borders, tol);
  return f;
}

CornerQuality corner_quality(const Points& points, const std::vector<std::uint8_t>& labels,
                             const std::vector<Eigen::Vector3d>& corners, double tol) {
  if (labels.size() != static_cast<std::size_t>(points.rows()))
    throw std::invalid_argument("corner_quality: labels and points differ in size");
  CornerQuality q;
  q.true_corners = corners.size();
  std::vector<bool> found(corners.size(), false);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (!(labels[i] & kLabelJunction)) continue;
    ++q.junction_points;
    const Vec3 p = points.row(static_cast<Eigen::Index>(i)).transpose();
    bool near = false;
    for (std::size_t c = 0; c < corners.size(); ++c) {
      if ((p - corners[c]).norm() <= tol) {
        near = true;
        found[c] = true;
      }
    }
    if (near) ++q.junctions_near;
  }
  q.found = static_cast<std::size_t>(std::count(found.begin(), found.end(), true));
  return q;
}

RecoveryQuality recovery_quality(const Shape& shape, const FeatureResult& result, double tol) {
  RecoveryQuality q;
  if (!result.recovered) throw std::invalid_argument("recovery_quality: the result has no recovery");
  const SegmentGrid grid(shape.creases, tol);
  double sd = 0, ss = 0, sr = 0, sd_all = 0, sr_all = 0;
  const auto dist = [&](const Vec3& p) {
    double best = std::numeric_limits<double>::infinity();
    for (const Segment& s : shape.creases) best = std::min(best, point_segment_distance(p, s));
    return best;
  };
  for (std::size_t s = 0; s < result.strips.size(); ++s) {
    const Strip& strip = result.strips[s];
    if (strip.kind != FeatureKind::Crease) continue;
    for (std::size_t i = 0; i < strip.vertices.size(); ++i) {
      const std::int32_t v = strip.vertices[i];
      if (result.labels[static_cast<std::size_t>(v)] & kLabelJunction) continue;
      ++q.vertices;
      const Vec3 p = shape.cloud.points.row(v).transpose();
      const double d = dist(p);
      const double dr = dist(result.recovery.positions.row(v).transpose());
      sd_all += d * d;
      sr_all += dr * dr;
      if (!std::isfinite(grid.nearest(p, tol))) continue;
      ++q.measured;
      const double ds = dist(result.recovery.smoothed[s].row(static_cast<Eigen::Index>(i)).transpose());
      sd += d * d;
      ss += ds * ds;
      sr += dr * dr;
    }
  }
  if (q.vertices > 0) {
    q.rms_detected_all = std::sqrt(sd_all / static_cast<double>(q.vertices));
    q.rms_recovered_all = std::sqrt(sr_all / static_cast<double>(q.vertices));
  }
  if (q.measured > 0) {
    const double m = static_cast<double>(q.measured);
    q.rms_detected = std::sqrt(sd / m);
    q.rms_smoothed = std::sqrt(ss / m);
    q.rms_recovered = std::sqrt(sr / m);
  }
  double cd = 0, cr = 0, ca = 0;
  const auto nearest_corner = [&](const Vec3& p, double& nearest) {
    nearest = std::numeric_limits<double>::infinity();
    Vec3 truth = Vec3::Zero();
    for (const Vec3& c : shape.corners)
      if ((c - p).norm() < nearest) {
        nearest = (c - p).norm();
        truth = c;
      }
    return truth;
  };
  for (std::size_t j = 0; j < result.recovery.junctions.size(); ++j) {
    const Vec3 p = shape.cloud.points.row(result.recovery.junctions[j]).transpose();
    double best = 0;
    const Vec3 truth = nearest_corner(p, best);
    const std::vector<Vec3>* split =
        j < result.recovery.split_corners.size() ? &result.recovery.split_corners[j] : nullptr;
    if (split == nullptr || split->empty()) {
      double d = 0;
      nearest_corner(result.recovery.corners[j], d);
      ++q.junctions;
      ca += d * d;
    } else {
      for (const Vec3& c : *split) {
        double d = 0;
        nearest_corner(c, d);
        ++q.junctions;
        ca += d * d;
      }
    }
    if (best > 3.0 * tol) continue;
    if (split == nullptr || split->empty()) {
      ++q.corners;
      cd += best * best;
      cr += (result.recovery.corners[j] - truth).squaredNorm();
      continue;
    }
    // Two corners: each against its nearest true corner, the junction's point against both.
    for (const Vec3& c : *split) {
      double d = 0;
      const Vec3 t = nearest_corner(c, d);
      ++q.corners;
      cd += (p - t).squaredNorm();
      cr += d * d;
    }
  }
  if (q.junctions > 0 && !shape.corners.empty())
    q.corner_recovered_all = std::sqrt(ca / static_cast<double>(q.junctions));
  if (q.corners > 0) {
    q.corner_detected = std::sqrt(cd / static_cast<double>(q.corners));
    q.corner_recovered = std::sqrt(cr / static_cast<double>(q.corners));
  }
  return q;
}

std::vector<int> pattern_degrees(std::size_t num_vertices, const std::vector<Edge>& edges) {
  std::vector<int> deg(num_vertices, 0);
  for (const Edge& e : edges) {
    if (e.a < 0 || e.b < 0 || static_cast<std::size_t>(e.a) >= num_vertices ||
        static_cast<std::size_t>(e.b) >= num_vertices)
      throw std::invalid_argument("pattern_degrees: vertex id out of range");
    ++deg[static_cast<std::size_t>(e.a)];
    ++deg[static_cast<std::size_t>(e.b)];
  }
  return deg;
}

}  // namespace featline::testing
