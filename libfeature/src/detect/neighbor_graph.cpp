#include "detect/neighbor_graph.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "detail/parallel.h"
#include "geometry/kdtree.h"

namespace featline {
namespace {

// The test of drop_long_edges: edge i-j stays when it is at most `f2`
// (factor squared) times the smaller r^2 of its ends.
bool short_enough(const Points& points, const std::vector<double>& r2, double f2, std::size_t i, std::int32_t j) {
  const double d2 = (points.row(static_cast<Eigen::Index>(i)) - points.row(j)).squaredNorm();
  return d2 <= f2 * std::min(r2[i], r2[static_cast<std::size_t>(j)]);
}

// Directed lists: the k nearest other points of each point, sorted by id,
// n x k in `directed`; with `drop`, r2[i] gets the squared distance to the
// k-th nearest neighbor of i.
void knn_lists(const Points& points, const KdTree3& tree, int k, bool drop, int threads,
               std::vector<std::int32_t>& directed, std::vector<double>& r2) {
  const std::size_t n = static_cast<std::size_t>(points.rows());
#pragma omp parallel num_threads(threads)
  {
    const std::size_t want = static_cast<std::size_t>(k) + 2;  // self, k others, one to detect a tie
    std::vector<std::int32_t> ids(want);
    std::vector<double> dists(want);
    std::vector<std::pair<std::int32_t, double>> matches;
    std::vector<std::pair<double, std::int32_t>> cand;
#pragma omp for schedule(dynamic, 1024)
    for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i) {
      const double q[3] = {points(i, 0), points(i, 1), points(i, 2)};
      // The matches come sorted by distance.
      const std::size_t found = tree.nearest(q, want, ids.data(), dists.data());
      std::int32_t* out = directed.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(k);
      // Squared distance of the k-th other point: self, or a duplicate of
      // it at distance 0, is among the first k+1 entries.
      const double kth = dists[static_cast<std::size_t>(k)];
      std::size_t m = 0;
      if (found == want && dists[want - 1] <= kth) {
        // A tie at the k-th distance: take every point at most that far and
        // break the tie by id, so the graph does not depend on the tree.
        matches.clear();
        tree.within(q, kth * (1.0 + 1e-9) + std::numeric_limits<double>::min(), matches);
        cand.clear();
        for (const auto& match : matches)
          if (match.second <= kth) cand.push_back({match.second, match.first});
        std::sort(cand.begin(), cand.end());
        for (std::size_t j = 0; j < cand.size() && m < static_cast<std::size_t>(k); ++j)
          if (cand[j].second != static_cast<std::int32_t>(i)) out[m++] = cand[j].second;
      } else {
        for (std::size_t j = 0; j < found && m < static_cast<std::size_t>(k); ++j)
          if (ids[j] != static_cast<std::int32_t>(i)) out[m++] = ids[j];
      }
      if (drop) {
        double r = 0;
        for (int j = 0; j < k; ++j) r = std::max(r, (points.row(i) - points.row(out[j])).squaredNorm());
        r2[static_cast<std::size_t>(i)] = r;
      }
      std::sort(out, out + k);
    }
  }
}

// The edges i -> j of `directed` whose reverse is not a kNN edge: each adds
// i to row j of (extra_offsets, extra), a CSR graph. Collected per block of
// sources and scattered in block order, so every extra list comes out sorted
// by source for any thread count.
void one_way_edges(const std::vector<std::int32_t>& directed, std::size_t n, int k, int threads,
                   std::vector<std::int64_t>& extra_offsets, std::vector<std::int32_t>& extra) {
  constexpr std::int64_t kBlock = 4096;
  const std::int64_t blocks = (static_cast<std::int64_t>(n) + kBlock - 1) / kBlock;
  std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>> one_way(static_cast<std::size_t>(blocks));
  auto row_of = [&](std::size_t v) { return directed.data() + v * static_cast<std::size_t>(k); };
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (std::int64_t blk = 0; blk < blocks; ++blk) {
    auto& list = one_way[static_cast<std::size_t>(blk)];
    const std::int64_t end = std::min(static_cast<std::int64_t>(n), (blk + 1) * kBlock);
    for (std::int64_t i = blk * kBlock; i < end; ++i) {
      const std::int32_t* out = row_of(static_cast<std::size_t>(i));
      for (int j = 0; j < k; ++j) {
        // A scan without branches: a search's branches are unpredictable.
        const std::int32_t* back = row_of(static_cast<std::size_t>(out[j]));
        int mutual = 0;
        for (int t = 0; t < k; ++t) mutual |= back[t] == static_cast<std::int32_t>(i) ? 1 : 0;
        if (!mutual) list.push_back({out[j], static_cast<std::int32_t>(i)});
      }
    }
  }
  extra_offsets.assign(n + 1, 0);
  for (const auto& list : one_way)
    for (const auto& e : list) ++extra_offsets[static_cast<std::size_t>(e.first) + 1];
  std::partial_sum(extra_offsets.begin(), extra_offsets.end(), extra_offsets.begin());
  extra.resize(static_cast<std::size_t>(extra_offsets[n]));
  {
    std::vector<std::int64_t> fill(extra_offsets.begin(), extra_offsets.end() - 1);
    for (auto& list : one_way) {
      for (const auto& e : list) extra[static_cast<std::size_t>(fill[static_cast<std::size_t>(e.first)]++)] = e.second;
      std::vector<std::pair<std::int32_t, std::int32_t>>().swap(list);
    }
  }
}

}  // namespace

