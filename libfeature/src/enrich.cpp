#include "featline/enrich.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "detail/parallel.h"
#include "featline/feature_lines.h"
#include "geometry/kdtree.h"
#include "geometry/quadratic_patch.h"

namespace featline {

void EnrichOptions::validate() const {
  FEATLINE_CHECK(std::isfinite(band) && std::isfinite(line_spacing), "enrich: band and line_spacing must be finite");
  FEATLINE_CHECK(line_spacing > 0 && line_spacing <= band, "enrich: need 0 < line_spacing <= band");
  FEATLINE_CHECK(threads >= 0, "enrich: threads must be >= 0");
}

namespace {

using Vec3 = Eigen::Vector3d;

Vec3 row(const Points& p, std::int64_t i) { return p.row(static_cast<Eigen::Index>(i)).transpose(); }

// The planes beside one crease line vertex (Sec. 5.2): per side, the
// direction into the side's face (across the line) and the plane normal.
struct SidePlanes {
  Vec3 t = Vec3::UnitX();
  Vec3 d[2] = {Vec3::Zero(), Vec3::Zero()};
  Vec3 n[2] = {Vec3::Zero(), Vec3::Zero()};
  bool valid[2] = {false, false};
  QuadraticPatch patch[2];  // the side's curved fit, where `curved`
  bool curved[2] = {false, false};
};

// New points closer than `min_dist` to an accepted one are refused: a hash
// grid over the accepted points.
class SpacingGrid {
 public:
  explicit SpacingGrid(double min_dist) : cell_(min_dist), min2_(min_dist * min_dist) {}

  bool free(const Vec3& q) const {
    const auto c = cell_of(q);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(key(c[0] + dx, c[1] + dy, c[2] + dz));
          if (it == cells_.end()) continue;
          for (const Vec3& p : it->second)
            if ((p - q).squaredNorm() < min2_) return false;
        }
    return true;
  }
  void add(const Vec3& q) {
    const auto c = cell_of(q);
    cells_[key(c[0], c[1], c[2])].push_back(q);
  }

 private:
  std::array<std::int64_t, 3> cell_of(const Vec3& q) const {
    return {static_cast<std::int64_t>(std::floor(q[0] / cell_)), static_cast<std::int64_t>(std::floor(q[1] / cell_)),
            static_cast<std::int64_t>(std::floor(q[2] / cell_))};
  }
  static std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
    const auto h = [](std::int64_t v) { return static_cast<std::uint64_t>(v) * 0x9E3779B97F4A7C15ull; };
    return h(x) ^ (h(y) >> 21 | h(y) << 43) ^ (h(z) >> 42 | h(z) << 22);
  }
  double cell_, min2_;
  std::unordered_map<std::uint64_t, std::vector<Vec3>> cells_;
};

class Enricher {
 public:
  Enricher(const PointCloud& cloud, const FeatureResult& result, const EnrichOptions& opt)
      : cloud_(cloud), result_(result), opt_(opt), tree_(cloud.points) {}

