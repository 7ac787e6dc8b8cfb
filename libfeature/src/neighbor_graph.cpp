#include "featline/neighbor_graph.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>

#include "detail/parallel.h"
#include "featline/kdtree.h"

namespace featline {
namespace {

// The test of drop_long_edges: edge i-j stays when it is at most `f2`
// (factor squared) times the smaller r^2 of its ends.
bool short_enough(const Points& points, const std::vector<double>& r2, double f2, std::size_t i, std::int32_t j) {
  const double d2 = (points.row(static_cast<Eigen::Index>(i)) - points.row(j)).squaredNorm();
  return d2 <= f2 * std::min(r2[i], r2[static_cast<std::size_t>(j)]);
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

  // Directed lists: the k nearest other points of each point, sorted by id.
  std::vector<std::int32_t> directed(n * static_cast<std::size_t>(k));
  std::vector<std::atomic<std::int32_t>> in_degree(n);
  const bool drop = opt.long_edge_factor > 0;
  std::vector<double> r2(drop ? n : 0);  // squared distance to the k-th nearest neighbor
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
      for (int j = 0; j < k; ++j) in_degree[static_cast<std::size_t>(out[j])].fetch_add(1, std::memory_order_relaxed);
    }
  }

  // Incoming lists, filled in parallel in any order and then sorted by
  // source id, so the result does not depend on the schedule.
  std::vector<std::int64_t> in_offsets(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) in_offsets[i + 1] = in_offsets[i] + in_degree[i].load(std::memory_order_relaxed);
  std::vector<std::int32_t> incoming(directed.size());
  {
    std::vector<std::atomic<std::int64_t>> fill(n);
#pragma omp parallel num_threads(threads)
    {
#pragma omp for schedule(static)
      for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i)
        fill[static_cast<std::size_t>(i)].store(in_offsets[static_cast<std::size_t>(i)], std::memory_order_relaxed);
#pragma omp for schedule(static)
      for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i)
        for (int j = 0; j < k; ++j) {
          const auto t = static_cast<std::size_t>(
              directed[static_cast<std::size_t>(i) * static_cast<std::size_t>(k) + static_cast<std::size_t>(j)]);
          incoming[static_cast<std::size_t>(fill[t].fetch_add(1, std::memory_order_relaxed))] =
              static_cast<std::int32_t>(i);
        }
#pragma omp for schedule(static)
      for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i)
        std::sort(incoming.begin() + in_offsets[static_cast<std::size_t>(i)],
                  incoming.begin() + in_offsets[static_cast<std::size_t>(i) + 1]);
    }
  }

  // drop_long_edges' test, with r_i the k-th nearest neighbor's distance.
  const double f2 = opt.long_edge_factor * opt.long_edge_factor;
  auto keep = [&](std::size_t i, std::int32_t j) { return !drop || short_enough(points, r2, f2, i, j); };

  // Row i = sorted union of its outgoing and incoming lists.
  auto merge_row = [&](std::size_t i, std::int32_t* out) -> std::int64_t {
    const std::int32_t* a = directed.data() + i * static_cast<std::size_t>(k);
    const std::int32_t* a_end = a + k;
    const std::int32_t* b = incoming.data() + in_offsets[i];
    const std::int32_t* b_end = incoming.data() + in_offsets[i + 1];
    std::int64_t m = 0;
    while (a != a_end || b != b_end) {
      std::int32_t v;
      if (b == b_end || (a != a_end && *a < *b))
        v = *a++;
      else if (a == a_end || *b < *a)
        v = *b++;
      else {
        v = *a++;
        ++b;
      }
      if (!keep(i, v)) continue;
      if (out) out[m] = v;
      ++m;
    }
    return m;
  };

  NeighborGraph g;
  g.offsets.assign(n + 1, 0);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i)
    g.offsets[static_cast<std::size_t>(i) + 1] = merge_row(static_cast<std::size_t>(i), nullptr);
  std::partial_sum(g.offsets.begin(), g.offsets.end(), g.offsets.begin());
  g.targets.resize(static_cast<std::size_t>(g.offsets[n]));
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i)
    merge_row(static_cast<std::size_t>(i), g.targets.data() + g.offsets[static_cast<std::size_t>(i)]);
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
