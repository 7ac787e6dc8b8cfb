// The feature lines of a recovery as chains (Sec. 5.1): every strip
// resampled by the sizing, the sides of each vertex, crease ends snapped to
// borders, chains cut at branches.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "featline/feature_lines.h"
#include "geometry/plane.h"
#include "geometry/quadratic_patch.h"
#include "walk_builder.h"

namespace featline::mesher::detail {

namespace {

// Circular mean directions of the two angular clusters of `q` (unit vectors
// across t) split at their two largest gaps; false for fewer than 4.
bool split_by_gaps(const std::vector<Vec3>& q, const Vec3& t, Vec3 out[2]) {
  if (q.size() < 4) return false;
  const Vec3 e1 = t.unitOrthogonal(), e2 = t.cross(e1);
  std::vector<double> phi;
  for (const Vec3& x : q) phi.push_back(std::atan2(x.dot(e2), x.dot(e1)));
  std::sort(phi.begin(), phi.end());
  const std::size_t n = phi.size();
  std::size_t g0 = 0, g1 = 0;  // gap after index g
  double w0 = -1, w1 = -1;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = i + 1 < n ? phi[i + 1] - phi[i] : phi[0] + 2 * kPi - phi[i];
    if (w > w0) {
      w1 = w0, g1 = g0;
      w0 = w, g0 = i;
    } else if (w > w1) {
      w1 = w, g1 = i;
    }
  }
  const std::size_t lo = std::min(g0, g1), hi = std::max(g0, g1);
  Vec3 sum[2] = {Vec3::Zero(), Vec3::Zero()};
  for (std::size_t i = 0; i < n; ++i) {
    const int c = (i > lo && i <= hi) ? 0 : 1;
    sum[c] += std::cos(phi[i]) * e1 + std::sin(phi[i]) * e2;
  }
  if (sum[0].norm() < 1e-9 || sum[1].norm() < 1e-9) return false;
  out[0] = sum[0].normalized();
  out[1] = sum[1].normalized();
  return out[0].dot(out[1]) < 0.95;
}

}  // namespace

void WalkBuilder::sides_at(const Vec3& x, const Vec3& t, std::int32_t strip, FeatureKind kind, bool by_gaps, Vec3 d[2],
                           bool& valid, double& k, double& rms) {
  // The points within 3 mu (at most 60, nearest first).
  constexpr std::size_t kn = 60;
  std::int32_t ids[kn];
  double d2[kn];
  std::size_t found = tree_.nearest(x.data(), kn, ids, d2);
  while (found > 12 && d2[found - 1] > 9.0 * mu_ * mu_) --found;
  const std::vector<std::int32_t>& side = result_.recovery.side;
  Vec3 sum[2] = {Vec3::Zero(), Vec3::Zero()};
  int count[2] = {0, 0};
  std::vector<Vec3> all;
  std::vector<std::int32_t> all_ids;
  for (std::size_t j = 0; j < found; ++j) {
    const Vec3 r = points_.row(ids[j]).transpose() - x;
    const Vec3 q0 = r - t * t.dot(r);
    if (q0.norm() < 0.25 * mu_ || q0.norm() < 0.5 * r.norm()) continue;  // on the line or along it
    Vec3 q = q0;
    q.normalize();
    all.push_back(q);
    all_ids.push_back(ids[j]);
    const std::int32_t s = side.empty() ? -1 : side[static_cast<std::size_t>(ids[j])];
    if (kind == FeatureKind::Border) {
      sum[0] += q, ++count[0];
    } else if (s == 2 * strip || s == 2 * strip + 1) {
      sum[s - 2 * strip] += q, ++count[s - 2 * strip];
    }
  }
  valid = false;
  if (kind == FeatureKind::Border) {
    if (count[0] >= 3 && sum[0].norm() > 0.3 * count[0]) {
      d[0] = sum[0].normalized();
      d[1] = -d[0];
      valid = true;
    }
  } else if (count[0] >= 3 && count[1] >= 3 && sum[0].norm() > 1e-9 && sum[1].norm() > 1e-9) {
    d[0] = sum[0].normalized();
    d[1] = sum[1].normalized();
    valid = d[0].dot(d[1]) < 0.95;
  }
  if (by_gaps && kind == FeatureKind::Crease) valid = split_by_gaps(all, t, d);
  // Curvature of each side's points (a quadratic patch of that side only).
  k = 0;
  rms = 0;
  if (!valid) return;
  for (int s = 0; s < (kind == FeatureKind::Border ? 1 : 2); ++s) {
    std::vector<std::int32_t> mine;
    for (std::size_t j = 0; j < all.size(); ++j)
      if (kind == FeatureKind::Border || all[j].dot(d[s]) > all[j].dot(d[1 - s])) mine.push_back(all_ids[j]);
    Plane plane;
    QuadraticPatch patch;
    if (mine.size() < 12 || !fit_plane(points_, mine.data(), mine.size(), plane)) continue;
    if (!fit_quadratic_patch(points_, mine.data(), mine.size(), plane, x, t, patch)) continue;
    const Eigen::Vector2d kk = patch.principal_curvatures();
    k = std::max({k, std::abs(kk[0]), std::abs(kk[1])});
    rms = std::max(rms, patch.rms);
  }
}

