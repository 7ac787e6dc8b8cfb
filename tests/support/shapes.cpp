#include "shapes.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

namespace featline::testing {

namespace {

constexpr double kPi = 3.14159265358979323846;

using Vec3 = Eigen::Vector3d;

/// Collects samples and applies the noise; keeps the draw order fixed
/// (noise variates are drawn even when noise is 0, so that clouds of
/// different noise levels share their base positions).
class CloudBuilder {
 public:
  CloudBuilder(std::size_t n, double area, double noise, const SampleOptions& opt)
      : opt_(opt), noise_(noise) {
    shape_.area = area;
    shape_.spacing = n > 0 ? std::sqrt(area / static_cast<double>(n)) : 0.0;
    shape_.cloud.points.resize(static_cast<Eigen::Index>(n), 3);
    if (opt.normals) shape_.cloud.normals.resize(static_cast<Eigen::Index>(n), 3);
  }

  double spacing() const { return shape_.spacing; }

  void set(std::size_t i, Rng& rng, const Vec3& p, const Vec3& normal) {
    Vec3 q = p;
    const double sigma = noise_ * shape_.spacing;
    if (opt_.noise_model == NoiseModel::AlongNormal) {
      q += sigma * rng.normal() * normal;
    } else {
      const double dx = rng.normal();
      const double dy = rng.normal();
      const double dz = rng.normal();
      q += sigma * Vec3(dx, dy, dz);
    }
    const auto row = static_cast<Eigen::Index>(i);
    shape_.cloud.points.row(row) = q.transpose();
    if (opt_.normals) shape_.cloud.normals.row(row) = normal.transpose();
  }

  Shape& shape() { return shape_; }

 private:
  Shape shape_;
  SampleOptions opt_;
  double noise_;
};

/// A flat parallelogram o + s u + t v, s, t in [0, 1).
struct Rect {
  Vec3 o, u, v, normal;
  double area() const { return u.cross(v).norm(); }
  Vec3 sample(Rng& rng) const {
    const double s = rng.uniform();
    const double t = rng.uniform();
    return o + s * u + t * v;
  }
};

/// Index of the patch containing the cumulative-area position x * total.
std::size_t pick(const std::vector<double>& cumulative, Rng& rng) {
  const double x = rng.uniform() * cumulative.back();
  const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), x);
  const auto k = static_cast<std::size_t>(it - cumulative.begin());
  return std::min(k, cumulative.size() - 1);
}

std::vector<double> cumulative_areas(const std::vector<Rect>& rects) {
  std::vector<double> c;
  double sum = 0.0;
  for (const Rect& r : rects) {
    sum += r.area();
    c.push_back(sum);
  }
  return c;
}

Shape sample_rects(const std::vector<Rect>& rects, std::size_t n, std::uint64_t seed,
                   double noise, const SampleOptions& opt) {
  const std::vector<double> cum = cumulative_areas(rects);
  CloudBuilder b(n, cum.back(), noise, opt);
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const Rect& r = rects[pick(cum, rng)];
    const Vec3 p = r.sample(rng);
    b.set(i, rng, p, r.normal);
  }
  return std::move(b.shape());
}

void add_circle(std::vector<Segment>& out, const Vec3& center, double radius, double spacing) {
  const int m = circle_segments(radius, spacing);
  auto at = [&](int j) {
    const double a = 2.0 * kPi * static_cast<double>(j % m) / static_cast<double>(m);
    return Vec3(center.x() + radius * std::cos(a), center.y() + radius * std::sin(a), center.z());
  };
  for (int j = 0; j < m; ++j) out.push_back({at(j), at(j + 1)});
}

/// Point uniform on the disc of the given radius around the origin of the xy-plane.
Eigen::Vector2d disc_point(Rng& rng, double radius) {
  const double r = radius * std::sqrt(rng.uniform());
  const double a = 2.0 * kPi * rng.uniform();
  return {r * std::cos(a), r * std::sin(a)};
}

void check_n(std::size_t n) {
  if (n == 0) throw std::invalid_argument("shapes: n must be positive");
}

