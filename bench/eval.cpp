// eval: the yardstick of detection and recovery on shapes with a known truth.
//
//   eval [--points N] [--noise a,b,...] [--seed S] [--threads T] [--tsv] [--dump DIR] MODEL...
//
// MODEL is a triangle mesh (OFF, PLY, OBJ, STL) or `shape:NAME` for an
// analytic shape of tests/support (shape:list prints the names). For each
// model and noise level it
// - samples N points uniformly by area (seeded; the same clean sample for
//   every noise level) and adds an isotropic Gaussian displacement whose
//   per-axis standard deviation is the given multiple of h, the clean
//   cloud's mean nearest-neighbour distance;
// - derives the truth from the mesh: edges whose faces meet at more than 30
//   degrees are creases, 15 to 30 degrees are ambiguous (neither required
//   nor counted as false), edges of one face are borders, vertices with three
//   or more crease edges are corners (coincident vertices are welded first);
// - runs extract_features with default options and measures:
//   * labels: crease points' precision (within 1 mu of a crease or an
//     ambiguous edge), recall (share of the true crease length with a crease
//     point within 1 mu) and F1; border points' F1 likewise;
//   * recovered crease lines (RecoveryResult::lines of the crease strips,
//     every vertex and segment): coverage (share of the true crease length
//     within 1.5 h of a line), precision (share of the line length within
//     1.5 h of a crease or ambiguous edge), and the RMS and 95th percentile
//     of the distance of every line vertex to the nearest such edge;
//   * recovered corners (split junctions count both corners): recall (share
//     of true corners with one within 1 mu) and precision;
//   * the crease points (for featureless shapes) and the time.
// mu is the clean cloud's mean density (FeatureResult::mean_density of the
// noise-free run), so the tolerances do not grow with the noise.
// Output: one markdown table row per model and noise level, then the means
// per noise level (--tsv: tab-separated key=value lines instead).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Geometry>

#include "featline/extract.h"
#include "featline/io.h"
#include "geometry/kdtree.h"
#include "metrics.h"
#include "shapes.h"