void WalkBuilder::resample() {
  const ResampledLines fine = resample_feature_lines(points_, result_, 0.5 * mu_);
  std::vector<Vec3> fv(static_cast<std::size_t>(fine.vertices.rows()));
  for (std::size_t i = 0; i < fv.size(); ++i) fv[i] = fine.vertices.row(static_cast<Eigen::Index>(i)).transpose();
  std::vector<std::int32_t> remap(fv.size(), -1);
  for (std::size_t s = 0; s < fine.chains.size(); ++s) {
    const auto& fc = fine.chains[s];
    const std::size_t n = fc.size();
    if (n < 2 || (fine.closed[s] && n < 3)) continue;
    Chain ch;
    ch.closed = fine.closed[s];
    ch.kind = fine.kind[s];
    ch.strip = static_cast<std::int32_t>(s);
    auto at = [&](long i) {
      if (ch.closed) i = ((i % static_cast<long>(n)) + static_cast<long>(n)) % static_cast<long>(n);
      i = std::clamp(i, 0L, static_cast<long>(n) - 1);
      return fv[static_cast<std::size_t>(fc[static_cast<std::size_t>(i)])];
    };
    // Sides from the recovery's side labels; by the angular gaps of the
    // points around the line where a whole strip has none.
    std::vector<double> arc(n, 0.0);
    for (std::size_t i = 1; i < n; ++i)
      arc[i] = arc[i - 1] + (at(static_cast<long>(i)) - at(static_cast<long>(i) - 1)).norm();
    for (const bool by_gaps : {false, true}) {
      ch.v.clear(), ch.t.clear(), ch.d[0].clear(), ch.d[1].clear(), ch.h.clear(), ch.valid.clear();
      for (std::size_t i = 0; i < n; ++i) {
        const long li = static_cast<long>(i);
        Vec3 t = at(li + 4) - at(li - 4);  // over about 4 mu: the line's noise averages out
        if (t.norm() < 1e-12) t = Vec3::UnitX();
        t.normalize();
        Vec3 d[2] = {t.unitOrthogonal(), -t.unitOrthogonal()};
        bool valid = false;
        double k = 0, rms = 0;
        sides_at(at(li), t, ch.strip, ch.kind, by_gaps, d, valid, k, rms);
        // Near an end (a junction) the sides are its sectors': taken from further in.
        const double from_end = ch.closed ? 1e300 : std::min(arc[i], arc[n - 1] - arc[i]);
        if (from_end < 3.0 * mu_ && arc[n - 1] > 7.0 * mu_) valid = false;
        // The line's own curvature: the circle through points 4 apart.
        const Vec3 a = at(li - 4), b = at(li), c = at(li + 4);
        const double area2 = (b - a).cross(c - a).norm();
        const double abc = (b - a).norm() * (c - b).norm() * (c - a).norm();
        if (abc > 0) k = std::max(k, 2.0 * area2 / abc);
        ch.v.push_back(fc[i]);
        ch.t.push_back(t);
        ch.d[0].push_back(d[0]);
        ch.d[1].push_back(d[1]);
        ch.h.push_back(size_for_(k, rms));
        ch.valid.push_back(valid ? 1 : 0);
      }
      if (std::find(ch.valid.begin(), ch.valid.end(), 1) != ch.valid.end()) break;
    }
    fill_invalid(ch);
    // Median sizing over 9 vertices: the curvature estimates are noisy.
    std::vector<double> h = ch.h;
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<double> win;
      for (long j = static_cast<long>(i) - 4; j <= static_cast<long>(i) + 4; ++j) {
        long jj = j;
        if (ch.closed) jj = ((jj % static_cast<long>(n)) + static_cast<long>(n)) % static_cast<long>(n);
        if (jj >= 0 && jj < static_cast<long>(n)) win.push_back(ch.h[static_cast<std::size_t>(jj)]);
      }
      std::nth_element(win.begin(), win.begin() + static_cast<long>(win.size() / 2), win.end());
      h[i] = win[win.size() / 2];
    }
    ch.h = h;
    // Thin: equal steps of the length measured in target edge lengths.
    std::vector<double> u(n + 1, 0.0);
    for (std::size_t i = 1; i <= n; ++i) {
      if (i == n && !ch.closed) break;
      const std::size_t a = i - 1, b = i % n;
      u[i] = u[i - 1] + (fv[static_cast<std::size_t>(fc[b])] - fv[static_cast<std::size_t>(fc[a])]).norm() /
                            (0.5 * (ch.h[a] + ch.h[b]));
    }
    const double total = ch.closed ? u[n] : u[n - 1];
    const std::size_t last = ch.closed ? n : n - 1;
    std::size_t m = std::max<std::size_t>(ch.closed ? 3 : 1, static_cast<std::size_t>(std::lround(total)));
    m = std::min(m, last);
    std::vector<std::size_t> keep{0};
    for (std::size_t k = 1; k < m; ++k) {
      const double target = total * static_cast<double>(k) / static_cast<double>(m);
      std::size_t i = static_cast<std::size_t>(
          std::lower_bound(u.begin(), u.begin() + static_cast<long>(last), target) - u.begin());
      if (i > 0 && target - u[i - 1] < u[i] - target) --i;
      i = std::max(i, keep.back() + 1);
      if (i >= last) break;
      keep.push_back(i);
    }
    if (!ch.closed) keep.push_back(n - 1);
    Chain coarse;
    coarse.closed = ch.closed;
    coarse.kind = ch.kind;
    coarse.strip = ch.strip;
    for (const std::size_t i : keep) {
      coarse.push(ch, i);
      std::int32_t& r = remap[static_cast<std::size_t>(ch.v[i])];
      if (r < 0) {
        r = static_cast<std::int32_t>(verts_.size());
        verts_.push_back(fv[static_cast<std::size_t>(ch.v[i])]);
      }
      coarse.v.back() = r;
    }
    if (coarse.closed && coarse.size() < 3) continue;
    chains_.push_back(std::move(coarse));
  }
}

