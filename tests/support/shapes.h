#pragma once
/// @file shapes.h
/// Seeded generators of point clouds whose features are known, for the
/// tests and the benchmarks (namespace featline::testing).
///
/// Conventions shared by every generator:
/// - Randomness comes from std::mt19937_64 seeded with `seed`, turned into
///   uniform and normal variates by this file's own code (Rng), never by the
///   std:: distributions, whose output differs between standard libraries.
///   The same (arguments, seed) give the same cloud on every platform up to
///   the last bits of libm's sin/cos/log.
/// - `noise` is the standard deviation of a Gaussian displacement in units
///   of Shape::spacing. By default (NoiseModel::AlongNormal) each point moves
///   along the true normal of the face it was sampled on; with
///   NoiseModel::Isotropic it moves by an isotropic 3D Gaussian whose
///   per-axis standard deviation is `noise * spacing`.
/// - Shape::spacing is the nominal sample spacing sqrt(area / N).
/// - The true normals go to cloud.normals only when SampleOptions::normals
///   is set; by default the cloud has none (0 x 3).
/// - Circles are represented in the truth by `circle_segments(...)` short
///   chords (segment length about spacing / 2, at least 64 chords), so their
///   sagitta is negligible against any tolerance in units of spacing.

#include "featline/io.h"
#include "featline/types.h"

#include <Eigen/Core>

#include <cstdint>
#include <random>
#include <vector>

namespace featline::testing {

/// A straight piece of a true feature line.
struct Segment {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
};

/// A sampled shape with its known features.
struct Shape {
  PointCloud cloud;                      ///< N points (normals only on request)
  std::vector<Segment> creases;          ///< true crease lines
  std::vector<Segment> borders;          ///< true border lines
  std::vector<Eigen::Vector3d> corners;  ///< true junctions (>= 3 creases meet)
  double spacing = 0.0;                  ///< nominal spacing sqrt(area / N), length units
  double area = 0.0;                     ///< true surface area the points were drawn from
};

/// How the noise displaces a point.
enum class NoiseModel {
  AlongNormal,  ///< along the true normal of the sampled face (default)
  Isotropic,    ///< isotropic 3D Gaussian, per-axis sigma = noise * spacing
};

/// Options common to every generator.
struct SampleOptions {
  NoiseModel noise_model = NoiseModel::AlongNormal;
  bool normals = false;  ///< fill cloud.normals with the true (unit) normals
};

/// Deterministic random numbers from the raw output of std::mt19937_64.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  /// Raw 64-bit engine output.
  std::uint64_t bits() { return engine_(); }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform();
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n), n > 0, without modulo bias.
  std::uint64_t index(std::uint64_t n);
  /// Standard normal variate (Marsaglia's polar method).
  double normal();
  /// Uniform unit vector in 3D.
  Eigen::Vector3d unit_vector();

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// Number of chords used to represent a circle of radius `radius` when the
/// sample spacing is `spacing`: about 2 per spacing of arc, at least 64.
int circle_segments(double radius, double spacing);

/// Square [-size/2, size/2]^2 in the plane z = 0, normal +z. No creases;
/// borders: its 4 sides.
Shape sample_plane(std::size_t n, std::uint64_t seed, double noise = 0.0, double size = 2.0,
                   const SampleOptions& opt = {});

/// Disc of radius `radius` centered at the origin in z = 0, normal +z.
/// Borders: the rim circle.
Shape sample_disc(std::size_t n, std::uint64_t seed, double noise = 0.0, double radius = 1.0,
                  const SampleOptions& opt = {});

/// Rectangle x in [-size/2, size/2], y in [0, size/2] in z = 0 (normal +z):
/// a piece of a half-plane whose straight border y = 0 is the border of
/// interest. Borders: its 4 sides (y = 0 first).
Shape sample_half_plane(std::size_t n, std::uint64_t seed, double noise = 0.0,
                        double size = 2.0, const SampleOptions& opt = {});