namespace {

using featline::Points;
using featline::testing::Segment;
using featline::testing::Shape;
using Vec3 = Eigen::Vector3d;

constexpr const char* kUsage =
    "usage: eval [--points N] [--noise a,b,...] [--seed S] [--threads T] [--no-auto] [--rings R] [--tau T]\n"
    "            [--bridge B] [--no-sheets] [--no-jumps] [--jump-gate D] [--jump-strong D]\n"
    "            [--branch-factor F] [--branch-rings R] [--rung-length L] [--delaunay] [--jump-stats] [--dump DIR] [--tsv] MODEL...\n"
    "  MODEL     a triangle mesh (OFF, PLY, OBJ, STL) or shape:NAME (shape:list for the names)\n"
    "  --points  points sampled per model (default 50000)\n"
    "  --noise   noise levels, per-axis standard deviation in units of h (default 0,0.2,0.5)\n"
    "  --seed    sampling seed (default 1); the noise uses seed + 1\n"
    "  --no-auto the fixed parameters (ExtractOptions::automatic off) instead of the noise's choice\n"
    "  --no-sheets  keep the edges between the sides of thin sheets (Tuning::separate_sheets off)\n"
    "  --no-jumps   crease candidates without the normal jumps (Tuning::normal_jumps off)\n"
    "  --jump-gate, --jump-strong  Tuning::jump_gate and jump_strong (degrees)\n"
    "  --branch-factor, --branch-rings, --rung-length  Tuning::branch_factor, branch_rings and rung_length\n"
    "  --delaunay   the Delaunay neighbor graph instead of kNN\n"
    "  --jump-stats per row, the normal jumps' quantiles (degrees) of the points within 0.5 mu of a true\n"
    "               crease, 0.5-1.5 mu from one and over 2 mu from every crease or ambiguous edge, and the\n"
    "               shares above 10, 15, 20 and 25 degrees\n"
    "  --tsv     tab-separated key=value lines instead of a markdown table\n"
    "  --rings, --tau, --bridge  fixed values of these automatic parameters\n"
    "  --dump    write every noisy cloud, its labels and its lines to DIR/MODEL_NOISE.{xyz,ply,obj}, the true\n"
    "            creases to DIR/MODEL_NOISE_truth.txt (a segment per line, 6 numbers) and the normal jumps\n"
    "            (radians, a point per line) to DIR/MODEL_NOISE_jump.txt\n";

struct Config {
  std::size_t points = 50000;
  std::vector<double> noise{0.0, 0.2, 0.5};
  std::uint64_t seed = 1;
  int threads = 0;
  bool tsv = false;
  bool automatic = true;
  bool sheets = true;
  bool jumps = true;
  bool delaunay = false;
  bool jump_stats = false;
  std::string dump;
  std::optional<int> rings, bridge;
  std::optional<double> tau, jump_gate, jump_strong, branch_factor, rung_length, branch_rings;
  std::vector<std::string> models;
};

// The truth of one model: required lines and the don't-care superset.
struct Truth {
  std::string name;
  Shape clean;                       // sampled points and required features
  std::vector<Segment> allowed;      // creases plus ambiguous edges
  std::vector<Vec3> allowed_corners; // corners counting ambiguous edges too
};

// --- analytic shapes ---------------------------------------------------------

using Generator = std::function<Shape(std::size_t, std::uint64_t)>;

const std::map<std::string, Generator>& analytic_shapes() {
  namespace t = featline::testing;
  static const std::map<std::string, Generator> shapes{
      {"cube", [](std::size_t n, std::uint64_t s) { return t::sample_cube_surface(n, s); }},
      {"cylinder", [](std::size_t n, std::uint64_t s) { return t::sample_closed_cylinder(n, s); }},
      {"sphere", [](std::size_t n, std::uint64_t s) { return t::sample_sphere(n, s); }},
      {"open-box", [](std::size_t n, std::uint64_t s) { return t::sample_open_box(n, s); }},
      {"plane-hole", [](std::size_t n, std::uint64_t s) { return t::sample_plane_with_hole(n, s); }},
      // Two large faces 1.5 spacings (about 1 mu) apart: a thin wall.
      {"slab", [](std::size_t n, std::uint64_t s) { return t::sample_slab(n, s, 1.5); }},
      // A plate 3 spacings (about 2 mu) thick.
      {"plate-2mu", [](std::size_t n, std::uint64_t s) { return t::sample_slab(n, s, 3.0); }},
      // A plate 4.5 spacings (about 3 mu) thick: its rim faces are that narrow,
      // the two creases of each that close.
      // A crease of 40 degrees (faces meeting at 140), shallow.
      {"wedge-40", [](std::size_t n, std::uint64_t s) { return t::sample_wedge(n, s, 140.0); }},
      // A hole of radius 4 spacings (about 3 mu) in a square: a small circular border.
      {"small-hole", [](std::size_t n, std::uint64_t s) {
         return t::sample_plane_with_hole(n, s, 0.0, 2.0, 4.0 * std::sqrt(4.0 / static_cast<double>(n)));
       }},
      // The cube with a density 10 times higher at x = +1 than at x = -1.
      {"cube-graded", [](std::size_t n, std::uint64_t s) { return t::sample_cube_graded(n, s, 10.0); }},
      // The cube sampled along rows 2 spacings apart, as a scanner.
      {"cube-rows", [](std::size_t n, std::uint64_t s) { return t::sample_cube_rows(n, s, 2.0); }},
      // Round fillets of radius 3 and 7 spacings (about 2 and 5 mu): no crease.
      {"fillet-2mu", [](std::size_t n, std::uint64_t s) { return t::sample_fillet(n, s, 3.0); }},
      {"fillet-5mu", [](std::size_t n, std::uint64_t s) { return t::sample_fillet(n, s, 7.0); }},
      {"narrow-face", [](std::size_t n, std::uint64_t s) { return t::sample_slab(n, s, 4.5); }},
  };
  return shapes;
}

// --- mesh truth --------------------------------------------------------------

// Coincident vertices merged (CAD exports repeat a vertex per patch), faces
// re-indexed, faces that collapse dropped.
featline::TriangleMesh weld(const featline::TriangleMesh& in) {
  std::map<std::tuple<double, double, double>, int> index;
  std::vector<int> remap(static_cast<std::size_t>(in.vertices.rows()));
  std::vector<Vec3> verts;
  for (Eigen::Index v = 0; v < in.vertices.rows(); ++v) {
    const auto key = std::make_tuple(in.vertices(v, 0), in.vertices(v, 1), in.vertices(v, 2));
    const auto [it, fresh] = index.emplace(key, static_cast<int>(verts.size()));
    if (fresh) verts.emplace_back(in.vertices.row(v).transpose());
    remap[static_cast<std::size_t>(v)] = it->second;
  }
  std::vector<Eigen::Vector3i> faces;
  for (Eigen::Index f = 0; f < in.faces.rows(); ++f) {
    Eigen::Vector3i t;
    for (int c = 0; c < 3; ++c) t[c] = remap[static_cast<std::size_t>(in.faces(f, c))];
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) faces.push_back(t);
  }
  featline::TriangleMesh out;
  out.vertices.resize(static_cast<Eigen::Index>(verts.size()), 3);
  for (std::size_t i = 0; i < verts.size(); ++i) out.vertices.row(static_cast<Eigen::Index>(i)) = verts[i].transpose();
  out.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t i = 0; i < faces.size(); ++i) out.faces.row(static_cast<Eigen::Index>(i)) = faces[i].transpose();
  return out;
}