void WalkBuilder::fill_invalid(Chain& ch) {
  const std::size_t n = ch.size();
  std::vector<long> src(n, -1);
  long last = -1;
  for (std::size_t i = 0; i < n; ++i) {
    if (ch.valid[i]) last = static_cast<long>(i);
    src[i] = last;
  }
  last = -1;
  for (std::size_t i = n; i-- > 0;) {
    if (ch.valid[i]) last = static_cast<long>(i);
    if (last >= 0 && (src[i] < 0 || last - static_cast<long>(i) < static_cast<long>(i) - src[i])) src[i] = last;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (src[i] < 0 || ch.valid[i]) continue;
    for (int s = 0; s < 2; ++s) {
      Vec3 d = ch.d[s][static_cast<std::size_t>(src[i])];
      d -= ch.t[i] * ch.t[i].dot(d);
      if (d.norm() > 1e-9) ch.d[s][i] = d.normalized();
    }
  }
  // Keep each side's direction continuous along the chain.
  for (std::size_t i = 1; i < n; ++i)
    if (ch.d[0][i].dot(ch.d[0][i - 1]) + ch.d[1][i].dot(ch.d[1][i - 1]) <
        ch.d[0][i].dot(ch.d[1][i - 1]) + ch.d[1][i].dot(ch.d[0][i - 1]))
      std::swap(ch.d[0][i], ch.d[1][i]);
}

