// The software rasterizer of render_points and render_mesh: a supersampled
// depth buffer filled band by band (every band by one thread, its splats or
// triangles in id order, so the picture does not depend on the thread
// count), then the feature lines and junction dots, then a box filter.

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "detect/density.h"
#include "detect/neighbor_graph.h"
#include "featline/render.h"

namespace featline {
namespace {

constexpr int kBandRows = 16;                  // rows of the supersampled frame per band
constexpr double kMaxSlope = 4.0;              // largest depth slope of a splat (about 76 degrees from the view)
constexpr double kMinSplat = 0.75;             // smallest splat radius, supersampled pixels
constexpr double kLineStep = 0.5;              // visibility samples along a line, supersampled pixels
constexpr std::size_t kSpacingSample = 20000;  // points of the spacing estimate
constexpr double kOnLine = 0.35;               // points this close to a line, in splat radii, are left out
constexpr float kEmpty = std::numeric_limits<float>::infinity();

// What covers a sample besides the surface.
enum Ink : std::uint8_t { kNoInk = 0, kCreaseInk, kBorderInk, kJunctionInk, kOutlineInk };

int thread_count(int requested) { return requested > 0 ? requested : omp_get_max_threads(); }

// The supersampled buffers.
struct Frame {
  Camera cam;  // at the supersampled resolution
  int w = 0, h = 0;
  std::vector<float> depth;      // surface depth, kEmpty where there is none
  std::vector<float> shade;      // surface brightness in [0, 1]
  std::vector<float> ink_depth;  // depth of the line or dot drawn
  std::vector<std::uint8_t> ink;

  Frame(Camera c, int ss) : cam(std::move(c)) {
    cam.width *= ss;
    cam.height *= ss;
    cam.scale *= ss;
    w = cam.width;
    h = cam.height;
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    depth.assign(n, kEmpty);
    shade.assign(n, 0.0f);
    ink_depth.assign(n, kEmpty);
    ink.assign(n, kNoInk);
  }
  std::size_t at(int x, int y) const { return static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + x; }
  int bands() const { return (h + kBandRows - 1) / kBandRows; }
};

// Items grouped by band: band b lists, in ascending id, every item whose
// rows [y0, y1] meet it (y0 > y1: off the picture).
struct Bins {
  std::vector<std::size_t> offsets;
  std::vector<std::int32_t> items;
};

template <class Rows>
Bins bin_rows(std::size_t n, const Rows& rows_of, int bands) {
  Bins b;
  b.offsets.assign(static_cast<std::size_t>(bands) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::array<int, 2> r = rows_of(i);
    if (r[0] <= r[1])
      for (int k = r[0] / kBandRows; k <= r[1] / kBandRows; ++k) ++b.offsets[static_cast<std::size_t>(k) + 1];
  }
  for (std::size_t k = 0; k < static_cast<std::size_t>(bands); ++k) b.offsets[k + 1] += b.offsets[k];
  b.items.resize(b.offsets.back());
  std::vector<std::size_t> fill(b.offsets.begin(), b.offsets.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::array<int, 2> r = rows_of(i);
    if (r[0] <= r[1])
      for (int k = r[0] / kBandRows; k <= r[1] / kBandRows; ++k)
        b.items[fill[static_cast<std::size_t>(k)]++] = static_cast<std::int32_t>(i);
  }
  return b;
}

// Pixels whose centers i + 0.5 lie in [lo, hi], clipped to [0, n).
std::array<int, 2> pixel_span(double lo, double hi, int n) {
  const double a = std::max(0.0, std::ceil(lo - 0.5)), b = std::min(n - 1.0, std::floor(hi - 0.5));
  if (!(a <= b)) return {1, 0};
  return {static_cast<int>(a), static_cast<int>(b)};
}

// Mean spacing mu (Sec. 2.2, k = 13) of a stride sample, scaled to the
// whole cloud (spacing goes with 1 / sqrt(density)); 0 when too few points.
double estimate_spacing(const Points& points, int threads) {
  const std::size_t n = static_cast<std::size_t>(points.rows());
  const std::size_t stride = (n + kSpacingSample - 1) / kSpacingSample;
  if (n < 15) return 0;
  Points sample(
      (static_cast<Eigen::Index>(n) + static_cast<Eigen::Index>(stride) - 1) / static_cast<Eigen::Index>(stride), 3);
  for (Eigen::Index i = 0; i < sample.rows(); ++i) sample.row(i) = points.row(i * static_cast<Eigen::Index>(stride));
  if (sample.rows() < 15) return 0;
  KnnOptions knn;
  knn.threads = threads;
  const double mu = sampling_density(sample, knn_graph(sample, knn), threads).mean();
  return mu * std::sqrt(static_cast<double>(sample.rows()) / static_cast<double>(n));
}

// The segments of the feature lines by screen cell: a segment is listed in
// every cell within `reach` pixels of it, so a point's own cell lists every
// segment within `reach` of it.
struct SegmentGrid {
  double cell = 1;
  int cols = 0, rows = 0;
  std::vector<std::size_t> offsets;
  std::vector<std::int32_t> items;
  std::vector<Eigen::Vector3d> a, b;    // world end points
  std::vector<Eigen::Vector2d> pa, pb;  // screen end points