// Seams: border edges that lie along another border edge of the mesh. CAD
// exports tessellate each patch on its own, so two patches that share a
// curve meet along border edges whose vertices differ (T-junctions) and
// lie a small gap apart; welding coincident vertices does not join them,
// and without this they would count as true borders that no point cloud
// can show (the gap is far below the sample spacing). A border edge is a
// seam when its points at 1/4, 1/2 and 3/4 lie within `tol` of border
// edges that share no vertex with it; across a seam the faces meet as
// across an interior edge, so its dihedral angle (against the face of the
// nearest such edge at its midpoint, orientation taken from the edges'
// directions as in sharp_edges) makes it a crease (above 30 degrees),
// ambiguous (15 to 30) or smooth.
struct Seams {
  std::vector<Segment> seams;               // border edges that are seams
  std::vector<Segment> creases, ambiguous;  // the seams by their angle
};

Seams find_seams(const featline::TriangleMesh& mesh, double tol) {
  struct Border {
    int a, b;     // in the face's order
    Vec3 normal;  // of its face
  };
  std::map<std::pair<int, int>, std::vector<std::pair<Eigen::Index, int>>> uses;  // edge -> (face, first vertex)
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = mesh.faces(f, c), b = mesh.faces(f, (c + 1) % 3);
      uses[{std::min(a, b), std::max(a, b)}].push_back({f, a});
    }
  const auto point = [&](int v) -> Vec3 { return mesh.vertices.row(v).transpose(); };
  std::vector<Border> border;
  for (const auto& [key, u] : uses) {
    if (u.size() != 1) continue;
    const Eigen::Index f = u[0].first;
    const Vec3 p0 = point(mesh.faces(f, 0)), e1 = point(mesh.faces(f, 1)) - p0, e2 = point(mesh.faces(f, 2)) - p0;
    const Vec3 n = e1.cross(e2);
    const int a = u[0].second, b = a == key.first ? key.second : key.first;
    border.push_back({a, b, n.norm() > 0 ? Vec3(n.normalized()) : Vec3(Vec3::Zero())});
  }
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const double cos30 = std::cos(30.0 * kDeg), cos15 = std::cos(15.0 * kDeg);
  Seams out;
  for (std::size_t i = 0; i < border.size(); ++i) {
    const Border& e = border[i];
    const Segment si{point(e.a), point(e.b)};
    bool seam = true;
    std::size_t mid_other = border.size();
    for (const double t : {0.25, 0.5, 0.75}) {
      const Vec3 q = si.a + t * (si.b - si.a);
      double best = std::numeric_limits<double>::infinity();
      std::size_t arg = border.size();
      for (std::size_t j = 0; j < border.size(); ++j) {
        const Border& o = border[j];
        if (j == i || o.a == e.a || o.a == e.b || o.b == e.a || o.b == e.b) continue;
        const double d = featline::testing::point_segment_distance(q, Segment{point(o.a), point(o.b)});
        if (d < best) best = d, arg = j;
      }
      if (!(best <= tol)) {
        seam = false;
        break;
      }
      if (t == 0.5) mid_other = arg;
    }
    if (!seam) continue;
    out.seams.push_back(si);
    const Border& o = border[mid_other];
    // Consistently oriented faces run a shared edge in opposite directions.
    const bool same = (point(e.b) - point(e.a)).dot(point(o.b) - point(o.a)) > 0;
    const double c = e.normal.dot(same ? Vec3(-o.normal) : o.normal);
    if (c < cos30) out.creases.push_back(si);
    else if (c < cos15) out.ambiguous.push_back(si);
  }
  return out;
}

bool same_segment(const Segment& x, const Segment& y) {
  return (x.a == y.a && x.b == y.b) || (x.a == y.b && x.b == y.a);
}

