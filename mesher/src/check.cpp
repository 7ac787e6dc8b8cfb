#include "featline/mesher/check.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

namespace featline::mesher {
namespace {

using Vec3 = Eigen::Vector3d;
using Id = std::int32_t;

constexpr double kAreaTol = 1e-12;  // tiny area, relative to the squared bbox diagonal
constexpr double kTouchTol = 1e-9;  // contact tolerance, relative to a triangle's longest edge
constexpr double kRadToDeg = 57.29577951308232;
constexpr std::size_t kMaxCellsPerTri = 4096;  // larger boxes are tested against all triangles
constexpr std::int64_t kMaxCellsPerAxis = std::int64_t{1} << 20;

// Union-find with path halving; the root is the smallest index of a set.
class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), std::size_t{0}); }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::size_t> parent_;
};

// One triangle's use of an undirected edge a < b.
struct HalfEdge {
  Id b = 0;
  Id tri = 0;
  bool forward = false;  // the triangle runs a -> b
};

struct BorderEdge {
  std::size_t key_a = 0, key_b = 0;  // fan (corner root) at either end
};

bool repeated_ids(const std::array<Id, 3>& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

// Corner 3 t + k of vertex v in triangle t.
std::size_t corner(const Triangles& tris, Id t, Id v) {
  const auto& tri = tris[static_cast<std::size_t>(t)];
  const std::size_t k = tri[0] == v ? 0 : (tri[1] == v ? 1 : 2);
  return 3 * static_cast<std::size_t>(t) + k;
}

std::string edge_name(Id a, Id b) { return std::to_string(a) + "-" + std::to_string(b); }

void add_problem(MeshCheck& r, std::size_t n, const char* one, const char* many, const std::string& first) {
  if (n == 0) return;
  r.problems.push_back(std::to_string(n) + " " + (n == 1 ? one : many) + " (first: " + first + ")");
}

// ---- triangle-triangle test -------------------------------------------------
// Closed triangles intersect iff an edge of one meets the other (the ends of
// their common segment or polygon lie on edges). Contact within eps counts as
// intersection, so exact touching (vertex on face, edge on edge) is reported
// regardless of rounding.

struct TriGeom {
  Vec3 p[3];
  Vec3 n;          // unit normal
  double eps = 0;  // contact tolerance
  Vec3 lo, hi;     // box grown by eps
};

bool point_in_triangle(const Vec3& x, const TriGeom& t, double eps) {
  for (int k = 0; k < 3; ++k) {
    const Vec3 ab = t.p[(k + 1) % 3] - t.p[k];
    if (ab.cross(x - t.p[k]).dot(t.n) < -eps * ab.norm()) return false;
  }
  return true;
}

// Squared distance between segments p0-p1 and q0-q1 (clamped closest points).
double segment_distance2(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  if (a <= 0 && e <= 0) return r.squaredNorm();
  double s = 0, t = 0;
  if (a <= 0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p0 + s * d1 - (q0 + t * d2)).squaredNorm();
}

// Segment p-q, with signed distances dp, dq to the plane of t, meets t.
bool segment_meets_triangle(const Vec3& p, const Vec3& q, double dp, double dq, const TriGeom& t, double eps) {
  if ((dp > eps && dq > eps) || (dp < -eps && dq < -eps)) return false;
  if (std::abs(dp) <= eps && std::abs(dq) <= eps) {  // in the plane
    if (point_in_triangle(p, t, eps) || point_in_triangle(q, t, eps)) return true;
    for (int k = 0; k < 3; ++k)
      if (segment_distance2(p, q, t.p[k], t.p[(k + 1) % 3]) <= eps * eps) return true;
    return false;
  }
  const double s = std::clamp(dp / (dp - dq), 0.0, 1.0);
  return point_in_triangle(p + s * (q - p), t, eps);
}

bool one_side(const double d[3], double eps) {
  return (d[0] > eps && d[1] > eps && d[2] > eps) || (d[0] < -eps && d[1] < -eps && d[2] < -eps);
}

bool triangles_intersect(const TriGeom& a, const TriGeom& b) {
  const double eps = std::max(a.eps, b.eps);
  double db[3], da[3];
  for (int k = 0; k < 3; ++k) db[k] = a.n.dot(b.p[k] - a.p[0]);
  if (one_side(db, eps)) return false;
  for (int k = 0; k < 3; ++k) da[k] = b.n.dot(a.p[k] - b.p[0]);
  if (one_side(da, eps)) return false;
  for (int k = 0; k < 3; ++k) {
    const int l = (k + 1) % 3;
    if (segment_meets_triangle(a.p[k], a.p[l], da[k], da[l], b, eps)) return true;
    if (segment_meets_triangle(b.p[k], b.p[l], db[k], db[l], a, eps)) return true;
  }
  return false;
}

bool boxes_overlap(const TriGeom& a, const TriGeom& b) {
  return (a.lo.array() <= b.hi.array()).all() && (b.lo.array() <= a.hi.array()).all();
}

bool share_vertex(const std::array<Id, 3>& s, const std::array<Id, 3>& t) {
  for (Id u : s)
    if (u == t[0] || u == t[1] || u == t[2]) return true;
  return false;
}

// The geometry of the triangles `ids`, the sum of their edge lengths and
// the box of them all.
std::vector<TriGeom> triangle_geoms(const Points& pos, const Triangles& tris, const std::vector<Id>& ids,
                                    double& edge_sum, Vec3& lo, Vec3& hi) {
  const std::size_t m = ids.size();
  std::vector<TriGeom> g(m);
  edge_sum = 0;
  lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  hi = -lo;
  for (std::size_t i = 0; i < m; ++i) {
    const auto& t = tris[static_cast<std::size_t>(ids[i])];
    TriGeom& x = g[i];
    for (int k = 0; k < 3; ++k) x.p[k] = pos.row(t[static_cast<std::size_t>(k)]).transpose();
    x.n = (x.p[1] - x.p[0]).cross(x.p[2] - x.p[0]).normalized();
    double longest = 0;
    for (int k = 0; k < 3; ++k) {
      const double len = (x.p[(k + 1) % 3] - x.p[k]).norm();
      edge_sum += len;
      longest = std::max(longest, len);
    }
    x.eps = kTouchTol * longest;
    x.lo = x.p[0].cwiseMin(x.p[1]).cwiseMin(x.p[2]).array() - x.eps;
    x.hi = x.p[0].cwiseMax(x.p[1]).cwiseMax(x.p[2]).array() + x.eps;
    lo = lo.cwiseMin(x.lo);
    hi = hi.cwiseMax(x.hi);
  }
  return g;
}

// Intersecting pairs among the triangles `ids` (ascending) that share no
// vertex: uniform grid over their boxes, each pair tested once, in the
// lowest cell both boxes cover. Returns the count; `first` gets the smallest
// pair as (i << 32) | j.
std::size_t count_intersections(const Points& pos, const Triangles& tris, const std::vector<Id>& ids,
                                std::uint64_t* first, std::vector<std::uint64_t>* pairs) {
  const std::size_t m = ids.size();
  *first = std::numeric_limits<std::uint64_t>::max();
  if (m < 2) return 0;

  double edge_sum = 0;
  Vec3 lo, hi;
  const std::vector<TriGeom> g = triangle_geoms(pos, tris, ids, edge_sum, lo, hi);

  // Cell size: the mean edge length, coarser if an axis would get too many cells.
  double cell = edge_sum / static_cast<double>(3 * m);
  const double extent = (hi - lo).maxCoeff();
  cell = std::max(cell, extent / static_cast<double>(kMaxCellsPerAxis - 1));
  if (!(cell > 0)) cell = 1;
  std::int64_t dims[3];
  for (int a = 0; a < 3; ++a)
    dims[a] = std::min(kMaxCellsPerAxis, static_cast<std::int64_t>((hi[a] - lo[a]) / cell) + 1);
  const auto cell_of = [&](double x, int a) {
    return std::clamp(static_cast<std::int64_t>(std::floor((x - lo[a]) / cell)), std::int64_t{0}, dims[a] - 1);
  };
  const auto key_of = [&](const std::int64_t c[3]) {
    return static_cast<std::uint64_t>((c[0] * dims[1] + c[1]) * dims[2] + c[2]);
  };

  // Boxes in cells: a counting sort of (cell, triangle) entries into hashed
  // buckets; a bucket may hold several cells.
  std::vector<std::int64_t> cell_lo(3 * m), cell_hi(3 * m);
  std::vector<char> big(m, 0);
  std::vector<std::uint32_t> bigs;
  std::size_t num_entries = 0;
  for (std::size_t i = 0; i < m; ++i) {
    std::size_t cells = 1;
    for (int a = 0; a < 3; ++a) {
      cell_lo[3 * i + a] = cell_of(g[i].lo[a], a);
      cell_hi[3 * i + a] = cell_of(g[i].hi[a], a);
      cells *= static_cast<std::size_t>(cell_hi[3 * i + a] - cell_lo[3 * i + a] + 1);
    }
    if (cells > kMaxCellsPerTri) {
      big[i] = 1;
      bigs.push_back(static_cast<std::uint32_t>(i));
    } else {
      num_entries += cells;
    }
  }
  int bits = 1;
  while ((std::size_t{1} << bits) < num_entries) ++bits;
  const std::size_t num_buckets = std::size_t{1} << bits;
  const auto bucket_of = [&](std::uint64_t key) {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> (64 - bits));
  };
  const auto for_cells = [&](std::size_t i, auto&& f) {
    const std::int64_t* c0 = &cell_lo[3 * i];
    const std::int64_t* c1 = &cell_hi[3 * i];
    std::int64_t c[3];
    for (c[0] = c0[0]; c[0] <= c1[0]; ++c[0])
      for (c[1] = c0[1]; c[1] <= c1[1]; ++c[1])
        for (c[2] = c0[2]; c[2] <= c1[2]; ++c[2]) f(key_of(c));
  };
  std::vector<std::size_t> starts(num_buckets + 1, 0);
  for (std::size_t i = 0; i < m; ++i)
    if (!big[i]) for_cells(i, [&](std::uint64_t key) { ++starts[bucket_of(key) + 1]; });
  std::partial_sum(starts.begin(), starts.end(), starts.begin());
  std::vector<std::uint64_t> entry_key(num_entries);
  std::vector<std::uint32_t> entry_tri(num_entries);  // ascending within a bucket
  {
    std::vector<std::size_t> fill(starts.begin(), starts.end() - 1);
    for (std::size_t i = 0; i < m; ++i)
      if (!big[i])
        for_cells(i, [&](std::uint64_t key) {
          const std::size_t at = fill[bucket_of(key)]++;
          entry_key[at] = key;
          entry_tri[at] = static_cast<std::uint32_t>(i);
        });
  }

  const auto test = [&](std::size_t i, std::size_t j) {  // i < j
    if (!boxes_overlap(g[i], g[j])) return false;
    if (share_vertex(tris[static_cast<std::size_t>(ids[i])], tris[static_cast<std::size_t>(ids[j])])) return false;
    return triangles_intersect(g[i], g[j]);
  };
  const auto pair_code = [&](std::size_t i, std::size_t j) {
    return (static_cast<std::uint64_t>(ids[i]) << 32) | static_cast<std::uint64_t>(ids[j]);
  };

  std::size_t count = 0;
  std::uint64_t best = std::numeric_limits<std::uint64_t>::max();
  const auto num_bucket_ids = static_cast<std::ptrdiff_t>(num_buckets);
#pragma omp parallel for schedule(dynamic, 256) reduction(+ : count) reduction(min : best)
  for (std::ptrdiff_t bk = 0; bk < num_bucket_ids; ++bk) {
    const std::size_t b = starts[static_cast<std::size_t>(bk)], e = starts[static_cast<std::size_t>(bk) + 1];
    for (std::size_t x = b; x < e; ++x) {
      const std::size_t i = entry_tri[x];
      const std::uint64_t key = entry_key[x];
      for (std::size_t y = x + 1; y < e; ++y) {
        if (entry_key[y] != key) continue;
        const std::size_t j = entry_tri[y];
        std::int64_t low[3];  // test each pair in the lowest cell both cover
        for (int a = 0; a < 3; ++a) low[a] = std::max(cell_lo[3 * i + a], cell_lo[3 * j + a]);
        if (key_of(low) != key || !test(i, j)) continue;
        ++count;
        best = std::min(best, pair_code(i, j));
        if (pairs) {
#pragma omp critical(featline_check_pairs)
          pairs->push_back(pair_code(i, j));
        }
      }
    }
  }
  // Triangles with boxes too large for the grid: against every other one.
  const auto num_big = static_cast<std::ptrdiff_t>(bigs.size());
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : count) reduction(min : best)
  for (std::ptrdiff_t k = 0; k < num_big; ++k) {
    const std::size_t i = bigs[static_cast<std::size_t>(k)];
    for (std::size_t j = 0; j < m; ++j) {
      if (j == i || (big[j] && j < i)) continue;
      const std::size_t u = std::min(i, j), v = std::max(i, j);
      if (!test(u, v)) continue;
      ++count;
      best = std::min(best, pair_code(u, v));
      if (pairs) {
#pragma omp critical(featline_check_pairs)
        pairs->push_back(pair_code(u, v));
      }
    }
  }
  *first = best;
  return count;
}

