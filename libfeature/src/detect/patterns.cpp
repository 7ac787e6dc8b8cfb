#include "detect/patterns.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <tuple>

#include "detect/disjoint_set.h"
#include "geometry/kdtree.h"

namespace featline {
namespace {

// Pattern adjacency in CSR form with edge ids, neighbors ascending.
struct EdgeAdjacency {
  std::vector<std::int64_t> offsets;
  std::vector<std::pair<std::int32_t, std::int32_t>> entries;  // (neighbor, edge id)

  EdgeAdjacency(std::size_t n, const std::vector<Edge>& edges) : offsets(n + 1, 0) {
    for (const Edge& e : edges) {
      ++offsets[static_cast<std::size_t>(e.a) + 1];
      ++offsets[static_cast<std::size_t>(e.b) + 1];
    }
    for (std::size_t i = 0; i < n; ++i) offsets[i + 1] += offsets[i];
    entries.resize(static_cast<std::size_t>(offsets[n]));
    std::vector<std::int64_t> fill(offsets.begin(), offsets.end() - 1);
    for (std::size_t id = 0; id < edges.size(); ++id) {
      const Edge& e = edges[id];
      entries[static_cast<std::size_t>(fill[static_cast<std::size_t>(e.a)]++)] = {e.b, static_cast<std::int32_t>(id)};
      entries[static_cast<std::size_t>(fill[static_cast<std::size_t>(e.b)]++)] = {e.a, static_cast<std::int32_t>(id)};
    }
    for (std::size_t i = 0; i < n; ++i) std::sort(entries.begin() + offsets[i], entries.begin() + offsets[i + 1]);
  }
  int degree(std::int32_t v) const {
    return static_cast<int>(offsets[static_cast<std::size_t>(v) + 1] - offsets[static_cast<std::size_t>(v)]);
  }
};

}  // namespace

std::vector<Strip> decompose_strips(std::size_t num_vertices, const std::vector<Edge>& pattern, FeatureKind kind) {
  for (const Edge& e : pattern)
    FEATLINE_CHECK(e.a >= 0 && e.b >= 0 && static_cast<std::size_t>(e.a) < num_vertices &&
                       static_cast<std::size_t>(e.b) < num_vertices && e.a != e.b,
                   "edge end point out of range");
  const EdgeAdjacency adj(num_vertices, pattern);
  std::vector<char> used(pattern.size(), 0);
  std::vector<Strip> strips;

  // Walks from `start` through edge entry `first` until a vertex of degree
  // other than 2, or back to `start`.
  auto walk = [&](std::int32_t start, std::size_t first) {
    Strip s;
    s.kind = kind;
    s.vertices.push_back(start);
    std::size_t entry = first;
    while (true) {
      const auto [next, id] = adj.entries[entry];
      used[static_cast<std::size_t>(id)] = 1;
      if (next == start) {
        s.closed = true;
        break;
      }
      s.vertices.push_back(next);
      if (adj.degree(next) != 2) break;
      std::size_t e = static_cast<std::size_t>(adj.offsets[static_cast<std::size_t>(next)]);
      if (used[static_cast<std::size_t>(adj.entries[e].second)]) ++e;
      if (used[static_cast<std::size_t>(adj.entries[e].second)]) break;
      entry = e;
    }
    strips.push_back(std::move(s));
  };

  // Strips between vertices of degree 1 or >= 3.
  for (std::size_t v = 0; v < num_vertices; ++v) {
    const int deg = adj.degree(static_cast<std::int32_t>(v));
    if (deg == 0 || deg == 2) continue;
    for (auto e = adj.offsets[v]; e < adj.offsets[v + 1]; ++e)
      if (!used[static_cast<std::size_t>(adj.entries[static_cast<std::size_t>(e)].second)])
        walk(static_cast<std::int32_t>(v), static_cast<std::size_t>(e));
  }
  // Loops of degree-2 vertices only.
  for (std::size_t v = 0; v < num_vertices; ++v) {
    if (adj.degree(static_cast<std::int32_t>(v)) != 2) continue;
    const auto e = static_cast<std::size_t>(adj.offsets[v]);
    if (!used[static_cast<std::size_t>(adj.entries[e].second)]) walk(static_cast<std::int32_t>(v), e);
  }
  return strips;
}

std::vector<std::uint8_t> classify_points(std::size_t num_vertices, const std::vector<Edge>& crease,
                                          const std::vector<Edge>& border) {
  std::vector<int> degree(num_vertices, 0);
  std::vector<std::uint8_t> labels(num_vertices, 0);
  for (const Edge& e : crease) {
    FEATLINE_CHECK(static_cast<std::size_t>(std::max(e.a, e.b)) < num_vertices && std::min(e.a, e.b) >= 0,
                   "edge end point out of range");
    ++degree[static_cast<std::size_t>(e.a)];
    ++degree[static_cast<std::size_t>(e.b)];
  }
  for (std::size_t v = 0; v < num_vertices; ++v) {
    if (degree[v] == 0) continue;
    labels[v] |= kLabelCrease;
    if (degree[v] == 1) labels[v] |= kLabelEnd;
    if (degree[v] >= 3) labels[v] |= kLabelJunction;
  }
  for (const Edge& e : border) {
    FEATLINE_CHECK(static_cast<std::size_t>(std::max(e.a, e.b)) < num_vertices && std::min(e.a, e.b) >= 0,
                   "edge end point out of range");
    labels[static_cast<std::size_t>(e.a)] |= kLabelBorder;
    labels[static_cast<std::size_t>(e.b)] |= kLabelBorder;
  }
  return labels;
}

namespace {

// Length of a strip along its vertices, first to last.
double open_length(const Points& points, const Strip& s) {
  double len = 0;
  for (std::size_t i = 1; i < s.vertices.size(); ++i)
    len += (points.row(s.vertices[i]) - points.row(s.vertices[i - 1])).norm();
  return len;
}

// Edges of strips, a < b, sorted and unique.
std::vector<Edge> edges_of(const std::vector<Strip>& strips) {
  std::vector<Edge> out;
  for (const Strip& s : strips) {
    const std::size_t m = s.vertices.size();
    for (std::size_t i = 0; i + 1 < m + (s.closed ? 1 : 0); ++i) {
      const std::int32_t a = s.vertices[i], b = s.vertices[(i + 1) % m];
      if (a != b) out.push_back({std::min(a, b), std::max(a, b)});
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Removes doubled strands: of two open strips joining the same two
// junctions, the longer one goes when each of its vertices lies within
// `max_dist` of the other strip's vertices.
std::vector<Edge> drop_parallel_strips(const Points& points, const std::vector<Edge>& pattern, double max_dist) {
  const auto n = static_cast<std::size_t>(points.rows());
  std::vector<Strip> strips = decompose_strips(n, pattern, FeatureKind::Crease);
  std::vector<std::tuple<std::int32_t, std::int32_t, double, std::size_t>> ends;  // (a, b, length, strip)
  for (std::size_t i = 0; i < strips.size(); ++i) {
    const Strip& s = strips[i];
    if (s.closed || s.vertices.size() < 2 || s.vertices.front() == s.vertices.back()) continue;
    double len = 0;
    for (std::size_t j = 1; j < s.vertices.size(); ++j)
      len += (points.row(s.vertices[j]) - points.row(s.vertices[j - 1])).norm();
    ends.emplace_back(std::min(s.vertices.front(), s.vertices.back()), std::max(s.vertices.front(), s.vertices.back()),
                      len, i);
  }
  std::sort(ends.begin(), ends.end());
  std::vector<bool> dropped(strips.size(), false);
  bool any = false;
  for (std::size_t i = 0; i < ends.size(); ++i) {
    const std::size_t keep = std::get<3>(ends[i]);
    if (dropped[keep]) continue;
    for (std::size_t j = i + 1; j < ends.size() && std::get<0>(ends[j]) == std::get<0>(ends[i]) &&
                                std::get<1>(ends[j]) == std::get<1>(ends[i]);
         ++j) {
      const std::size_t other = std::get<3>(ends[j]);  // not shorter than `keep`
      if (dropped[other]) continue;
      bool beside = true;
      for (const std::int32_t v : strips[other].vertices) {
        double best = std::numeric_limits<double>::infinity();
        for (const std::int32_t w : strips[keep].vertices)
          best = std::min(best, (points.row(v) - points.row(w)).norm());
        if (best > max_dist) {
          beside = false;
          break;
        }
      }
      if (beside) dropped[other] = any = true;
    }
  }
  if (!any) return pattern;
  std::vector<Strip> kept;
  for (std::size_t i = 0; i < strips.size(); ++i)
    if (!dropped[i]) kept.push_back(std::move(strips[i]));
  return edges_of(kept);
}

}  // namespace

std::vector<Edge> merge_junctions(const Points& points, const std::vector<Edge>& input_pattern,
                                  const Eigen::VectorXd& corner_penalty, double max_length) {
  const auto n = static_cast<std::size_t>(points.rows());
  FEATLINE_CHECK(static_cast<std::size_t>(corner_penalty.size()) == n, "points and corner_penalty differ in size");
  FEATLINE_CHECK(max_length >= 0 && std::isfinite(max_length), "max_length must be finite and >= 0");
  const std::vector<Edge> pattern = drop_parallel_strips(points, input_pattern, max_length);
  std::vector<Strip> strips = decompose_strips(n, pattern, FeatureKind::Crease);
  std::vector<int> degree(n, 0);
  for (const Edge& e : pattern) {
    ++degree[static_cast<std::size_t>(e.a)];
    ++degree[static_cast<std::size_t>(e.b)];
  }
  const auto is_junction = [&](std::int32_t v) { return degree[static_cast<std::size_t>(v)] >= 3; };
  const auto length = [&](const Strip& s) { return open_length(points, s); };
  detail::DisjointSet clusters(n);
  bool any = false;
  for (const Strip& s : strips) {
    if (s.closed || s.vertices.size() < 2) continue;
    const std::int32_t a = s.vertices.front(), b = s.vertices.back();
    if (a != b && is_junction(a) && is_junction(b) && length(s) <= max_length) {
      clusters.unite(a, b);
      any = true;
    }
  }
  if (!any) return pattern;  // after the doubled strands are gone
  // Representative of each cluster: least corner penalty, then least id.
  std::vector<std::int32_t> rep(n, -1);
  for (std::size_t v = 0; v < n; ++v) {
    if (degree[v] < 3) continue;
    std::int32_t& r = rep[static_cast<std::size_t>(clusters.find(static_cast<std::int32_t>(v)))];
    if (r < 0 || corner_penalty[static_cast<Eigen::Index>(v)] < corner_penalty[r]) r = static_cast<std::int32_t>(v);
  }
  const auto rep_of = [&](std::int32_t v) {
    return is_junction(v) ? rep[static_cast<std::size_t>(clusters.find(v))] : v;
  };
  std::vector<Strip> out;
  for (Strip& s : strips) {
    if (!s.closed && s.vertices.size() >= 2) {
      const std::int32_t ra = rep_of(s.vertices.front()), rb = rep_of(s.vertices.back());
      const bool inside = is_junction(s.vertices.front()) && is_junction(s.vertices.back()) && ra == rb;
      if (inside && length(s) <= 2.0 * max_length) continue;  // inside a cluster
      s.vertices.front() = ra;
      s.vertices.back() = rb;
    }
    out.push_back(std::move(s));
  }
  return edges_of(out);
}

std::vector<Edge> remove_rungs(const Points& points, const std::vector<Edge>& pattern, double max_length,
                               double straight_deg) {
  const auto n = static_cast<std::size_t>(points.rows());
  FEATLINE_CHECK(max_length >= 0 && std::isfinite(max_length), "max_length must be finite and >= 0");
  FEATLINE_CHECK(straight_deg >= 0 && straight_deg < 90, "straight_deg must lie in [0, 90)");
  if (max_length == 0 || pattern.empty()) return pattern;
  const std::vector<Strip> strips = decompose_strips(n, pattern, FeatureKind::Crease);
  std::vector<int> degree(n, 0);
  for (const Edge& e : pattern) {
    ++degree[static_cast<std::size_t>(e.a)];
    ++degree[static_cast<std::size_t>(e.b)];
  }
  // The open strips' ends at junctions, (junction, strip, the strip starts
  // there), sorted by junction: a few per junction, not a list per point.
  struct End {
    std::int32_t v;
    std::size_t s;
    bool front;
  };
  std::vector<End> ends;
  for (std::size_t s = 0; s < strips.size(); ++s) {
    const Strip& st = strips[s];
    if (st.closed || st.vertices.size() < 2) continue;
    if (degree[static_cast<std::size_t>(st.vertices.front())] >= 3) ends.push_back({st.vertices.front(), s, true});
    if (degree[static_cast<std::size_t>(st.vertices.back())] >= 3) ends.push_back({st.vertices.back(), s, false});
  }
  std::sort(ends.begin(), ends.end(), [](const End& x, const End& y) { return x.v < y.v || (x.v == y.v && x.s < y.s); });
  const auto length = [&](const Strip& s) { return open_length(points, s); };
  // The direction in which a strip leaves a junction: to its vertex about
  // `reach` along it (or its far end).
  const double reach = 0.5 * max_length;
  const auto leaving = [&](std::size_t s, bool from_front) {
    const Strip& st = strips[s];
    const std::size_t m = st.vertices.size();
    const auto vertex = [&](std::size_t k) { return st.vertices[from_front ? k : m - 1 - k]; };
    const Eigen::RowVector3d p0 = points.row(vertex(0));
    double walked = 0;
    std::size_t k = 1;
    for (; k + 1 < m && walked < reach; ++k) walked += (points.row(vertex(k)) - points.row(vertex(k - 1))).norm();
    return Eigen::Vector3d((points.row(vertex(k)) - p0).transpose());
  };
  const double cos_straight = std::cos(straight_deg * 3.14159265358979323846 / 180.0);
  // Whether the line runs straight through junction v past strip s: v joins
  // exactly three strips and the two others leave it in opposite directions.
  const auto straight_past = [&](std::int32_t v, std::size_t s) {
    if (degree[static_cast<std::size_t>(v)] != 3) return false;
    const auto first = std::lower_bound(ends.begin(), ends.end(), v, [](const End& x, std::int32_t w) { return x.v < w; });
    const auto last = std::upper_bound(first, ends.end(), v, [](std::int32_t w, const End& x) { return w < x.v; });
    if (last - first != 3) return false;
    std::vector<Eigen::Vector3d> other;
    for (auto e = first; e != last; ++e)
      if (e->s != s) other.push_back(leaving(e->s, e->front));
    if (other.size() != 2) return false;
    const double len = other[0].norm() * other[1].norm();
    return len > 0 && other[0].dot(other[1]) <= -cos_straight * len;
  };
  std::vector<char> drop(strips.size(), 0);
  bool any = false;
  for (std::size_t s = 0; s < strips.size(); ++s) {
    const Strip& st = strips[s];
    if (st.closed || st.vertices.size() < 2) continue;
    const std::int32_t a = st.vertices.front(), b = st.vertices.back();
    if (a == b || degree[static_cast<std::size_t>(a)] < 3 || degree[static_cast<std::size_t>(b)] < 3) continue;
    if (length(st) > max_length || !straight_past(a, s) || !straight_past(b, s)) continue;
    drop[s] = 1;
    any = true;
  }
  if (!any) return pattern;
  std::vector<Strip> kept;
  for (std::size_t s = 0; s < strips.size(); ++s)
    if (!drop[s]) kept.push_back(strips[s]);
  return edges_of(kept);
}

std::vector<Edge> detach_short_branches(std::size_t num_vertices, const std::vector<Edge>& pattern, double max_edges) {
  FEATLINE_CHECK(max_edges >= 0 && std::isfinite(max_edges), "max_edges must be finite and >= 0");
  std::vector<Edge> out = pattern;
  if (max_edges == 0) return out;
  std::vector<int> degree(num_vertices, 0);
  // A detachment can leave a junction of two strips, whose strip then runs
  // on to the next junction as a dead end: rounds until none changes.
  for (int round = 0; round < 64 && !out.empty(); ++round) {
    std::fill(degree.begin(), degree.end(), 0);
    for (const Edge& e : out) {
      ++degree[static_cast<std::size_t>(e.a)];
      ++degree[static_cast<std::size_t>(e.b)];
    }
    const std::vector<Strip> strips = decompose_strips(num_vertices, out, FeatureKind::Crease);
    // Per junction, its incident strips: (junction, edges, is a short dead
    // end, the strip's vertex next to the junction).
    struct End {
      std::int32_t v;
      std::size_t edges;
      bool short_dead_end;
      std::int32_t next;
    };
    std::vector<End> ends;
    for (const Strip& st : strips) {
      if (st.vertices.size() < 2) continue;
      const std::int32_t a = st.vertices.front(), b = st.vertices.back();
      const std::size_t m = st.vertices.size();
      const int da = degree[static_cast<std::size_t>(a)], db = degree[static_cast<std::size_t>(b)];
      if (st.closed) {  // a loop through a junction carries the line both ways
        if (da >= 3) {
          ends.push_back({a, m, false, st.vertices[1]});
          ends.push_back({a, m, false, b});
        }
        continue;
      }
      const bool is_short = static_cast<double>(m - 1) < max_edges;
      if (da >= 3) ends.push_back({a, m - 1, is_short && db == 1, st.vertices[1]});
      if (db >= 3) ends.push_back({b, m - 1, is_short && da == 1, st.vertices[m - 2]});
    }
    std::sort(ends.begin(), ends.end(), [](const End& x, const End& y) {
      return x.v < y.v || (x.v == y.v && (x.edges > y.edges || (x.edges == y.edges && x.next < y.next)));
    });
    std::vector<Edge> cut;
    for (std::size_t i = 0; i < ends.size();) {
      std::size_t j = i;
      int others = 0;
      while (j < ends.size() && ends[j].v == ends[i].v) others += ends[j++].short_dead_end ? 0 : 1;
      // Two other strips carry the line past the junction: every short dead
      // end goes. One: the longest short one continues the line. None: the
      // two longest stay (as Sec. 3.3's step 2 keeps them).
      int keep = others >= 2 ? 0 : 2 - others;
      for (std::size_t k = i; k < j; ++k) {  // longest first
        if (!ends[k].short_dead_end) continue;
        if (keep > 0) {
          --keep;
          continue;
        }
        cut.push_back({std::min(ends[k].v, ends[k].next), std::max(ends[k].v, ends[k].next)});
      }
      i = j;
    }
    if (cut.empty()) break;
    std::sort(cut.begin(), cut.end());
    std::vector<Edge> kept;
    kept.reserve(out.size());
    for (const Edge& e : out)
      if (!std::binary_search(cut.begin(), cut.end(), Edge{std::min(e.a, e.b), std::max(e.a, e.b)}))
        kept.push_back(e);
    out = std::move(kept);
  }
  return out;
}

std::vector<Edge> keep_evident_pieces(const Points& points, const std::vector<Edge>& pattern, double min_edges,
                                      const Eigen::VectorXd& jump, double min_jump, double beside) {
  const auto n = static_cast<std::size_t>(points.rows());
  FEATLINE_CHECK(static_cast<std::size_t>(jump.size()) == n, "jump must have one value per point");
  FEATLINE_CHECK(min_edges >= 0 && std::isfinite(min_edges), "min_edges must be finite and >= 0");
  FEATLINE_CHECK(beside >= 0 && std::isfinite(beside), "beside must be finite and >= 0");
  if (pattern.empty() || min_edges == 0) return pattern;
  // Components by union-find, and their edges.
  detail::DisjointSet sets(n);
  for (const Edge& e : pattern) sets.unite(e.a, e.b);
  std::vector<std::size_t> edges_at(n, 0);  // per component root
  for (const Edge& e : pattern) ++edges_at[static_cast<std::size_t>(sets.find(e.a))];
  const auto is_short = [&](std::int32_t v) {
    return static_cast<double>(edges_at[static_cast<std::size_t>(sets.find(v))]) < min_edges;
  };
  // The pattern's vertices: the short components' grouped by root (the
  // pieces), the rest's, to tell a strand beside a line.
  std::vector<std::int32_t> verts;
  verts.reserve(2 * pattern.size());
  for (const Edge& e : pattern) {
    verts.push_back(e.a);
    verts.push_back(e.b);
  }
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  std::vector<std::pair<std::int32_t, std::int32_t>> pieces;  // (root, vertex)
  std::vector<std::int32_t> rest;
  for (const std::int32_t v : verts) {
    if (is_short(v))
      pieces.push_back({sets.find(v), v});
    else
      rest.push_back(v);
  }
  if (pieces.empty()) return pattern;
  std::sort(pieces.begin(), pieces.end());
  Points rest_points(static_cast<Eigen::Index>(rest.size()), 3);
  for (std::size_t i = 0; i < rest.size(); ++i) rest_points.row(static_cast<Eigen::Index>(i)) = points.row(rest[i]);
  std::optional<KdTree3> tree;
  if (!rest.empty()) tree.emplace(rest_points);
  std::vector<char> drop(n, 0);
  std::vector<double> j;
  std::vector<std::int32_t> comp;
  for (std::size_t i = 0; i < pieces.size();) {
    comp.clear();
    const std::int32_t root = pieces[i].first;
    for (; i < pieces.size() && pieces[i].first == root; ++i) comp.push_back(pieces[i].second);
    // A crease's points jump nearly all along it; a spur into a face, or
    // noise, has stretches that do not (the lower quartile).
    j.clear();
    for (const std::int32_t v : comp) j.push_back(jump[v]);
    const std::size_t q = j.size() / 4;
    std::nth_element(j.begin(), j.begin() + static_cast<std::ptrdiff_t>(q), j.end());
    bool weak = j[q] < min_jump;
    // A piece lying all along within `beside` of the rest doubles a line.
    if (!weak && tree && beside > 0) {
      weak = true;
      for (const std::int32_t v : comp) {
        const Eigen::RowVector3d p = points.row(v);
        if (!tree->any_closer(p.data(), beside * beside)) {
          weak = false;
          break;
        }
      }
    }
    if (weak)
      for (const std::int32_t v : comp) drop[static_cast<std::size_t>(v)] = 1;
  }
  std::vector<Edge> out;
  out.reserve(pattern.size());
  for (const Edge& e : pattern)
    if (!drop[static_cast<std::size_t>(e.a)]) out.push_back(e);
  return out;
}

}  // namespace featline
