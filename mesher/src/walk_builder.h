#pragma once
// The builder of face_walks (walks.h): the feature lines resampled into
// chains (chains.cpp), then walked around the faces (walks.cpp).

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "common.h"
#include "featline/result.h"
#include "geometry/kdtree.h"
#include "featline/types.h"
#include "walks.h"

namespace featline::mesher::detail {

// A resampled feature line with, per vertex, its tangent and the in-face
// directions of its sides (across the tangent); a border has side 0 only.
struct Chain {
  std::vector<std::int32_t> v;
  std::vector<Vec3> t, d[2];
  std::vector<double> h;  // target edge length
  std::vector<char> valid;
  bool closed = false;
  FeatureKind kind = FeatureKind::Crease;
  std::int32_t strip = -1;
  std::size_t size() const { return v.size(); }
  std::size_t edges() const { return closed ? v.size() : v.size() - 1; }
  void push(const Chain& from, std::size_t i) {
    v.push_back(from.v[i]);
    t.push_back(from.t[i]);
    d[0].push_back(from.d[0][i]);
    d[1].push_back(from.d[1][i]);
    h.push_back(from.h[i]);
    valid.push_back(from.valid[i]);
  }
};

class WalkBuilder {
 public:
  WalkBuilder(const Points& points, const KdTree3& tree, const FeatureResult& result, double mu,
              const SizeFunction& size_for)
      : points_(points), tree_(tree), result_(result), mu_(mu), size_for_(size_for) {}

  FaceWalks build();

 private:
  const Vec3& pos(std::int32_t v) const { return verts_[static_cast<std::size_t>(v)]; }

  // Tangent, side directions and curvature at x on strip s.
  void sides_at(const Vec3& x, const Vec3& t, std::int32_t strip, FeatureKind kind, bool by_gaps, Vec3 d[2],
                bool& valid, double& k, double& rms);

  // Every strip resampled finely, its vertices described, then thinned to
  // the sizing's spacing (vertices of the fine chain kept).
  void resample();

  // Vertices without a side estimate take the nearest one's along the chain.
  static void fill_invalid(Chain& ch);

  // A free crease end near a border joins it (a crease that runs into the
  // border of an open surface), at a border vertex or a new one.
  void snap_ends_to_borders();

  // Border vertices close to a new junction (`targets`, each within its
  // reach along the border) go: they are the rounded-off corner that the
  // junction replaces. `ends` counts the chain ends at each vertex.
  void drop_rounded_corners(const std::vector<std::int32_t>& targets, const std::vector<double>& target_reach,
                            const std::vector<int>& ends);

  // Chains cut where a vertex joins other than two chain edges.
  void split_at_branches();
  // Border chains with a free end go (below), and the vertices no chain
  // uses any more.
  void drop_open_borders();

  // Direction from the end `e` (0 front, 1 back) of chain c along it.
  Vec3 leaving(std::size_t c, int e) const;

  // Side s of chain c near its end e, from at least 5 mu in (at the end
  // itself the estimate sees the other faces of the junction).
  Vec3 side_near_end(std::size_t c, int e, int s) const;

  // The chain ends at a vertex in counterclockwise order about the
  // surface normal there, and which side of each faces the sector after it
  // (towards the next end) and before it; -1 where a border has no side.
  struct Rotation {
    std::vector<std::pair<std::size_t, int>> ends;
    std::vector<int> next_side, prev_side;
  };

  const Rotation& rotation(std::int32_t v);

  // Every walk through the unvisited sides of chain c's edges.
  void walk_all(std::size_t c0);

  // The walk from side s0 of edge k0 of chain c0 around its face, kept when
  // it closes there.
  void walk(std::size_t c0, std::size_t k0, int s0);

  // Walks turned so that their normals agree with the detection's oriented normals.
  void orient();

  // Faces of the points: a flood over the crease-aware graph from the
  // points beside each walk; walks whose floods meet without a crease
  // between them (no cut edges) share a face.
  void label_points();

  struct Seed {
    std::int32_t v;
    Vec3 t, d, other;  // other: the opposite side's direction, zero for a border
    double reach;
  };

  const Points& points_;
  const KdTree3& tree_;
  const FeatureResult& result_;
  double mu_;
  const SizeFunction& size_for_;
  std::vector<Vec3> verts_;
  std::vector<Chain> chains_;
  std::vector<std::vector<char>> visited_;
  std::size_t sides_ = 0;  // chain edge sides in all: no walk is longer
  std::vector<std::vector<std::pair<std::size_t, int>>> ends_at_;
  std::map<std::int32_t, Rotation> rotations_;
  std::vector<std::vector<WalkNode>> walks_;
  std::vector<std::vector<Seed>> walk_seeds_;
  std::vector<std::int32_t> walk_face_, point_face_;
};

}  // namespace featline::mesher::detail