/// Two half-planes meeting along the x axis at dihedral angle `angle_deg`
/// (180: flat, 90: right-angle crease). Each sheet is x in [-size/2,
/// size/2] and distance t in [0, size/2] from the apex, going from the x
/// axis in the directions (0, +-cos(phi), sin(phi)), phi = (180 - angle)/2.
/// Normals point away from the inside of the V. Creases: the apex
/// segment from (-size/2, 0, 0) to (size/2, 0, 0) (none when the angle is
/// 180); borders: the 6 outer sides.
Shape sample_wedge(std::size_t n, std::uint64_t seed, double angle_deg = 90.0,
                   double noise = 0.0, double size = 2.0, const SampleOptions& opt = {});

/// Surface of the axis-aligned cube of edge `edge` centered at the origin,
/// uniform by area. Creases: the 12 edges; corners: the 8 vertices.
Shape sample_cube_surface(std::size_t n, std::uint64_t seed, double noise = 0.0,
                          double edge = 2.0, const SampleOptions& opt = {});

/// The cube of sample_cube_surface sampled with a density that grows
/// exponentially along x by `ratio` from x = -edge/2 to x = +edge/2
/// (rejection sampling; `spacing` is the nominal sqrt(area / n)). Creases
/// and corners: the cube's.
Shape sample_cube_graded(std::size_t n, std::uint64_t seed, double ratio = 10.0, double noise = 0.0,
                         double edge = 2.0, const SampleOptions& opt = {});

/// The cube of sample_cube_surface sampled along rows, as a scanner does:
/// on each face the points lie on lines parallel to one side,
/// `row_spacings` nominal spacings apart, uniform along each line (so
/// about row_spacings times denser along the rows than across them).
/// Creases and corners: the cube's.
Shape sample_cube_rows(std::size_t n, std::uint64_t seed, double row_spacings = 2.0, double noise = 0.0,
                       double edge = 2.0, const SampleOptions& opt = {});

/// A thin square plate: the surface of the box [-size/2, size/2]^2 x
/// [-t/2, t/2] whose thickness t is `thickness_spacings` times the nominal
/// spacing sqrt(area / n) of the cloud drawn on it (uniform by area). Its two
/// large faces are that close, the case of a thin wall. Creases: the 12 box
/// edges; corners: the 8 vertices.
Shape sample_slab(std::size_t n, std::uint64_t seed, double thickness_spacings, double noise = 0.0,
                  double size = 2.0, const SampleOptions& opt = {});

/// Local patch at one cube corner: the three squares [0, size]^2 in the
/// planes x = 0, y = 0 and z = 0 (outward normals -x, -y, -z), uniform by
/// area. Creases: the 3 half-axes from the origin, length `size`;
/// corners: the origin; borders: the 6 outer sides.
Shape sample_cube_corner(std::size_t n, std::uint64_t seed, double noise = 0.0,
                         double size = 1.0, const SampleOptions& opt = {});

/// Closed cylinder (side and both caps) of radius `radius` around the z
/// axis, z in [-height/2, height/2], uniform by area. Creases: the two rim
/// circles, each as circle_segments(radius, spacing) chords. No corners.
Shape sample_closed_cylinder(std::size_t n, std::uint64_t seed, double noise = 0.0,
                             double radius = 1.0, double height = 2.0,
                             const SampleOptions& opt = {});

/// The cube of sample_cube_surface without its top face (z = +edge/2).
/// Creases: 4 bottom edges then 4 vertical edges; borders: the 4 top edges;
/// corners: the 4 bottom vertices.
Shape sample_open_box(std::size_t n, std::uint64_t seed, double noise = 0.0, double edge = 2.0,
                      const SampleOptions& opt = {});

/// Sphere of radius `radius` centered at the origin. No features.
Shape sample_sphere(std::size_t n, std::uint64_t seed, double noise = 0.0, double radius = 1.0,
                    const SampleOptions& opt = {});