/// The 8 vertices and 12 edges of the cube of edge `e` centered at the origin.
std::vector<Vec3> cube_vertices(double e) {
  std::vector<Vec3> v;
  const double h = e / 2.0;
  for (int i = 0; i < 8; ++i) v.emplace_back((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? h : -h);
  return v;
}

std::vector<Segment> cube_edges(double e) {
  const std::vector<Vec3> v = cube_vertices(e);
  std::vector<Segment> s;
  for (int i = 0; i < 8; ++i)
    for (int bit = 1; bit < 8; bit <<= 1)
      if (!(i & bit)) s.push_back({v[i], v[i | bit]});
  return s;
}

/// The 6 faces of the centered cube of edge e, outward normals; the +z face last.
std::vector<Rect> cube_faces(double e) {
  const double h = e / 2.0;
  std::vector<Rect> f;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      if (axis == 2 && sgn == 1) continue;
      Vec3 nrm = Vec3::Zero();
      nrm[axis] = sgn;
      const int a1 = (axis + 1) % 3;
      const int a2 = (axis + 2) % 3;
      Vec3 o = Vec3::Constant(-h);
      o[axis] = sgn * h;
      Vec3 u = Vec3::Zero();
      u[a1] = e;
      Vec3 v = Vec3::Zero();
      v[a2] = e;
      f.push_back({o, u, v, nrm});
    }
  }
  f.push_back({Vec3(-h, -h, h), Vec3(e, 0, 0), Vec3(0, e, 0), Vec3(0, 0, 1)});
  return f;
}

}  // namespace

double Rng::uniform() {
  return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0);  // 2^-53
}

std::uint64_t Rng::index(std::uint64_t n) {
  if (n == 0) throw std::invalid_argument("Rng::index: n must be positive");
  const std::uint64_t max = ~std::uint64_t{0};
  const std::uint64_t limit = max - (max % n + 1) % n;  // accept x <= limit
  std::uint64_t x = engine_();
  while (x > limit) x = engine_();
  return x % n;
}

double Rng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u, v, s;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

Eigen::Vector3d Rng::unit_vector() {
  const double z = 2.0 * uniform() - 1.0;
  const double a = 2.0 * kPi * uniform();
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(a), r * std::sin(a), z};
}

int circle_segments(double radius, double spacing) {
  if (!(spacing > 0.0)) return 64;
  const double m = std::ceil(2.0 * kPi * radius / (0.5 * spacing));
  return std::max(64, static_cast<int>(std::min(m, 1e7)));
}

Shape sample_plane(std::size_t n, std::uint64_t seed, double noise, double size,
                   const SampleOptions& opt) {
  check_n(n);
  const double h = size / 2.0;
  Shape s = sample_rects({{Vec3(-h, -h, 0), Vec3(size, 0, 0), Vec3(0, size, 0), Vec3(0, 0, 1)}}, n,
                         seed, noise, opt);
  const Vec3 c00(-h, -h, 0), c10(h, -h, 0), c11(h, h, 0), c01(-h, h, 0);
  s.borders = {{c00, c10}, {c10, c11}, {c11, c01}, {c01, c00}};
  return s;
}

Shape sample_disc(std::size_t n, std::uint64_t seed, double noise, double radius,
                  const SampleOptions& opt) {
  check_n(n);
  CloudBuilder b(n, kPi * radius * radius, noise, opt);
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d q = disc_point(rng, radius);
    b.set(i, rng, Vec3(q.x(), q.y(), 0.0), Vec3(0, 0, 1));
  }
  Shape s = std::move(b.shape());
  add_circle(s.borders, Vec3::Zero(), radius, s.spacing);
  return s;
}

Shape sample_half_plane(std::size_t n, std::uint64_t seed, double noise, double size,
                        const SampleOptions& opt) {
  check_n(n);
  const double h = size / 2.0;
  Shape s = sample_rects({{Vec3(-h, 0, 0), Vec3(size, 0, 0), Vec3(0, h, 0), Vec3(0, 0, 1)}}, n,
                         seed, noise, opt);
  const Vec3 c00(-h, 0, 0), c10(h, 0, 0), c11(h, h, 0), c01(-h, h, 0);
  s.borders = {{c00, c10}, {c10, c11}, {c11, c01}, {c01, c00}};
  return s;
}