  SegmentGrid(const FeatureLines& lines, const Camera& cam, double reach) {
    for (const FeatureLines::Line& line : lines.lines) {
      const Eigen::Index m = line.vertices.rows();
      for (Eigen::Index i = 0; i + 1 < m || (line.closed && m > 2 && i < m); ++i) {
        a.push_back(line.vertices.row(i));
        b.push_back(line.vertices.row((i + 1) % m));
      }
    }
    for (std::size_t k = 0; k < a.size(); ++k) {
      pa.push_back(cam.project(a[k]));
      pb.push_back(cam.project(b[k]));
    }
    cell = std::max(16.0, 2 * reach);
    cols = static_cast<int>(std::ceil(cam.width / cell));
    rows = static_cast<int>(std::ceil(cam.height / cell));
    std::vector<std::array<int, 4>> spans(a.size());  // x0, x1, y0, y1 in cells
    for (std::size_t k = 0; k < a.size(); ++k) {
      auto to_cell = [&](double v, int n) { return std::clamp(static_cast<int>(std::floor(v / cell)), 0, n - 1); };
      spans[k] = {
          to_cell(std::min(pa[k].x(), pb[k].x()) - reach, cols), to_cell(std::max(pa[k].x(), pb[k].x()) + reach, cols),
          to_cell(std::min(pa[k].y(), pb[k].y()) - reach, rows), to_cell(std::max(pa[k].y(), pb[k].y()) + reach, rows)};
    }
    offsets.assign(static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows) + 1, 0);
    auto each_cell = [&](auto&& visit) {
      for (std::size_t k = 0; k < spans.size(); ++k)
        for (int cy = spans[k][2]; cy <= spans[k][3]; ++cy)
          for (int cx = spans[k][0]; cx <= spans[k][1]; ++cx)
            visit(static_cast<std::size_t>(cy) * static_cast<std::size_t>(cols) + cx, k);
    };
    each_cell([&](std::size_t c, std::size_t) { ++offsets[c + 1]; });
    for (std::size_t c = 0; c + 1 < offsets.size(); ++c) offsets[c + 1] += offsets[c];
    items.resize(offsets.back());
    std::vector<std::size_t> fill(offsets.begin(), offsets.end() - 1);
    each_cell([&](std::size_t c, std::size_t k) { items[fill[c]++] = static_cast<std::int32_t>(k); });
  }
};

// Up to two half-planes sx dx + sy dy + sd >= 0 about a splat's center: the
// projections of the nearest feature segments within `reach` (length units)
// of its point p, each keeping the side the center is on. A disc crossing a
// crease would otherwise show beyond it: past a convex crease it floats in
// front of the other face, past a silhouette it sticks out. A point within
// kOnLine * reach of a line is not drawn: the discs on either side reach the
// line, and its own would overhang on one side or the other.
struct Clip {
  int count = 0;
  bool on_line = false;  // the point lies on a line: a disc there belongs to neither side
  float sx[2] = {0, 0}, sy[2] = {0, 0}, sd[2] = {0, 0};
};

Clip clip_at_lines(const SegmentGrid& g, const Eigen::Vector3d& p, const Eigen::Vector2d& c, double reach) {
  Clip clip;
  if (g.items.empty() || c.x() < 0 || c.y() < 0 || c.x() >= g.cols * g.cell || c.y() >= g.rows * g.cell) return clip;
  const std::size_t cell = static_cast<std::size_t>(c.y() / g.cell) * static_cast<std::size_t>(g.cols) +
                           static_cast<std::size_t>(c.x() / g.cell);
  double best[2] = {reach * reach, reach * reach};
  std::int32_t pick[2] = {-1, -1};
  for (std::size_t j = g.offsets[cell]; j < g.offsets[cell + 1]; ++j) {
    const std::int32_t k = g.items[j];
    const Eigen::Vector3d ab = g.b[static_cast<std::size_t>(k)] - g.a[static_cast<std::size_t>(k)];
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - g.a[static_cast<std::size_t>(k)]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d = (p - g.a[static_cast<std::size_t>(k)] - t * ab).squaredNorm();
    if (d < best[0]) {
      best[1] = best[0], pick[1] = pick[0];
      best[0] = d, pick[0] = k;
    } else if (d < best[1]) {
      best[1] = d, pick[1] = k;
    }
  }
  if (pick[0] >= 0 && best[0] < kOnLine * kOnLine * reach * reach) {
    clip.on_line = true;
    return clip;
  }
  for (const std::int32_t k : pick) {
    if (k < 0) continue;
    const Eigen::Vector2d e = g.pb[static_cast<std::size_t>(k)] - g.pa[static_cast<std::size_t>(k)];
    if (e.norm() < 1e-9) continue;
    const Eigen::Vector2d m = Eigen::Vector2d(-e.y(), e.x()) / e.norm();
    const double d0 = m.dot(c - g.pa[static_cast<std::size_t>(k)]);
    if (std::abs(d0) < 0.05) continue;  // on the line: no side to keep
    const double sign = d0 > 0 ? 1 : -1;
    clip.sx[clip.count] = static_cast<float>(sign * m.x());
    clip.sy[clip.count] = static_cast<float>(sign * m.y());
    clip.sd[clip.count] = static_cast<float>(std::abs(d0));
    ++clip.count;
  }
  return clip;
}

// Brightness of a surface with normal n (any length, either sign) under a
// headlight: Lambert.
double lambert(const Eigen::Vector3d& n, const Eigen::Vector3d& toward, double ambient) {
  const double len = n.norm();
  return len > 0 ? ambient + (1 - ambient) * std::abs(n.dot(toward)) / len : 1.0;
}

// Lines and dots over the surface. `tol`: how far behind the surface a
// line stays visible, length units.
void draw_features(Frame& f, const FeatureLines& lines, const RenderOptions& opt, double tol) {
  const Camera& cam = f.cam;
  const double ss = opt.supersample;
  const double hw = 0.5 * opt.line_width * ss;
  // The footprint of a thick line reaches hw pixels off its center line, where
  // the surface may be nearer by the slope times that distance.
  const double footprint_tol = tol + kMaxSlope * hw / cam.scale;
  // Against the nearest surface of the 3 x 3 pixels about (x, y): a line
  // behind the surface does not show through a pinhole between splats.
  auto visible = [&](double x, double y, double z) {
    if (x < 0 || y < 0 || x >= f.w || y >= f.h) return true;
    const int cx = static_cast<int>(x), cy = static_cast<int>(y);
    float nearest = kEmpty;
    for (int py = std::max(0, cy - 1); py <= std::min(f.h - 1, cy + 1); ++py)
      for (int px = std::max(0, cx - 1); px <= std::min(f.w - 1, cx + 1); ++px)
        nearest = std::min(nearest, f.depth[f.at(px, py)]);
    return z <= nearest + tol;
  };
  // A round-capped thick segment from p0 to p1 (pixels) with depths z0, z1.
  auto capsule = [&](const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, double z0, double z1, Ink ink) {
    const Eigen::Vector2d d = p1 - p0;
    const double dd = d.squaredNorm();
    const auto xs = pixel_span(std::min(p0.x(), p1.x()) - hw, std::max(p0.x(), p1.x()) + hw, f.w);
    const auto ys = pixel_span(std::min(p0.y(), p1.y()) - hw, std::max(p0.y(), p1.y()) + hw, f.h);
    for (int y = ys[0]; y <= ys[1]; ++y)
      for (int x = xs[0]; x <= xs[1]; ++x) {
        const Eigen::Vector2d c(x + 0.5, y + 0.5);
        const double u = dd > 0 ? std::clamp((c - p0).dot(d) / dd, 0.0, 1.0) : 0.0;
        if ((c - p0 - u * d).squaredNorm() > hw * hw) continue;
        const double z = z0 + u * (z1 - z0);
        const std::size_t i = f.at(x, y);
        if (z > f.depth[i] + footprint_tol || !(z < f.ink_depth[i])) continue;
        f.ink_depth[i] = static_cast<float>(z);
        f.ink[i] = ink;
      }
  };
  auto segment = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, Ink ink) {
    const Eigen::Vector2d pa = cam.project(a), pb = cam.project(b);
    const double za = cam.depth(a), zb = cam.depth(b);
    const int n = std::max(1, static_cast<int>(std::ceil((pb - pa).norm() / kLineStep)));
    int run = -1;  // first visible sample of the current run
    for (int k = 0; k <= n + 1; ++k) {
      const double t = static_cast<double>(k) / n;
      const Eigen::Vector2d p = pa + t * (pb - pa);
      const bool vis = k <= n && visible(p.x(), p.y(), za + t * (zb - za));
      if (vis && run < 0) run = k;
      if (!vis && run >= 0) {
        const double t0 = static_cast<double>(run) / n, t1 = static_cast<double>(k - 1) / n;
        capsule(pa + t0 * (pb - pa), pa + t1 * (pb - pa), za + t0 * (zb - za), za + t1 * (zb - za), ink);
        run = -1;
      }
    }
  };
  for (const FeatureLines::Line& line : lines.lines) {
    const Ink ink = line.kind == FeatureKind::Border ? kBorderInk : kCreaseInk;
    const Eigen::Index m = line.vertices.rows();
    if (m == 1) segment(line.vertices.row(0), line.vertices.row(0), ink);
    for (Eigen::Index i = 0; i + 1 < m; ++i) segment(line.vertices.row(i), line.vertices.row(i + 1), ink);
    if (line.closed && m > 2) segment(line.vertices.row(m - 1), line.vertices.row(0), ink);
  }
  // Junction dots go over every line; of two dots the nearer wins.
  const double r = opt.junction_radius * ss, ring = std::min(r, ss);
  for (Eigen::Index j = 0; r > 0 && j < lines.junctions.rows(); ++j) {
    const Eigen::Vector3d q = lines.junctions.row(j);
    const Eigen::Vector2d c = cam.project(q);
    const double z = cam.depth(q);
    if (!visible(c.x(), c.y(), z)) continue;
    const auto xs = pixel_span(c.x() - r, c.x() + r, f.w), ys = pixel_span(c.y() - r, c.y() + r, f.h);
    for (int y = ys[0]; y <= ys[1]; ++y)
      for (int x = xs[0]; x <= xs[1]; ++x) {
        const double d = (Eigen::Vector2d(x + 0.5, y + 0.5) - c).norm();
        const std::size_t i = f.at(x, y);
        const bool dot = f.ink[i] == kJunctionInk || f.ink[i] == kOutlineInk;
        if (d > r || (dot && !(z < f.ink_depth[i]))) continue;
        f.ink_depth[i] = static_cast<float>(z);
        f.ink[i] = d <= r - ring ? kJunctionInk : kOutlineInk;
      }
  }
}

