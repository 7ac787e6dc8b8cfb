// libFuzzer target: the mesher (mesh_point_cloud, Sec. 5.1) on small clouds
// made of the input bytes, after detection and recovery (default options,
// one thread).
//
// Input: byte 0 flags (bit 0: int16 coordinates, else int8; bit 1: mesh
// without the features; bits 2-3: relax sweeps 0-3), then up to kMaxPoints
// points. Coordinates on a small integer grid make duplicates, collinear and
// coplanar sets common. std::invalid_argument is the documented outcome of
// too few points; the mesh must index its own vertices and be finite.

#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "featline/extract.h"
#include "featline/mesher/mesher.h"
#include "featline/types.h"
#include "fuzz_reader.h"

namespace {

using featline::fuzz::require;

constexpr std::size_t kMaxPoints = 300;

featline::Points make_points(const std::uint8_t* data, std::size_t size, bool wide) {
  const std::size_t stride = wide ? 6 : 3;
  const std::size_t n = std::min(kMaxPoints, size / stride);
  featline::Points p(static_cast<Eigen::Index>(n), 3);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      if (wide) {
        std::int16_t q = 0;
        std::memcpy(&q, data + i * stride + 2 * c, 2);
        p(static_cast<Eigen::Index>(i), c) = q;
      } else {
        p(static_cast<Eigen::Index>(i), c) = static_cast<std::int8_t>(data[i * stride + c]);
      }
    }
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return -1;
  omp_set_num_threads(1);
  const std::uint8_t flags = data[0];
  featline::PointCloud cloud;
  cloud.points = make_points(data + 1, size - 1, flags & 1);
  featline::ExtractOptions opt;
  opt.threads = 1;
  if (cloud.size() <= static_cast<std::size_t>(opt.k)) return 0;  // extract_features' precondition
  featline::FeatureResult r;
  try {
    r = featline::extract_features(cloud, opt);
  } catch (const featline::DelaunayError&) {
    return 0;
  }
  featline::mesher::MeshOptions mo;
  mo.features = !(flags & 2);
  mo.relax = (flags >> 2) & 3;
  featline::mesher::MeshResult m;
  try {
    m = featline::mesher::mesh_point_cloud(cloud.points, r, mo);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const auto nv = m.vertices.rows();
  require(m.vertices.allFinite());
  for (const auto& t : m.triangles)
    for (const std::int32_t v : t) require(v >= 0 && v < nv);
  for (const auto& e : m.feature_edges) require(e[0] >= 0 && e[0] < nv && e[1] >= 0 && e[1] < nv);
  require(m.feature_kind.size() == m.feature_edges.size());
  return 0;
}