// Median edge length of the mesh's faces.
double median_edge_length(const featline::TriangleMesh& mesh) {
  std::vector<double> len;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    for (int c = 0; c < 3; ++c)
      len.push_back((mesh.vertices.row(mesh.faces(f, c)) - mesh.vertices.row(mesh.faces(f, (c + 1) % 3))).norm());
  if (len.empty()) return 0.0;
  std::nth_element(len.begin(), len.begin() + static_cast<std::ptrdiff_t>(len.size() / 2), len.end());
  return len[len.size() / 2];
}

std::string base_name(const std::string& path) {
  std::string s = path.substr(path.find_last_of('/') + 1);
  return s.substr(0, s.find_last_of('.'));
}

Truth make_truth(const std::string& model, const Config& c) {
  Truth t;
  if (model.rfind("shape:", 0) == 0) {
    t.name = model.substr(6);
    const auto it = analytic_shapes().find(t.name);
    if (it == analytic_shapes().end()) throw std::invalid_argument("unknown shape '" + t.name + "' (try shape:list)");
    t.clean = it->second(c.points, c.seed);
    t.allowed = t.clean.creases;
    t.allowed_corners = t.clean.corners;
    return t;
  }
  t.name = base_name(model);
  const featline::TriangleMesh mesh = weld(featline::read_triangle_mesh(model));
  t.clean = featline::testing::sample_mesh(mesh, c.points, c.seed, 0.0, 30.0);
  const featline::testing::MeshFeatures loose = featline::testing::sharp_edges(mesh, 15.0);
  t.allowed = loose.creases;
  t.allowed_corners = loose.corners;
  // Seams between patches are no borders; sharp ones are creases. The gap
  // tolerance: a tenth of the median edge length.
  if (!t.clean.borders.empty()) {
    const Seams sm = find_seams(mesh, 0.1 * median_edge_length(mesh));
    const auto is_seam = [&](const Segment& b) {
      return std::any_of(sm.seams.begin(), sm.seams.end(), [&](const Segment& x) { return same_segment(x, b); });
    };
    t.clean.borders.erase(std::remove_if(t.clean.borders.begin(), t.clean.borders.end(), is_seam),
                          t.clean.borders.end());
    t.clean.creases.insert(t.clean.creases.end(), sm.creases.begin(), sm.creases.end());
    t.allowed.insert(t.allowed.end(), sm.creases.begin(), sm.creases.end());
    t.allowed.insert(t.allowed.end(), sm.ambiguous.begin(), sm.ambiguous.end());
  }
  return t;
}

// --- measures ----------------------------------------------------------------

double nearest_segment_distance(const Vec3& p, const std::vector<Segment>& segs) {
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& s : segs) best = std::min(best, featline::testing::point_segment_distance(p, s));
  return best;
}

// Points every `step` (at most) along the crease lines, their vertices included.
Points densify(const std::vector<Points>& lines, const std::vector<bool>& closed, double step) {
  std::vector<Vec3> out;
  for (std::size_t l = 0; l < lines.size(); ++l) {
    const Points& L = lines[l];
    const Eigen::Index m = L.rows();
    const Eigen::Index segs = closed[l] && m > 2 ? m : m - 1;
    if (m == 1) out.emplace_back(L.row(0).transpose());
    for (Eigen::Index i = 0; i < segs; ++i) {
      const Vec3 a = L.row(i).transpose(), b = L.row((i + 1) % m).transpose();
      const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
      for (int k = 0; k < pieces; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / pieces));
      if (i + 1 == segs && !(closed[l] && m > 2)) out.push_back(b);
    }
  }
  Points p(static_cast<Eigen::Index>(out.size()), 3);
  for (std::size_t i = 0; i < out.size(); ++i) p.row(static_cast<Eigen::Index>(i)) = out[i].transpose();
  return p;
}

struct Row {
  std::string model;
  double noise = 0;
  std::size_t points = 0;
  double h = 0, mu = 0;
  double label_p = 0, label_r = 0, label_f1 = 0;
  double border_f1 = -1;  // -1: no borders, none found
  double border_p = -1, border_r = -1;
  double line_cov = 0, line_prec = 0, line_rms = 0, line_p95 = 0;  // in h
  std::size_t line_vertices = 0;
  double detected_rms = 0;  // in h, the strips' detected points
  double corner_r = -1, corner_p = -1;  // -1: undefined
  std::size_t true_corners = 0, corners = 0;
  std::size_t crease_points = 0;
  std::size_t sheet_cut = 0;
  double seconds = 0;
};

double f1(double p, double r) { return p + r > 0 ? 2 * p * r / (p + r) : 0.0; }