// The triangles' vertex ids in range and every position finite; per
// vertex, whether a triangle uses it.
std::vector<char> used_vertices(const Points& positions, const Triangles& tris) {
  const Eigen::Index n = positions.rows();
  const std::size_t nv = static_cast<std::size_t>(n);
  const std::size_t nt = tris.size();
  std::vector<char> used(nv, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    for (Id v : tris[t]) {
      FEATLINE_CHECK(v >= 0 && v < n, "triangle " + std::to_string(t) + ": vertex id " + std::to_string(v) +
                                          " out of range [0, " + std::to_string(n) + ")");
      FEATLINE_CHECK(positions.row(v).allFinite(),
                     "triangle " + std::to_string(t) + ": vertex " + std::to_string(v) + " has a non-finite position");
      used[static_cast<std::size_t>(v)] = 1;
    }
  }
  for (Eigen::Index v = 0; v < n; ++v)
    FEATLINE_CHECK(positions.row(v).allFinite(),
                   "vertex " + std::to_string(v) + ": non-finite position (used by no triangle)");
  return used;
}

// Per-triangle geometry: degeneracy and angles; the counts and the smallest
// angle go to r.
struct TriangleShapes {
  std::vector<char> repeated, degenerate, flat;
  std::vector<Vec3> normal;
  std::size_t first_degenerate = 0;
};

