// How well a mesh covers the cloud it was made from (issue 25, for
// bench/run_scans.sh): the distance of every input point to the mesh, in
// units of the cloud's mean spacing (mean distance of a point to its
// nearest other point), and the mesh's check.
//
//   scan_stats CLOUD MESH [--name NAME]
//
// Prints one JSON object on a line: name, points, spacing, vertices,
// triangles, coverage (share of the points within 2 spacings of the mesh),
// mean and p95 distance in spacings, components, border loops, valid and
// the check's problems. A mesh without triangles covers nothing (coverage
// 0, distances null). Reads any cloud featline reads and any mesh OpenMesh
// reads (OFF, PLY, OBJ, STL).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "featline/io.h"
#include "featline/mesher/check.h"
#include "mesh_metrics.h"
#include "metrics.h"

int main(int argc, char** argv) {
  if (argc != 3 && argc != 5) {
    std::fprintf(stderr, "usage: scan_stats CLOUD MESH [--name NAME]\n");
    return 2;
  }
  std::string name = argv[1];
  if (argc == 5 && std::string(argv[3]) == "--name") name = argv[4];
  try {
    const featline::PointCloud cloud = featline::read_point_cloud(argv[1]);
    const featline::TriangleMesh mesh = featline::read_triangle_mesh(argv[2]);
    const double mu = featline::testing::mean_nn_spacing(cloud.points);
    nlohmann::ordered_json out;
    out["name"] = name;
    out["points"] = cloud.size();
    out["spacing"] = mu;
    out["vertices"] = mesh.vertices.rows();
    out["triangles"] = mesh.faces.rows();
    featline::mesher::Triangles tris(static_cast<std::size_t>(mesh.faces.rows()));
    for (std::size_t t = 0; t < tris.size(); ++t)
      for (int c = 0; c < 3; ++c) tris[t][static_cast<std::size_t>(c)] = mesh.faces(static_cast<Eigen::Index>(t), c);
    if (tris.empty()) {
      out["coverage"] = 0.0;
      out["mean"] = nullptr;
      out["p95"] = nullptr;
      out["components"] = 0;
      out["border_loops"] = 0;
      out["valid"] = false;
      out["problems"] = {"no triangles"};
      std::printf("%s\n", out.dump().c_str());
      return 0;
    }
    const featline::testing::SurfaceDistance distance(mesh);
    std::vector<double> d(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i)
      d[i] = distance.distance(cloud.points.row(static_cast<Eigen::Index>(i)).transpose()) / mu;
    const double within = static_cast<double>(std::count_if(d.begin(), d.end(), [](double x) { return x <= 2.0; }));
    double sum = 0.0;
    for (const double x : d) sum += x;
    std::vector<double> sorted = d;
    const auto k = static_cast<std::ptrdiff_t>(std::floor(0.95 * static_cast<double>(sorted.size() - 1)));
    std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
    const featline::mesher::MeshCheck check = featline::mesher::check_mesh(mesh.vertices, tris);
    out["coverage"] = within / static_cast<double>(d.size());
    out["mean"] = sum / static_cast<double>(d.size());
    out["p95"] = sorted[static_cast<std::size_t>(k)];
    out["components"] = check.components;
    out["border_loops"] = check.border_loops;
    out["valid"] = check.problems.empty();
    out["problems"] = check.problems;
    std::printf("%s\n", out.dump().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scan_stats: %s\n", e.what());
    return 1;
  }
  return 0;
}