// Splats leave pinholes where the random sampling is sparse, through which
// the background or a surface behind shows. A pixel at least `gap` behind
// 5 or more of its 8 neighbors takes their mean depth and shade (one pass,
// reading the unfilled frame).
void fill_pinholes(Frame& f, double gap, int threads) {
  // Found on the unfilled frame row by row, then written.
  std::vector<std::vector<std::pair<std::size_t, std::array<float, 2>>>> fills(static_cast<std::size_t>(f.h));
#pragma omp parallel for num_threads(thread_count(threads)) schedule(static)
  for (int y = 1; y < f.h - 1; ++y)
    for (int x = 1; x < f.w - 1; ++x) {
      const std::size_t i = f.at(x, y);
      const double limit = static_cast<double>(f.depth[i]) - gap;
      double z = 0, s = 0;
      int count = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::size_t j = f.at(x + dx, y + dy);
          if (j == i || !(f.depth[j] < limit)) continue;
          z += f.depth[j];
          s += f.shade[j];
          ++count;
        }
      if (count >= 5)
        fills[static_cast<std::size_t>(y)].push_back(
            {i, {static_cast<float>(z / count), static_cast<float>(s / count)}});
    }
  for (const auto& row : fills)
    for (const auto& [i, value] : row) {
      f.depth[i] = value[0];
      f.shade[i] = value[1];
    }
}

