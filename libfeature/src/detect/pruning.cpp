#include "detect/pruning.h"

#include <algorithm>
#include <limits>
#include <vector>

namespace featline {
namespace {

std::uint64_t edge_key(std::int32_t a, std::int32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

// A pattern under pruning: adjacency lists and per-vertex search scratch.
class Pattern {
 public:
  Pattern(std::size_t n, const std::vector<Edge>& edges, const std::vector<WeightedEdge>& weights)
      : start_(n + 1, 0), count_(n, 0), stamp_(n, 0), parent_(n, -1), depth_(n, 0), cost_(n, 0.0) {
    // Each vertex's neighbors in ascending order, in a fixed segment of
    // one array (its initial degree); removals shift the rest of the
    // segment down.
    for (const Edge& e : edges) {
      ++start_[static_cast<std::size_t>(e.a) + 1];
      ++start_[static_cast<std::size_t>(e.b) + 1];
    }
    for (std::size_t v = 0; v < n; ++v) start_[v + 1] += start_[v];
    nbr_.resize(start_[n]);
    wts_.assign(start_[n], 0.0f);
    for (const Edge& e : edges) {
      nbr_[start_[static_cast<std::size_t>(e.a)] + count_[static_cast<std::size_t>(e.a)]++] = e.b;
      nbr_[start_[static_cast<std::size_t>(e.b)] + count_[static_cast<std::size_t>(e.b)]++] = e.a;
    }
    for (std::size_t v = 0; v < n; ++v)
      std::sort(nbr_.begin() + static_cast<std::ptrdiff_t>(start_[v]),
                nbr_.begin() + static_cast<std::ptrdiff_t>(start_[v] + count_[v]));
    // A pattern vertex has a few edges: its weights are found by a scan.
    for (const WeightedEdge& e : weights) {
      const std::ptrdiff_t i = slot(e.a, e.b);
      if (i < 0) continue;
      wts_[start_[static_cast<std::size_t>(e.a)] + static_cast<std::size_t>(i)] = e.weight;
      wts_[start_[static_cast<std::size_t>(e.b)] + static_cast<std::size_t>(slot(e.b, e.a))] = e.weight;
    }
  }

  /// A vertex's current neighbors, ascending.
  struct Neighbors {
    const std::int32_t* first;
    const std::int32_t* last;
    const std::int32_t* begin() const { return first; }
    const std::int32_t* end() const { return last; }
    std::size_t size() const { return static_cast<std::size_t>(last - first); }
    bool empty() const { return first == last; }
    std::vector<std::int32_t> copy() const { return {first, last}; }
  };

  std::size_t size() const { return count_.size(); }
  int degree(std::int32_t v) const { return static_cast<int>(count_[static_cast<std::size_t>(v)]); }
  Neighbors neighbors(std::int32_t v) const {
    const std::int32_t* b = nbr_.data() + start_[static_cast<std::size_t>(v)];
    return {b, b + count_[static_cast<std::size_t>(v)]};
  }

  /// The branch at root v through its neighbor w: every vertex reachable
  /// from w without using the edge v-w. `tree` is false when the branch
  /// holds a cycle or leads back to v; depth counts edges from v; the
  /// search stops once the depth reaches `limit` (then `tree` is false).
  struct Branch {
    bool is_short = false;               // a tree shallower than limit
    std::vector<std::int32_t> vertices;  // w first, breadth-first order
    std::int32_t deepest = -1;           // leaf of the longest path (ties: least weight)
    int depth = 0;
  };

  Branch branch(std::int32_t v, std::int32_t w, double limit) {
    Branch b;
    ++current_;
    stamp_[static_cast<std::size_t>(v)] = current_;
    visit(w, v, 1, weight(v, w));
    b.vertices.push_back(w);
    b.deepest = w;
    b.depth = 1;
    if (1 >= limit) return b;
    for (std::size_t head = 0; head < b.vertices.size(); ++head) {
      const std::int32_t x = b.vertices[head];
      const std::size_t base = start_[static_cast<std::size_t>(x)];
      for (std::size_t k = 0; k < count_[static_cast<std::size_t>(x)]; ++k) {
        const std::int32_t y = nbr_[base + k];
        if (y == parent_[static_cast<std::size_t>(x)]) continue;
        if (stamp_[static_cast<std::size_t>(y)] == current_) return b;  // cycle or back to v: long
        const int d = depth_[static_cast<std::size_t>(x)] + 1;
        visit(y, x, d, cost_[static_cast<std::size_t>(x)] + wts_[base + k]);
        if (d >= limit) return b;
        b.vertices.push_back(y);
        if (static_cast<double>(b.vertices.size()) > 8.0 * limit + 64) return b;  // a patch, not a spur
        if (d > b.depth ||
            (d == b.depth && cost_[static_cast<std::size_t>(y)] < cost_[static_cast<std::size_t>(b.deepest)])) {
          b.depth = d;
          b.deepest = y;
        }
      }
    }
    b.is_short = true;
    return b;
  }

  /// The whole branch at root v through w if it is a tree of at most
  /// `cap` vertices, else empty.
  std::vector<std::int32_t> tree_branch(std::int32_t v, std::int32_t w, std::size_t cap) {
    std::vector<std::int32_t> out;
    ++current_;
    stamp_[static_cast<std::size_t>(v)] = current_;
    visit(w, v, 1, 0.0);
    out.push_back(w);
    for (std::size_t head = 0; head < out.size(); ++head) {
      const std::int32_t x = out[head];
      for (std::int32_t y : neighbors(x)) {
        if (y == parent_[static_cast<std::size_t>(x)]) continue;
        if (stamp_[static_cast<std::size_t>(y)] == current_ || out.size() >= cap) return {};
        visit(y, x, 0, 0.0);
        out.push_back(y);
      }
    }
    return out;
  }

  /// True when every vertex of the branch just returned by tree_branch has
  /// a graph neighbor on the rest of the pattern: the branch runs beside
  /// another line instead of leading somewhere.
  /// `global` maps pattern ids to graph ids, `local` graph ids to pattern
  /// ids (-1 off the pattern).
  bool runs_beside(const std::vector<std::int32_t>& branch, std::int32_t root, const NeighborGraph& graph,
                   const std::vector<std::int32_t>& global, const std::vector<std::int32_t>& local) const {
    for (std::int32_t x : branch) {
      const std::size_t gx = static_cast<std::size_t>(global[static_cast<std::size_t>(x)]);
      bool beside = false;
      for (const std::int32_t* y = graph.begin(gx); y != graph.end(gx) && !beside; ++y) {
        const std::int32_t ly = local[static_cast<std::size_t>(*y)];
        beside = ly >= 0 && count_[static_cast<std::size_t>(ly)] > 0 &&
                 (ly == root || stamp_[static_cast<std::size_t>(ly)] != current_);
      }
      if (!beside) return false;
    }
    return true;
  }

  void remove_vertices(std::int32_t root, const std::vector<std::int32_t>& branch) {
    remove_edge(root, branch.front());
    for (std::int32_t x : branch)
      for (std::int32_t y : neighbors(x).copy()) remove_edge(x, y);
  }

  /// Path from a branch's deepest leaf back to (excluding) the root.
  std::vector<std::int32_t> path_to_root(const Branch& b) const {
    std::vector<std::int32_t> path;
    for (std::int32_t x = b.deepest; x != -1; x = (x == b.vertices.front() ? -1 : parent_[static_cast<std::size_t>(x)]))
      path.push_back(x);
    return path;
  }

  double path_cost(const Branch& b) const { return cost_[static_cast<std::size_t>(b.deepest)]; }

  void remove_edge(std::int32_t a, std::int32_t b) {
    for (const auto& [x, y] : {std::pair{a, b}, std::pair{b, a}}) {
      const auto xs = static_cast<std::size_t>(x);
      const std::size_t first = start_[xs] + static_cast<std::size_t>(slot(x, y)), last = start_[xs] + count_[xs];
      std::copy(nbr_.begin() + static_cast<std::ptrdiff_t>(first + 1), nbr_.begin() + static_cast<std::ptrdiff_t>(last),
                nbr_.begin() + static_cast<std::ptrdiff_t>(first));
      std::copy(wts_.begin() + static_cast<std::ptrdiff_t>(first + 1), wts_.begin() + static_cast<std::ptrdiff_t>(last),
                wts_.begin() + static_cast<std::ptrdiff_t>(first));
      --count_[xs];
    }
  }

  /// Removes the branch's vertices' edges and the edge root-w, except the
  /// vertices in `keep` (a path, in order from the leaf to w).
  void remove_branch(std::int32_t root, const Branch& b, const std::vector<std::int32_t>& keep) {
    if (keep.empty()) {
      remove_edge(root, b.vertices.front());
      for (std::int32_t x : b.vertices) {
        for (std::int32_t y : neighbors(x).copy()) remove_edge(x, y);
      }
      return;
    }
    std::vector<std::uint64_t> kept;
    for (std::size_t i = 0; i + 1 < keep.size(); ++i) kept.push_back(edge_key(keep[i], keep[i + 1]));
    std::sort(kept.begin(), kept.end());
    for (std::int32_t x : b.vertices) {
      for (std::int32_t y : neighbors(x).copy()) {
        if (y == root && x == b.vertices.front()) continue;
        if (!std::binary_search(kept.begin(), kept.end(), edge_key(x, y))) remove_edge(x, y);
      }
    }
  }

  std::vector<Edge> edges() const {
    std::vector<Edge> out;
    for (std::size_t a = 0; a < size(); ++a)
      for (std::int32_t b : neighbors(static_cast<std::int32_t>(a)))
        if (static_cast<std::int32_t>(a) < b) out.push_back({static_cast<std::int32_t>(a), b});
    return out;
  }

  /// Connected components of the pattern with at least one edge.
  std::vector<std::vector<std::int32_t>> components() {
    std::vector<std::vector<std::int32_t>> comps;
    ++current_;
    for (std::size_t s = 0; s < size(); ++s) {
      if (count_[s] == 0 || stamp_[s] == current_) continue;
      std::vector<std::int32_t> comp{static_cast<std::int32_t>(s)};
      stamp_[s] = current_;
      for (std::size_t head = 0; head < comp.size(); ++head)
        for (std::int32_t y : neighbors(comp[head]))
          if (stamp_[static_cast<std::size_t>(y)] != current_) {
            stamp_[static_cast<std::size_t>(y)] = current_;
            comp.push_back(y);
          }
      comps.push_back(std::move(comp));
    }
    return comps;
  }

 private:
  void visit(std::int32_t x, std::int32_t parent, int depth, double cost) {
    stamp_[static_cast<std::size_t>(x)] = current_;
    parent_[static_cast<std::size_t>(x)] = parent;
    depth_[static_cast<std::size_t>(x)] = depth;
    cost_[static_cast<std::size_t>(x)] = cost;
  }
  // Position of b in a's list, -1 when they are not joined.
  std::ptrdiff_t slot(std::int32_t a, std::int32_t b) const {
    const Neighbors list = neighbors(a);
    const std::int32_t* it = std::find(list.begin(), list.end(), b);
    return it == list.end() ? -1 : it - list.begin();
  }
  double weight(std::int32_t a, std::int32_t b) const {
    const std::ptrdiff_t i = slot(a, b);
    return i < 0 ? 0.0 : wts_[start_[static_cast<std::size_t>(a)] + static_cast<std::size_t>(i)];
  }

  std::vector<std::size_t> start_;  // segment of each vertex in nbr_ and wts_
  std::vector<std::size_t> count_;  // current degree
  std::vector<std::int32_t> nbr_;
  std::vector<float> wts_;  // edge weights, parallel to nbr_
  std::vector<std::uint32_t> stamp_;
  std::vector<std::int32_t> parent_;
  std::vector<int> depth_;
  std::vector<double> cost_;
  std::uint32_t current_ = 0;
};

// Branch depths of every vertex by peeling leaves (linear time): a vertex
// peeled off with parent p heads a tree branch of p; vertices never peeled
// lie on or between cycles. In trees with no cycle at all, `up` is the
// depth of the branch toward the parent, by rerooting.
struct Peel {
  static constexpr int kCyclic = std::numeric_limits<int>::max();
  std::vector<std::int32_t> parent;  // -1: on a cycle, or the root of a tree
  std::vector<char> peeled;
  std::vector<int> down;                // height of the subtree below the vertex
  std::vector<int> up;                  // depth of the branch through the parent, kCyclic if it holds a cycle
  std::vector<std::int32_t> size;       // vertices of the subtree
  std::vector<std::int32_t> tree_size;  // vertices of the whole tree (for roots and their trees)

  explicit Peel(const Pattern& p) {
    const std::size_t n = p.size();
    parent.assign(n, -1);
    peeled.assign(n, 0);
    down.assign(n, 0);
    up.assign(n, kCyclic);
    size.assign(n, 1);
    std::vector<int> deg(n);
    std::vector<int> best1(n, 0), best2(n, 0);
    std::vector<std::int32_t> best_child(n, -1), order, queue;
    for (std::size_t v = 0; v < n; ++v) {
      deg[v] = p.degree(static_cast<std::int32_t>(v));
      if (deg[v] == 1) queue.push_back(static_cast<std::int32_t>(v));
    }
    std::vector<std::int32_t> roots;
    for (std::size_t h = 0; h < queue.size(); ++h) {
      const std::int32_t v = queue[h];
      const std::size_t vs = static_cast<std::size_t>(v);
      if (peeled[vs]) continue;
      peeled[vs] = 1;
      order.push_back(v);
      std::int32_t par = -1;
      for (std::int32_t w : p.neighbors(v))
        if (!peeled[static_cast<std::size_t>(w)]) par = w;
      if (par < 0) {  // the last vertex of a tree
        roots.push_back(v);
        continue;
      }
      const std::size_t ps = static_cast<std::size_t>(par);
      parent[vs] = par;
      size[ps] += size[vs];
      const int d = down[vs] + 1;
      down[ps] = std::max(down[ps], d);
      if (d > best1[ps]) {
        best2[ps] = best1[ps];
        best1[ps] = d;
        best_child[ps] = v;
      } else if (d > best2[ps]) {
        best2[ps] = d;
      }
      if (--deg[ps] == 1) queue.push_back(par);
      if (deg[ps] == 0) {
        peeled[ps] = 1;
        order.push_back(par);
        roots.push_back(par);
      }
    }
    // Rerooting in reverse peel order: parents before children.
    tree_size.assign(n, 0);
    for (std::int32_t r : roots) {
      up[static_cast<std::size_t>(r)] = -1;
      tree_size[static_cast<std::size_t>(r)] = size[static_cast<std::size_t>(r)];
    }
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
      const std::size_t vs = static_cast<std::size_t>(*it);
      const std::int32_t par = parent[vs];
      if (par < 0) continue;
      const std::size_t ps = static_cast<std::size_t>(par);
      tree_size[vs] = tree_size[ps];
      if (up[ps] == kCyclic && tree_size[ps] == 0) continue;  // hangs off a cycle
      const int sibling = best_child[ps] == *it ? best2[ps] : best1[ps];
      up[vs] = 1 + std::max(std::max(up[ps], 0), sibling);
    }
  }

  /// Depth of the branch at v through its neighbor w, kCyclic when it
  /// holds a cycle or leads back to v; `vertices` gets its size.
  int branch_depth(std::int32_t v, std::int32_t w, std::size_t& vertices) const {
    const std::size_t vs = static_cast<std::size_t>(v), ws = static_cast<std::size_t>(w);
    if (peeled[ws] && parent[ws] == v) {
      vertices = static_cast<std::size_t>(size[ws]);
      return down[ws] + 1;
    }
    if (peeled[vs] && parent[vs] == w && up[vs] != kCyclic) {
      vertices = static_cast<std::size_t>(tree_size[vs] - size[vs]);
      return up[vs];
    }
    vertices = 0;
    return kCyclic;
  }
};

// Better = deeper, then cheaper.
bool better(const Pattern& p, const Pattern::Branch& x, const Pattern::Branch& y) {
  if (x.depth != y.depth) return x.depth > y.depth;
  return p.path_cost(x) < p.path_cost(y);
}

}  // namespace

void PruneOptions::validate() const {
  FEATLINE_CHECK(branch_factor >= 0, "branch_factor must be >= 0");
  FEATLINE_CHECK(min_component_factor >= 0, "min_component_factor must be >= 0");
}

std::vector<Edge> prune_pattern(std::size_t num_vertices, const std::vector<Edge>& pattern,
                                const std::vector<WeightedEdge>& weights, double rho, const PruneOptions& opt,
                                const NeighborGraph* graph) {
  opt.validate();
  // Work on the pattern's own vertices, numbered in ascending id order, so
  // that every array is as long as the pattern, not the cloud.
  std::vector<std::int32_t> global;
  global.reserve(2 * pattern.size());
  for (const Edge& e : pattern) {
    FEATLINE_CHECK(std::min(e.a, e.b) >= 0 && static_cast<std::size_t>(std::max(e.a, e.b)) < num_vertices,
                   "edge end point out of range");
    global.push_back(e.a);
    global.push_back(e.b);
  }
  std::sort(global.begin(), global.end());
  global.erase(std::unique(global.begin(), global.end()), global.end());
  std::vector<std::int32_t> local(num_vertices, -1);  // -1 off the pattern
  for (std::size_t i = 0; i < global.size(); ++i)
    local[static_cast<std::size_t>(global[i])] = static_cast<std::int32_t>(i);
  std::vector<Edge> local_pattern;
  local_pattern.reserve(pattern.size());
  for (const Edge& e : pattern)
    local_pattern.push_back({local[static_cast<std::size_t>(e.a)], local[static_cast<std::size_t>(e.b)]});
  // The candidates are most of the graph's edges; few touch the pattern.
  std::vector<WeightedEdge> local_weights;
  for (const WeightedEdge& e : weights) {
    if (std::min(e.a, e.b) < 0 || static_cast<std::size_t>(std::max(e.a, e.b)) >= num_vertices) continue;
    const std::int32_t a = local[static_cast<std::size_t>(e.a)], b = local[static_cast<std::size_t>(e.b)];
    if (a >= 0 && b >= 0) local_weights.push_back({a, b, e.weight});
  }
  Pattern p(global.size(), local_pattern, local_weights);
  const double limit = rho * opt.branch_factor;
  std::vector<std::int32_t> junctions;
  for (std::size_t v = 0; v < global.size(); ++v)
    if (p.degree(static_cast<std::int32_t>(v)) > 2) junctions.push_back(static_cast<std::int32_t>(v));

  // Step 1: with two or more long branches, the short ones are spurs. A
  // long tree branch that runs beside the rest of the pattern all along
  // (a doubled strand of a crease band two samples wide) is a spur too.
  // Depths are computed once: a removal at u needs a second long branch at
  // u, which stays, so no removal turns a long branch short, and the
  // precomputed depths classify every branch as a live search would.
  const std::size_t cap = static_cast<std::size_t>(4.0 * rho) + 16;
  {
    const Peel peel(p);
    for (std::int32_t v : junctions) {
      if (p.degree(v) <= 2) continue;
      std::vector<std::pair<std::int32_t, std::size_t>> shorts;  // (neighbor, branch size)
      std::vector<std::int32_t> beside;
      int long_count = 0;
      for (std::int32_t w : p.neighbors(v)) {
        std::size_t vertices = 0;
        const int depth = peel.branch_depth(v, w, vertices);
        if (depth < limit) {
          shorts.push_back({w, vertices});
          continue;
        }
        if (graph && depth != Peel::kCyclic && vertices <= cap) {
          const std::vector<std::int32_t> t = p.tree_branch(v, w, cap);
          if (!t.empty() && p.runs_beside(t, v, *graph, global, local)) {
            beside.push_back(w);
            continue;
          }
        }
        ++long_count;
      }
      if (long_count < 2) continue;
      for (const auto& [w, vertices] : shorts) {
        const std::vector<std::int32_t> t = p.tree_branch(v, w, vertices + 1);
        if (!t.empty()) p.remove_vertices(v, t);
      }
      for (std::int32_t w : beside) {  // re-checked: an earlier removal may have made it a lone line
        const std::vector<std::int32_t> t = p.tree_branch(v, w, cap);
        if (!t.empty() && p.runs_beside(t, v, *graph, global, local)) p.remove_vertices(v, t);
      }
    }
  }

  // Step 2: at a singleton end (fewer than two long branches), keep the
  // longest path (ties: least weight) and drop the other short branches.
  for (std::int32_t v : junctions) {
    if (p.degree(v) <= 2) continue;
    std::vector<Pattern::Branch> shorts;
    int long_count = 0;
    for (std::int32_t w : p.neighbors(v)) {
      Pattern::Branch b = p.branch(v, w, limit);
      if (b.is_short)
        shorts.push_back(std::move(b));
      else
        ++long_count;
    }
    if (long_count >= 2 || shorts.empty()) continue;
    std::vector<std::size_t> order(shorts.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t x, std::size_t y) { return better(p, shorts[x], shorts[y]); });
    // One long branch continues the line: keep one short path; none: keep two.
    const std::size_t keep = long_count == 1 ? 1 : 2;
    for (std::size_t r = 0; r < order.size(); ++r) {
      const auto& b = shorts[order[r]];
      p.remove_branch(v, b, r < keep ? p.path_to_root(b) : std::vector<std::int32_t>{});
    }
  }

  // Step 3: short components (the paper is silent; an option).
  const double min_edges = rho * opt.min_component_factor;
  for (const auto& comp : p.components()) {
    std::size_t degree_sum = 0;
    for (std::int32_t v : comp) degree_sum += static_cast<std::size_t>(p.degree(v));
    if (static_cast<double>(degree_sum / 2) >= min_edges) continue;
    for (std::int32_t v : comp)
      for (std::int32_t y : p.neighbors(v).copy()) p.remove_edge(v, y);
  }
  std::vector<Edge> out = p.edges();
  for (Edge& e : out) e = {global[static_cast<std::size_t>(e.a)], global[static_cast<std::size_t>(e.b)]};
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace featline
