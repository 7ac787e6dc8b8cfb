#pragma once
// Segments and points on a hashed grid, for the line and mesh metrics
// (private to tests/support; independent of the library's kd-tree, which the
// metrics measure).

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include "metrics.h"
#include "shapes.h"

namespace featline::testing::grid {

/// Hash of an integer cell; collisions only add candidates, never lose any.
inline std::uint64_t cell_key(std::int64_t x, std::int64_t y, std::int64_t z) {
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull;
  h ^= static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
  h ^= static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
  return h;
}

inline std::int64_t cell_of(double v, double cell) { return static_cast<std::int64_t>(std::floor(v / cell)); }

/// Segments bucketed on a grid of cell size 2 tol: every segment within tol
/// of a point p is listed in one of the 27 cells around p. Each segment is
/// sampled at steps <= tol / 2, so some sample lies within tol / 4 of the
/// point of the segment closest to p, hence within 1.25 tol < one cell of p.
class SegmentGrid {
 public:
  SegmentGrid(const std::vector<Segment>& segs, double tol) : segs_(segs), cell_(2.0 * tol) {
    for (std::size_t s = 0; s < segs.size(); ++s) {
      const Eigen::Vector3d d = segs[s].b - segs[s].a;
      const auto steps = static_cast<std::size_t>(std::ceil(d.norm() / (0.5 * tol)));
      for (std::size_t j = 0; j <= steps; ++j) {
        const double t = steps == 0 ? 0.0 : static_cast<double>(j) / static_cast<double>(steps);
        const Eigen::Vector3d q = segs[s].a + t * d;
        std::vector<std::int32_t>& bucket =
            cells_[cell_key(cell_of(q.x(), cell_), cell_of(q.y(), cell_), cell_of(q.z(), cell_))];
        const auto id = static_cast<std::int32_t>(s);
        if (bucket.empty() || bucket.back() != id) bucket.push_back(id);
      }
    }
  }

  /// Distance from p to the nearest segment if it is at most `limit`
  /// (<= tol), otherwise +infinity.
  double nearest(const Eigen::Vector3d& p, double limit) const {
    double best = std::numeric_limits<double>::infinity();
    const std::int64_t cx = cell_of(p.x(), cell_), cy = cell_of(p.y(), cell_), cz = cell_of(p.z(), cell_);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(cell_key(cx + dx, cy + dy, cz + dz));
          if (it == cells_.end()) continue;
          for (const std::int32_t s : it->second)
            best = std::min(best, point_segment_distance(p, segs_[static_cast<std::size_t>(s)]));
        }
    return best <= limit ? best : std::numeric_limits<double>::infinity();
  }

  /// Whether some segment lies within `limit` (<= tol) of p.
  bool near(const Eigen::Vector3d& p, double limit) const { return nearest(p, limit) <= limit; }

 private:
  const std::vector<Segment>& segs_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> cells_;
};

/// Points bucketed on a grid of cell size tol: every point within tol of p
/// lies in one of the 27 cells around p.
class PointGrid {
 public:
  PointGrid(const Points& points, double tol) : points_(points), cell_(tol) {
    for (Eigen::Index i = 0; i < points.rows(); ++i)
      cells_[cell_key(cell_of(points(i, 0), cell_), cell_of(points(i, 1), cell_), cell_of(points(i, 2), cell_))]
          .push_back(static_cast<std::int32_t>(i));
  }

  /// Whether some point lies within `limit` (<= tol) of p (squared distances compared).
  bool near(const Eigen::Vector3d& p, double limit) const {
    const double limit2 = limit * limit;
    const std::int64_t cx = cell_of(p.x(), cell_), cy = cell_of(p.y(), cell_), cz = cell_of(p.z(), cell_);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(cell_key(cx + dx, cy + dy, cz + dz));
          if (it == cells_.end()) continue;
          for (const std::int32_t i : it->second)
            if ((points_.row(i).transpose() - p).squaredNorm() <= limit2) return true;
        }
    return false;
  }

 private:
  const Points& points_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> cells_;
};

}  // namespace featline::testing::grid