// The box filter of the supersampled frame into the picture.
Image resolve(const Frame& f, const RenderOptions& opt) {
  const int ss = opt.supersample;
  Image img;
  img.width = opt.width;
  img.height = opt.height;
  img.rgb.assign(3 * static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height), 0);
  const std::array<Rgb, 5> inks{opt.background, opt.crease, opt.border, opt.junction, opt.outline};
  const double count = ss * ss;
#pragma omp parallel for num_threads(thread_count(opt.threads)) schedule(static)
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      double sum[3] = {0, 0, 0};
      for (int sy = 0; sy < ss; ++sy)
        for (int sx = 0; sx < ss; ++sx) {
          const std::size_t i = f.at(x * ss + sx, y * ss + sy);
          if (f.ink[i] != kNoInk) {
            const Rgb& c = inks[f.ink[i]];
            sum[0] += c.r, sum[1] += c.g, sum[2] += c.b;
          } else if (f.depth[i] < kEmpty) {
            const double s = f.shade[i];
            sum[0] += s * opt.surface.r, sum[1] += s * opt.surface.g, sum[2] += s * opt.surface.b;
          } else {
            sum[0] += opt.background.r, sum[1] += opt.background.g, sum[2] += opt.background.b;
          }
        }
      std::uint8_t* out = &img.rgb[3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) + x)];
      for (int c = 0; c < 3; ++c)
        out[c] = static_cast<std::uint8_t>(std::lround(std::clamp(sum[c] / count, 0.0, 255.0)));
    }
  return img;
}