void KnnOptions::validate() const {
  FEATLINE_CHECK(k >= 1 && k <= 256, "k must lie in [1, 256]");
  FEATLINE_CHECK(threads >= 0, "threads must be >= 0");
  FEATLINE_CHECK(long_edge_factor == 0 || (long_edge_factor >= 1 && std::isfinite(long_edge_factor)),
                 "long_edge_factor must be 0 or a finite value >= 1");
}

NeighborGraph knn_graph(const Points& points, const KnnOptions& opt) {
  opt.validate();
  const std::size_t n = static_cast<std::size_t>(points.rows());
  const int k = opt.k;
  FEATLINE_CHECK(n > static_cast<std::size_t>(k), "knn_graph needs more than k points");
  const int threads = detail::resolve_threads(opt.threads);

  const KdTree3 tree(points);

  std::vector<std::int32_t> directed(n * static_cast<std::size_t>(k));
  const bool drop = opt.long_edge_factor > 0;
  std::vector<double> r2(drop ? n : 0);  // squared distance to the k-th nearest neighbor
  knn_lists(points, tree, k, drop, threads, directed, r2);
  std::vector<std::int64_t> extra_offsets;
  std::vector<std::int32_t> extra;
  one_way_edges(directed, n, k, threads, extra_offsets, extra);
  auto row_of = [&](std::size_t v) { return directed.data() + v * static_cast<std::size_t>(k); };

  // Row i = sorted union of its kNN list and its one-way incoming edges:
  // the kNN list, then each incoming edge moved into place (a few per
  // row, so this beats a merge's unpredictable branches). The two lists are
  // disjoint, so row i of the union has k + #incoming entries.
  auto union_row = [&](std::size_t i, std::int32_t* out) {
    const std::int32_t* a = row_of(i);
    std::copy(a, a + k, out);
    std::int64_t m = k;
    for (std::int64_t e = extra_offsets[i]; e < extra_offsets[i + 1]; ++e) {
      const std::int32_t v = extra[static_cast<std::size_t>(e)];
      std::int64_t pos = m++;
      for (; pos > 0 && out[pos - 1] > v; --pos) out[pos] = out[pos - 1];
      out[pos] = v;
    }
    return m;
  };

  // Where row i of the union starts.
  auto union_offset = [&](std::size_t i) { return k * static_cast<std::int64_t>(i) + extra_offsets[i]; };

  NeighborGraph g;
  g.offsets.resize(n + 1);
  if (!drop) {
#pragma omp parallel for num_threads(threads) schedule(static)
    for (std::int64_t i = 0; i <= static_cast<std::int64_t>(n); ++i)
      g.offsets[static_cast<std::size_t>(i)] = union_offset(static_cast<std::size_t>(i));
    g.targets.resize(static_cast<std::size_t>(g.offsets[n]));
#pragma omp parallel for num_threads(threads) schedule(static)
    for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i)
      union_row(static_cast<std::size_t>(i), g.targets.data() + g.offsets[static_cast<std::size_t>(i)]);
    return g;
  }

  // drop_long_edges' test, with r_i the k-th nearest neighbor's distance:
  // evaluated once per entry of the union, its answers kept as flags at the
  // entry's place in the union's layout, then the kept entries written.
  const double f2 = opt.long_edge_factor * opt.long_edge_factor;
  std::vector<char> kept(static_cast<std::size_t>(union_offset(n)));
  // body(v, row, m, flags) for every row v, in parallel: its union and the
  // flags at its place.
  auto each_union_row = [&](auto&& body) {
#pragma omp parallel num_threads(threads)
    {
      std::vector<std::int32_t> row;
#pragma omp for schedule(static)
      for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i) {
        const auto v = static_cast<std::size_t>(i);
        row.resize(static_cast<std::size_t>(k + extra_offsets[v + 1] - extra_offsets[v]));
        const std::int64_t m = union_row(v, row.data());
        body(v, row.data(), m, kept.data() + union_offset(v));
      }
    }
  };
  g.offsets[0] = 0;
  each_union_row([&](std::size_t v, const std::int32_t* row, std::int64_t m, char* flag) {
    std::int64_t c = 0;
    for (std::int64_t t = 0; t < m; ++t) {
      flag[t] = short_enough(points, r2, f2, v, row[t]) ? 1 : 0;
      c += flag[t];
    }
    g.offsets[v + 1] = c;
  });
  std::partial_sum(g.offsets.begin(), g.offsets.end(), g.offsets.begin());
  g.targets.resize(static_cast<std::size_t>(g.offsets[n]));
  each_union_row([&](std::size_t v, const std::int32_t* row, std::int64_t m, const char* flag) {
    std::int32_t* out = g.targets.data() + g.offsets[v];
    for (std::int64_t t = 0; t < m; ++t)
      if (flag[t]) *out++ = row[t];
  });
  return g;
}

