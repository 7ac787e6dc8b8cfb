#pragma once
// The walks around the faces of a feature result (Sec. 5.1: the fronts
// start from the feature lines). The recovered creases and borders are
// resampled by the sizing into chains; every crease has two sides and every
// border one; a walk follows one side of a chain, turns at a junction into
// the next chain of the same sector and turns back at a free crease end, so
// each walk is a closed loop around (part of) one face, with the face on its
// left seen along the walk's normals. Private to the mesher.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "featline/result.h"
#include "featline/types.h"
#include "geometry/kdtree.h"

namespace featline::mesher::detail {

struct WalkNode {
  std::int32_t v = -1;                           ///< feature vertex
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();  ///< normal of the walk's face there
};

struct FaceWalks {
  std::vector<Eigen::Vector3d> vertices;  ///< feature vertices
  std::vector<std::vector<WalkNode>> walks;
  std::vector<std::int32_t> walk_face;             ///< per walk: its face (walks of one face share it)
  std::vector<std::int32_t> point_face;            ///< per input point: its face, -1 for none
  std::vector<std::array<std::int32_t, 2>> edges;  ///< feature edges (vertex ids)
  std::vector<FeatureKind> kind;                   ///< per feature edge
};

/// Target edge length at a point of absolute surface curvature k, where the
/// points scatter by rms about their local patch.
using SizeFunction = std::function<double(double k, double rms)>;

/// Walks of `result` (with recovery) over `points`; mu is the mean spacing.
/// Walks are oriented so that their normals agree with result.normals.
FaceWalks face_walks(const Points& points, const KdTree3& tree, const FeatureResult& result, double mu,
                     const SizeFunction& size_for);

}  // namespace featline::mesher::detail