TriangleShapes triangle_shapes(const Points& positions, const Triangles& tris, const CheckOptions& opt, double diag2,
                               MeshCheck& r) {
  const std::size_t nt = tris.size();
  std::vector<char> repeated(nt, 0), degenerate(nt, 0), flat(nt, 0);
  std::vector<Vec3> normal(nt, Vec3::Zero());
  std::size_t first_degenerate = 0;
  double min_angle = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = tris[t];
    if (repeated_ids(tri)) {
      repeated[t] = degenerate[t] = flat[t] = 1;
    } else {
      const Vec3 p0 = positions.row(tri[0]).transpose(), p1 = positions.row(tri[1]).transpose(),
                 p2 = positions.row(tri[2]).transpose();
      const Vec3 e0 = p1 - p0, e1 = p2 - p1, e2 = p0 - p2;
      normal[t] = e0.cross(-e2);
      const double twice_area = normal[t].norm();
      const double angle =
          kRadToDeg * std::min({std::atan2(twice_area, -e0.dot(e2)), std::atan2(twice_area, -e0.dot(e1)),
                                std::atan2(twice_area, -e1.dot(e2))});
      flat[t] = !(0.5 * twice_area > kAreaTol * diag2);
      degenerate[t] = flat[t] || !(angle >= opt.min_angle_deg);
      if (!degenerate[t]) {
        min_angle = std::min(min_angle, angle);
        if (angle < 20.0) ++r.min_angle_below_20;
      }
    }
    if (degenerate[t] && r.degenerate++ == 0) first_degenerate = t;
  }
  r.min_angle_deg = std::isfinite(min_angle) ? min_angle : 0.0;
  return {std::move(repeated), std::move(degenerate), std::move(flat), std::move(normal), first_degenerate};
}

