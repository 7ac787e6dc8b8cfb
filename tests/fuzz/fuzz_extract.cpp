// libFuzzer target: extract_features (detection and recovery, default
// options, one thread) and enrich_point_cloud on a small cloud made of the
// input bytes, then the writers of the output contract read back.
//
// Input: byte 0 flags (bit 0: int16 coordinates, else int8; bit 1: an int8
// normal follows each point; bit 2: the Delaunay graph), byte 1 a power-of-
// two scale 2^(8 b) for its int8 value b (up to 2^1008, so that the points
// stay finite), then up to kMaxPoints points. Coordinates on a small integer
// grid make duplicates, collinear and coplanar sets common; the scale
// reaches subnormal and near-overflowing coordinates.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "featline/enrich.h"
#include "featline/extract.h"
#include "featline/io.h"
#include "featline/types.h"
#include "fuzz_reader.h"

namespace {

using featline::fuzz::require;

constexpr std::size_t kMaxPoints = 400;

featline::PointCloud make_cloud(const std::uint8_t* data, std::size_t size, bool wide, bool normals, int exponent) {
  const std::size_t coord = wide ? 2 : 1;
  const std::size_t stride = 3 * coord + (normals ? 3 : 0);
  const std::size_t n = std::min(kMaxPoints, size / stride);
  featline::PointCloud cloud;
  cloud.points.resize(static_cast<Eigen::Index>(n), 3);
  cloud.normals.resize(normals ? static_cast<Eigen::Index>(n) : 0, 3);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = data + i * stride;
    for (int c = 0; c < 3; ++c) {
      double v = 0;
      if (wide) {
        std::int16_t q = 0;
        std::memcpy(&q, p + 2 * c, 2);
        v = q;
      } else {
        v = static_cast<std::int8_t>(p[c]);
      }
      cloud.points(static_cast<Eigen::Index>(i), c) = std::ldexp(v, exponent);
    }
    for (int c = 0; c < 3 && normals; ++c) {
      cloud.normals(static_cast<Eigen::Index>(i), c) = static_cast<std::int8_t>(p[3 * coord + c]);
    }
  }
  return cloud;
}

bool all_finite(const Eigen::VectorXd& v, std::size_t n) {
  return static_cast<std::size_t>(v.size()) == n && v.allFinite();
}

void check_result(const featline::PointCloud& cloud, const featline::FeatureResult& r) {
  const std::size_t n = cloud.size();
  const auto N = static_cast<Eigen::Index>(n);
  require(r.labels.size() == n);
  require(r.normals.rows() == N && r.normals.allFinite());
  require(all_finite(r.density, n) && all_finite(r.curvature, n) && all_finite(r.crease_penalty, n) &&
          all_finite(r.border_penalty, n) && all_finite(r.corner_penalty, n));
  for (const auto* edges : {&r.crease_edges, &r.border_edges}) {
    for (const featline::Edge& e : *edges) require(e.a >= 0 && e.a < e.b && static_cast<std::size_t>(e.b) < n);
  }
  for (const featline::Strip& s : r.strips) {
    for (std::int32_t v : s.vertices) require(v >= 0 && static_cast<std::size_t>(v) < n);
  }
  if (!r.recovered) return;
  const featline::RecoveryResult& rec = r.recovery;
  require(rec.positions.rows() == N && rec.positions.allFinite());
  require(rec.side.size() == n);
  const auto first_sector = static_cast<std::int32_t>(2 * r.strips.size());
  for (std::int32_t s : rec.side) {
    require(s >= -1);
    require(s < first_sector || (!rec.sector_base.empty() && s >= rec.sector_base.front()));
  }
  require(rec.corners.size() == rec.junctions.size() && rec.corner_planes.size() == rec.junctions.size());
  for (const Eigen::Vector3d& c : rec.corners) require(c.allFinite());
  for (const featline::Points& line : rec.lines) require(line.allFinite());
}

void check_enriched(const featline::PointCloud& cloud, const featline::EnrichResult& e) {
  const auto rows = e.points.rows();
  require(rows == static_cast<Eigen::Index>(cloud.size() + e.num_added()));
  require(e.normals.rows() == rows && static_cast<Eigen::Index>(e.added.size()) == rows);
  require(e.points.allFinite() && e.normals.allFinite());
  for (std::uint8_t a : e.added) require(a <= 3);
}

/// LABELS.ply and LINES.obj, read back (LABELS.ply only when its floats
/// can hold the points).
void check_writers(const featline::PointCloud& cloud, const featline::FeatureResult& r) {
  const std::string labels = featline::fuzz::temp_path("_labels.ply");
  featline::write_labels_ply(labels, cloud, r);
  if (cloud.points.cwiseAbs().maxCoeff() < 1e38) {
    const featline::PointCloud back = featline::read_point_cloud(labels);
    require(back.size() == cloud.size() && back.normals.rows() == back.points.rows());
  }
  const std::string lines = featline::fuzz::temp_path("_lines.obj");
  featline::write_lines(lines, cloud, r);
  featline::read_point_cloud(lines);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return -1;
  const std::uint8_t flags = data[0];
  const int exponent = std::min(1008, 8 * static_cast<std::int8_t>(data[1]));
  const featline::PointCloud cloud = make_cloud(data + 2, size - 2, flags & 1, flags & 2, exponent);

  featline::ExtractOptions opt;
  opt.threads = 1;
  if (flags & 4) opt.graph = featline::GraphKind::Delaunay;
  // The documented preconditions: N > k, |coordinates| <= kMaxCoordinate.
  if (cloud.size() <= static_cast<std::size_t>(opt.k) ||
      cloud.points.cwiseAbs().maxCoeff() > featline::kMaxCoordinate) {
    try {
      featline::extract_features(cloud, opt);
    } catch (const std::invalid_argument&) {
      return 0;
    }
    __builtin_trap();
  }
  featline::FeatureResult r;
  try {
    r = featline::extract_features(cloud, opt);
  } catch (const featline::DelaunayError&) {
    return 0;  // Qhull gave up: an outcome delaunay_graph documents
  }
  check_result(cloud, r);
  if (!r.recovered) return 0;
  featline::EnrichOptions eopt;
  eopt.threads = 1;
  check_enriched(cloud, featline::enrich_point_cloud(cloud, r, eopt));
  check_writers(cloud, r);
  return 0;
}
