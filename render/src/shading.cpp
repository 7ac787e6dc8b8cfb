// Shading normals that do not blend the two faces of a crease (render.h).

#include <omp.h>

#include <limits>

#include "detect/neighbor_graph.h"
#include "detect/penalties.h"
#include "featline/render.h"

namespace featline {
namespace {

constexpr int kNeighbors = 16;   // kNN among the points with a side
constexpr int kMinSameSide = 5;  // neighbors on the same side needed for a plane fit

}  // namespace

Points shading_normals(const PointCloud& cloud, const FeatureResult& result, int threads) {
  const std::size_t n = cloud.size();
  FEATLINE_CHECK(static_cast<std::size_t>(result.normals.rows()) == n,
                 "shading_normals: result.normals must have one row per point");
  Points normals = result.normals;
  if (!result.recovered) return normals;
  const std::vector<std::int32_t>& side = result.recovery.side;
  FEATLINE_CHECK(side.size() == n, "shading_normals: result.recovery.side must have one entry per point");
  FEATLINE_CHECK(result.labels.size() == n, "shading_normals: result.labels must have one entry per point");
  // The points with a side, and the crease points, which have none.
  std::vector<std::int32_t> ids;
  for (std::size_t i = 0; i < n; ++i)
    if (side[i] >= 0 || (result.labels[i] & (kLabelCrease | kLabelJunction)))
      ids.push_back(static_cast<std::int32_t>(i));
  if (ids.size() <= static_cast<std::size_t>(kNeighbors)) return normals;
  Points sub(static_cast<Eigen::Index>(ids.size()), 3);
  for (std::size_t j = 0; j < ids.size(); ++j) sub.row(static_cast<Eigen::Index>(j)) = cloud.points.row(ids[j]);
  KnnOptions knn;
  knn.k = kNeighbors;
  knn.threads = threads;
  const NeighborGraph graph = knn_graph(sub, knn);

  const auto m = static_cast<std::int64_t>(ids.size());
  const int team = threads > 0 ? threads : omp_get_max_threads();
  std::vector<char> fitted(ids.size(), 0);
#pragma omp parallel for num_threads(team) schedule(static)
  for (std::int64_t j = 0; j < m; ++j) {
    const std::int32_t label = side[static_cast<std::size_t>(ids[static_cast<std::size_t>(j)])];
    if (label < 0) continue;
    Eigen::Vector3d sum = sub.row(j);
    Eigen::Matrix3d outer = sum * sum.transpose();
    int count = 1;
    for (const std::int32_t* q = graph.begin(static_cast<std::size_t>(j)); q != graph.end(static_cast<std::size_t>(j));
         ++q) {
      if (side[static_cast<std::size_t>(ids[static_cast<std::size_t>(*q)])] != label) continue;
      const Eigen::Vector3d p = sub.row(*q);
      sum += p;
      outer += p * p.transpose();
      ++count;
    }
    if (count < kMinSameSide + 1) continue;
    const Eigen::Vector3d mean = sum / count;
    const Eigen::Matrix3d cov = outer / count - mean * mean.transpose();
    Eigen::Vector3d values;
    Eigen::Matrix3d vectors;
    eigen_symmetric3(cov, values, vectors);
    Eigen::Vector3d nv = vectors.col(0);
    const auto row = static_cast<Eigen::Index>(ids[static_cast<std::size_t>(j)]);
    if (nv.dot(normals.row(row).transpose()) < 0) nv = -nv;
    normals.row(row) = nv.transpose();
    fitted[static_cast<std::size_t>(j)] = 1;
  }
  // A crease point, or one with too few neighbors on its side, takes the
  // new normal of its nearest neighbor that has one (ties: the lower id):
  // its splat then lies in one face's plane.
  std::vector<Eigen::Vector3d> taken(ids.size(), Eigen::Vector3d::Zero());
#pragma omp parallel for num_threads(team) schedule(static)
  for (std::int64_t j = 0; j < m; ++j) {
    if (fitted[static_cast<std::size_t>(j)]) continue;
    double best = std::numeric_limits<double>::infinity();
    for (const std::int32_t* q = graph.begin(static_cast<std::size_t>(j)); q != graph.end(static_cast<std::size_t>(j));
         ++q) {
      const double d = (sub.row(*q) - sub.row(j)).squaredNorm();
      if (fitted[static_cast<std::size_t>(*q)] && d < best) {
        best = d;
        taken[static_cast<std::size_t>(j)] = normals.row(ids[static_cast<std::size_t>(*q)]).transpose();
      }
    }
  }
  for (std::size_t j = 0; j < ids.size(); ++j) {
    if (taken[j].squaredNorm() == 0) continue;
    const auto row = static_cast<Eigen::Index>(ids[j]);
    normals.row(row) = (taken[j].dot(normals.row(row).transpose()) < 0 ? -taken[j] : taken[j]).transpose();
  }
  return normals;
}

}  // namespace featline