// Half-edges bucketed by their smaller vertex (he[start[v], start[v + 1])),
// then sorted by (b, tri); triangles with a repeated id have none.
struct HalfEdges {
  std::vector<std::size_t> start;
  std::vector<HalfEdge> he;
};

HalfEdges sorted_half_edges(const Triangles& tris, const std::vector<char>& repeated, std::size_t nv) {
  const std::size_t nt = tris.size();
  std::vector<std::size_t> start(nv + 1, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    if (repeated[t]) continue;
    for (int k = 0; k < 3; ++k) ++start[static_cast<std::size_t>(std::min(tris[t][k], tris[t][(k + 1) % 3])) + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<HalfEdge> he(start[nv]);
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t t = 0; t < nt; ++t) {
      if (repeated[t]) continue;
      for (int k = 0; k < 3; ++k) {
        const Id u = tris[t][k], w = tris[t][(k + 1) % 3];
        he[fill[static_cast<std::size_t>(std::min(u, w))]++] = {std::max(u, w), static_cast<Id>(t), u < w};
      }
    }
  }
  for (std::size_t v = 0; v < nv; ++v)
    std::sort(he.begin() + static_cast<std::ptrdiff_t>(start[v]),
              he.begin() + static_cast<std::ptrdiff_t>(start[v + 1]),
              [](const HalfEdge& x, const HalfEdge& y) { return x.b < y.b || (x.b == y.b && x.tri < y.tri); });
  return {std::move(start), std::move(he)};
}