// Stage-entry checks of the lines.
void check_lines(const FeatureLines& lines) {
  for (const FeatureLines::Line& line : lines.lines)
    FEATLINE_CHECK(line.vertices.allFinite(), "render: feature line vertices must be finite");
  FEATLINE_CHECK(lines.junctions.allFinite(), "render: junctions must be finite");
}

// The depth tolerance of lines and dots (RenderOptions::depth_bias), length units.
double line_tolerance(const RenderOptions& opt, const Camera& cam, double spacing) {
  return opt.depth_bias * spacing + 2.0 / cam.scale;
}

}  // namespace

Image render_points(const Points& points, const Points& normals, const FeatureLines& lines, const RenderOptions& opt) {
  opt.validate();
  FEATLINE_CHECK(normals.rows() == 0 || normals.rows() == points.rows(),
                 "render_points: normals must have one row per point, or none");
  FEATLINE_CHECK(normals.allFinite(), "render_points: normals must be finite");
  check_lines(lines);
  const Camera cam = frame_camera(points, opt);
  double spacing = opt.spacing;
  if (spacing <= 0) spacing = estimate_spacing(points, opt.threads);
  if (!(spacing > 0) && points.rows() > 0)
    spacing = std::min(opt.width, opt.height) / cam.scale / std::sqrt(static_cast<double>(points.rows()));

  Frame f(cam, opt.supersample);
  const Camera& sc = f.cam;
  const double r = std::max(kMinSplat, opt.splat_radius * spacing * sc.scale);
  const bool shaded = normals.rows() > 0;

  const SegmentGrid segments(lines, sc, r);
  const double scale2 = sc.scale * sc.scale;
  const Eigen::Index n = points.rows();
  // Rows of a point's splat (the bounding square; none off the picture).
  auto splat_rows = [&](std::size_t i) {
    const Eigen::Vector2d c = sc.project(points.row(static_cast<Eigen::Index>(i)));
    const auto xs = pixel_span(c.x() - r, c.x() + r, f.w);
    return xs[0] <= xs[1] ? pixel_span(c.y() - r, c.y() + r, f.h) : std::array<int, 2>{1, 0};
  };
  const Bins bins = bin_rows(static_cast<std::size_t>(n), splat_rows, f.bands());

  // Every band draws its splats in point order; a splat is set up again in
  // each band it touches (most touch one), which keeps no per-point state.
#pragma omp parallel for num_threads(thread_count(opt.threads)) schedule(dynamic, 1)
  for (int b = 0; b < f.bands(); ++b) {
    const int row0 = b * kBandRows, row1 = std::min(f.h, row0 + kBandRows) - 1;
    for (std::size_t k = bins.offsets[static_cast<std::size_t>(b)]; k < bins.offsets[static_cast<std::size_t>(b) + 1];
         ++k) {
      const Eigen::Index id = bins.items[k];
      const Eigen::Vector3d p = points.row(id);
      const Eigen::Vector2d c = sc.project(p);
      const Clip clip = clip_at_lines(segments, p, c, r / sc.scale);
      if (clip.on_line) continue;
      // Depth and its gradient per pixel along the tangent plane (slope
      // clamped), brightness.
      const double z0 = sc.depth(p);
      double gx = 0, gy = 0;
      float shade = 1.0f;
      if (shaded) {
        const Eigen::Vector3d nv = normals.row(id);
        const double nr = nv.dot(sc.right), nu = nv.dot(sc.up), nt = nv.dot(sc.toward);
        const double tangential = std::sqrt(nr * nr + nu * nu);
        shade = static_cast<float>(lambert(nv, sc.toward, opt.ambient));
        // The plane n . x = const, solved for the depth -(x . toward).
        double factor = 0;
        if (tangential > kMaxSlope * std::abs(nt))
          factor = (nt < 0 ? -kMaxSlope : kMaxSlope) / tangential;
        else if (nt != 0)
          factor = 1 / nt;
        gx = nr * factor / sc.scale;
        gy = -nu * factor / sc.scale;
      }
      // The disc of radius r on the tangent plane, seen as an ellipse:
      // a dx^2 + 2 e dx dy + c dy^2 <= r^2 with (dx, dy) from the center.
      const double qa = 1 + gx * gx * scale2, qe = gx * gy * scale2, qc = 1 + gy * gy * scale2;
      const auto ys = pixel_span(c.y() - r, c.y() + r, f.h);
      for (int y = std::max(ys[0], row0); y <= std::min(ys[1], row1); ++y) {
        const double dy = y + 0.5 - c.y();
        const double half_b = qe * dy, disc = half_b * half_b - qa * (qc * dy * dy - r * r);
        if (disc < 0) continue;
        double lo = (-half_b - std::sqrt(disc)) / qa, hi = (-half_b + std::sqrt(disc)) / qa;
        bool empty = false;
        for (int j = 0; j < clip.count; ++j) {  // sx dx + sy dy + sd >= 0
          const double t = clip.sy[j] * dy + clip.sd[j];
          if (clip.sx[j] > 1e-12)
            lo = std::max(lo, -t / clip.sx[j]);
          else if (clip.sx[j] < -1e-12)
            hi = std::min(hi, -t / clip.sx[j]);
          else
            empty = empty || t < 0;
        }
        if (empty) continue;
        const auto xs = pixel_span(c.x() + lo, c.x() + hi, f.w);
        const double z_row = z0 + gy * dy;
        float* depth = &f.depth[f.at(0, y)];
        float* shades = &f.shade[f.at(0, y)];
        for (int x = xs[0]; x <= xs[1]; ++x) {
          const auto z = static_cast<float>(z_row + gx * (x + 0.5 - c.x()));
          if (z < depth[x]) {
            depth[x] = z;
            shades[x] = shade;
          }
        }
      }
    }
  }
  const double tol = line_tolerance(opt, cam, spacing);
  fill_pinholes(f, tol, opt.threads);
  draw_features(f, lines, opt, tol);
  return resolve(f, opt);
}

