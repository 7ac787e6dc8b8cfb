#pragma once
/// @file types.h
/// Basic types shared by every stage: point arrays, the CSR neighbor graph,
/// planes, the options' enums, error types and the stage-entry check macro.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace featline {

/// N x 3 row-major positions or directions (nanoflann reads it in place).
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// Which neighbor graph every stage works on (Sec. 2.1).
enum class GraphKind {
  Knn,       ///< symmetric k nearest neighbors (the default)
  Delaunay,  ///< edges of the Delaunay-filtered triangles (Sec. 2.1)
};

/// How the curvature penalty (4) is normalized.
enum class CurvatureScale {
  /// Eq. (4) as printed: w = 1 - kappa / kappa_max over all points. A cloud
  /// without creases (a sphere) then has small penalties everywhere.
  Max,
  /// Scale-free: w = 1 - min(1, kappa mu / kappa_mu_ref); kappa mu is the
  /// bending over one sample spacing, large on a crease, small on a
  /// well-sampled smooth surface.
  Spacing,
};

/// The two readings of the directional term of Sec. 3.2.
enum class DirectionalTerm {
  /// As printed: |w(p) . u| = s(p) |e2 . u|; smallest for an edge across e2.
  Printed,
  /// Favoring edges along e2: crease s(p) + (1 - s(p)) |e2 x u|, border
  /// s(p) |e2 x u|; smallest for an edge along e2.
  Along,
};

/// Loss applied to each squared residual s = (distance / unit)^2, with
/// a = Tuning::loss_scale (Ceres' HuberLoss and CauchyLoss).
enum class RobustLoss {
  None,    ///< rho(s) = s: plain least squares
  Huber,   ///< rho(s) = s for s <= a^2, 2 a sqrt(s) - a^2 beyond: convex, bounded influence
  Cauchy,  ///< rho(s) = a^2 log(1 + s / a^2): redescending, far outliers lose their influence
};

/// How the linear wedge and corner fits are refined.
enum class RefineMethod {
  None,   ///< keep the linear fits
  Ceres,  ///< robust nonlinear least squares (Sec. 4)
};

/// Qhull failed on input that passed the preconditions of delaunay_graph.
/// The message is one line and ends with Qhull's own error line
/// ("QHnnnn qhull ... error ...").
class DelaunayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The plane { x : normal . x = offset } with a unit normal.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;

  /// Signed distance of x (positive on the side the normal points to).
  double signed_distance(const Eigen::Vector3d& x) const { return normal.dot(x) - offset; }
};

/// A point cloud: positions and, optionally, normals.
struct PointCloud {
  Points points;   ///< N x 3 positions.
  Points normals;  ///< N x 3 unit normals, or 0 x 3 when the input has none.

  /// Number of points.
  std::size_t size() const { return static_cast<std::size_t>(points.rows()); }
  /// True when normals are present for every point.
  bool has_normals() const { return normals.rows() == points.rows() && normals.rows() > 0; }
  /// True when normals are present and every one is finite and not zero
  /// (extract_features estimates them all otherwise).
  bool has_usable_normals() const {
    if (!has_normals()) return false;
    for (Eigen::Index i = 0; i < normals.rows(); ++i) {
      const double len = normals.row(i).norm();
      if (!(len > 0) || !std::isfinite(len)) return false;
    }
    return true;
  }
};

/// Undirected graph on point ids in compressed sparse row form: the
/// neighbors of vertex i are targets[offsets[i] .. offsets[i+1]), sorted
/// ascending, without self loops or repeats; every edge is stored in both
/// directions.
struct NeighborGraph {
  std::vector<std::int64_t> offsets;  ///< #vertices + 1
  std::vector<std::int32_t> targets;  ///< 2 * #edges

  /// Number of vertices.
  std::size_t num_vertices() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  /// Number of undirected edges.
  std::size_t num_edges() const { return targets.size() / 2; }
  /// Degree of vertex i.
  int degree(std::size_t i) const { return static_cast<int>(offsets[i + 1] - offsets[i]); }
  /// Pointer to the first neighbor of vertex i.
  const std::int32_t* begin(std::size_t i) const { return targets.data() + offsets[i]; }
  /// Pointer past the last neighbor of vertex i.
  const std::int32_t* end(std::size_t i) const { return targets.data() + offsets[i + 1]; }
};

/// An undirected edge between two point ids, a < b.
struct Edge {
  std::int32_t a = 0;
  std::int32_t b = 0;
  friend bool operator==(const Edge& x, const Edge& y) { return x.a == y.a && x.b == y.b; }
  friend bool operator<(const Edge& x, const Edge& y) { return x.a < y.a || (x.a == y.a && x.b < y.b); }
};

/// Error at the IO boundary. The message starts with `path:line:` (or
/// `path: element N:` for binary data) and is one line.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
[[noreturn]] void check_failed(const char* file, int line, const std::string& msg);
}  // namespace detail

}  // namespace featline

/// Stage-entry precondition: throws std::invalid_argument with file:line.
#define FEATLINE_CHECK(cond, msg)                                             \
  do {                                                                        \
    if (!(cond)) ::featline::detail::check_failed(__FILE__, __LINE__, (msg)); \
  } while (0)