// What the edges tell: counts, orientation, folds (into r), the border
// edges, the fans (corner sets) and the triangles of edge problems.
struct EdgeScan {
  UnionFind corner_sets;
  std::vector<std::size_t> border_degree;
  std::vector<BorderEdge> border;
  std::vector<char> bad;  // with CheckOptions::list_problems
  std::string first_inconsistent, first_non_manifold, first_folded;
};

EdgeScan scan_edges(const Triangles& tris, const HalfEdges& edges, const TriangleShapes& shapes,
                    const CheckOptions& opt, MeshCheck& r) {
  const std::size_t nv = edges.start.size() - 1, nt = tris.size();
  const std::vector<std::size_t>& start = edges.start;
  const std::vector<HalfEdge>& he = edges.he;
  const std::vector<char>& degenerate = shapes.degenerate;
  const std::vector<Vec3>& normal = shapes.normal;
  // Triangle components and fans (corner sets).
  UnionFind tri_sets(nt), corner_sets(3 * nt);
  std::vector<std::size_t> border_degree(nv, 0);
  std::vector<BorderEdge> border;
  std::size_t inconsistent = 0, non_manifold = 0, folded = 0;
  std::vector<char> bad(opt.list_problems ? nt : 0, 0);
  const auto mark = [&](std::size_t from, std::size_t to) {  // the triangles of half-edges [from, to)
    if (opt.list_problems)
      for (std::size_t k = from; k < to; ++k) bad[static_cast<std::size_t>(he[k].tri)] = 1;
  };
  std::string first_inconsistent, first_non_manifold, first_folded;
  const double cos_fold = std::cos(opt.fold_angle_deg / kRadToDeg);
  for (std::size_t v = 0; v < nv; ++v) {
    const Id a = static_cast<Id>(v);
    for (std::size_t s = start[v]; s < start[v + 1];) {
      std::size_t e = s + 1;
      while (e < start[v + 1] && he[e].b == he[s].b) ++e;
      const Id b = he[s].b;
      const std::size_t count = e - s;
      ++r.edges;
      for (std::size_t k = s + 1; k < e; ++k) {
        tri_sets.unite(static_cast<std::size_t>(he[s].tri), static_cast<std::size_t>(he[k].tri));
        corner_sets.unite(corner(tris, he[s].tri, a), corner(tris, he[k].tri, a));
        corner_sets.unite(corner(tris, he[s].tri, b), corner(tris, he[k].tri, b));
      }
      if (count == 1) {
        ++border_degree[v];
        ++border_degree[static_cast<std::size_t>(b)];
        border.push_back({corner(tris, he[s].tri, a), corner(tris, he[s].tri, b)});
      } else if (count == 2) {
        const auto t0 = static_cast<std::size_t>(he[s].tri), t1 = static_cast<std::size_t>(he[s + 1].tri);
        if (he[s].forward == he[s + 1].forward) {
          if (inconsistent++ == 0) first_inconsistent = edge_name(a, b);
          mark(s, e);
        } else if (!degenerate[t0] && !degenerate[t1]) {
          const Vec3& n0 = normal[t0];
          const Vec3& n1 = normal[t1];
          // angle(n0, n1) > fold angle  <=>  cos < cos_fold
          if (n0.dot(n1) < cos_fold * n0.norm() * n1.norm()) {
            if (folded++ == 0) first_folded = edge_name(a, b);
            mark(s, e);
          }
        }
      } else {
        if (non_manifold++ == 0) first_non_manifold = edge_name(a, b);
        mark(s, e);
      }
      s = e;
    }
  }
  r.border_edges = border.size();
  r.non_manifold_edges = non_manifold;
  r.inconsistent_edges = inconsistent;
  r.folded = folded;
  for (std::size_t t = 0; t < nt; ++t)
    if (tri_sets.find(t) == t) ++r.components;
  r.euler = static_cast<long>(r.vertices) - static_cast<long>(r.edges) + static_cast<long>(nt);
  return {std::move(corner_sets),        std::move(border_degree),      std::move(border),      std::move(bad),
          std::move(first_inconsistent), std::move(first_non_manifold), std::move(first_folded)};
}

