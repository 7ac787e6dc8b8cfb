#include "surface.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "geometry/plane.h"

namespace featline::mesher::detail {

Surface::Surface(const Points& points, int k) : points_(points), tree_(points), k_(k) {
  ids_.resize(static_cast<std::size_t>(k));
  d2_.resize(static_cast<std::size_t>(k));
  // Mean spacing: mean distance to the 13 nearest points, over every 16th point.
  std::vector<std::int32_t> ids(14);
  std::vector<double> d2(14);
  double sum = 0;
  std::size_t count = 0;
  for (Eigen::Index i = 0; i < points.rows(); i += 16) {
    const Vec3 x = points.row(i).transpose();
    const std::size_t found = tree_.nearest(x.data(), 14, ids.data(), d2.data());
    for (std::size_t j = 1; j < found; ++j, ++count) sum += std::sqrt(d2[j]);
  }
  mu_ = count > 0 ? sum / static_cast<double>(count) : 0.0;
}

double Surface::gap(const Vec3& x) const {
  std::int32_t id = 0;
  double d2 = 0;
  tree_.nearest(x.data(), 1, &id, &d2);
  return std::sqrt(d2);
}

bool Surface::fit(const Vec3& x, const Vec3& ref, QuadraticPatch& patch, std::int32_t face) {
  std::size_t found = 0;
  if (faces_ && face >= 0) {
    for (const std::size_t wide : {3, 8}) {
      const std::size_t want = wide * static_cast<std::size_t>(k_);
      wide_ids_.resize(want);
      wide_d2_.resize(want);
      const std::size_t got = tree_.nearest(x.data(), want, wide_ids_.data(), wide_d2_.data());
      found = 0;
      for (std::size_t j = 0; j < got && found < static_cast<std::size_t>(k_); ++j)
        if ((*faces_)[static_cast<std::size_t>(wide_ids_[j])] == face) ids_[found++] = wide_ids_[j];
      if (found >= static_cast<std::size_t>(k_) || got < want) break;
    }
    if (found < 12) return false;
  } else {
    found = tree_.nearest(x.data(), static_cast<std::size_t>(k_), ids_.data(), d2_.data());
  }
  ++fits_;
  Plane plane;
  if (!fit_plane(points_, ids_.data(), found, plane)) return false;
  if (plane.normal.dot(ref) < 0) {
    plane.normal = -plane.normal;
    plane.offset = -plane.offset;
  }
  Vec3 dir = plane.normal.unitOrthogonal();
  return fit_quadratic_patch(points_, ids_.data(), found, plane, x, dir, patch);
}

bool Surface::project(const Vec3& x, const Vec3& ref, Vec3& out, Vec3& normal, double& curvature, std::int32_t face,
                      int steps, double* rms) {
  Vec3 y = x;
  QuadraticPatch patch;
  for (int step = 0; step < steps; ++step) {
    if (!fit(y, ref, patch, face)) return false;
    y = patch.project(y);
  }
  if (!y.allFinite()) return false;
  normal = patch.gradient(y).normalized();
  if (normal.dot(ref) < 0) normal = -normal;
  const Eigen::Vector2d k = patch.principal_curvatures();
  curvature = std::max(std::abs(k[0]), std::abs(k[1]));
  if (rms) *rms = patch.rms;
  out = y;
  return true;
}

bool orient_triangles(const std::vector<Vec3>& V, Triangles& T, const KdTree3* tree, const Points* normals) {
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> by_edge;
  const auto key = edge_key;
  for (std::size_t t = 0; t < T.size(); ++t)
    for (int c = 0; c < 3; ++c) by_edge[key(T[t][c], T[t][(c + 1) % 3])].push_back(static_cast<std::int32_t>(t));
  auto runs = [](const std::array<std::int32_t, 3>& t, std::int32_t a, std::int32_t b) {
    for (int c = 0; c < 3; ++c)
      if (t[c] == a && t[(c + 1) % 3] == b) return true;
    return false;
  };
  std::vector<char> done(T.size(), 0);
  bool outward = true;
  for (std::size_t t0 = 0; t0 < T.size(); ++t0) {
    if (done[t0]) continue;
    std::vector<std::int32_t> comp{static_cast<std::int32_t>(t0)};
    done[t0] = 1;
    bool closed = true;
    for (std::size_t head = 0; head < comp.size(); ++head) {
      const auto& t = T[static_cast<std::size_t>(comp[head])];
      for (int c = 0; c < 3; ++c) {
        const std::int32_t a = t[c], b = t[(c + 1) % 3];
        const auto& tris = by_edge[key(a, b)];
        if (tris.size() != 2) {
          if (tris.size() < 2) closed = false;
          continue;
        }
        const std::int32_t o = tris[0] == comp[head] ? tris[1] : tris[0];
        if (done[static_cast<std::size_t>(o)]) continue;
        done[static_cast<std::size_t>(o)] = 1;
        auto& to = T[static_cast<std::size_t>(o)];
        if (runs(to, a, b)) std::swap(to[1], to[2]);
        comp.push_back(o);
      }
    }
    double score = 0;
    if (closed) {
      for (const std::int32_t t : comp) {
        const auto& f = T[static_cast<std::size_t>(t)];
        score += V[static_cast<std::size_t>(f[0])].dot(
            V[static_cast<std::size_t>(f[1])].cross(V[static_cast<std::size_t>(f[2])]));
      }
    } else if (tree && normals) {
      for (const std::int32_t t : comp) {
        const auto& f = T[static_cast<std::size_t>(t)];
        const Vec3 &a = V[static_cast<std::size_t>(f[0])], &b = V[static_cast<std::size_t>(f[1])],
                   &c = V[static_cast<std::size_t>(f[2])];
        const Vec3 centroid = (a + b + c) / 3.0;
        std::int32_t id = 0;
        double d2 = 0;
        tree->nearest(centroid.data(), 1, &id, &d2);
        score += (b - a).cross(c - a).dot(normals->row(id).transpose());
      }
    } else {
      score = 1;
    }
    if (score < 0)
      for (const std::int32_t t : comp) std::swap(T[static_cast<std::size_t>(t)][1], T[static_cast<std::size_t>(t)][2]);
    if (closed && score == 0) outward = false;
  }
  return outward;
}

}  // namespace featline::mesher::detail
