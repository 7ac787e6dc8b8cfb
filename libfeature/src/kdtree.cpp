#include "geometry/kdtree.h"

#include <nanoflann.hpp>

namespace featline {

namespace {

// nanoflann's dataset adaptor over the N x 3 array.
struct PointsAdaptor {
  const Points& p;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(p.rows()); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const {
    return p(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(d));
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointsAdaptor>, PointsAdaptor,
                                                 3, std::int32_t>;

// A result set that stops at the first point closer than the limit.
struct AnyCloser {
  double limit;
  bool found = false;
  std::size_t size() const { return found ? 1 : 0; }
  bool full() const { return true; }
  bool addPoint(double dist, std::int32_t) {
    if (dist < limit) {
      found = true;
      return false;
    }
    return true;
  }
  double worstDist() const { return limit; }
};

}  // namespace

struct KdTree3::Impl {
  PointsAdaptor adaptor;
  Tree tree;
  Impl(const Points& p, int leaf) : adaptor{p}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(leaf)) {
    tree.buildIndex();
  }
};

KdTree3::KdTree3(const Points& points, int leaf_size)
    : impl_(std::make_unique<Impl>(points, leaf_size > 0 ? leaf_size : 16)) {}
KdTree3::~KdTree3() = default;
KdTree3::KdTree3(KdTree3&&) noexcept = default;
KdTree3& KdTree3::operator=(KdTree3&&) noexcept = default;

std::size_t KdTree3::nearest(const double* q, std::size_t k, std::int32_t* ids, double* d2) const {
  if (k == 0) return 0;
  return impl_->tree.knnSearch(q, k, ids, d2);
}

void KdTree3::within(const double* q, double r2, std::vector<std::pair<std::int32_t, double>>& out) const {
  out.clear();
  impl_->tree.radiusSearch(q, r2, out, nanoflann::SearchParams(32, 0, false));
}

bool KdTree3::any_closer(const double* q, double r2) const {
  AnyCloser any{r2};
  impl_->tree.findNeighbors(any, q, nanoflann::SearchParams(32, 0.0f, false));
  return any.found;
}

}  // namespace featline
