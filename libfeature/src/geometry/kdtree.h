#pragma once
/// @file kdtree.h
/// A kd-tree over the rows of an N x 3 array (nanoflann inside; its headers
/// stay private), for the neighbor graph, the Delaunay graph's checks, the
/// mesher and the tests.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "featline/types.h"

namespace featline {

class KdTree3 {
 public:
  /// Builds the tree; `points` must outlive it and stay unchanged.
  explicit KdTree3(const Points& points, int leaf_size = 16);
  ~KdTree3();
  KdTree3(KdTree3&&) noexcept;
  KdTree3& operator=(KdTree3&&) noexcept;
  KdTree3(const KdTree3&) = delete;
  KdTree3& operator=(const KdTree3&) = delete;

  /// The up to k points nearest to q (x y z), nearest first, and their
  /// squared distances; returns how many were found. Thread-safe.
  std::size_t nearest(const double* q, std::size_t k, std::int32_t* ids, double* d2) const;
  /// Every point at squared distance at most r2 from q, as (id, squared
  /// distance) in no particular order (out is cleared first).
  void within(const double* q, double r2, std::vector<std::pair<std::int32_t, double>>& out) const;
  /// Whether some point lies at squared distance below r2 from q (stops at
  /// the first).
  bool any_closer(const double* q, double r2) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace featline