Row measure(const Truth& t, const Points& pts, const featline::FeatureResult& res, double h, double mu) {
  namespace ft = featline::testing;
  Row r;
  r.points = static_cast<std::size_t>(pts.rows());
  r.h = h;
  r.mu = mu;
  const std::uint8_t crease_mask = featline::kLabelCrease | featline::kLabelJunction | featline::kLabelEnd;
  std::vector<bool> crease(res.labels.size()), border(res.labels.size());
  for (std::size_t i = 0; i < res.labels.size(); ++i) {
    crease[i] = (res.labels[i] & crease_mask) != 0;
    border[i] = (res.labels[i] & featline::kLabelBorder) != 0;
    r.crease_points += crease[i] ? 1 : 0;
  }
  // Labels at 1 mu.
  r.label_p = ft::line_quality(pts, crease, t.allowed, mu).precision;
  r.label_r = ft::line_quality(pts, crease, t.clean.creases, mu).recall;
  if (t.clean.creases.empty()) r.label_r = 1.0;
  r.label_f1 = f1(r.label_p, r.label_r);
  const std::size_t nb = static_cast<std::size_t>(std::count(border.begin(), border.end(), true));
  if (!t.clean.borders.empty() || nb > 0) {
    const ft::LineQuality b = ft::line_quality(pts, border, t.clean.borders, mu);
    r.border_f1 = t.clean.borders.empty() ? 0.0 : b.f1;
    r.border_p = b.precision;
    r.border_r = b.recall;
  }
  // Recovered crease lines at 1.5 h.
  std::vector<Points> lines;
  std::vector<bool> closed;
  for (std::size_t s = 0; s < res.strips.size(); ++s) {
    if (res.strips[s].kind != featline::FeatureKind::Crease) continue;
    lines.push_back(res.recovered ? res.recovery.lines[s] : Points());
    closed.push_back(res.strips[s].closed);
  }
  const double tol = 1.5 * h;
  const Points dense = densify(lines, closed, tol / 4);
  const std::vector<bool> all(static_cast<std::size_t>(dense.rows()), true);
  r.line_cov = t.clean.creases.empty() ? 1.0 : ft::line_quality(dense, all, t.clean.creases, tol).recall;
  r.line_prec = ft::line_quality(dense, all, t.allowed, tol).precision;
  std::vector<double> d;
  for (const Points& L : lines)
    for (Eigen::Index i = 0; i < L.rows(); ++i)
      d.push_back(nearest_segment_distance(L.row(i).transpose(), t.allowed) / h);
  r.line_vertices = d.size();
  {
    // The same measure on the detected points of the crease strips.
    double ss = 0;
    std::size_t m = 0;
    for (const featline::Strip& st : res.strips) {
      if (st.kind != featline::FeatureKind::Crease) continue;
      for (std::int32_t v : st.vertices) {
        const double x = nearest_segment_distance(pts.row(v).transpose(), t.allowed) / h;
        ss += x * x;
        ++m;
      }
    }
    r.detected_rms = t.allowed.empty() && m ? -1.0 : m ? std::sqrt(ss / static_cast<double>(m)) : 0.0;
  }
  if (t.allowed.empty() && !d.empty()) {
    r.line_rms = r.line_p95 = -1;  // lines on a shape without creases: no distance to measure
  } else if (!d.empty()) {
    double ss = 0;
    for (double x : d) ss += x * x;
    r.line_rms = std::sqrt(ss / static_cast<double>(d.size()));
    std::sort(d.begin(), d.end());
    r.line_p95 = d[std::min(d.size() - 1, static_cast<std::size_t>(0.95 * static_cast<double>(d.size())))];
  }
  // Recovered corners at 1 mu.
  std::vector<Vec3> found;
  if (res.recovered)
    for (std::size_t j = 0; j < res.recovery.corners.size(); ++j) {
      const auto& split = res.recovery.split_corners[j];
      if (split.empty()) found.push_back(res.recovery.corners[j]);
      else found.insert(found.end(), split.begin(), split.end());
    }
  r.sheet_cut = res.sheet_edges_cut;
  r.true_corners = t.clean.corners.size();
  r.corners = found.size();
  auto near_any = [&](const Vec3& p, const std::vector<Vec3>& set) {
    for (const Vec3& q : set)
      if ((p - q).norm() <= mu) return true;
    return false;
  };
  if (!t.clean.corners.empty()) {
    std::size_t hit = 0;
    for (const Vec3& c : t.clean.corners) hit += near_any(c, found) ? 1 : 0;
    r.corner_r = static_cast<double>(hit) / static_cast<double>(t.clean.corners.size());
  }
  if (!found.empty()) {
    std::size_t good = 0;
    for (const Vec3& c : found) good += near_any(c, t.allowed_corners) ? 1 : 0;
    r.corner_p = static_cast<double>(good) / static_cast<double>(found.size());
  }
  return r;
}

