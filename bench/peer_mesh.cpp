// The peers of `featline mesh` in bench/run_scans.sh: CGAL's advancing-front
// surface reconstruction (Cohen-Steiner and Da, 2004) and its Poisson
// reconstruction (Kazhdan et al., 2006), with the library's default
// parameters, on the same cloud. Built only when CGAL is installed
// (Debian's libcgal-dev); never a dependency of the library or the tool.
//
//   peer_mesh afs|poisson CLOUD OUT.off
//
// Poisson needs oriented normals: the cloud's own when every one is usable,
// else jet-fitted (18 neighbors) and oriented over a minimum spanning tree;
// points whose normal could not be oriented are left out. Prints the
// seconds the reconstruction took on stdout. Exit 1 with a line on stderr
// when the reconstruction fails.

#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/compute_average_spacing.h>
#include <CGAL/jet_estimate_normals.h>
#include <CGAL/mst_orient_normals.h>
#include <CGAL/poisson_surface_reconstruction.h>
#include <CGAL/property_map.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "featline/io.h"

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Vector = Kernel::Vector_3;
using PointNormal = std::pair<Point, Vector>;

void write_off(const std::string& path, const std::vector<Point>& vertices,
               const std::vector<std::array<std::size_t, 3>>& faces) {
  std::ofstream out(path);
  out.precision(17);
  out << "OFF\n" << vertices.size() << ' ' << faces.size() << " 0\n";
  for (const Point& p : vertices) out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (const auto& f : faces) out << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 || (std::string(argv[1]) != "afs" && std::string(argv[1]) != "poisson")) {
    std::fprintf(stderr, "usage: peer_mesh afs|poisson CLOUD OUT.off\n");
    return 2;
  }
  const std::string method = argv[1];
  try {
    const featline::PointCloud cloud = featline::read_point_cloud(argv[2]);
    std::vector<Point> points;
    points.reserve(cloud.size());
    for (Eigen::Index i = 0; i < cloud.points.rows(); ++i)
      points.emplace_back(cloud.points(i, 0), cloud.points(i, 1), cloud.points(i, 2));
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Point> vertices;
    std::vector<std::array<std::size_t, 3>> faces;
    if (method == "afs") {
      CGAL::advancing_front_surface_reconstruction(points.begin(), points.end(), std::back_inserter(faces));
      vertices = points;
    } else {
      std::vector<PointNormal> pn;
      pn.reserve(points.size());
      const bool given = cloud.has_usable_normals();
      for (std::size_t i = 0; i < points.size(); ++i) {
        const auto r = static_cast<Eigen::Index>(i);
        pn.emplace_back(points[i], given ? Vector(cloud.normals(r, 0), cloud.normals(r, 1), cloud.normals(r, 2))
                                         : Vector(0, 0, 0));
      }
      const auto params = CGAL::parameters::point_map(CGAL::First_of_pair_property_map<PointNormal>())
                              .normal_map(CGAL::Second_of_pair_property_map<PointNormal>());
      if (!given) {
        CGAL::jet_estimate_normals<CGAL::Sequential_tag>(pn, 18, params);
        const auto unoriented = CGAL::mst_orient_normals(pn, 18, params);
        pn.erase(unoriented, pn.end());
      }
      const double spacing = CGAL::compute_average_spacing<CGAL::Sequential_tag>(
          pn, 6, CGAL::parameters::point_map(CGAL::First_of_pair_property_map<PointNormal>()));
      CGAL::Surface_mesh<Point> mesh;
      if (!CGAL::poisson_surface_reconstruction_delaunay(pn.begin(), pn.end(),
                                                         CGAL::First_of_pair_property_map<PointNormal>(),
                                                         CGAL::Second_of_pair_property_map<PointNormal>(), mesh,
                                                         spacing))
        throw std::runtime_error("Poisson reconstruction failed");
      std::vector<std::size_t> id(mesh.number_of_vertices() + mesh.number_of_removed_vertices());
      for (const auto v : mesh.vertices()) {
        id[v.idx()] = vertices.size();
        vertices.push_back(mesh.point(v));
      }
      for (const auto f : mesh.faces()) {
        std::array<std::size_t, 3> t{};
        std::size_t c = 0;
        for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
          if (c < 3) t[c++] = id[v.idx()];
        if (c == 3) faces.push_back(t);
      }
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (faces.empty()) throw std::runtime_error("no triangles");
    write_off(argv[3], vertices, faces);
    std::printf("%.3f\n", seconds);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "peer_mesh %s %s: %s\n", method.c_str(), argv[2], e.what());
    return 1;
  }
  return 0;
}