// Border loops: walk border edges from fan to fan (a bow-tie vertex keeps
// its two loops apart); counts the walks that close into r.border_loops.
void count_border_loops(std::vector<BorderEdge>& border, UnionFind& corner_sets, std::size_t nt, MeshCheck& r) {
  for (auto& e : border) {
    e.key_a = corner_sets.find(e.key_a);
    e.key_b = corner_sets.find(e.key_b);
  }
  std::vector<std::size_t> off(3 * nt + 1, 0);
  for (const auto& e : border) {
    ++off[e.key_a + 1];
    ++off[e.key_b + 1];
  }
  std::partial_sum(off.begin(), off.end(), off.begin());
  std::vector<std::size_t> at(off.back());
  {
    std::vector<std::size_t> fill(off.begin(), off.end() - 1);
    for (std::size_t i = 0; i < border.size(); ++i) {
      at[fill[border[i].key_a]++] = i;
      at[fill[border[i].key_b]++] = i;
    }
  }
  std::vector<std::size_t> cursor(off.begin(), off.end() - 1);
  std::vector<char> done(border.size(), 0);
  for (std::size_t e0 = 0; e0 < border.size(); ++e0) {
    if (done[e0]) continue;
    done[e0] = 1;
    const std::size_t home = border[e0].key_a;
    std::size_t key = border[e0].key_b;
    while (key != home) {
      std::size_t& c = cursor[key];
      while (c < off[key + 1] && done[at[c]]) ++c;
      if (c == off[key + 1]) break;  // open chain
      const std::size_t e = at[c];
      done[e] = 1;
      key = border[e].key_a == key ? border[e].key_b : border[e].key_a;
    }
    if (key == home) ++r.border_loops;
  }
}

}  // namespace