Shape sample_wedge(std::size_t n, std::uint64_t seed, double angle_deg, double noise, double size,
                   const SampleOptions& opt) {
  check_n(n);
  const double phi = (180.0 - angle_deg) / 2.0 * kPi / 180.0;
  const double h = size / 2.0;
  const Vec3 d1(0, std::cos(phi), std::sin(phi));
  const Vec3 d2(0, -std::cos(phi), std::sin(phi));
  // Outward: away from the inside of the V (which contains +z for phi > 0).
  const Vec3 n1(0, std::sin(phi), -std::cos(phi));
  const Vec3 n2(0, -std::sin(phi), -std::cos(phi));
  const Vec3 ex(size, 0, 0);
  const Vec3 o(-h, 0, 0);
  Shape s = sample_rects({{o, ex, h * d1, n1}, {o, ex, h * d2, n2}}, n, seed, noise, opt);
  const Vec3 a(-h, 0, 0), b(h, 0, 0);
  if (std::abs(angle_deg - 180.0) > 1e-12) s.creases = {{a, b}};
  s.borders = {{a, a + h * d1}, {b, b + h * d1}, {a + h * d1, b + h * d1},
               {a, a + h * d2}, {b, b + h * d2}, {a + h * d2, b + h * d2}};
  return s;
}

Shape sample_cube_surface(std::size_t n, std::uint64_t seed, double noise, double edge,
                          const SampleOptions& opt) {
  check_n(n);
  Shape s = sample_rects(cube_faces(edge), n, seed, noise, opt);
  s.creases = cube_edges(edge);
  s.corners = cube_vertices(edge);
  return s;
}

Shape sample_cube_graded(std::size_t n, std::uint64_t seed, double ratio, double noise, double edge,
                         const SampleOptions& opt) {
  check_n(n);
  if (!(ratio >= 1)) throw std::invalid_argument("sample_cube_graded: ratio must be >= 1");
  const std::vector<Rect> faces = cube_faces(edge);
  const std::vector<double> cum = cumulative_areas(faces);
  // The density at x is ratio^((x + edge/2) / edge - 1) of the densest part's:
  // 1 / ratio at x = -edge/2, 1 at x = +edge/2; rejection sampling.
  CloudBuilder b(n, cum.back(), noise, opt);
  Rng rng(seed);
  for (std::size_t i = 0; i < n;) {
    const Rect& f = faces[pick(cum, rng)];
    const Vec3 p = f.sample(rng);
    if (rng.uniform() >= std::pow(ratio, (p.x() + edge / 2) / edge - 1.0)) continue;
    b.set(i++, rng, p, f.normal);
  }
  Shape s = std::move(b.shape());
  s.creases = cube_edges(edge);
  s.corners = cube_vertices(edge);
  return s;
}

Shape sample_cube_rows(std::size_t n, std::uint64_t seed, double row_spacings, double noise, double edge,
                       const SampleOptions& opt) {
  check_n(n);
  if (!(row_spacings > 0)) throw std::invalid_argument("sample_cube_rows: row spacing must be positive");
  const std::vector<Rect> faces = cube_faces(edge);
  const std::vector<double> cum = cumulative_areas(faces);
  CloudBuilder b(n, cum.back(), noise, opt);
  // Rows per face: row_spacings nominal spacings apart, along the face's u.
  const int rows = std::max(1, static_cast<int>(std::lround(edge / (row_spacings * b.spacing()))));
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const Rect& f = faces[pick(cum, rng)];
    const double s = rng.uniform();
    const double t = (std::floor(rng.uniform() * rows) + 0.5) / rows;
    b.set(i, rng, f.o + s * f.u + t * f.v, f.normal);
  }
  Shape out = std::move(b.shape());
  out.creases = cube_edges(edge);
  out.corners = cube_vertices(edge);
  return out;
}

