#pragma once
/// @file mesh_metrics.h
/// Quality of a triangle mesh against the true surface it was made from,
/// for the tests and the mesh benchmark (namespace featline::testing):
/// triangle meshes of the true surfaces of the sampled shapes, an exact
/// point-to-surface distance, and the distances, sharp-edge recall and
/// triangle shape of a mesh.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "featline/io.h"
#include "featline/mesher/check.h"
#include "featline/types.h"
#include "shapes.h"

namespace featline::testing {

/// The surface of sample_cube_surface: the cube of edge `edge` centered at
/// the origin, two triangles a face (12), outward.
TriangleMesh true_surface_cube(double edge = 2.0);

/// The surface of sample_open_box: true_surface_cube without its two z = +edge/2
/// triangles (10); the top rim is its border.
TriangleMesh true_surface_open_box(double edge = 2.0);

/// The surface of sample_closed_cylinder: radius `radius` around the z axis,
/// z in [-height/2, height/2], `segments` (>= 3) chords around; the side in
/// rows of nearly square triangles, the caps as fans from their centers;
/// outward. The chords' sagitta is radius (1 - cos(pi / segments)),
/// 7.5e-5 radius at 256.
TriangleMesh true_surface_closed_cylinder(double radius = 1.0, double height = 2.0, int segments = 256);

/// The surface of sample_sphere: an icosahedron subdivided `subdivisions`
/// (>= 0) times, vertices on the sphere of radius `radius` at the origin;
/// 20 * 4^subdivisions triangles, outward. The faces lie up to 2.9e-4 radius
/// inside the sphere at 5 (1.1e-3 at 4).
TriangleMesh true_surface_sphere(double radius = 1.0, int subdivisions = 5);

/// The mesh of mesher output (ids checked: throws std::invalid_argument
/// when out of range).
TriangleMesh to_triangle_mesh(const Points& vertices, const mesher::Triangles& tris);

/// Euclidean distance from p to the closed triangle (a, b, c); degenerate
/// triangles are handled as their edges.
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c);

/// Exact distance from a point to a surface: the nearest triangle of a mesh
/// through a bounding-volume hierarchy (median splits, leaves of <= 4
/// triangles), or an analytic function. Thread-safe to query.
class SurfaceDistance {
 public:
  using Function = std::function<double(const Eigen::Vector3d&)>;

  /// The mesh's triangles (zero-area ones included, as their edges).
  /// @throws std::invalid_argument for face ids out of range.
  explicit SurfaceDistance(const TriangleMesh& mesh);
  /// An analytic distance (sphere_distance, closed_cylinder_distance).
  explicit SurfaceDistance(Function distance);

  /// Distance from p to the surface; +infinity for a mesh without triangles.
  double distance(const Eigen::Vector3d& p) const;

  /// Triangles of the mesh (0 for an analytic distance).
  std::size_t triangles() const { return tris_.size(); }

 private:
  struct Node {
    Eigen::Vector3d lo, hi;  ///< bounding box
    std::int32_t first = 0;  ///< leaf: first triangle; inner: index of the second child
    std::int32_t count = 0;  ///< leaf: number of triangles; 0 for an inner node
  };
  std::int32_t build(std::int32_t begin, std::int32_t end, std::vector<Eigen::Vector3d>& centers);

  std::vector<std::array<Eigen::Vector3d, 3>> tris_;
  std::vector<Node> nodes_;  ///< depth first: an inner node's first child follows it
  Function function_;
};

/// Exact distance to the sphere of radius `radius` at the origin.
SurfaceDistance::Function sphere_distance(double radius = 1.0);

/// Exact distance to the surface of sample_closed_cylinder (side and caps).
SurfaceDistance::Function closed_cylinder_distance(double radius = 1.0, double height = 2.0);