MeshCheck check_mesh(const Points& positions, const Triangles& tris, const CheckOptions& opt) {
  const Eigen::Index n = positions.rows();
  const std::size_t nv = static_cast<std::size_t>(n);
  const std::size_t nt = tris.size();
  FEATLINE_CHECK(nt <= static_cast<std::size_t>(std::numeric_limits<Id>::max()),
                 "too many triangles: " + std::to_string(nt));

  const std::vector<char> used = used_vertices(positions, tris);

  MeshCheck r;
  r.triangles = nt;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t v = 0; v < nv; ++v) {
    if (!used[v]) continue;
    ++r.vertices;
    const Vec3 p = positions.row(static_cast<Eigen::Index>(v)).transpose();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  r.unused_vertices = nv - r.vertices;
  const double diag2 = r.vertices > 0 ? (hi - lo).squaredNorm() : 0.0;

  const TriangleShapes shapes = triangle_shapes(positions, tris, opt, diag2, r);
  const std::vector<char>& degenerate = shapes.degenerate;
  const std::vector<char>& flat = shapes.flat;
  const HalfEdges edges = sorted_half_edges(tris, shapes.repeated, nv);
  EdgeScan scan = scan_edges(tris, edges, shapes, opt, r);
  UnionFind& corner_sets = scan.corner_sets;
  std::vector<char>& bad = scan.bad;

  // Non-manifold vertices: several fans, or more than two border edges.
  std::vector<std::size_t> fans(nv, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    if (shapes.repeated[t]) continue;
    for (std::size_t k = 0; k < 3; ++k)
      if (corner_sets.find(3 * t + k) == 3 * t + k) ++fans[static_cast<std::size_t>(tris[t][k])];
  }
  std::size_t first_nm_vertex = 0;
  std::vector<char> nm_vertex(nv, 0);
  for (std::size_t v = 0; v < nv; ++v)
    if (fans[v] > 1 || scan.border_degree[v] > 2) {
      nm_vertex[v] = 1;
      if (r.non_manifold_vertices++ == 0) first_nm_vertex = v;
    }

  count_border_loops(scan.border, corner_sets, nt, r);

  // Self-intersections among triangles with a well-defined plane.
  std::uint64_t first_pair = 0;
  if (opt.self_intersections) {
    std::vector<Id> ids;
    for (std::size_t t = 0; t < nt; ++t)
      if (!flat[t]) ids.push_back(static_cast<Id>(t));
    std::vector<std::uint64_t> pairs;
    r.intersecting = count_intersections(positions, tris, ids, &first_pair, opt.list_problems ? &pairs : nullptr);
    for (const std::uint64_t p : pairs) {
      bad[static_cast<std::size_t>(p >> 32)] = 1;
      bad[static_cast<std::size_t>(p & 0xffffffffu)] = 1;
    }
  }
  if (opt.list_problems) {
    for (std::size_t t = 0; t < nt; ++t) {
      bool at_nm = false;
      for (const Id v : tris[t]) at_nm = at_nm || nm_vertex[static_cast<std::size_t>(v)];
      if (bad[t] || degenerate[t] || at_nm) r.problem_triangles.push_back(static_cast<std::int32_t>(t));
    }
  }

  add_problem(r, r.non_manifold_edges, "non-manifold edge", "non-manifold edges", scan.first_non_manifold);
  add_problem(r, r.non_manifold_vertices, "non-manifold vertex", "non-manifold vertices",
              std::to_string(first_nm_vertex));
  add_problem(r, r.inconsistent_edges, "inconsistently oriented edge", "inconsistently oriented edges",
              scan.first_inconsistent);
  add_problem(r, r.degenerate, "degenerate triangle", "degenerate triangles", std::to_string(shapes.first_degenerate));
  add_problem(r, r.folded, "folded edge", "folded edges", scan.first_folded);
  add_problem(r, r.intersecting, "intersecting triangle pair", "intersecting triangle pairs",
              std::to_string(first_pair >> 32) + " and " + std::to_string(first_pair & 0xffffffffu));
  return r;
}

}  // namespace featline::mesher