Shape sample_slab(std::size_t n, std::uint64_t seed, double thickness_spacings, double noise, double size,
                  const SampleOptions& opt) {
  check_n(n);
  if (!(thickness_spacings > 0)) throw std::invalid_argument("sample_slab: thickness must be positive");
  // The thickness t in spacings sqrt(area / n) with area = 2 size^2 + 4 size t:
  // t = c sqrt((2 size^2 + 4 size t) / n), solved for t.
  const double c2 = thickness_spacings * thickness_spacings / static_cast<double>(n);
  const double t = 2.0 * size * c2 + std::sqrt(4.0 * size * size * c2 * c2 + 2.0 * size * size * c2);
  const Vec3 half(size / 2, size / 2, t / 2);
  std::vector<Rect> faces;
  for (int axis = 0; axis < 3; ++axis)
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      Vec3 nrm = Vec3::Zero(), o = -half, u = Vec3::Zero(), v = Vec3::Zero();
      nrm[axis] = sgn;
      o[axis] = sgn * half[axis];
      u[a1] = 2 * half[a1];
      v[a2] = 2 * half[a2];
      faces.push_back({o, u, v, nrm});
    }
  Shape s = sample_rects(faces, n, seed, noise, opt);
  std::vector<Vec3> corner;
  for (int i = 0; i < 8; ++i)
    corner.emplace_back((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(), (i & 4) ? half.z() : -half.z());
  for (int i = 0; i < 8; ++i)
    for (int bit = 1; bit < 8; bit <<= 1)
      if (!(i & bit)) s.creases.push_back({corner[i], corner[i | bit]});
  s.corners = corner;
  return s;
}

Shape sample_cube_corner(std::size_t n, std::uint64_t seed, double noise, double size,
                         const SampleOptions& opt) {
  check_n(n);
  const Vec3 ex(size, 0, 0), ey(0, size, 0), ez(0, 0, size), o = Vec3::Zero();
  Shape s = sample_rects({{o, ey, ez, Vec3(-1, 0, 0)},
                          {o, ez, ex, Vec3(0, -1, 0)},
                          {o, ex, ey, Vec3(0, 0, -1)}},
                         n, seed, noise, opt);
  s.creases = {{o, ex}, {o, ey}, {o, ez}};
  s.corners = {o};
  s.borders = {{ey, ey + ez}, {ez, ey + ez}, {ez, ez + ex},
               {ex, ez + ex}, {ex, ex + ey}, {ey, ex + ey}};
  return s;
}

Shape sample_closed_cylinder(std::size_t n, std::uint64_t seed, double noise, double radius,
                             double height, const SampleOptions& opt) {
  check_n(n);
  const double side = 2.0 * kPi * radius * height;
  const double cap = kPi * radius * radius;
  const std::vector<double> cum = {side, side + cap, side + 2.0 * cap};
  const double hz = height / 2.0;
  CloudBuilder b(n, cum.back(), noise, opt);
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = pick(cum, rng);
    if (k == 0) {
      const double a = 2.0 * kPi * rng.uniform();
      const double z = rng.uniform(-hz, hz);
      const Vec3 nrm(std::cos(a), std::sin(a), 0.0);
      b.set(i, rng, Vec3(radius * nrm.x(), radius * nrm.y(), z), nrm);
    } else {
      const double z = k == 1 ? -hz : hz;
      const Eigen::Vector2d q = disc_point(rng, radius);
      b.set(i, rng, Vec3(q.x(), q.y(), z), Vec3(0, 0, k == 1 ? -1.0 : 1.0));
    }
  }
  Shape s = std::move(b.shape());
  add_circle(s.creases, Vec3(0, 0, -hz), radius, s.spacing);
  add_circle(s.creases, Vec3(0, 0, hz), radius, s.spacing);
  return s;
}

Shape sample_open_box(std::size_t n, std::uint64_t seed, double noise, double edge,
                      const SampleOptions& opt) {
  check_n(n);
  std::vector<Rect> faces = cube_faces(edge);
  faces.pop_back();  // the +z face
  Shape s = sample_rects(faces, n, seed, noise, opt);
  const std::vector<Vec3> v = cube_vertices(edge);  // bit 2 of the index: +z
  s.creases = {{v[0], v[1]}, {v[1], v[3]}, {v[3], v[2]}, {v[2], v[0]},
               {v[0], v[4]}, {v[1], v[5]}, {v[2], v[6]}, {v[3], v[7]}};
  s.borders = {{v[4], v[5]}, {v[5], v[7]}, {v[7], v[6]}, {v[6], v[4]}};
  s.corners = {v[0], v[1], v[2], v[3]};
  return s;
}