// --- output ------------------------------------------------------------------


std::string fmt(double v, int digits = 2) {
  if (v < 0) return "-";
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

// --jump-stats: the normal jumps (FeatureResult::normal_jump, degrees) by
// distance to the truth: within 0.5 mu of a true crease ("near"), 0.5-1.5 mu
// from one ("band"), over 2 mu from every crease and ambiguous edge ("far").
void jump_stats(const Truth& t, const Points& pts, const featline::FeatureResult& res, double mu) {
  if (res.normal_jump.size() != pts.rows()) {
    std::cout << "  jumps: none (the normal jumps are off)\n";
    return;
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> by_class[3];
  for (Eigen::Index i = 0; i < pts.rows(); ++i) {
    const Vec3 p = pts.row(i).transpose();
    const double d_true = t.clean.creases.empty() ? kInf : nearest_segment_distance(p, t.clean.creases);
    const double d_any = t.allowed.empty() ? kInf : nearest_segment_distance(p, t.allowed);
    const double deg = res.normal_jump[i] * 180.0 / 3.14159265358979323846;
    if (d_true < 0.5 * mu) by_class[0].push_back(deg);
    else if (d_true < 1.5 * mu) by_class[1].push_back(deg);
    else if (d_any > 2 * mu) by_class[2].push_back(deg);
  }
  const char* names[3] = {"near", "band", "far"};
  const double above[4] = {10, 15, 20, 25};
  std::cout << "  jumps";
  for (int c = 0; c < 3; ++c) {
    std::vector<double>& v = by_class[c];
    std::sort(v.begin(), v.end());
    const auto quantile = [&](double f) {
      return v.empty() ? -1.0 : v[std::min(v.size() - 1, static_cast<std::size_t>(f * static_cast<double>(v.size())))];
    };
    std::cout << " | " << names[c] << " n=" << v.size() << " p10/50/90=" << fmt(quantile(0.1), 1) << '/'
              << fmt(quantile(0.5), 1) << '/' << fmt(quantile(0.9), 1) << " >10,15,20,25:";
    for (double th : above) {
      const auto over = std::count_if(v.begin(), v.end(), [&](double x) { return x > th; });
      std::cout << ' ' << fmt(v.empty() ? 0.0 : static_cast<double>(over) / static_cast<double>(v.size()), 3);
    }
  }
  std::cout << '\n';
}

void print_header() {
  std::cout << "| model | points | noise (h) | labels P / R / F1 | border F1 | lines coverage / precision | "
               "line vertices RMS / p95 (h) | corners R / P (found / true) | crease points | time (s) |\n"
               "|---|---|---|---|---|---|---|---|---|---|\n";
}

void print_row(const Row& r) {
  std::cout << "| " << r.model << " | " << r.points << " | " << fmt(r.noise, 1) << " | " << fmt(r.label_p) << " / "
            << fmt(r.label_r) << " / " << fmt(r.label_f1) << " | " << fmt(r.border_f1) << " | " << fmt(r.line_cov)
            << " / " << fmt(r.line_prec) << " | " << fmt(r.line_rms) << " / " << fmt(r.line_p95) << " | "
            << fmt(r.corner_r) << " / " << fmt(r.corner_p) << " (" << r.corners << " / " << r.true_corners << ") | "
            << r.crease_points << " | " << fmt(r.seconds) << " |\n";
}

void print_tsv(const Row& r) {
  std::cout << "model=" << r.model << "\tpoints=" << r.points << "\tnoise_h=" << r.noise << "\th=" << r.h
            << "\tmu=" << r.mu << "\tlabel_p=" << r.label_p << "\tlabel_r=" << r.label_r << "\tlabel_f1=" << r.label_f1
            << "\tborder_f1=" << r.border_f1 << "\tborder_p=" << r.border_p << "\tborder_r=" << r.border_r << "\tline_cov=" << r.line_cov << "\tline_prec=" << r.line_prec
            << "\tline_rms_h=" << r.line_rms << "\tline_p95_h=" << r.line_p95 << "\tdetected_rms_h=" << r.detected_rms << "\tline_vertices=" << r.line_vertices
            << "\tcorner_r=" << r.corner_r << "\tcorner_p=" << r.corner_p << "\tcorners=" << r.corners
            << "\ttrue_corners=" << r.true_corners << "\tcrease_points=" << r.crease_points << "\tsheet_cut=" << r.sheet_cut << "\tseconds=" << r.seconds
            << '\n';
}

double total_length(const std::vector<Segment>& segs) {
  double sum = 0;
  for (const Segment& s : segs) sum += (s.b - s.a).norm();
  return sum;
}

void print_truth(const Truth& t, double h) {
  std::vector<double> len;
  for (const Segment& s : t.clean.creases) len.push_back((s.b - s.a).norm() / h);
  std::sort(len.begin(), len.end());
  std::cout << "truth=" << t.name << "\th=" << h << "\tcrease_segments=" << len.size()
            << "\tcrease_length_h=" << total_length(t.clean.creases) / h
            << "\tmedian_segment_h=" << (len.empty() ? 0.0 : len[len.size() / 2])
            << "\tambiguous_segments=" << t.allowed.size() - t.clean.creases.size()
            << "\tborder_length_h=" << total_length(t.clean.borders) / h << "\tcorners=" << t.clean.corners.size()
            << '\n';
}

// Means over the models at each noise level; undefined entries left out.
void print_means(const std::vector<Row>& rows, const std::vector<double>& noise) {
  std::cout << "\n| noise (h) | models | labels F1 | lines coverage / precision | worst lines (model) | "
               "corners R / P | worst label F1 (model) |\n|---|---|---|---|---|---|---|\n";
  for (double nz : noise) {
    double f = 0, cov = 0, prec = 0, cr = 0, cp = 0;
    int n = 0, ncr = 0, ncp = 0;
    const Row* worst_line = nullptr;
    const Row* worst_label = nullptr;
    for (const Row& r : rows) {
      if (r.noise != nz) continue;
      ++n;
      f += r.label_f1;
      cov += r.line_cov;
      prec += r.line_prec;
      if (r.corner_r >= 0) cr += r.corner_r, ++ncr;
      if (r.corner_p >= 0) cp += r.corner_p, ++ncp;
      if (!worst_line || std::min(r.line_cov, r.line_prec) < std::min(worst_line->line_cov, worst_line->line_prec))
        worst_line = &r;
      if (!worst_label || r.label_f1 < worst_label->label_f1) worst_label = &r;
    }
    if (n == 0) continue;
    std::cout << "| " << fmt(nz, 1) << " | " << n << " | " << fmt(f / n) << " | " << fmt(cov / n) << " / "
              << fmt(prec / n) << " | " << fmt(worst_line->line_cov) << " / " << fmt(worst_line->line_prec) << " ("
              << worst_line->model << ") | " << (ncr ? fmt(cr / ncr) : "-") << " / " << (ncp ? fmt(cp / ncp) : "-")
              << " | " << fmt(worst_label->label_f1) << " (" << worst_label->model << ") |\n";
  }
}

// --- driver ------------------------------------------------------------------

std::vector<double> parse_list(const std::string& s) {
  std::vector<double> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !(v >= 0)) throw std::invalid_argument("--noise: bad value '" + item + "'");
    out.push_back(v);
  }
  if (out.empty()) throw std::invalid_argument("--noise: no values");
  return out;
}

