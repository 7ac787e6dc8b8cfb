// Fillets (detect/fillets.h, docs/design.md#fillets): a round edge between
// two flat faces is no crease, though its neighborhoods bend as much as a
// crease's; across it the one-sided normals turn gradually, across a crease
// in one step.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <vector>

#include "detect/fillets.h"
#include "featline/extract.h"
#include "metrics.h"
#include "shapes.h"

namespace featline {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Unit normals in the y-z plane at the given angles (degrees), and their ids.
Points normals_at(const std::vector<double>& deg, std::vector<std::int32_t>& ids) {
  Points n(static_cast<Eigen::Index>(deg.size()), 3);
  ids.clear();
  for (std::size_t i = 0; i < deg.size(); ++i) {
    const double a = deg[i] * kPi / 180.0;
    n.row(static_cast<Eigen::Index>(i)) << 0.0, std::cos(a), std::sin(a);
    ids.push_back(static_cast<std::int32_t>(i));
  }
  return n;
}

std::size_t crease_points(const FeatureResult& r) {
  std::size_t c = 0;
  for (const std::uint8_t l : r.labels) c += (l & kLabelCrease) ? 1 : 0;
  return c;
}

// Two faces' normals (a crease) put none in the middle of their arc; normals
// spread evenly over it (a fillet) put about half there. Unoriented: a
// normal and its opposite are one.
TEST(Fillets, MiddleShareTellsSpreadFromTwoFaces) {
  std::vector<double> crease, spread;
  for (int i = 0; i < 20; ++i) {
    crease.push_back(0.2 * i);
    crease.push_back(i % 2 ? 90.0 - 0.2 * i : 270.0 - 0.2 * i);  // the second face, some flipped
  }
  for (int i = 0; i <= 40; ++i) spread.push_back(90.0 * i / 40.0 + (i % 3 ? 0.0 : 180.0));
  std::vector<std::int32_t> ids;
  const Points a = normals_at(crease, ids);
  Eigen::Vector3d ends[2];
  EXPECT_LT(middle_share(a, ids, 0.0, ends), 0.05);
  // The ends are the two faces' normals (y and z, either sign).
  const double ey = std::max(std::abs(ends[0].y()), std::abs(ends[1].y()));
  const double ez = std::max(std::abs(ends[0].z()), std::abs(ends[1].z()));
  EXPECT_GT(ey, 0.99);
  EXPECT_GT(ez, 0.99);
  const Points b = normals_at(spread, ids);
  const double share = middle_share(b, ids, 0.0);
  EXPECT_GT(share, 0.35);
  EXPECT_LT(share, 0.6);
  // A margin wider than a quarter of the arc narrows its middle.
  EXPECT_LT(middle_share(b, ids, 2.0 * 35.0 * kPi / 180.0), 0.3);
  const std::vector<std::int32_t> few(ids.begin(), ids.begin() + 7);
  EXPECT_EQ(middle_share(b, few, 0.0), -1.0);
}

// A fillet of radius 2 mu joining faces at a right angle: the truth has no
// crease. Its neighborhoods read it as one (the control); the fillet test
// drops it, clean and with noise.
TEST(Fillets, RoundEdgeIsNoCrease) {
  for (const double noise : {0.0, 0.07}) {
    SCOPED_TRACE(noise);
    const testing::Shape s = testing::sample_fillet(50000, 3, 3.0, noise);
    ASSERT_TRUE(s.creases.empty());
    ExtractOptions with, without;
    without.tuning.drop_fillets = false;
    const FeatureResult a = extract_features(s.cloud, with);
    const FeatureResult b = extract_features(s.cloud, without);
    std::cout << "  noise " << noise << ": crease points " << crease_points(a) << " (" << a.fillet_strips
              << " strips dropped), without the test " << crease_points(b) << "\n";
    EXPECT_EQ(crease_points(a), 0u);
    EXPECT_GE(a.fillet_strips, 1u);
    EXPECT_GT(crease_points(b), 100u);
    EXPECT_EQ(b.fillet_strips, 0u);
  }
}

// Creases between flat faces stay: the cube's edges and corners, a right
// angle and a 40-degree wedge, clean and noisy, give the same labels with
// and without the test.
TEST(Fillets, CreasesBetweenFlatFacesStay) {
  const std::vector<testing::Shape> shapes{
      testing::sample_cube_surface(30000, 5), testing::sample_cube_surface(30000, 6, 0.2),
      testing::sample_wedge(30000, 7, 90.0), testing::sample_wedge(30000, 8, 140.0, 0.1)};
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    SCOPED_TRACE(i);
    ExtractOptions with, without;
    without.tuning.drop_fillets = false;
    const FeatureResult a = extract_features(shapes[i].cloud, with);
    const FeatureResult b = extract_features(shapes[i].cloud, without);
    EXPECT_GT(crease_points(a), 100u);
    EXPECT_EQ(a.fillet_strips, 0u);
    EXPECT_EQ(a.labels, b.labels);
  }
}

TEST(Fillets, BadOptionsThrow) {
  FilletOptions o;
  o.faces_to = o.faces_from;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.max_share = 0.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace featline