Shape sample_sphere(std::size_t n, std::uint64_t seed, double noise, double radius,
                    const SampleOptions& opt) {
  check_n(n);
  CloudBuilder b(n, 4.0 * kPi * radius * radius, noise, opt);
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 u = rng.unit_vector();
    b.set(i, rng, radius * u, u);
  }
  return std::move(b.shape());
}

Shape sample_plane_with_hole(std::size_t n, std::uint64_t seed, double noise, double size,
                             double hole_radius, const SampleOptions& opt) {
  check_n(n);
  if (!(2.0 * hole_radius < size)) throw std::invalid_argument("shapes: hole larger than square");
  const double h = size / 2.0;
  CloudBuilder b(n, size * size - kPi * hole_radius * hole_radius, noise, opt);
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    double x, y;
    do {
      x = rng.uniform(-h, h);
      y = rng.uniform(-h, h);
    } while (x * x + y * y < hole_radius * hole_radius);
    b.set(i, rng, Vec3(x, y, 0.0), Vec3(0, 0, 1));
  }
  Shape s = std::move(b.shape());
  const Vec3 c00(-h, -h, 0), c10(h, -h, 0), c11(h, h, 0), c01(-h, h, 0);
  s.borders = {{c00, c10}, {c10, c11}, {c11, c01}, {c01, c00}};
  add_circle(s.borders, Vec3::Zero(), hole_radius, s.spacing);
  return s;
}

Shape sample_random_cube_solid(std::size_t n, std::uint64_t seed, double outer, double inner,
                               const SampleOptions& opt) {
  check_n(n);
  if (!(inner >= 0.0 && inner < outer)) throw std::invalid_argument("shapes: need 0 <= inner < outer");
  const double mid = 0.5 * (outer + inner);
  SampleOptions o = opt;
  CloudBuilder b(n, 6.0 * mid * mid, 0.0, o);
  Rng rng(seed);
  const double ho = outer / 2.0, hi = inner / 2.0;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 p;
    do {
      const double x = rng.uniform(-ho, ho);
      const double y = rng.uniform(-ho, ho);
      const double z = rng.uniform(-ho, ho);
      p = Vec3(x, y, z);
    } while (p.cwiseAbs().maxCoeff() < hi);
    Eigen::Index axis = 0;
    p.cwiseAbs().maxCoeff(&axis);
    Vec3 nrm = Vec3::Zero();
    nrm[axis] = p[axis] < 0.0 ? -1.0 : 1.0;
    b.set(i, rng, p, nrm);  // noise 0: position unchanged
  }
  Shape s = std::move(b.shape());
  s.creases = cube_edges(mid);
  s.corners = cube_vertices(mid);
  return s;
}