/// Quality of a mesh against the true surface. Distances are in units of mu.
struct MeshQuality {
  double hausdorff_mu = 0.0;           ///< max(mesh_to_truth_max_mu, truth_to_mesh_max_mu)
  double mean_mu = 0.0;                ///< (mesh_to_truth_mean_mu + truth_to_mesh_mean_mu) / 2
  double mesh_to_truth_mean_mu = 0.0;  ///< mean over the mesh samples
  double mesh_to_truth_max_mu = 0.0;
  double truth_to_mesh_mean_mu = 0.0;  ///< mean over the truth samples
  double truth_to_mesh_max_mu = 0.0;
  double sharp_recall = 1.0;        ///< share of the true sharp length near a sharp mesh edge (1 without truth)
  double false_sharp_length = 0.0;  ///< length of the sharp mesh edges far from every true one, in mu
  double true_sharp_length = 0.0;   ///< total length of the true sharp segments, in mu
  double sharp_length = 0.0;        ///< total length of the sharp mesh edges, in mu
  std::size_t sharp_edges = 0;      ///< sharp mesh edges
  std::size_t triangles = 0;
  double below20_share = 0.0;  ///< share of the triangles whose smallest angle is below 20 degrees
  double min_angle_deg = 0.0;  ///< smallest angle of any triangle (0 for none or a degenerate one)
};

/// Measures the mesh (vertices, tris) against the true surface:
/// - mesh to truth: `truth` distances of the vertices used by a triangle and
///   of 4 points a triangle (barycentric (1,1,1)/3 and (4,1,1)/6 with its
///   permutations);
/// - truth to mesh: distances of `truth_samples` (points on the true
///   surface) to the mesh (0 without samples);
/// - sharp edges of the mesh: edges of exactly two triangles whose normals
///   make an angle above `dihedral_deg` (zero-area triangles make no sharp
///   edge). With tol = tol_mu * mu, sharp_recall is the share of the length
///   of `sharp_truth` whose pieces (length <= tol / 4) have their midpoint
///   within tol of a sharp mesh edge; a sharp mesh edge is false when its
///   midpoint is farther than 2 tol from every segment of `sharp_truth`
///   (every one when it is empty);
/// - the triangles' angles.
/// Without triangles the distances are +infinity and the recall is 0 (1
/// without truth). Parallel over the samples (OpenMP's default threads);
/// the result does not depend on the thread count.
/// @throws std::invalid_argument for mu or tol_mu <= 0 or ids out of range.
MeshQuality mesh_quality(const Points& vertices, const mesher::Triangles& tris, const SurfaceDistance& truth,
                         const std::vector<Eigen::Vector3d>& truth_samples, const std::vector<Segment>& sharp_truth,
                         double mu, double dihedral_deg = 30.0, double tol_mu = 1.0);

/// The sharp edges of a mesh: edges of exactly two triangles whose normals
/// make an angle above `dihedral_deg` (the second normal turned when both
/// triangles run the edge the same way, so any orientation works;
/// zero-area triangles make none).
/// @throws std::invalid_argument for ids out of range.
std::vector<Segment> sharp_mesh_edges(const Points& vertices, const mesher::Triangles& tris,
                                      double dihedral_deg = 30.0);

/// Share of the length of `sharp_truth` that runs along sharp mesh edges
/// (sharp_mesh_edges): an edge runs along the truth when its ends and its
/// midpoint lie within tol = tol_mu * mu of it, and a piece of the truth
/// (length <= tol / 4) is covered when its midpoint lies within tol of such
/// an edge. Stricter than MeshQuality::sharp_recall, which any sharp edge
/// near the truth satisfies (the zigzag of a triangulation across a crease).
/// 1 without truth.
/// @throws std::invalid_argument for mu or tol_mu <= 0 or ids out of range.
double sharp_edge_share(const Points& vertices, const mesher::Triangles& tris, const std::vector<Segment>& sharp_truth,
                        double mu, double dihedral_deg = 30.0, double tol_mu = 0.5);

/// The rows of a cloud as vectors (for truth_samples).
std::vector<Eigen::Vector3d> as_vectors(const Points& points);

}  // namespace featline::testing