Image render_mesh(const Points& vertices, const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& faces,
                  const FeatureLines& lines, const RenderOptions& opt) {
  opt.validate();
  const Eigen::Index nv = vertices.rows(), nf = faces.rows();
  FEATLINE_CHECK(nf == 0 || (faces.minCoeff() >= 0 && faces.maxCoeff() < nv),
                 "render_mesh: face vertex id out of range");
  check_lines(lines);
  const Camera cam = frame_camera(vertices, opt);
  Frame f(cam, opt.supersample);
  const Camera& sc = f.cam;

  // Face normals (length: twice the area), then per corner the sum of the
  // normals at its vertex within smooth_angle of its face's, turned to agree.
  std::vector<Eigen::Vector3d> fn(static_cast<std::size_t>(nf));
  for (Eigen::Index t = 0; t < nf; ++t) {
    const Eigen::Vector3d a = vertices.row(faces(t, 0)), b = vertices.row(faces(t, 1)), c = vertices.row(faces(t, 2));
    fn[static_cast<std::size_t>(t)] = (b - a).cross(c - a);
  }
  std::vector<std::size_t> start(static_cast<std::size_t>(nv) + 1, 0);
  for (Eigen::Index t = 0; t < nf; ++t)
    for (int k = 0; k < 3; ++k) ++start[static_cast<std::size_t>(faces(t, k)) + 1];
  for (std::size_t v = 0; v < static_cast<std::size_t>(nv); ++v) start[v + 1] += start[v];
  std::vector<std::int32_t> around(start.back());
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (Eigen::Index t = 0; t < nf; ++t)
      for (int k = 0; k < 3; ++k) around[fill[static_cast<std::size_t>(faces(t, k))]++] = static_cast<std::int32_t>(t);
  }
  const double cos_smooth = std::cos(opt.smooth_angle * 3.14159265358979323846 / 180);
  std::vector<std::array<Eigen::Vector3d, 3>> corner(static_cast<std::size_t>(nf));
