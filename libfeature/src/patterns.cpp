#include "featline/patterns.h"

#include <algorithm>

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

}  // namespace featline
