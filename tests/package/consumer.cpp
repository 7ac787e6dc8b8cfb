#include <featline/featline.h>
#include <featline/io.h>
#include <featline/mesher/check.h>
#include <featline/render.h>

#include <iostream>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const featline::PointCloud cloud = featline::read_point_cloud(argv[1]);
  const featline::FeatureResult r = featline::extract_features(cloud);
  const featline::FeatureCounts c = featline::count_features(r);
  std::cout << c.points << " points, " << c.crease_points << " crease points\n";
  // featline::mesher links too: one triangle is a valid open mesh.
  featline::Points tri(3, 3);
  tri << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  const featline::mesher::MeshCheck m = featline::mesher::check_mesh(tri, {{0, 1, 2}});
  // featline::render (with libpng) links too: the triangle seen from the top covers the center.
  featline::RenderOptions ro;
  ro.width = ro.height = 16;
  ro.view = featline::parse_view("top");
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> face(1, 3);
  face << 0, 1, 2;
  const featline::Image img = featline::render_mesh(tri, face, {}, ro);
  const bool drawn = img.at(6, 8) == ro.surface && img.at(0, 0) == ro.background;
  return c.points == cloud.size() && c.crease_points > 0 && m.problems.empty() && m.border_loops == 1 && drawn ? 0 : 1;
}