Config parse(int argc, char** argv) {
  Config c;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      std::exit(0);
    } else if (a == "--points") {
      c.points = static_cast<std::size_t>(std::stoull(value()));
    } else if (a == "--noise") {
      c.noise = parse_list(value());
    } else if (a == "--seed") {
      c.seed = std::stoull(value());
    } else if (a == "--threads") {
      c.threads = std::stoi(value());
    } else if (a == "--no-sheets") {
      c.sheets = false;
    } else if (a == "--no-jumps") {
      c.jumps = false;
    } else if (a == "--jump-gate") {
      c.jump_gate = std::stod(value());
    } else if (a == "--jump-strong") {
      c.jump_strong = std::stod(value());
    } else if (a == "--branch-factor") {
      c.branch_factor = std::stod(value());
    } else if (a == "--branch-rings") {
      c.branch_rings = std::stod(value());
    } else if (a == "--rung-length") {
      c.rung_length = std::stod(value());
    } else if (a == "--delaunay") {
      c.delaunay = true;
    } else if (a == "--jump-stats") {
      c.jump_stats = true;
    } else if (a == "--no-auto") {
      c.automatic = false;
    } else if (a == "--tsv") {
      c.tsv = true;
    } else if (a == "--rings") {
      c.rings = std::stoi(value());
    } else if (a == "--tau") {
      c.tau = std::stod(value());
    } else if (a == "--bridge") {
      c.bridge = std::stoi(value());
    } else if (a == "--dump") {
      c.dump = value();
    } else if (a.rfind("--", 0) == 0) {
      throw std::invalid_argument("unknown option '" + a + "'");
    } else if (a == "shape:list") {
      for (const auto& [name, gen] : analytic_shapes()) std::cout << "shape:" << name << '\n';
      std::exit(0);
    } else {
      c.models.push_back(a);
    }
  }
  if (c.models.empty()) throw std::invalid_argument("no MODEL given");
  if (c.points < 100) throw std::invalid_argument("--points must be at least 100");
  return c;
}

