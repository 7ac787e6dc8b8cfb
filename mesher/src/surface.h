#pragma once
// The sampled surface of the mesher (Sec. 5.1): local quadratic patches of
// the nearest points, and the orientation of the finished triangles.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common.h"
#include "featline/mesher/check.h"
#include "featline/types.h"
#include "geometry/kdtree.h"
#include "geometry/quadratic_patch.h"

namespace featline::mesher::detail {

// The sampled surface: local quadratic patches of the k nearest points.
class Surface {
 public:
  Surface(const Points& points, int k);

  double mu() const { return mu_; }
  std::size_t fits() const { return fits_; }

  // Distance from x to the nearest point of the cloud.
  double gap(const Vec3& x) const;

  const KdTree3& tree() const { return tree_; }
  const Points& points() const { return points_; }
  void set_faces(const std::vector<std::int32_t>* faces) { faces_ = faces; }

  // Patch of the points nearest to x (of face `face` only, when the points
  // have faces and face >= 0), its normal turned along `ref`.
  bool fit(const Vec3& x, const Vec3& ref, QuadraticPatch& patch, std::int32_t face = -1);

  // x moved onto the surface (two fit-and-project steps); its normal and
  // its patch's largest absolute curvature.
  bool project(const Vec3& x, const Vec3& ref, Vec3& out, Vec3& normal, double& curvature, std::int32_t face = -1,
               int steps = 2, double* rms = nullptr);

 private:
  const Points& points_;
  KdTree3 tree_;
  int k_;
  std::vector<std::int32_t> ids_, wide_ids_;
  std::vector<double> d2_, wide_d2_;
  const std::vector<std::int32_t>* faces_ = nullptr;
  double mu_ = 0;
  std::size_t fits_ = 0;
};

// Triangles turned consistently across every manifold edge (breadth
// first from the lowest triangle of each component); a closed component is
// then turned outward (positive signed volume), an open one to agree with
// `normals` at the nearest points when given. Returns whether every closed
// component needed or got that.
bool orient_triangles(const std::vector<Vec3>& V, Triangles& T, const KdTree3* tree, const Points* normals);

}  // namespace featline::mesher::detail
