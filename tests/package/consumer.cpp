#include <featline/io.h>
#include <featline/pipeline.h>

#include <iostream>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const featline::PointCloud cloud = featline::read_point_cloud(argv[1]);
  const featline::FeatureResult r = featline::extract_features(cloud);
  const featline::FeatureCounts c = featline::count_features(r);
  std::cout << c.points << " points, " << c.crease_points << " crease points\n";
  return c.points == cloud.size() && c.crease_points > 0 ? 0 : 1;
}
