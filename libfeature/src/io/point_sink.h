#pragma once
/// @file point_sink.h
/// Where the point readers put what they parse: growing N x 3 buffers and
/// the non-finite policy of ReadOptions::drop_invalid.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "featline/io.h"

namespace featline::io {

/// Rows appended to an N x 3 matrix whose capacity grows geometrically;
/// Eigen reallocates with realloc, so growing and the final shrink are cheap.
class RowBuffer {
 public:
  void reserve(std::size_t rows) {
    if (static_cast<Eigen::Index>(rows) > m_.rows()) m_.conservativeResize(static_cast<Eigen::Index>(rows), 3);
  }
  void push(const double* v) {
    if (n_ == m_.rows()) m_.conservativeResize(std::max<Eigen::Index>(1024, 2 * m_.rows()), 3);
    double* row = m_.data() + 3 * n_;
    row[0] = v[0];
    row[1] = v[1];
    row[2] = v[2];
    ++n_;
  }
  Eigen::Index size() const { return n_; }
  void clear() {
    m_.resize(0, 3);
    n_ = 0;
  }
  /// Keeps the rows i with keep[i], in order.
  void compact(const std::vector<char>& keep) {
    Eigen::Index j = 0;
    for (Eigen::Index i = 0; i < n_; ++i) {
      if (keep[static_cast<std::size_t>(i)]) m_.row(j++) = m_.row(i);
    }
    n_ = j;
  }
  /// The rows pushed, as an n x 3 matrix; the buffer is left empty.
  Points take() {
    if (m_.rows() != n_) m_.conservativeResize(n_, 3);
    Points out = std::move(m_);
    m_.resize(0, 3);
    n_ = 0;
    return out;
  }

 private:
  Points m_ = Points(0, 3);
  Eigen::Index n_ = 0;
};

/// Collects points (and normals) and applies the non-finite policy.
class PointSink {
 public:
  PointSink(bool drop_invalid, std::size_t expected) : drop_(drop_invalid), expected_(expected) {
    xyz_.reserve(expected);
  }

  /// Adds v[0..2] and, when has_normal, the normal v[3..5]. Normals are kept
  /// only when the first point and every later one has them. Returns nullptr
  /// when the point was kept or dropped, else what is wrong with it.
  const char* add(const double* v, bool has_normal) {
    if (!decided_) {
      decided_ = true;
      normals_ = has_normal;
      if (normals_) nrm_.reserve(expected_);
    } else if (normals_ && !has_normal) {
      normals_ = false;
      nrm_.clear();
    }
    const char* bad = nullptr;
    if (!(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]))) {
      bad = "non-finite coordinate";
    } else if (has_normal && !(std::isfinite(v[3]) && std::isfinite(v[4]) && std::isfinite(v[5]))) {
      bad = "non-finite normal";
    }
    if (bad != nullptr) {
      if (!drop_) return bad;
      ++dropped_;
      return nullptr;
    }
    xyz_.push(v);
    if (normals_) nrm_.push(v + 3);
    return nullptr;
  }

  PointCloud finish(ReadInfo& info) {
    PointCloud cloud;
    cloud.points = xyz_.take();
    if (normals_ && cloud.points.rows() > 0) {
      cloud.normals = nrm_.take();
    } else {
      cloud.normals.resize(0, 3);
    }
    info.dropped_invalid += dropped_;
    return cloud;
  }

 private:
  bool drop_;
  std::size_t expected_;
  bool decided_ = false;
  bool normals_ = false;
  std::size_t dropped_ = 0;
  RowBuffer xyz_, nrm_;
};

/// A reservation that a lying header cannot blow up: at most one point per
/// `min_bytes` bytes of the file.
inline std::size_t bounded(std::uint64_t declared, std::size_t bytes, std::size_t min_bytes) {
  return static_cast<std::size_t>(std::min<std::uint64_t>(declared, bytes / min_bytes + 1));
}

}  // namespace featline::io