NeighborGraph drop_long_edges(const Points& points, const NeighborGraph& graph, int k, double factor, int threads) {
  const std::size_t n = graph.num_vertices();
  FEATLINE_CHECK(static_cast<std::size_t>(points.rows()) == n, "drop_long_edges: points and graph differ in size");
  FEATLINE_CHECK(k >= 1 && factor >= 1 && std::isfinite(factor), "drop_long_edges: need k >= 1 and factor >= 1");
  const int team = detail::resolve_threads(threads);
  // r_i^2: the k-th smallest squared edge length at i.
  std::vector<double> r2(n, 0.0);
#pragma omp parallel num_threads(team)
  {
    std::vector<double> d2;
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i) {
      const auto v = static_cast<std::size_t>(i);
      d2.clear();
      for (const std::int32_t* j = graph.begin(v); j != graph.end(v); ++j)
        d2.push_back((points.row(i) - points.row(*j)).squaredNorm());
      if (d2.empty()) continue;
      const std::size_t kk = std::min(d2.size(), static_cast<std::size_t>(k)) - 1;
      std::nth_element(d2.begin(), d2.begin() + static_cast<std::ptrdiff_t>(kk), d2.end());
      r2[v] = d2[kk];
    }
  }
  const double f2 = factor * factor;
  auto keep = [&](std::size_t i, std::int32_t j) { return short_enough(points, r2, f2, i, j); };
  NeighborGraph g;
  g.offsets.assign(n + 1, 0);
#pragma omp parallel for num_threads(team) schedule(static)
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i) {
    const auto v = static_cast<std::size_t>(i);
    std::int64_t m = 0;
    for (const std::int32_t* j = graph.begin(v); j != graph.end(v); ++j) m += keep(v, *j);
    g.offsets[v + 1] = m;
  }
  std::partial_sum(g.offsets.begin(), g.offsets.end(), g.offsets.begin());
  g.targets.resize(static_cast<std::size_t>(g.offsets[n]));
#pragma omp parallel for num_threads(team) schedule(static)
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i) {
    const auto v = static_cast<std::size_t>(i);
    std::int32_t* out = g.targets.data() + g.offsets[v];
    for (const std::int32_t* j = graph.begin(v); j != graph.end(v); ++j)
      if (keep(v, *j)) *out++ = *j;
  }
  return g;
}

std::vector<std::vector<std::int32_t>> knn_brute_force(const Points& points, int k) {
  const Eigen::Index n = points.rows();
  FEATLINE_CHECK(k >= 1 && n > k, "knn_brute_force needs more than k points");
  std::vector<std::vector<std::int32_t>> result(static_cast<std::size_t>(n));
  std::vector<std::pair<double, std::int32_t>> d(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j)
      d[static_cast<std::size_t>(j)] = {(points.row(i) - points.row(j)).squaredNorm(), static_cast<std::int32_t>(j)};
    d[static_cast<std::size_t>(i)].first = std::numeric_limits<double>::infinity();
    std::partial_sort(d.begin(), d.begin() + k, d.end());
    auto& row = result[static_cast<std::size_t>(i)];
    for (int j = 0; j < k; ++j) row.push_back(d[static_cast<std::size_t>(j)].second);
    std::sort(row.begin(), row.end());
  }
  return result;
}

}  // namespace featline