  EnrichResult run() {
    const std::size_t n = cloud_.size();
    mu_ = feature_density();
    h_ = opt_.line_spacing * mu_;
    band_ = opt_.band * mu_;
    // The noise along the normal, about sigma / 0.6 (noise.h), widens the
    // tangent-plane test of the plane points.
    surface_tol_ = mu_ * (0.25 + 2.0 * result_.noise.sigma / 0.6);
    min_input2_ = 0.25 * h_ * h_;
    point_strip_.assign(cloud_.size(), -1);
    for (std::size_t st = 0; st < result_.strips.size(); ++st)
      for (const std::int32_t v : result_.strips[st].vertices)
        point_strip_[static_cast<std::size_t>(v)] = static_cast<std::int64_t>(st);
    lines_ = resample_feature_lines(cloud_.points, result_, h_);
    fit_all_planes();

    out_.spacing = h_;
    SpacingGrid grid(0.6 * h_);
    add_lines(grid);
    add_corner_planes(grid);
    add_crease_planes(grid);

    EnrichResult r;
    const std::size_t m = pts_.size();
    r.points.resize(static_cast<Eigen::Index>(n + m), 3);
    r.normals.resize(static_cast<Eigen::Index>(n + m), 3);
    r.points.topRows(static_cast<Eigen::Index>(n)) = cloud_.points;
    r.normals.topRows(static_cast<Eigen::Index>(n)) = cloud_.has_normals() ? cloud_.normals : result_.normals;
    for (std::size_t i = 0; i < m; ++i) {
      r.points.row(static_cast<Eigen::Index>(n + i)) = pts_[i].transpose();
      r.normals.row(static_cast<Eigen::Index>(n + i)) = nrm_[i].transpose();
    }
    r.added.assign(n, static_cast<std::uint8_t>(Added::Original));
    r.added.insert(r.added.end(), kind_.begin(), kind_.end());
    r.spacing = h_;
    r.line_points = out_.line_points;
    r.crease_plane_points = out_.crease_plane_points;
    r.corner_plane_points = out_.corner_plane_points;
    if (opt_.snap) snap(r);
    return r;
  }

 private:
  // Median density of the points on the patterns (all points without any).
  double feature_density() const {
    std::vector<double> mu;
    for (std::size_t i = 0; i < cloud_.size(); ++i)
      if (result_.labels[i] & (kLabelCrease | kLabelBorder))
        mu.push_back(result_.density[static_cast<Eigen::Index>(i)]);
    if (mu.empty()) mu.assign(result_.density.data(), result_.density.data() + result_.density.size());
    std::nth_element(mu.begin(), mu.begin() + static_cast<long>(mu.size() / 2), mu.end());
    return mu[mu.size() / 2];
  }

  bool crease(std::size_t s) const { return lines_.kind[s] == FeatureKind::Crease; }

  // Tangent of chain s at its i-th vertex, over 2 vertices either way.
  Vec3 tangent(std::size_t s, std::size_t i) const {
    const auto& ch = lines_.chains[s];
    const long k = static_cast<long>(ch.size());
    auto at = [&](long j) {
      j = lines_.closed[s] ? ((j % k) + k) % k : std::clamp(j, 0L, k - 1);
      return row(lines_.vertices, ch[static_cast<std::size_t>(j)]);
    };
    Vec3 t = at(static_cast<long>(i) + 2) - at(static_cast<long>(i) - 2);
    return t.norm() > 1e-12 ? Vec3(t.normalized()) : Vec3(Vec3::UnitX());
  }

  // The two side planes at x with tangent t (Sec. 5.2): per side, the plane
  // through the line that best fits the side's points within 3 mu.
  SidePlanes fit_planes(const Vec3& x, const Vec3& t, std::size_t strip) const {
    SidePlanes sp;
    sp.t = t;
    constexpr std::size_t kn = 64;
    std::int32_t ids[kn];
    double d2[kn];
    std::size_t found = tree_.nearest(x.data(), kn, ids, d2);
    while (found > 0 && d2[found - 1] > 9.0 * mu_ * mu_) --found;
    const std::vector<std::int32_t>& side = result_.recovery.side;
    for (int s = 0; s < 2; ++s) {
      const std::int32_t label = static_cast<std::int32_t>(2 * strip) + s;
      Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
      Vec3 sum = Vec3::Zero(), nsum = Vec3::Zero();
      std::vector<std::int32_t> mine;
      int across = 0;
      for (std::size_t j = 0; j < found; ++j) {
        if (side[static_cast<std::size_t>(ids[j])] != label) continue;
        mine.push_back(ids[j]);
        const Vec3 r = row(cloud_.points, ids[j]) - x;
        const Vec3 o = r - t * t.dot(r);
        if (o.norm() < 0.25 * mu_) continue;  // on the line: no direction
        ++across;
        scatter += o * o.transpose();
        sum += o;
        nsum += row(result_.normals, ids[j]);
      }
      if (across < 3) continue;
      // Total least squares through the line: the offsets' main direction.
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
      Vec3 d = es.eigenvectors().col(2);
      d -= t * t.dot(d);
      if (d.norm() < 1e-9) continue;
      d.normalize();
      if (d.dot(sum) < 0) d = -d;
      Vec3 nn = t.cross(d);
      if (nn.dot(nsum) < 0) nn = -nn;
      sp.d[s] = d;
      sp.n[s] = nn;
      sp.valid[s] = true;
      // A curved face leaves its plane by about kappa r^2 / 2 at distance r:
      // a quadratic height field over the plane follows it (patches.h).
      Plane plane{nn, nn.dot(x)};
      sp.curved[s] =
          opt_.curved && fit_quadratic_patch(cloud_.points, mine.data(), mine.size(), plane, x, t, sp.patch[s]);
    }
    return sp;
  }