MeshFeatures sharp_edges(const TriangleMesh& mesh, double angle_deg) {
  const Eigen::Index nf = mesh.faces.rows();
  const Eigen::Index nv = mesh.vertices.rows();
  std::vector<Vec3> normal(static_cast<std::size_t>(nf), Vec3::Zero());
  // Directed use of an undirected edge by a face: +1 if the face runs a -> b (a < b).
  struct Use {
    Eigen::Index face;
    int dir;
  };
  std::map<std::pair<int, int>, std::vector<Use>> edges;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const int i0 = mesh.faces(f, 0), i1 = mesh.faces(f, 1), i2 = mesh.faces(f, 2);
    if (i0 < 0 || i1 < 0 || i2 < 0 || i0 >= nv || i1 >= nv || i2 >= nv)
      throw std::invalid_argument("sharp_edges: face index out of range");
    const Vec3 p0 = mesh.vertices.row(i0).transpose();
    const Vec3 p1 = mesh.vertices.row(i1).transpose();
    const Vec3 p2 = mesh.vertices.row(i2).transpose();
    const Vec3 c = (p1 - p0).cross(p2 - p0);
    if (!(c.norm() > 0.0)) continue;
    normal[static_cast<std::size_t>(f)] = c.normalized();
    const int ids[3] = {i0, i1, i2};
    for (int j = 0; j < 3; ++j) {
      const int a = ids[j], b = ids[(j + 1) % 3];
      if (a == b) continue;
      edges[{std::min(a, b), std::max(a, b)}].push_back({f, a < b ? 1 : -1});
    }
  }
  const double cos_limit = std::cos(angle_deg * kPi / 180.0);
  MeshFeatures out;
  std::vector<int> crease_degree(static_cast<std::size_t>(nv), 0);
  for (const auto& [key, uses] : edges) {
    const Segment seg{mesh.vertices.row(key.first).transpose(),
                      mesh.vertices.row(key.second).transpose()};
    if (uses.size() == 1) {
      out.borders.push_back(seg);
      continue;
    }
    bool sharp = false;
    for (std::size_t x = 0; x < uses.size() && !sharp; ++x) {
      for (std::size_t y = x + 1; y < uses.size() && !sharp; ++y) {
        const Vec3& nx = normal[static_cast<std::size_t>(uses[x].face)];
        Vec3 ny = normal[static_cast<std::size_t>(uses[y].face)];
        // Consistently oriented neighbors run the edge in opposite directions.
        if (uses[x].dir == uses[y].dir) ny = -ny;
        sharp = nx.dot(ny) < cos_limit;
      }
    }
    if (sharp) {
      out.creases.push_back(seg);
      ++crease_degree[static_cast<std::size_t>(key.first)];
      ++crease_degree[static_cast<std::size_t>(key.second)];
    }
  }
  for (Eigen::Index v = 0; v < nv; ++v)
    if (crease_degree[static_cast<std::size_t>(v)] >= 3)
      out.corners.push_back(mesh.vertices.row(v).transpose());
  return out;
}

TriangleMesh fillet_mesh(double r) {
  if (!(r > 0) || !(r < 1)) throw std::invalid_argument("fillet_mesh: the radius must lie in (0, 1)");
  std::vector<Eigen::Vector2d> profile{{-1.0, 0.0}};
  for (int k = 0; k <= 90; ++k) {
    const double a = k * 3.14159265358979323846 / 180.0;
    profile.emplace_back(r * std::sin(a), r - r * std::cos(a));
  }
  profile.emplace_back(r, 1.0 + r);
  TriangleMesh m;
  const auto np = static_cast<Eigen::Index>(profile.size());
  m.vertices.resize(2 * np, 3);
  for (Eigen::Index i = 0; i < np; ++i) {
    const auto& q = profile[static_cast<std::size_t>(i)];
    m.vertices.row(2 * i) << -1.0, q.x(), q.y();
    m.vertices.row(2 * i + 1) << 1.0, q.x(), q.y();
  }
  m.faces.resize(2 * (np - 1), 3);
  for (Eigen::Index i = 0; i + 1 < np; ++i) {
    const int a = static_cast<int>(2 * i);
    m.faces.row(2 * i) << a, a + 1, a + 2;
    m.faces.row(2 * i + 1) << a + 1, a + 3, a + 2;
  }
  return m;
}

Shape sample_fillet(std::size_t n, std::uint64_t seed, double radius_spacings, double noise) {
  check_n(n);
  // Area about 2 * (2 + pi r / 2): the spacing sqrt(area / n) for r small.
  return sample_mesh(fillet_mesh(radius_spacings * std::sqrt(4.0 / static_cast<double>(n))), n, seed, noise, 30.0);
}

