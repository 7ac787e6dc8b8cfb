#include "walks.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "crease_graph.h"
#include "detect/neighbor_graph.h"
#include "walk_builder.h"

namespace featline::mesher::detail {

FaceWalks WalkBuilder::build() {
  resample();
  snap_ends_to_borders();
  split_at_branches();
  drop_open_borders();
  for (std::size_t c = 0; c < chains_.size(); ++c) walk_all(c);
  orient();
  label_points();
  FaceWalks out;
  out.vertices = verts_;
  out.walks = std::move(walks_);
  out.walk_face = std::move(walk_face_);
  out.point_face = std::move(point_face_);
  for (const Chain& ch : chains_)
    for (std::size_t k = 0; k < ch.edges(); ++k) {
      out.edges.push_back({ch.v[k], ch.v[(k + 1) % ch.size()]});
      out.kind.push_back(ch.kind);
    }
  return out;
}

// A border is a closed curve of the surface. A border chain with a free
// end (no other chain meets it there) is a piece of one that the detection
// did not close (a scan's ragged edge): it bounds no face, so no walk
// starts from it, and as a barrier it only keeps the fronts and seeds a
// triangle short of the samples beside it. It is dropped, again while that
// frees another's end, and the fronts mesh up to the samples' own end.
void WalkBuilder::drop_open_borders() {
  bool any = false;
  for (bool dropped = true; dropped;) {
    dropped = false;
    std::vector<int> ends(verts_.size(), 0);
    for (const Chain& ch : chains_)
      if (!ch.closed && ch.size() > 0) {
        ++ends[static_cast<std::size_t>(ch.v.front())];
        ++ends[static_cast<std::size_t>(ch.v.back())];
      }
    std::vector<Chain> kept;
    kept.reserve(chains_.size());
    for (Chain& ch : chains_) {
      const bool open = ch.kind == FeatureKind::Border && !ch.closed && ch.size() > 0 &&
                        (ends[static_cast<std::size_t>(ch.v.front())] == 1 ||
                         ends[static_cast<std::size_t>(ch.v.back())] == 1);
      if (open) {
        dropped = any = true;
      } else {
        kept.push_back(std::move(ch));
      }
    }
    chains_ = std::move(kept);
  }
  if (!any) return;
  std::vector<char> used(verts_.size(), 0);
  for (const Chain& ch : chains_)
    for (const std::int32_t v : ch.v) used[static_cast<std::size_t>(v)] = 1;
  std::vector<std::int32_t> remap(verts_.size(), -1);
  std::vector<Vec3> kept;
  for (std::size_t v = 0; v < verts_.size(); ++v)
    if (used[v]) {
      remap[v] = static_cast<std::int32_t>(kept.size());
      kept.push_back(verts_[v]);
    }
  verts_ = std::move(kept);
  for (Chain& ch : chains_)
    for (std::int32_t& v : ch.v) v = remap[static_cast<std::size_t>(v)];
}

Vec3 WalkBuilder::leaving(std::size_t c, int e) const {
  const Chain& ch = chains_[c];
  const std::size_t n = ch.size(), j = e == 0 ? 0 : n - 1;
  // The first vertex 3 mu away (or the far end): short first steps point anywhere.
  std::size_t a = e == 0 ? 1 : n - 2;
  while ((pos(ch.v[a]) - pos(ch.v[j])).norm() < 3.0 * mu_ && (e == 0 ? a + 1 < n : a > 0)) a = e == 0 ? a + 1 : a - 1;
  return (pos(ch.v[a]) - pos(ch.v[j])).normalized();
}

Vec3 WalkBuilder::side_near_end(std::size_t c, int e, int s) const {
  const Chain& ch = chains_[c];
  const std::size_t n = ch.size(), j = e == 0 ? 0 : n - 1;
  std::size_t i = j;
  double arc = 0;
  while (arc < 5.0 * mu_) {
    const std::size_t next = e == 0 ? i + 1 : i - 1;
    if (e == 0 ? next >= n - 1 : next == 0) break;
    arc += (pos(ch.v[next]) - pos(ch.v[i])).norm();
    i = next;
  }
  return ch.d[s][i];
}

const WalkBuilder::Rotation& WalkBuilder::rotation(std::int32_t v) {
  auto it = rotations_.find(v);
  if (it != rotations_.end()) return it->second;
  Rotation rot;
  const auto& ends = ends_at_[static_cast<std::size_t>(v)];
  // Axis: the detection's oriented normals around the vertex.
  constexpr std::size_t kn = 16;
  std::int32_t ids[kn];
  double d2[kn];
  const std::size_t found = tree_.nearest(pos(v).data(), kn, ids, d2);
  Vec3 axis = Vec3::Zero();
  for (std::size_t j = 0; j < found; ++j) axis += result_.normals.row(ids[j]).transpose();
  if (axis.norm() < 1e-9 && ends.size() >= 2)
    axis = leaving(ends[0].first, ends[0].second).cross(leaving(ends[1].first, ends[1].second));
  if (axis.norm() < 1e-9) axis = Vec3::UnitZ();
  axis.normalize();
  const Vec3 u = axis.unitOrthogonal(), w = axis.cross(u);
  std::vector<std::pair<double, std::size_t>> order;
  for (std::size_t i = 0; i < ends.size(); ++i) {
    const Vec3 e = leaving(ends[i].first, ends[i].second);
    order.push_back({std::atan2(e.dot(w), e.dot(u)), i});
  }
  std::sort(order.begin(), order.end());
  for (const auto& [angle, i] : order) {
    const auto [c, e] = ends[i];
    rot.ends.push_back(ends[i]);
    const Vec3 toward_next = axis.cross(leaving(c, e));
    if (chains_[c].kind == FeatureKind::Border) {
      const bool next = side_near_end(c, e, 0).dot(toward_next) > 0;
      rot.next_side.push_back(next ? 0 : -1);
      rot.prev_side.push_back(next ? -1 : 0);
    } else {
      const bool zero_next = side_near_end(c, e, 0).dot(toward_next) >= side_near_end(c, e, 1).dot(toward_next);
      rot.next_side.push_back(zero_next ? 0 : 1);
      rot.prev_side.push_back(zero_next ? 1 : 0);
    }
  }
  return rotations_.emplace(v, std::move(rot)).first->second;
}

void WalkBuilder::walk_all(std::size_t c0) {
  if (visited_.size() < chains_.size()) {
    visited_.resize(chains_.size());
    for (std::size_t c = 0; c < chains_.size(); ++c) {
      visited_[c].assign(chains_[c].edges() * 2, 0);
      sides_ += visited_[c].size();
    }
    ends_at_.assign(verts_.size(), {});
    for (std::size_t c = 0; c < chains_.size(); ++c)
      if (!chains_[c].closed) {
        ends_at_[static_cast<std::size_t>(chains_[c].v.front())].push_back({c, 0});
        ends_at_[static_cast<std::size_t>(chains_[c].v.back())].push_back({c, 1});
      }
  }
  const int sides = chains_[c0].kind == FeatureKind::Border ? 1 : 2;
  for (std::size_t k0 = 0; k0 < chains_[c0].edges(); ++k0)
    for (int s0 = 0; s0 < sides; ++s0) {
      if (visited_[c0][2 * k0 + static_cast<std::size_t>(s0)]) continue;
      walk(c0, k0, s0);
    }
}

void WalkBuilder::walk(std::size_t c0, std::size_t k0, int s0) {
  std::vector<WalkNode> nodes;
  std::vector<Seed> seeds;
  std::size_t c = c0, k = k0;
  int dir = 1, s = s0;
  for (std::size_t step = 0;; ++step) {
    if (step > sides_ + 2) return;  // not a loop: drop it
    char& seen = visited_[c][2 * k + static_cast<std::size_t>(s)];
    if (seen) {
      if (c == c0 && k == k0 && s == s0 && dir == 1 && step > 0) break;
      return;
    }
    seen = 1;
    const Chain& ch = chains_[c];
    const std::size_t n = ch.size();
    const std::size_t j = dir > 0 ? (k + 1) % n : k;
    if (ch.closed || (j > 0 && j + 1 < n)) {
      const Vec3 w = static_cast<double>(dir) * ch.t[j];
      nodes.push_back({ch.v[j], w.cross(ch.d[s][j]).normalized()});
      seeds.push_back({ch.v[j], ch.t[j], ch.d[s][j], ch.kind == FeatureKind::Border ? Vec3::Zero() : ch.d[1 - s][j],
                       0.5 * ch.h[j]});
      k = dir > 0 ? j : (j + n - 1) % n;
      continue;
    }
    // A chain end: the next chain of the sector on the walk's left.
    const int e = j == 0 ? 0 : 1;
    const std::int32_t v = ch.v[j];
    const Vec3 ec = leaving(c, e);
    const Vec3 dsn = side_near_end(c, e, s);
    const Vec3 din = (dsn - ec * ec.dot(dsn)).normalized();
    std::size_t c2 = c;
    int e2 = e, s2 = 1 - s;  // no other chain here: back along the other side
    const Rotation& rot = rotation(v);
    const std::size_t deg = rot.ends.size();
    if (deg >= 2) {
      std::size_t at = 0;
      while (at < deg && !(rot.ends[at].first == c && rot.ends[at].second == e)) ++at;
      // The walk's side faces the sector after or before this end (about the axis).
      const bool next = rot.next_side[at] == s;
      const std::size_t to = next ? (at + 1) % deg : (at + deg - 1) % deg;
      c2 = rot.ends[to].first;
      e2 = rot.ends[to].second;
      const int want = next ? rot.prev_side[to] : rot.next_side[to];
      if (want >= 0) {
        s2 = want;
      } else {  // a border with no side there: not a face; turn back
        c2 = c, e2 = e, s2 = chains_[c].kind == FeatureKind::Border ? 0 : 1 - s;
      }
    } else if (ch.kind == FeatureKind::Border) {
      s2 = 0;  // a free border end: back along the same side
    }
    const Chain& nx = chains_[c2];
    const Vec3 nin = (-ec).cross(din).normalized();
    Vec3 dout = side_near_end(c2, e2, s2);
    dout -= leaving(c2, e2) * leaving(c2, e2).dot(dout);
    const Vec3 nout = leaving(c2, e2).cross(dout).normalized();
    Vec3 nv = nin + nout;
    if (nv.norm() < 1e-6) nv = nin;
    nodes.push_back({v, nv.normalized()});
    c = c2;
    s = s2;
    dir = e2 == 0 ? 1 : -1;
    k = e2 == 0 ? 0 : nx.size() - 2;
  }
  if (nodes.size() < 2) return;
  walks_.push_back(std::move(nodes));
  walk_seeds_.push_back(std::move(seeds));
}

void WalkBuilder::orient() {
  constexpr std::size_t kn = 8;
  std::int32_t ids[kn];
  double d2[kn];
  for (auto& w : walks_) {
    double vote = 0;
    for (const WalkNode& nd : w) {
      const std::size_t found = tree_.nearest(pos(nd.v).data(), kn, ids, d2);
      for (std::size_t j = 0; j < found; ++j) vote += nd.n.dot(result_.normals.row(ids[j]).transpose());
    }
    if (vote >= 0) continue;
    std::reverse(w.begin(), w.end());
    for (WalkNode& nd : w) nd.n = -nd.n;
  }
}

void WalkBuilder::label_points() {
  const std::size_t n = static_cast<std::size_t>(points_.rows());
  KnnOptions ko;
  ko.k = 12;
  const NeighborGraph g = knn_graph(points_, ko);
  const NeighborGraph cg = crease_aware_graph(points_, g, result_);
  std::vector<std::int32_t> label(n, -1);
  std::vector<double> best(n, 1e300);
  std::vector<std::pair<std::int32_t, double>> near;
  for (std::size_t w = 0; w < walk_seeds_.size(); ++w)
    for (const Seed& sd : walk_seeds_[w]) {
      const Vec3 x = pos(sd.v);
      const double r = std::max(2.0 * mu_, sd.reach);
      tree_.within(x.data(), r * r, near);
      for (const auto& [id, dd] : near) {
        Vec3 q = points_.row(id).transpose() - x;
        q -= sd.t * sd.t.dot(q);
        if (q.norm() < 0.3 * mu_) continue;
        q.normalize();
        const bool mine = sd.other.isZero() ? q.dot(sd.d) > 0.3 : q.dot(sd.d) > q.dot(sd.other);
        if (!mine || dd >= best[static_cast<std::size_t>(id)]) continue;
        best[static_cast<std::size_t>(id)] = dd;
        label[static_cast<std::size_t>(id)] = static_cast<std::int32_t>(w);
      }
    }
  std::vector<std::int32_t> queue;
  for (std::size_t i = 0; i < n; ++i)
    if (label[i] >= 0) queue.push_back(static_cast<std::int32_t>(i));
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::size_t i = static_cast<std::size_t>(queue[head]);
    for (const std::int32_t* k = cg.begin(i); k != cg.end(i); ++k)
      if (label[static_cast<std::size_t>(*k)] < 0) {
        label[static_cast<std::size_t>(*k)] = label[i];
        queue.push_back(*k);
      }
  }
  // Points away from every feature line (4 mu): where two floods meet
  // there, no feature parts them.
  std::vector<Vec3> samples;
  for (const Chain& ch : chains_)
    for (std::size_t k = 0; k < ch.edges(); ++k) {
      const Vec3 &p = pos(ch.v[k]), &q = pos(ch.v[(k + 1) % ch.size()]);
      const int steps = std::max(1, static_cast<int>(std::ceil((q - p).norm() / mu_)));
      for (int i = 0; i < steps; ++i) samples.push_back(p + (q - p) * (static_cast<double>(i) / steps));
    }
  std::vector<char> far(n, 1);
  if (!samples.empty()) {
    Points sp(static_cast<Eigen::Index>(samples.size()), 3);
    for (std::size_t i = 0; i < samples.size(); ++i) sp.row(static_cast<Eigen::Index>(i)) = samples[i].transpose();
    const KdTree3 lines(sp);
    const double r2 = 16.0 * mu_ * mu_;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 x = points_.row(static_cast<Eigen::Index>(i)).transpose();
      far[i] = lines.any_closer(x.data(), r2) ? 0 : 1;
    }
  }
  std::map<std::pair<std::int32_t, std::int32_t>, std::size_t> between;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t a = label[i];
    if (a < 0 || !far[i]) continue;
    for (const std::int32_t* k = cg.begin(i); k != cg.end(i); ++k) {
      const std::int32_t b = label[static_cast<std::size_t>(*k)];
      if (b >= 0 && a < b && far[static_cast<std::size_t>(*k)]) ++between[{a, b}];
    }
  }
  std::vector<std::int32_t> parent(walks_.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::int32_t x) {
    while (parent[static_cast<std::size_t>(x)] != x)
      x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  for (const auto& [ab, meet] : between) {
    if (meet >= 5) {
      const std::int32_t ra = find(ab.first), rb = find(ab.second);
      if (ra != rb) parent[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
    }
  }
  std::vector<std::int32_t> face_id(walks_.size(), -1);
  std::int32_t faces = 0;
  walk_face_.resize(walks_.size());
  for (std::size_t w = 0; w < walks_.size(); ++w) {
    const std::size_t r = static_cast<std::size_t>(find(static_cast<std::int32_t>(w)));
    if (face_id[r] < 0) face_id[r] = faces++;
    walk_face_[w] = face_id[r];
  }
  point_face_.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i)
    if (label[i] >= 0) point_face_[i] = walk_face_[static_cast<std::size_t>(label[i])];
}

FaceWalks face_walks(const Points& points, const KdTree3& tree, const FeatureResult& result, double mu,
                     const SizeFunction& size_for) {
  return WalkBuilder(points, tree, result, mu, size_for).build();
}

}  // namespace featline::mesher::detail
