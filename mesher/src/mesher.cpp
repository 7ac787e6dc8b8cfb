// mesh_surface and mesh_point_cloud (Sec. 5.1): the fronts run, their
// holes closed, the mesh relaxed, repaired and checked.

#include "featline/mesher/mesher.h"

#include <Eigen/Geometry>
#include <cmath>
#include <unordered_set>
#include <vector>

#include "cover.h"
#include "front.h"
#include "holes.h"
#include "repair.h"
#include "surface.h"
#include "walks.h"

namespace featline::mesher {

void MeshOptions::validate() const {
  FEATLINE_CHECK(edge >= 0 && std::isfinite(edge), "edge must be finite and >= 0");
  FEATLINE_CHECK(max_error > 0 && std::isfinite(max_error), "max_error must be positive");
  FEATLINE_CHECK(min_edge > 0 && max_edge >= min_edge && std::isfinite(max_edge), "need 0 < min_edge <= max_edge");
  FEATLINE_CHECK(neighbors >= 10 && neighbors <= 256, "neighbors must lie in [10, 256]");
  FEATLINE_CHECK(max_triangles_per_point > 0, "max_triangles_per_point must be positive");
  FEATLINE_CHECK(gradation > 1 && std::isfinite(gradation), "gradation must be finite and > 1");
}

namespace {

using detail::close_small_holes;
using detail::count_holes;
using detail::drop_small_pieces;
using detail::edge_key;
using detail::flip_edges;
using detail::Front;
using detail::orient_triangles;
using detail::repair_problems;
using detail::Surface;
using detail::Vec3;

// The front's mesh as a result: unused vertices dropped, checked.
void finish(Front& front, const Surface& surface, const MeshOptions& opt, const KdTree3* tree, const Points* normals,
            const detail::FaceWalks* fw, MeshResult& res) {
  res.outward = orient_triangles(front.V, front.T, tree, normals);
  std::unordered_set<std::uint64_t> borders;  // the mesh's true border: no hole
  if (fw)
    for (std::size_t e = 0; e < fw->edges.size(); ++e)
      if (fw->kind[e] == FeatureKind::Border) borders.insert(edge_key(fw->edges[e][0], fw->edges[e][1]));
  res.holes_filled += close_small_holes(front.V, front.T, borders, opt.fill_holes, nullptr);
  flip_edges(front.V, front.T, front.feature_edges(), 8);
  res.repaired = repair_problems(front.V, front.T, front.feature_edges(), borders, opt.fill_holes);
  res.pieces_dropped = drop_small_pieces(front.V, front.T, 0.05, surface.points(), surface.tree(), 2.0 * surface.mu(),
                                         static_cast<std::size_t>(opt.neighbors));
  res.open_fronts = count_holes(front.T, borders);
  std::vector<std::int32_t> remap(front.V.size(), -1);
  std::int32_t used = 0;
  for (const auto& t : front.T)
    for (const std::int32_t v : t)
      if (remap[static_cast<std::size_t>(v)] < 0) remap[static_cast<std::size_t>(v)] = used++;
  // Ids in the front's order (feature vertices first).
  used = 0;
  for (std::size_t v = 0; v < front.V.size(); ++v) remap[v] = remap[v] >= 0 ? used++ : -1;
  res.vertices.resize(used, 3);
  for (std::size_t v = 0; v < front.V.size(); ++v)
    if (remap[v] >= 0) res.vertices.row(remap[v]) = front.V[v].transpose();
  res.triangles = std::move(front.T);
  for (auto& t : res.triangles)
    for (std::int32_t& v : t) v = remap[static_cast<std::size_t>(v)];
  if (fw) {
    res.faces = fw->walks.size();
    for (std::size_t e = 0; e < fw->edges.size(); ++e) {
      const std::int32_t a = remap[static_cast<std::size_t>(fw->edges[e][0])],
                         b = remap[static_cast<std::size_t>(fw->edges[e][1])];
      if (a < 0 || b < 0) continue;
      res.feature_edges.push_back({a, b});
      res.feature_kind.push_back(fw->kind[e]);
    }
  }
  res.closed_fronts = front.closed_fronts;
  res.capped = front.capped;
  res.patches = surface.fits();
  res.check = check_mesh(res.vertices, res.triangles, CheckOptions{});
}

}  // namespace

MeshResult mesh_surface(const Points& points, const MeshOptions& opt) {
  opt.validate();
  FEATLINE_CHECK(points.rows() >= 10, "mesh_surface needs at least 10 points");
  FEATLINE_CHECK(points.allFinite(), "mesh_surface needs finite points");
  Surface surface(points, opt.neighbors);
  MeshResult res;
  res.mu = surface.mu();
  FEATLINE_CHECK(res.mu > 0, "mesh_surface: the points coincide");
  const Vec3 centroid = points.colwise().mean().transpose();
  Eigen::Index start = 0;
  (points.rowwise() - centroid.transpose()).rowwise().squaredNorm().minCoeff(&start);
  const Vec3 at = points.row(start).transpose();
  Vec3 outward = at - centroid;
  {
    QuadraticPatch patch;
    Vec3 ref = outward.norm() > 0 ? outward.normalized() : Vec3::UnitZ();
    if (surface.fit(at, ref, patch)) outward = patch.n;
  }
  Front front(surface, opt, res.mu);
  const std::size_t cap =
      static_cast<std::size_t>(opt.max_triangles_per_point * static_cast<double>(points.rows())) + 16;
  if (front.seed(at, outward.normalized())) front.run(cap);
  res.seeds = detail::cover(front, surface, points, Points(), nullptr, nullptr, opt, cap);
  res.holes_filled = front.fill_holes(opt.fill_holes);
  front.relax(opt.relax, 0);
  finish(front, surface, opt, nullptr, nullptr, nullptr, res);
  return res;
}

MeshResult mesh_point_cloud(const Points& points, const FeatureResult& features, const MeshOptions& opt) {
  opt.validate();
  FEATLINE_CHECK(features.num_points() == static_cast<std::size_t>(points.rows()),
                 "mesh_point_cloud: the feature result has another number of points");
  if (!opt.features || !features.recovered || features.strips.empty()) return mesh_surface(points, opt);
  FEATLINE_CHECK(points.rows() >= 10, "mesh_point_cloud needs at least 10 points");
  FEATLINE_CHECK(points.allFinite(), "mesh_point_cloud needs finite points");
  Surface surface(points, opt.neighbors);
  MeshResult res;
  res.mu = surface.mu();
  FEATLINE_CHECK(res.mu > 0, "mesh_point_cloud: the points coincide");
  Front front(surface, opt, res.mu);
  const detail::FaceWalks fw = detail::face_walks(points, surface.tree(), features, res.mu,
                                                  [&](double k, double rms) { return front.size_for(k, rms); });
  surface.set_faces(&fw.point_face);
  front.start(fw);
  const std::size_t cap =
      static_cast<std::size_t>(opt.max_triangles_per_point * static_cast<double>(points.rows())) + 16;
  front.run(cap);
  res.seeds = detail::cover(front, surface, points, features.normals, &fw.point_face, &features.labels, opt, cap);
  res.holes_filled = front.fill_holes(opt.fill_holes);
  front.relax(opt.relax, fw.vertices.size());
  finish(front, surface, opt, &surface.tree(), &features.normals, &fw, res);
  return res;
}

}  // namespace featline::mesher