void WalkBuilder::snap_ends_to_borders() {
  std::vector<int> ends(verts_.size(), 0);
  for (const Chain& ch : chains_)
    if (!ch.closed) {
      ++ends[static_cast<std::size_t>(ch.v.front())];
      ++ends[static_cast<std::size_t>(ch.v.back())];
    }
  std::vector<std::int32_t> targets;
  std::vector<double> target_reach;
  for (std::size_t c = 0; c < chains_.size(); ++c) {
    if (chains_[c].kind != FeatureKind::Crease || chains_[c].closed) continue;
    for (int e = 0; e < 2; ++e) {
      Chain& ch = chains_[c];
      const std::size_t j = e == 0 ? 0 : ch.size() - 1;
      const std::int32_t v = ch.v[j];
      if (ends[static_cast<std::size_t>(v)] != 1) continue;
      const Vec3 x = pos(v);
      // Ahead of the end: the direction the line leaves it in.
      const Vec3 ahead = (x - pos(ch.v[e == 0 ? 1 : ch.size() - 2])).normalized();
      const double reach = std::max(6.0 * mu_, ch.h[j]);
      double best = reach;
      std::size_t bc = 0, bk = 0;
      double bs = 0;
      for (std::size_t c2 = 0; c2 < chains_.size(); ++c2) {
        const Chain& b = chains_[c2];
        if (b.kind != FeatureKind::Border) continue;
        for (std::size_t k = 0; k < b.edges(); ++k) {
          const Vec3 &p = pos(b.v[k]), &q = pos(b.v[(k + 1) % b.size()]);
          const double len2 = (q - p).squaredNorm();
          const double s = len2 > 0 ? std::clamp((x - p).dot(q - p) / len2, 0.0, 1.0) : 0.0;
          const Vec3 to = p + s * (q - p) - x;
          const double dist = to.norm();
          if (dist > 2.0 * mu_ && to.dot(ahead) < 0.7 * dist) continue;  // not where the line runs
          if (dist < best) best = dist, bc = c2, bk = k, bs = s;
        }
      }
      if (best >= reach) continue;
      Chain& b = chains_[bc];
      std::int32_t target;
      if (bs < 0.35) {
        target = b.v[bk];
      } else if (bs > 0.65) {
        target = b.v[(bk + 1) % b.size()];
      } else {
        const Vec3 p = pos(b.v[bk]) + bs * (pos(b.v[(bk + 1) % b.size()]) - pos(b.v[bk]));
        target = static_cast<std::int32_t>(verts_.size());
        verts_.push_back(p);
        ends.push_back(0);
        Chain nb;
        nb.closed = b.closed;
        nb.kind = b.kind;
        nb.strip = b.strip;
        for (std::size_t k = 0; k < b.size(); ++k) {
          nb.push(b, k);
          if (k == bk) {
            nb.push(b, k);
            nb.v.back() = target;
          }
        }
        b = std::move(nb);
      }
      // The junction lies on the crease line's extension, beside the
      // border point (the recovered border rounds such corners off).
      {
        const Chain& bb = chains_[bc];
        const Vec3 bp = pos(bb.v[bk]) + bs * (pos(bb.v[(bk + 1) % bb.size()]) - pos(bb.v[bk]));
        verts_[static_cast<std::size_t>(target)] = x + ahead * std::max(0.0, (bp - x).dot(ahead));
      }
      // The line runs on to the border, in steps of at most its spacing.
      Chain& cr = chains_[c];
      const Vec3 y = pos(target);
      const double hj = cr.h[j];
      const int steps = std::max(1, static_cast<int>(std::lround((y - x).norm() / hj)));
      Chain ext;
      ext.closed = false;
      ext.kind = cr.kind;
      ext.strip = cr.strip;
      auto add = [&](std::int32_t id) {
        ext.push(cr, j);
        ext.v.back() = id;
      };
      auto between = [&](int q) {  // q-th of the steps from x towards y
        const auto id = static_cast<std::int32_t>(verts_.size());
        verts_.push_back(x + (y - x) * (static_cast<double>(q) / steps));
        ends.push_back(0);
        return id;
      };
      if ((y - x).norm() < 0.5 * hj) {  // close: the end moves onto the border
        cr.v[j] = target;
      } else if (e == 0) {
        add(target);
        for (int q = steps - 1; q >= 1; --q) add(between(q));
        for (std::size_t k = 0; k < cr.size(); ++k) ext.push(cr, k);
      } else {
        for (std::size_t k = 0; k < cr.size(); ++k) ext.push(cr, k);
        for (int q = 1; q < steps; ++q) add(between(q));
        add(target);
      }
      if (!ext.v.empty()) cr = std::move(ext);
      --ends[static_cast<std::size_t>(v)];
      ++ends[static_cast<std::size_t>(target)];
      targets.push_back(target);
      target_reach.push_back(std::max(0.6 * hj, 3.0 * mu_));
    }
  }
  drop_rounded_corners(targets, target_reach, ends);
}

