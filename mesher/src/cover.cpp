// New fronts in the parts of the cloud the fronts did not reach (cover.h).

#include "cover.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "geometry/kdtree.h"

namespace featline::mesher::detail {

namespace {

constexpr std::size_t kNeighbors = 10;  // the kNN graph that groups the uncovered points
constexpr int kRounds = 64;             // seeding rounds at most
constexpr int kTriesPerGroup = 3;       // seed spots tried in a group per round

std::int32_t find(std::vector<std::int32_t>& parent, std::int32_t i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    i = parent[static_cast<std::size_t>(i)];
  }
  return i;
}

}  // namespace

std::size_t cover(Front& front, Surface& surface, const Points& points, const Points& normals,
                  const std::vector<std::int32_t>* point_face, const std::vector<std::uint8_t>* labels,
                  const MeshOptions& opt, std::size_t max_triangles) {
  const auto n = static_cast<std::size_t>(points.rows());
  const double mu = surface.mu();
  const double far = 4.0 * opt.max_edge * mu;  // a mesh vertex this near orients a seed
  const double link = 2.0 * mu;                // uncovered points this near are one group
  const Vec3 centroid = points.colwise().mean().transpose();
  const bool have_normals = normals.rows() == points.rows();
  std::vector<char> tried(n, 0);
  std::vector<double> dist(n);
  std::vector<std::int32_t> nearest(n), parent(n);
  std::vector<char> open(n);
  std::vector<std::int32_t> nb(kNeighbors + 1);
  std::vector<double> nd2(kNeighbors + 1);
  std::unordered_map<std::int32_t, std::vector<std::int32_t>> knn;  // of the points found uncovered
  std::size_t seeds = 0;
  for (int round = 0; round < kRounds && front.T.size() < max_triangles; ++round) {
    // Distance of every point to the nearest vertex of a triangle.
    std::vector<char> used(front.V.size(), 0);
    for (const auto& t : front.T)
      for (const std::int32_t v : t) used[static_cast<std::size_t>(v)] = 1;
    std::vector<std::int32_t> ids;
    for (std::size_t v = 0; v < used.size(); ++v)
      if (used[v]) ids.push_back(static_cast<std::int32_t>(v));
    Points M(static_cast<Eigen::Index>(ids.size()), 3);
    for (std::size_t r = 0; r < ids.size(); ++r)
      M.row(static_cast<Eigen::Index>(r)) = front.V[static_cast<std::size_t>(ids[r])].transpose();
    std::size_t uncovered = 0;
    {
      const KdTree3 mesh_tree(M);
      for (std::size_t i = 0; i < n; ++i) {
        dist[i] = std::numeric_limits<double>::infinity();
        nearest[i] = -1;
        if (!ids.empty()) {
          std::int32_t r = 0;
          double d2 = 0;
          const Vec3 p = points.row(static_cast<Eigen::Index>(i)).transpose();
          mesh_tree.nearest(p.data(), 1, &r, &d2);
          dist[i] = std::sqrt(d2);
          nearest[i] = ids[static_cast<std::size_t>(r)];
        }
        // Within a vertex's edge length of it: inside or beside its triangles.
        const double reach =
            nearest[i] < 0 ? 0.0 : std::max(2.0 * mu, front.H[static_cast<std::size_t>(nearest[i])]);
        open[i] = dist[i] > reach;
        uncovered += open[i];
      }
    }
    if (uncovered < static_cast<std::size_t>(opt.neighbors)) break;
    // Groups of uncovered points: components of their kNN graph.
    std::iota(parent.begin(), parent.end(), 0);
    const KdTree3& tree = surface.tree();
    for (std::size_t i = 0; i < n; ++i) {
      if (!open[i]) continue;
      const auto id = static_cast<std::int32_t>(i);
      auto [it, fresh] = knn.try_emplace(id);
      if (fresh) {  // the neighbors within `link`, itself left out
        const Vec3 p = points.row(static_cast<Eigen::Index>(i)).transpose();
        const std::size_t got = tree.nearest(p.data(), kNeighbors + 1, nb.data(), nd2.data());
        for (std::size_t j = 0; j < got; ++j)
          if (nb[j] != id && nd2[j] <= link * link) it->second.push_back(nb[j]);
      }
      for (const std::int32_t j : it->second)
        if (open[static_cast<std::size_t>(j)]) {
          const std::int32_t a = find(parent, id), b = find(parent, j);
          if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
        }
    }
    // The groups in the order of their lowest point.
    std::vector<std::vector<std::int32_t>> groups;
    std::unordered_map<std::int32_t, std::size_t> group_of;  // root -> group
    for (std::size_t i = 0; i < n; ++i) {
      if (!open[i]) continue;
      const auto [it, fresh] = group_of.try_emplace(find(parent, static_cast<std::int32_t>(i)), groups.size());
      if (fresh) groups.emplace_back();
      groups[it->second].push_back(static_cast<std::int32_t>(i));
    }
    std::size_t took = 0;
    for (const auto& g : groups) {
      if (g.size() < static_cast<std::size_t>(opt.neighbors)) continue;
      Vec3 c = Vec3::Zero();
      for (const std::int32_t i : g) c += points.row(i).transpose();
      c /= static_cast<double>(g.size());
      for (int attempt = 0; attempt < kTriesPerGroup; ++attempt) {
        // The innermost spot: farthest from the mesh (up to `far`), then
        // nearest to the group's centroid; its neighbors all uncovered
        // and on its face, so that a patch fits there.
        std::int32_t best = -1;
        double best_d = -1, best_c = 0;
        for (const std::int32_t i : g) {
          const auto ui = static_cast<std::size_t>(i);
          if (tried[ui]) continue;
          const std::int32_t face = point_face ? (*point_face)[ui] : -1;
          auto free = [&](std::size_t j) {
            return open[j] && (!labels || (*labels)[j] == 0) && (!point_face || (*point_face)[j] == face);
          };
          bool inner = free(ui);
          for (const std::int32_t j : knn.at(i)) inner = inner && free(static_cast<std::size_t>(j));
          if (!inner) continue;
          const double d = std::min(dist[ui], far), dc = (points.row(i).transpose() - c).norm();
          if (d > best_d || (d == best_d && dc < best_c)) best = i, best_d = d, best_c = dc;
        }
        if (best < 0) break;
        const auto ub = static_cast<std::size_t>(best);
        const Vec3 at = points.row(best).transpose();
        Vec3 ref = at - centroid;
        if (have_normals && normals.row(best).norm() > 0.5) ref = normals.row(best).transpose();
        if (nearest[ub] >= 0 && dist[ub] <= far) ref = front.N[static_cast<std::size_t>(nearest[ub])];
        if (!(ref.norm() > 0)) ref = Vec3::UnitZ();
        if (front.seed(at, ref.normalized(), point_face ? (*point_face)[ub] : -1)) {
          ++took;
          tried[ub] = 1;
          break;
        }
        tried[ub] = 1;
        for (const std::int32_t j : knn.at(best)) tried[static_cast<std::size_t>(j)] = 1;
      }
    }
    if (took == 0) break;
    seeds += took;
    front.run(max_triangles);
  }
  return seeds;
}

}  // namespace featline::mesher::detail