int run(int argc, char** argv) {
  const Config c = parse(argc, argv);
  featline::ExtractOptions opt;
  if (c.threads > 0) opt.threads = c.threads;
  opt.automatic = c.automatic;
  opt.tuning.separate_sheets = c.sheets;
  opt.tuning.normal_jumps = c.jumps;
  opt.tuning.jump_gate = c.jump_gate;
  opt.tuning.jump_strong = c.jump_strong;
  opt.tuning.branch_factor = c.branch_factor;
  opt.tuning.rung_length = c.rung_length;
  opt.tuning.branch_rings = c.branch_rings;
  if (c.delaunay) opt.graph = featline::GraphKind::Delaunay;
  opt.rings = c.rings;
  opt.tau = c.tau;
  opt.tuning.bridge_hops = c.bridge;
  std::vector<Row> rows;
  if (!c.tsv) print_header();
  for (const std::string& model : c.models) {
    const Truth t = make_truth(model, c);
    const Points& clean = t.clean.cloud.points;
    const double h = featline::testing::mean_nn_spacing(clean);
    if (c.tsv) print_truth(t, h);
    double mu = 0;
    for (double nz : c.noise) {
      featline::PointCloud cloud;
      cloud.points = clean;
      featline::testing::Rng rng(c.seed + 1);
      for (Eigen::Index i = 0; i < cloud.points.rows(); ++i)
        for (int d = 0; d < 3; ++d) cloud.points(i, d) += nz * h * rng.normal();
      // The tolerances' unit: the clean cloud's mean density (from the
      // noise-free row when it comes first, else from a run of its own).
      if (mu == 0 && nz != 0) mu = featline::extract_features(t.clean.cloud, opt).mean_density;
      const auto t0 = std::chrono::steady_clock::now();
      const featline::FeatureResult res = featline::extract_features(cloud, opt);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (mu == 0) mu = res.mean_density;
      if (!c.dump.empty()) {
        std::ostringstream stem;
        stem << c.dump << '/' << t.name << '_' << nz;
        featline::write_file_atomically(stem.str() + ".xyz", [&](std::ostream& os) {
          os << std::setprecision(17);
          for (Eigen::Index i = 0; i < cloud.points.rows(); ++i)
            os << cloud.points(i, 0) << ' ' << cloud.points(i, 1) << ' ' << cloud.points(i, 2) << '\n';
        });
        featline::write_labels_ply(stem.str() + ".ply", cloud, res);
        if (res.normal_jump.size() > 0)
          featline::write_file_atomically(stem.str() + "_jump.txt", [&](std::ostream& os) {
            for (Eigen::Index i = 0; i < res.normal_jump.size(); ++i) os << res.normal_jump[i] << '\n';
          });
        featline::write_file_atomically(stem.str() + "_truth.txt", [&](std::ostream& os) {
          os << std::setprecision(17);
          for (const auto& sg : t.clean.creases)
            os << sg.a.x() << ' ' << sg.a.y() << ' ' << sg.a.z() << ' ' << sg.b.x() << ' ' << sg.b.y() << ' ' << sg.b.z()
               << '\n';
        });
        featline::write_lines(stem.str() + ".obj", cloud, res);
      }
      if (c.jump_stats) jump_stats(t, cloud.points, res, mu);
      Row r = measure(t, cloud.points, res, h, mu);
      r.model = t.name;
      r.noise = nz;
      r.seconds = secs;
      if (c.tsv) print_tsv(r);
      else print_row(r);
      std::cout.flush();
      rows.push_back(r);
    }
  }
  if (!c.tsv) print_means(rows, c.noise);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const featline::IoError& e) {
    std::cerr << "eval: error: " << e.what() << '\n';
    return 3;
  } catch (const std::invalid_argument& e) {
    std::cerr << "eval: error: " << e.what() << '\n' << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "eval: error: " << e.what() << '\n';
    return 1;
  }
}