  void fit_all_planes() {
    planes_.assign(lines_.chains.size(), {});
    for (std::size_t s = 0; s < lines_.chains.size(); ++s) planes_[s].resize(crease(s) ? lines_.chains[s].size() : 0);
    // (strip, vertex) pairs, fitted in parallel: each fit reads only the inputs.
    std::vector<std::pair<std::size_t, std::size_t>> jobs;
    for (std::size_t s = 0; s < planes_.size(); ++s)
      for (std::size_t i = 0; i < planes_[s].size(); ++i) jobs.emplace_back(s, i);
    const int threads = detail::resolve_threads(opt_.threads);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 64)
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      const auto [s, i] = jobs[k];
      const Vec3 x = row(lines_.vertices, lines_.chains[s][i]);
      planes_[s][i] = fit_planes(x, tangent(s, i), s);
    }
    // Near a junction the points carry its sectors, not the strip's sides:
    // vertices within 3 mu of a junction end, and those without a fit,
    // take the planes of the nearest fitted vertex, turned to their tangent.
    for (std::size_t s = 0; s < planes_.size(); ++s) {
      auto& ps = planes_[s];
      const auto& ch = lines_.chains[s];
      const std::size_t k = ps.size();
      if (k == 0) continue;
      std::vector<double> arc(k, 0.0);
      for (std::size_t i = 1; i < k; ++i)
        arc[i] = arc[i - 1] + (row(lines_.vertices, ch[i]) - row(lines_.vertices, ch[i - 1])).norm();
      const bool jf = !lines_.closed[s] && is_junction_vertex(ch.front());
      const bool jb = !lines_.closed[s] && is_junction_vertex(ch.back());
      for (int side = 0; side < 2; ++side) {
        std::vector<char> ok(k, 0);
        for (std::size_t i = 0; i < k; ++i) {
          const bool near = (jf && arc[i] < 3.0 * mu_) || (jb && arc[k - 1] - arc[i] < 3.0 * mu_);
          ok[i] = ps[i].valid[side] && !near;
        }
        std::vector<long> src(k, -1);
        long last = -1;
        for (std::size_t i = 0; i < k; ++i) {
          if (ok[i]) last = static_cast<long>(i);
          src[i] = last;
        }
        last = -1;
        for (std::size_t i = k; i-- > 0;) {
          if (ok[i]) last = static_cast<long>(i);
          if (last >= 0 && (src[i] < 0 || last - static_cast<long>(i) < static_cast<long>(i) - src[i])) src[i] = last;
        }
        for (std::size_t i = 0; i < k; ++i) {
          if (ok[i]) continue;
          ps[i].valid[side] = false;
          if (src[i] < 0) continue;
          const SidePlanes& from = ps[static_cast<std::size_t>(src[i])];
          Vec3 d = from.d[side] - ps[i].t * ps[i].t.dot(from.d[side]);
          if (d.norm() < 1e-9) continue;
          d.normalize();
          Vec3 nn = ps[i].t.cross(d);
          if (nn.dot(from.n[side]) < 0) nn = -nn;
          ps[i].d[side] = d;
          ps[i].n[side] = nn;
          ps[i].valid[side] = true;
          ps[i].patch[side] = from.patch[side];
          ps[i].curved[side] = from.curved[side];
        }
      }
    }
  }

  bool is_junction_vertex(std::int32_t v) const {
    return std::find(lines_.junction_vertex.begin(), lines_.junction_vertex.end(), v) != lines_.junction_vertex.end();
  }

  void push(const Vec3& q, const Vec3& nn, Added kind, SpacingGrid& grid) {
    grid.add(q);
    pts_.push_back(q);
    nrm_.push_back(nn.normalized());
    kind_.push_back(static_cast<std::uint8_t>(kind));
  }

  // Normal of the input point nearest to x.
  Vec3 nearest_normal(const Vec3& x) const {
    std::int32_t id;
    double d2;
    tree_.nearest(x.data(), 1, &id, &d2);
    return row(result_.normals, id);
  }

  // Offset of a crease line point into the wedge between its two faces.
  // The Delaunay filter's umbrella at a point (Sec. 2.1) winds its fan
  // around the point's pole. The pole of a point on a crease lies on the
  // side away from the wedge, often along one face's normal; seen along it,
  // the other face's points project onto the line itself when the faces
  // meet at a right angle (and onto the first face's side when sharper), so
  // whether the fan through the other face closes is left to roundoff, and
  // the crease edges lose their triangles on that face. Moved by delta
  // along the bisector w of the two face directions d0, d1 (angle theta
  // between them), the other face's point at distance h along d1 lies at
  // h cos(theta) - delta cos(theta / 2) along d0: delta makes it at least
  // kWedgeMargin h beyond the line, up to kWedgeMax h; faces flatter than
  // that need no offset, and a shallow crease keeps its angle.
  Vec3 wedge_offset(const SidePlanes& sp) const {
    constexpr double kWedgeMargin = 0.07, kWedgeMax = 0.25;
    if (!sp.valid[0] || !sp.valid[1]) return Vec3::Zero();
    const Vec3 w = sp.d[0] + sp.d[1];
    if (w.norm() < 1e-9) return Vec3::Zero();
    const double c = std::clamp(sp.d[0].dot(sp.d[1]), -1.0, 1.0);
    const double half = std::sqrt(0.5 * (1.0 + c));  // cos(theta / 2)
    const double delta = std::min(kWedgeMax, (c + kWedgeMargin) / half);
    return delta > 0 ? Vec3(delta * h_ * w.normalized()) : Vec3(Vec3::Zero());
  }

  // Every line vertex, once (Sec. 5.2: "resample along the recovered feature
  // lines"); a crease vertex away from junctions moved by wedge_offset.
  void add_lines(SpacingGrid& grid) {
    std::vector<char> done(static_cast<std::size_t>(lines_.vertices.rows()), 0);
    for (std::size_t s = 0; s < lines_.chains.size(); ++s)
      for (std::size_t i = 0; i < lines_.chains[s].size(); ++i) {
        const std::int32_t v = lines_.chains[s][i];
        if (done[static_cast<std::size_t>(v)]) continue;
        done[static_cast<std::size_t>(v)] = 1;
        Vec3 x = row(lines_.vertices, v);
        Vec3 nn = Vec3::Zero();
        if (crease(s) && planes_[s][i].valid[0] && planes_[s][i].valid[1]) {
          nn = planes_[s][i].n[0] + planes_[s][i].n[1];
          if (!is_junction_vertex(v)) x += wedge_offset(planes_[s][i]);
        }
        if (nn.norm() < 1e-9) nn = nearest_normal(x);
        push(x, nn, Added::Line, grid);
        ++out_.line_points;
      }
  }

  enum class Fit { Ok, Skip, Stop };

  // Whether a new point q lies on the sampled surface of the side labels
  // `accept` (or of strip `strip`'s own points): Stop where its nearest
  // input point is far or belongs elsewhere (the face ends), Skip where an
  // input point is already there (a sliver with it) or q is off that
  // point's tangent plane.
  template <class Accept>
  Fit on_surface(const Vec3& q, const Accept& accept, std::int64_t strip) const {
    std::int32_t id;
    double d2;
    if (tree_.nearest(q.data(), 1, &id, &d2) == 0 || d2 > 2.25 * mu_ * mu_) return Fit::Stop;
    if (d2 < min_input2_) return Fit::Skip;
    const auto i = static_cast<std::size_t>(id);
    const std::int32_t label = result_.recovery.side[i];
    const bool pattern = (result_.labels[i] & (kLabelCrease | kLabelBorder)) != 0;
    if (label >= 0 ? !accept(label) : pattern && point_strip_[i] != strip) return Fit::Stop;
    if (pattern) return Fit::Ok;  // a pattern point's normal mixes its faces: no tangent test
    return std::abs((q - row(cloud_.points, id)).dot(row(result_.normals, id))) <= surface_tol_ ? Fit::Ok : Fit::Skip;
  }

  // Junction of a sector label, or -1.
  long junction_of_label(std::int32_t label) const {
    const auto& base = result_.recovery.sector_base;
    if (base.empty() || label < base.front()) return -1;
    return static_cast<long>(std::upper_bound(base.begin(), base.end(), label) - base.begin()) - 1;
  }

  // Each sector plane of each corner on a grid within the band (Sec. 5.2:
  // "the k planes at each corner"), kept on the sector's own side of the
  // other planes, as its points lie.
  void add_corner_planes(SpacingGrid& grid) {
    const RecoveryResult& rec = result_.recovery;
    const int m = static_cast<int>(std::floor(opt_.band / opt_.line_spacing + 1e-9));
    std::vector<std::pair<std::int32_t, double>> hood;
    for (std::size_t j = 0; j < rec.corners.size(); ++j) {
      const auto& planes = rec.corner_planes[j];
      const std::size_t k = planes.size();
      if (k < 2 || j >= rec.sector_base.size()) continue;
      const Vec3 c = rec.corners[j];
      // Which side of every other plane each sector's points lie on (0: both).
      tree_.within(c.data(), (band_ + mu_) * (band_ + mu_), hood);
      std::vector<std::vector<double>> mean(k, std::vector<double>(k, 0.0));
      std::vector<int> count(k, 0);
      for (const auto& [id, dist2] : hood) {
        const long t = static_cast<long>(rec.side[static_cast<std::size_t>(id)]) - rec.sector_base[j];
        if (t < 0 || t >= static_cast<long>(k)) continue;
        ++count[static_cast<std::size_t>(t)];
        for (std::size_t u = 0; u < k; ++u)
          mean[static_cast<std::size_t>(t)][u] += planes[u].signed_distance(row(cloud_.points, id));
      }
      for (std::size_t t = 0; t < k; ++t) {
        if (count[t] < 3) continue;
        const Plane& pl = planes[t];
        std::vector<int> sign(k, 0);
        for (std::size_t u = 0; u < k; ++u) {
          const double mval = mean[t][u] / count[t];
          if (u != t && std::abs(mval) > 0.25 * mu_) sign[u] = mval > 0 ? 1 : -1;
        }
        const Vec3 c0 = c - pl.normal * pl.signed_distance(c);
        const Vec3 u0 = pl.normal.unitOrthogonal(), v0 = pl.normal.cross(u0);
        const auto label = static_cast<std::int32_t>(rec.sector_base[j] + static_cast<std::int32_t>(t));
        Vec3 nn = pl.normal;
        if (nn.dot(nearest_normal(c0 + 0.5 * band_ * (u0 + v0).normalized())) < 0) nn = -nn;
        for (int a = -m; a <= m; ++a)
          for (int b = -m; b <= m; ++b) {
            if ((a == 0 && b == 0) || a * a + b * b > m * m) continue;
            const Vec3 q = c0 + h_ * (a * u0 + b * v0);
            bool inside = true;
            for (std::size_t u = 0; u < k && inside; ++u)
              if (sign[u] != 0) inside = sign[u] * planes[u].signed_distance(q) > 0.05 * mu_;
            if (!inside || !grid.free(q)) continue;
            if (on_surface(
                    q, [&](std::int32_t l) { return l == label; }, -1) != Fit::Ok)
              continue;
            push(q, orient_like_points(q, nn), Added::CornerPlane, grid);
            ++out_.corner_plane_points;
          }
      }
    }
  }

  Vec3 orient_like_points(const Vec3& q, const Vec3& nn) const { return nn.dot(nearest_normal(q)) < 0 ? -nn : nn; }

  // The two planes beside every crease vertex, out to the band (Sec. 5.2).
  void add_crease_planes(SpacingGrid& grid) {
    const int m = static_cast<int>(std::floor(opt_.band / opt_.line_spacing + 1e-9));
    for (std::size_t s = 0; s < lines_.chains.size(); ++s) {
      if (!crease(s)) continue;
      const auto& ch = lines_.chains[s];
      // Sector labels of the junctions at this strip's ends.
      std::vector<long> end_junctions;
      for (std::size_t j = 0; j < lines_.junction_vertex.size(); ++j)
        if (!lines_.closed[s] && !ch.empty() &&
            (lines_.junction_vertex[j] == ch.front() || lines_.junction_vertex[j] == ch.back()))
          end_junctions.push_back(static_cast<long>(j));
      for (std::size_t i = 0; i < ch.size(); ++i) {
        if (is_junction_vertex(ch[i])) continue;
        const SidePlanes& sp = planes_[s][i];
        const Vec3 x = row(lines_.vertices, ch[i]);
        for (int side = 0; side < 2; ++side) {
          if (!sp.valid[side]) continue;
          const auto label = static_cast<std::int32_t>(2 * s) + side;
          const auto accept = [&](std::int32_t l) {
            if (l == label) return true;
            const long j = junction_of_label(l);
            return j >= 0 && std::find(end_junctions.begin(), end_junctions.end(), j) != end_junctions.end();
          };
          for (int step = 1; step <= m; ++step) {
            Vec3 q = x + step * h_ * sp.d[side];
            Vec3 nn = sp.n[side];
            if (sp.curved[side]) {
              q = sp.patch[side].project(q);
              const Vec3 g = sp.patch[side].gradient(q);
              if (g.norm() > 1e-12) nn = g.dot(nn) < 0 ? Vec3(-g) : g;
            }
            if (!grid.free(q)) continue;
            const Fit fit = on_surface(q, accept, static_cast<std::int64_t>(s));
            if (fit == Fit::Stop) break;  // the face ends (another feature, a border)
            if (fit == Fit::Skip) continue;
            push(q, nn, Added::CreasePlane, grid);
            ++out_.crease_plane_points;
          }
        }
      }
    }
  }

  // Input points within the band of a crease or corner onto their plane.
  void snap(EnrichResult& r) const {
    const RecoveryResult& rec = result_.recovery;
    // The crease line vertices with their planes, for the nearest-vertex search.
    std::vector<std::pair<std::size_t, std::size_t>> where;
    Points verts;
    {
      std::vector<Vec3> vs;
      for (std::size_t s = 0; s < lines_.chains.size(); ++s)
        for (std::size_t i = 0; i < planes_[s].size(); ++i) {
          if (is_junction_vertex(lines_.chains[s][i])) continue;
          vs.push_back(row(lines_.vertices, lines_.chains[s][i]));
          where.emplace_back(s, i);
        }
      verts.resize(static_cast<Eigen::Index>(vs.size()), 3);
      for (std::size_t i = 0; i < vs.size(); ++i) verts.row(static_cast<Eigen::Index>(i)) = vs[i].transpose();
    }
    if (verts.rows() == 0 && rec.corners.empty()) return;
    const KdTree3 vtree(verts);
    const auto n = static_cast<std::int64_t>(cloud_.size());
    std::vector<char> moved(static_cast<std::size_t>(n), 0);
    const int threads = detail::resolve_threads(opt_.threads);
#pragma omp parallel for num_threads(threads) schedule(static)
    for (std::int64_t p = 0; p < n; ++p) {
      const std::int32_t label = rec.side[static_cast<std::size_t>(p)];
      if (label < 0) continue;
      const Vec3 x = row(cloud_.points, p);
      const long j = junction_of_label(label);
      if (j >= 0) {
        const auto t = static_cast<std::size_t>(label - rec.sector_base[static_cast<std::size_t>(j)]);
        const auto& planes = rec.corner_planes[static_cast<std::size_t>(j)];
        if (t >= planes.size() || (x - rec.corners[static_cast<std::size_t>(j)]).norm() > band_) continue;
        Vec3 nn = planes[t].normal;
        if (nn.dot(row(result_.normals, p)) < 0) nn = -nn;
        r.points.row(static_cast<Eigen::Index>(p)) = (x - planes[t].normal * planes[t].signed_distance(x)).transpose();
        r.normals.row(static_cast<Eigen::Index>(p)) = nn.transpose();
        moved[static_cast<std::size_t>(p)] = 1;
        continue;
      }
      if (verts.rows() == 0) continue;
      const std::size_t s = static_cast<std::size_t>(label / 2);
      const int side = label % 2;
      constexpr std::size_t kn = 16;
      std::int32_t ids[kn];
      double d2[kn];
      const std::size_t found = vtree.nearest(x.data(), kn, ids, d2);
      for (std::size_t k = 0; k < found; ++k) {
        const auto [vs, vi] = where[static_cast<std::size_t>(ids[k])];
        if (vs != s) continue;
        const SidePlanes& sp = planes_[vs][vi];
        if (!sp.valid[side] || d2[k] > band_ * band_) break;
        const Vec3 c = row(verts, ids[k]);
        Vec3 y = x - sp.n[side] * sp.n[side].dot(x - c), nn = sp.n[side];
        if (sp.curved[side]) {
          y = sp.patch[side].project(x);
          const Vec3 g = sp.patch[side].gradient(y);
          if (g.norm() > 1e-12) nn = (g.dot(nn) < 0 ? Vec3(-g) : g).normalized();
        }
        r.points.row(static_cast<Eigen::Index>(p)) = y.transpose();
        r.normals.row(static_cast<Eigen::Index>(p)) = nn.transpose();
        moved[static_cast<std::size_t>(p)] = 1;
        break;
      }
    }
    r.snapped = static_cast<std::size_t>(std::count(moved.begin(), moved.end(), 1));
  }

  const PointCloud& cloud_;
  const FeatureResult& result_;
  const EnrichOptions& opt_;
  const KdTree3 tree_;
  double mu_ = 0, h_ = 0, band_ = 0, surface_tol_ = 0, min_input2_ = 0;
  ResampledLines lines_;
  std::vector<std::int64_t> point_strip_;        // strip of each pattern point (a junction: the last), else -1
  std::vector<std::vector<SidePlanes>> planes_;  // per strip, per chain vertex (creases only)
  std::vector<Vec3> pts_, nrm_;
  std::vector<std::uint8_t> kind_;
  EnrichResult out_;
};

}  // namespace

EnrichResult enrich_point_cloud(const PointCloud& cloud, const FeatureResult& result, const EnrichOptions& opt) {
  opt.validate();
  const auto n = static_cast<Eigen::Index>(cloud.size());
  FEATLINE_CHECK(result.recovered, "enrich: the result has no recovery (run extract_features with recovery on)");
  FEATLINE_CHECK(result.labels.size() == cloud.size() && result.normals.rows() == n && result.density.size() == n &&
                     result.recovery.side.size() == cloud.size(),
                 "enrich: the result does not match the cloud");
  FEATLINE_CHECK(result.recovery.corner_planes.size() == result.recovery.corners.size(),
                 "enrich: the result's corners and corner planes differ in number");
  FEATLINE_CHECK(n > 0, "enrich: empty cloud");
  return Enricher(cloud, result, opt).run();
}

}  // namespace featline