Shape sample_mesh(const TriangleMesh& mesh, std::size_t n, std::uint64_t seed, double noise,
                  double crease_angle_deg, const SampleOptions& opt) {
  check_n(n);
  const Eigen::Index nf = mesh.faces.rows();
  std::vector<double> cum;
  std::vector<Vec3> normal;
  cum.reserve(static_cast<std::size_t>(nf));
  normal.reserve(static_cast<std::size_t>(nf));
  double total = 0.0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Vec3 p0 = mesh.vertices.row(mesh.faces(f, 0)).transpose();
    const Vec3 p1 = mesh.vertices.row(mesh.faces(f, 1)).transpose();
    const Vec3 p2 = mesh.vertices.row(mesh.faces(f, 2)).transpose();
    const Vec3 c = (p1 - p0).cross(p2 - p0);
    total += 0.5 * c.norm();
    cum.push_back(total);
    normal.push_back(c.norm() > 0.0 ? Vec3(c.normalized()) : Vec3(Vec3::Zero()));
  }
  if (!(total > 0.0)) throw std::invalid_argument("sample_mesh: mesh has no area");
  CloudBuilder b(n, total, noise, opt);
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t f = pick(cum, rng);
    const auto fi = static_cast<Eigen::Index>(f);
    const double r1 = std::sqrt(rng.uniform());
    const double u2 = rng.uniform();
    const Vec3 p0 = mesh.vertices.row(mesh.faces(fi, 0)).transpose();
    const Vec3 p1 = mesh.vertices.row(mesh.faces(fi, 1)).transpose();
    const Vec3 p2 = mesh.vertices.row(mesh.faces(fi, 2)).transpose();
    const Vec3 p = (1.0 - r1) * p0 + r1 * (1.0 - u2) * p1 + r1 * u2 * p2;
    b.set(i, rng, p, normal[f]);
  }
  Shape s = std::move(b.shape());
  MeshFeatures feat = sharp_edges(mesh, crease_angle_deg);
  s.creases = std::move(feat.creases);
  s.borders = std::move(feat.borders);
  s.corners = std::move(feat.corners);
  return s;
}

std::vector<std::int32_t> random_permutation(std::size_t n, std::uint64_t seed) {
  std::vector<std::int32_t> perm(n);
  for (std::size_t i = 0; i < n; ++i) perm[i] = static_cast<std::int32_t>(i);
  Rng rng(seed);
  for (std::size_t i = n; i > 1; --i) {
    const auto j = static_cast<std::size_t>(rng.index(i));
    std::swap(perm[i - 1], perm[j]);
  }
  return perm;
}

PointCloud permute_cloud(const PointCloud& cloud, const std::vector<std::int32_t>& perm) {
  if (perm.size() != cloud.size()) throw std::invalid_argument("permute_cloud: size mismatch");
  PointCloud out;
  const auto n = static_cast<Eigen::Index>(perm.size());
  out.points.resize(n, 3);
  const bool normals = cloud.has_normals();
  if (normals) out.normals.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index j = perm[static_cast<std::size_t>(i)];
    out.points.row(i) = cloud.points.row(j);
    if (normals) out.normals.row(i) = cloud.normals.row(j);
  }
  return out;
}

PointCloud shuffle_cloud(const PointCloud& cloud, std::uint64_t seed,
                         std::vector<std::int32_t>* perm) {
  std::vector<std::int32_t> p = random_permutation(cloud.size(), seed);
  PointCloud out = permute_cloud(cloud, p);
  if (perm) *perm = std::move(p);
  return out;
}

Eigen::Matrix3d random_rotation(std::uint64_t seed) {
  Rng rng(seed);
  double w, x, y, z;
  do {
    w = rng.normal();
    x = rng.normal();
    y = rng.normal();
    z = rng.normal();
  } while (w * w + x * x + y * y + z * z < 1e-12);
  return Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
}

Shape transform_shape(const Shape& shape, double scale, const Eigen::Matrix3d& rotation,
                      const Eigen::Vector3d& translation) {
  Shape s = shape;
  auto move = [&](const Vec3& p) -> Vec3 { return scale * (rotation * p) + translation; };
  for (Eigen::Index i = 0; i < s.cloud.points.rows(); ++i)
    s.cloud.points.row(i) = move(shape.cloud.points.row(i).transpose()).transpose();
  for (Eigen::Index i = 0; i < s.cloud.normals.rows(); ++i)
    s.cloud.normals.row(i) = (rotation * shape.cloud.normals.row(i).transpose()).transpose();
  for (Segment& g : s.creases) g = {move(g.a), move(g.b)};
  for (Segment& g : s.borders) g = {move(g.a), move(g.b)};
  for (Vec3& c : s.corners) c = move(c);
  s.spacing *= scale;
  s.area *= scale * scale;
  return s;
}

}  // namespace featline::testing