#pragma omp parallel for num_threads(thread_count(opt.threads)) schedule(static)
  for (Eigen::Index t = 0; t < nf; ++t) {
    const Eigen::Vector3d& own = fn[static_cast<std::size_t>(t)];
    const double own_len = own.norm();
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d sum = own;
      const std::size_t v = static_cast<std::size_t>(faces(t, k));
      for (std::size_t j = start[v]; opt.smooth_angle > 0 && own_len > 0 && j < start[v + 1]; ++j) {
        const Eigen::Vector3d& other = fn[static_cast<std::size_t>(around[j])];
        const double len = other.norm();
        if (around[j] == t || len == 0) continue;
        const double c = own.dot(other) / (own_len * len);
        if (std::abs(c) >= cos_smooth) sum += c < 0 ? -other : other;
      }
      corner[static_cast<std::size_t>(t)][static_cast<std::size_t>(k)] = sum;
    }
  }

  std::vector<Eigen::Vector3d> screen(static_cast<std::size_t>(nv));  // x, y, depth
#pragma omp parallel for num_threads(thread_count(opt.threads)) schedule(static)
  for (Eigen::Index v = 0; v < nv; ++v) {
    const Eigen::Vector3d p = vertices.row(v);
    const Eigen::Vector2d c = sc.project(p);
    screen[static_cast<std::size_t>(v)] = Eigen::Vector3d(c.x(), c.y(), sc.depth(p));
  }
  std::vector<std::array<int, 2>> rows(static_cast<std::size_t>(nf));
  for (Eigen::Index t = 0; t < nf; ++t) {
    const Eigen::Vector3d& a = screen[static_cast<std::size_t>(faces(t, 0))];
    const Eigen::Vector3d& b = screen[static_cast<std::size_t>(faces(t, 1))];
    const Eigen::Vector3d& c = screen[static_cast<std::size_t>(faces(t, 2))];
    const auto xs = pixel_span(std::min({a.x(), b.x(), c.x()}), std::max({a.x(), b.x(), c.x()}), f.w);
    const bool usable = fn[static_cast<std::size_t>(t)].squaredNorm() > 0 && xs[0] <= xs[1];
    rows[static_cast<std::size_t>(t)] =
        usable ? pixel_span(std::min({a.y(), b.y(), c.y()}), std::max({a.y(), b.y(), c.y()}), f.h)
               : std::array<int, 2>{1, 0};
  }
  const Bins bins = bin_rows(
      rows.size(), [&](std::size_t t) { return rows[t]; }, f.bands());