void WalkBuilder::drop_rounded_corners(const std::vector<std::int32_t>& targets,
                                       const std::vector<double>& target_reach, const std::vector<int>& ends) {
  std::vector<char> keep(verts_.size(), 1);
  for (const Chain& b : chains_) {
    if (b.kind != FeatureKind::Border) continue;
    for (std::size_t i = 0; i < b.size(); ++i) {
      const std::int32_t t = b.v[i];
      const auto found = std::find(targets.begin(), targets.end(), t);
      if (found == targets.end()) continue;
      const double r = target_reach[static_cast<std::size_t>(found - targets.begin())];
      for (const int step : {-1, 1}) {
        double arc = 0;
        std::size_t k = i;
        for (;;) {
          long nk = static_cast<long>(k) + step;
          if (b.closed) nk = (nk + static_cast<long>(b.size())) % static_cast<long>(b.size());
          if (nk < 0 || nk >= static_cast<long>(b.size())) break;
          const std::int32_t u = b.v[static_cast<std::size_t>(nk)];
          arc += (pos(u) - pos(b.v[k])).norm();
          if (arc > r || ends[static_cast<std::size_t>(u)] > 0 ||
              std::find(targets.begin(), targets.end(), u) != targets.end())
            break;
          keep[static_cast<std::size_t>(u)] = 0;
          k = static_cast<std::size_t>(nk);
        }
      }
    }
  }
  for (Chain& b : chains_) {
    if (b.kind != FeatureKind::Border) continue;
    Chain kept;
    kept.closed = b.closed;
    kept.kind = b.kind;
    kept.strip = b.strip;
    for (std::size_t i = 0; i < b.size(); ++i)
      if (keep[static_cast<std::size_t>(b.v[i])]) kept.push(b, i);
    if (kept.size() >= (kept.closed ? 3u : 2u)) b = std::move(kept);
  }
}

void WalkBuilder::split_at_branches() {
  std::vector<int> degree(verts_.size(), 0);
  for (const Chain& ch : chains_)
    for (std::size_t k = 0; k < ch.edges(); ++k) {
      ++degree[static_cast<std::size_t>(ch.v[k])];
      ++degree[static_cast<std::size_t>(ch.v[(k + 1) % ch.size()])];
    }
  std::vector<Chain> out;
  for (Chain& ch : chains_) {
    const std::size_t n = ch.size();
    auto branch = [&](std::size_t i) { return degree[static_cast<std::size_t>(ch.v[i])] != 2; };
    if (ch.closed) {
      std::size_t b = 0;
      while (b < n && !branch(b)) ++b;
      if (b == n) {
        out.push_back(std::move(ch));
        continue;
      }
      Chain open;
      open.kind = ch.kind;
      open.strip = ch.strip;
      for (std::size_t k = 0; k <= n; ++k) open.push(ch, (b + k) % n);
      ch = std::move(open);
    }
    Chain piece;
    for (std::size_t i = 0; i < ch.size(); ++i) {
      piece.push(ch, i);
      if (piece.size() >= 2 && (i + 1 == ch.size() || branch(i))) {
        piece.kind = ch.kind;
        piece.strip = ch.strip;
        out.push_back(piece);
        piece = Chain();
        piece.push(ch, i);
      }
    }
  }
  chains_ = std::move(out);
}

}  // namespace featline::mesher::detail