/// Square [-size/2, size/2]^2 in z = 0 with a round hole of radius
/// `hole_radius` at the origin (rejection sampling). Borders: the 4 outer
/// sides, then the hole circle as chords.
Shape sample_plane_with_hole(std::size_t n, std::uint64_t seed, double noise = 0.0,
                             double size = 2.0, double hole_radius = 0.5,
                             const SampleOptions& opt = {});

/// The paper's "random cube" (Table 1): n points uniform in the solid
/// between the centered cubes of edge `outer` and `inner` (default 2 and
/// 1.6). The truth is the mid-surface cube of edge (outer + inner) / 2: its
/// 12 edges as creases and 8 vertices as corners; `area` and `spacing` are
/// those of the mid-surface. With opt.normals, each point gets the normal
/// of the nearest face of the mid-surface. No extra noise.
Shape sample_random_cube_solid(std::size_t n, std::uint64_t seed, double outer = 2.0,
                               double inner = 1.6, const SampleOptions& opt = {});

/// Feature lines of a triangle mesh.
struct MeshFeatures {
  std::vector<Segment> creases;          ///< interior edges with dihedral angle > angle_deg
  std::vector<Segment> borders;          ///< edges with exactly one incident face
  std::vector<Eigen::Vector3d> corners;  ///< vertices with >= 3 incident crease edges
};

/// The sharp and border edges of a mesh. The dihedral angle of an edge is
/// the angle between the normals of its two faces (0: flat). Edges with
/// more than two faces are creases when any pair of their faces exceeds the
/// angle. Zero-area faces are ignored.
MeshFeatures sharp_edges(const TriangleMesh& mesh, double angle_deg);

/// Two faces at a right angle joined by a round fillet of radius `r`: the
/// plane z = 0 for y <= 0, the quarter cylinder of axis (x, 0, r), the plane
/// y = r for z >= r, over x in [-1, 1] (extent 1 beyond the fillet). The
/// fillet is cut into 90 facets of 1 degree: no edge of the mesh is sharp.
TriangleMesh fillet_mesh(double r);

/// fillet_mesh sampled by area, its radius `radius_spacings` nominal
/// spacings sqrt(4 / n) (3: about 2 mu, 7: about 5 mu): no crease, the
/// four sides of the sheet are its borders.
Shape sample_fillet(std::size_t n, std::uint64_t seed, double radius_spacings, double noise = 0.0);

/// Samples the triangles of `mesh` uniformly by area (normal: the face
/// normal). The truth is sharp_edges(mesh, crease_angle_deg).
Shape sample_mesh(const TriangleMesh& mesh, std::size_t n, std::uint64_t seed,
                  double noise = 0.0, double crease_angle_deg = 30.0,
                  const SampleOptions& opt = {});

/// A uniformly random permutation of 0..n-1 (Fisher-Yates on Rng).
std::vector<std::int32_t> random_permutation(std::size_t n, std::uint64_t seed);

/// The cloud reordered so that out[i] = in[perm[i]] (normals too).
/// @param[in] perm a permutation of 0..N-1
PointCloud permute_cloud(const PointCloud& cloud, const std::vector<std::int32_t>& perm);

/// The cloud in a random order; `perm` (optional) receives the permutation
/// used: out[i] = in[(*perm)[i]].
PointCloud shuffle_cloud(const PointCloud& cloud, std::uint64_t seed,
                         std::vector<std::int32_t>* perm = nullptr);

/// A uniformly random rotation matrix.
Eigen::Matrix3d random_rotation(std::uint64_t seed);

/// The shape moved by p -> scale * R p + t: points, normals (rotated) and
/// truth; spacing and area scaled accordingly.
Shape transform_shape(const Shape& shape, double scale, const Eigen::Matrix3d& rotation,
                      const Eigen::Vector3d& translation);

}  // namespace featline::testing