#pragma omp parallel for num_threads(thread_count(opt.threads)) schedule(dynamic, 1)
  for (int b = 0; b < f.bands(); ++b) {
    const int row0 = b * kBandRows, row1 = std::min(f.h, row0 + kBandRows) - 1;
    for (std::size_t k = bins.offsets[static_cast<std::size_t>(b)]; k < bins.offsets[static_cast<std::size_t>(b) + 1];
         ++k) {
      const std::size_t t = static_cast<std::size_t>(bins.items[k]);
      const Eigen::Index ti = static_cast<Eigen::Index>(t);
      const Eigen::Vector3d& pa = screen[static_cast<std::size_t>(faces(ti, 0))];
      const Eigen::Vector3d& pb = screen[static_cast<std::size_t>(faces(ti, 1))];
      const Eigen::Vector3d& pc = screen[static_cast<std::size_t>(faces(ti, 2))];
      const double area = (pb.x() - pa.x()) * (pc.y() - pa.y()) - (pb.y() - pa.y()) * (pc.x() - pa.x());
      if (std::abs(area) < 1e-12) continue;  // edge-on
      const auto xs = pixel_span(std::min({pa.x(), pb.x(), pc.x()}), std::max({pa.x(), pb.x(), pc.x()}), f.w);
      const auto ys = pixel_span(std::min({pa.y(), pb.y(), pc.y()}), std::max({pa.y(), pb.y(), pc.y()}), f.h);
      const double eps = -1e-9;
      for (int y = std::max(ys[0], row0); y <= std::min(ys[1], row1); ++y) {
        const double py = y + 0.5;
        for (int x = xs[0]; x <= xs[1]; ++x) {
          const double px = x + 0.5;
          // Barycentric weights of a, b, c.
          const double wa = ((pb.x() - px) * (pc.y() - py) - (pb.y() - py) * (pc.x() - px)) / area;
          const double wb = ((pc.x() - px) * (pa.y() - py) - (pc.y() - py) * (pa.x() - px)) / area;
          const double wc = 1 - wa - wb;
          if (wa < eps || wb < eps || wc < eps) continue;
          const float z = static_cast<float>(wa * pa.z() + wb * pb.z() + wc * pc.z());
          const std::size_t i = f.at(x, y);
          if (!(z < f.depth[i])) continue;
          const auto& cn = corner[t];
          f.depth[i] = z;
          f.shade[i] = static_cast<float>(lambert(wa * cn[0] + wb * cn[1] + wc * cn[2], sc.toward, opt.ambient));
        }
      }
    }
  }
  draw_features(f, lines, opt, line_tolerance(opt, cam, opt.spacing));
  return resolve(f, opt);
}

}  // namespace featline
