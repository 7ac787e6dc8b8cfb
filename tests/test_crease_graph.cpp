/// @file test_crease_graph.cpp
/// The mesher's crease-aware neighbor graph (Sec. 5.1).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "crease_graph.h"
#include "detect/neighbor_graph.h"
#include "featline/extract.h"
#include "shapes.h"

namespace featline::mesher {
namespace {

// Face of a point of the cube [-1, 1]^3 surface (axis * 2 + sign) and its
// distance to the nearest other face's plane (how far from an edge).
int cube_face(const Eigen::Vector3d& p, double* edge_distance) {
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(p[a]) > std::abs(p[axis])) axis = a;
  double second = 0;
  for (int a = 0; a < 3; ++a)
    if (a != axis) second = std::max(second, std::abs(p[a]));
  *edge_distance = 1.0 - second;
  return 2 * axis + (p[axis] > 0 ? 1 : 0);
}

struct CutCounts {
  std::size_t cross = 0, cross_kept = 0, cross_kept_far = 0, same = 0, same_cut = 0;
};

// Edges of `before` across two faces, and kept in `after`; "far": both ends
// more than `far` from the cube's edges (closer, a point lies on both faces
// up to the noise, and the test's face is a guess).
CutCounts count_cuts(const testing::Shape& s, const NeighborGraph& before, const NeighborGraph& after, double far) {
  CutCounts c;
  const Points& p = s.cloud.points;
  auto has = [](const NeighborGraph& g, std::size_t i, std::int32_t k) {
    return std::binary_search(g.begin(i), g.end(i), k);
  };
  for (std::size_t i = 0; i < before.num_vertices(); ++i)
    for (const std::int32_t* k = before.begin(i); k != before.end(i); ++k) {
      if (static_cast<std::size_t>(*k) < i) continue;
      double di = 0, dk = 0;
      const int fi = cube_face(p.row(static_cast<Eigen::Index>(i)).transpose(), &di);
      const int fk = cube_face(p.row(*k).transpose(), &dk);
      const bool kept = has(after, i, *k);
      if (fi != fk) {
        ++c.cross;
        if (kept) ++c.cross_kept;
        if (kept && std::min(di, dk) > far) ++c.cross_kept_far;

      } else if (std::min(di, dk) > far) {
        ++c.same;
        if (!kept) ++c.same_cut;
      }
    }
  return c;
}

TEST(CreaseGraph, CubeEdgesAcrossFacesAreCut) {
  for (const double noise : {0.0, 0.2}) {
    SCOPED_TRACE(noise);
    const testing::Shape s = testing::sample_cube_surface(30000, 7, noise);
    const FeatureResult r = extract_features(s.cloud);
    ASSERT_TRUE(r.recovered);
    const NeighborGraph g = knn_graph(s.cloud.points);
    CreaseGraphStats st;
    const NeighborGraph cut = crease_aware_graph(s.cloud.points, g, r, &st);
    ASSERT_EQ(cut.num_vertices(), g.num_vertices());
    // Symmetric, a subgraph.
    for (std::size_t i = 0; i < cut.num_vertices(); ++i)
      for (const std::int32_t* k = cut.begin(i); k != cut.end(i); ++k) {
        ASSERT_TRUE(std::binary_search(cut.begin(*k), cut.end(*k), static_cast<std::int32_t>(i)));
        ASSERT_TRUE(std::binary_search(g.begin(i), g.end(i), *k));
      }
    const double far = 0.25 * r.mean_density + 3.0 * noise * s.spacing;
    const CutCounts c = count_cuts(s, g, cut, far);
    std::cout << "cube noise " << noise << ": " << st.edges << " edges, cut " << st.cut_crease << " crease, "
              << st.cut_sector << " sector, " << st.cut_mixed << " mixed; across faces " << c.cross << ", kept "
              << c.cross_kept << " (" << c.cross_kept_far << " with both ends over " << far / r.mean_density
              << " mu from the edges); within a face "
              << c.same << ", cut " << c.same_cut << '\n';
    EXPECT_EQ(st.edges, g.num_edges());
    EXPECT_EQ(st.edges - st.cut_crease - st.cut_sector - st.cut_mixed, cut.num_edges());
    EXPECT_GT(st.cut_sector, 0u);
    // The points kept on both sides lie on the crease (the recovery leaves
    // them without a side): within 0.25 mu, plus the noise.
    EXPECT_LE(static_cast<double>(c.cross_kept_far), 0.001 * static_cast<double>(c.cross));
    EXPECT_GT(st.cut_crease + st.cut_sector + st.cut_mixed, c.cross / 2);
    EXPECT_LT(static_cast<double>(c.same_cut), 0.002 * static_cast<double>(c.same));
  }
}

TEST(CreaseGraph, SphereKeepsEveryEdge) {
  const testing::Shape s = testing::sample_sphere(20000, 8);
  const FeatureResult r = extract_features(s.cloud);
  const NeighborGraph g = knn_graph(s.cloud.points);
  CreaseGraphStats st;
  const NeighborGraph cut = crease_aware_graph(s.cloud.points, g, r, &st);
  EXPECT_EQ(cut.targets, g.targets);
  EXPECT_EQ(st.cut_crease + st.cut_sector + st.cut_mixed, 0u);
}

TEST(CreaseGraph, NeedsRecoveryAndMatchingSizes) {
  const testing::Shape s = testing::sample_cube_surface(5000, 9, 0.0);
  ExtractOptions o;
  o.recover = false;
  const FeatureResult r = extract_features(s.cloud, o);
  const NeighborGraph g = knn_graph(s.cloud.points);
  EXPECT_THROW(crease_aware_graph(s.cloud.points, g, r), std::invalid_argument);
  const FeatureResult rr = extract_features(s.cloud);
  const NeighborGraph small = knn_graph(s.cloud.points.topRows(100));
  EXPECT_THROW(crease_aware_graph(s.cloud.points, small, rr), std::invalid_argument);
}

}  // namespace
}  // namespace featline::mesher
