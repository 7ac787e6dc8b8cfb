#include "recover/wedges.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "detect/penalties.h"

namespace featline {
namespace {

// Entries beyond these magnitudes are rescaled by a power of two so that
// their squares neither overflow nor underflow.
constexpr double kHugeEntry = 0x1p450;
constexpr double kTinyEntry = 0x1p-450;

// Power-of-two exponent that brings the largest entry to about 1, or 0 when
// no rescaling is needed.
inline int rescale_exponent(double a, double b, double c) {
  const double k = std::max(std::abs(a), std::max(std::abs(b), std::abs(c)));
  if (k <= kHugeEntry && (k >= kTinyEntry || k == 0.0)) return 0;
  return std::ilogb(k);
}

// Smallest eigenvalue of [[a, b], [b, c]] without the vector: one square root,
// one division (Sec. 4.1). Entries must be in the safe range.
inline double smallest_value_unscaled(double a, double b, double c) {
  const double h = 0.5 * (a - c);
  const double r = std::sqrt(h * h + b * b);
  const double s = r + std::abs(h);
  if (s == 0.0) return a;
  // lambda = (a + c) / 2 - r = min(a, c) - (r - |h|), and r - |h| = b^2 / s.
  return (h >= 0.0 ? c : a) - b * b / s;
}

inline double smallest_value(double a, double b, double c) {
  const int e = rescale_exponent(a, b, c);
  if (e == 0) return smallest_value_unscaled(a, b, c);
  return std::scalbn(smallest_value_unscaled(std::scalbn(a, -e), std::scalbn(b, -e), std::scalbn(c, -e)), e);
}

// Upper triangle of a symmetric 2x2 matrix.
struct Sym2 {
  double xx = 0.0, xy = 0.0, yy = 0.0;
};

// One point of the sweep: its pseudo-angle modulo pi, its index and whether
// it lies in the upper half-plane (y > 0, or y == 0 and x > 0).
struct SweepEntry {
  double key;
  std::int32_t index;
  bool upper;
};

}  // namespace

Eigen2 smallest_eigen2(double a, double b, double c) {
  const int e = rescale_exponent(a, b, c);
  if (e != 0) {
    a = std::scalbn(a, -e);
    b = std::scalbn(b, -e);
    c = std::scalbn(c, -e);
  }
  Eigen2 out;
  const double h = 0.5 * (a - c);
  const double r = std::sqrt(h * h + b * b);
  const double s = r + std::abs(h);  // no cancellation: both terms >= 0
  if (s == 0.0) {                    // b == 0 and a == c: every vector is an eigenvector
    out.value = std::scalbn(a, e);
    out.vector = Eigen::Vector2d::UnitX();
    return out;
  }
  // (A - lambda I) has rows (h + r, b) and (b, r - h); the eigenvector is
  // orthogonal to the larger one. |(-b, s)|^2 = b^2 + s^2 = 2 r s.
  const double inv = 1.0 / std::sqrt(b * b + s * s);
  out.vector = h >= 0.0 ? Eigen::Vector2d(-b * inv, s * inv) : Eigen::Vector2d(s * inv, -b * inv);
  // lambda = min(a, c) - b^2 / s, with 1 / s = 2 r inv^2.
  out.value = std::scalbn((h >= 0.0 ? c : a) - 2.0 * r * b * b * inv * inv, e);
  return out;
}

WedgeSplit fit_wedge_2d(const std::vector<Eigen::Vector2d>& points, const std::vector<double>* weights) {
  FEATLINE_CHECK(weights == nullptr || weights->size() == points.size(),
                 "fit_wedge_2d: weights must have one value per point");
  const std::size_t n = points.size();
  const double* w = weights != nullptr ? weights->data() : nullptr;
  WedgeSplit result;

  thread_local std::vector<SweepEntry> entries;
  entries.clear();
  // The split line at angle phi puts into L the points of polar angle in
  // (phi, phi + pi). Just below phi = 0, L holds the upper points; as phi
  // passes a point's angle modulo pi that point changes side.
  Sym2 ml, mr;
  int count_l = 0, count_r = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = points[i].x(), y = points[i].y();
    if (x == 0.0 && y == 0.0) continue;
    const double wi = w != nullptr ? w[i] : 1.0;
    assert(wi >= 0.0);
    const bool upper = y > 0.0 || (y == 0.0 && x > 0.0);
    const double ux = upper ? x : -x, uy = upper ? y : -y;
    // Pseudo-angle of u in [0, pi): increasing in the angle, in [-1, 1).
    entries.push_back({-ux / (std::abs(ux) + uy), static_cast<std::int32_t>(i), upper});
    Sym2& m = upper ? ml : mr;
    m.xx += wi * x * x;
    m.xy += wi * x * y;
    m.yy += wi * y * y;
    (upper ? count_l : count_r) += wi > 0.0 ? 1 : 0;
  }
  const std::size_t m = entries.size();
  if (m < 4) return result;
  std::sort(entries.begin(), entries.end(), [](const SweepEntry& p, const SweepEntry& q) { return p.key < q.key; });

  // State s: entries[0..s) have changed side. Only states between distinct
  // keys are evaluated, so points on one line through the origin move
  // together; the state after the last move is the first one mirrored.
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_state = 0;
  bool found = false;
  auto evaluate = [&](std::size_t state) {
    if (count_l < 2 || count_r < 2) return;
    const double residual = smallest_value(ml.xx, ml.xy, ml.yy) + smallest_value(mr.xx, mr.xy, mr.yy);
    if (!found || residual < best) {
      best = residual;
      best_state = state;
      found = true;
    }
  };
  evaluate(0);
  for (std::size_t k = 0; k + 1 < m; ++k) {
    const SweepEntry& e = entries[k];
    const Eigen::Vector2d& q = points[e.index];
    const double wi = w != nullptr ? w[e.index] : 1.0;
    // Sec. 4.1: 3 multiplies and 6 additions move q q^T between the groups.
    const double dxx = wi * q.x() * q.x(), dxy = wi * q.x() * q.y(), dyy = wi * q.y() * q.y();
    Sym2& from = e.upper ? ml : mr;
    Sym2& to = e.upper ? mr : ml;
    from.xx -= dxx;
    from.xy -= dxy;
    from.yy -= dyy;
    to.xx += dxx;
    to.xy += dxy;
    to.yy += dyy;
    const int dc = wi > 0.0 ? 1 : 0;
    (e.upper ? count_l : count_r) -= dc;
    (e.upper ? count_r : count_l) += dc;
    if (entries[k + 1].key != e.key) evaluate(k + 1);
  }
  if (!found) return result;

  // Both groups' sums from scratch, free of the sweep's rounding drift.
  Sym2 sl, sr;
  Eigen::Vector2d cl = Eigen::Vector2d::Zero(), cr = Eigen::Vector2d::Zero();
  for (std::size_t j = 0; j < m; ++j) {
    const SweepEntry& e = entries[j];
    const bool in_l = e.upper != (j < best_state);
    const Eigen::Vector2d& q = points[e.index];
    const double wi = w != nullptr ? w[e.index] : 1.0;
    Sym2& s = in_l ? sl : sr;
    s.xx += wi * q.x() * q.x();
    s.xy += wi * q.x() * q.y();
    s.yy += wi * q.y() * q.y();
    (in_l ? cl : cr) += wi * q;
  }
  const Eigen2 el = smallest_eigen2(sl.xx, sl.xy, sl.yy);
  const Eigen2 er = smallest_eigen2(sr.xx, sr.xy, sr.yy);
  // The line direction is orthogonal to the normal (the smallest eigenvector).
  Eigen::Vector2d dl(-el.vector.y(), el.vector.x()), dr(-er.vector.y(), er.vector.x());
  if (dl.dot(cl) < 0.0) dl = -dl;
  if (dr.dot(cr) < 0.0) dr = -dr;
  const bool l_is_a = dl.x() * dr.y() - dl.y() * dr.x() >= 0.0;
  result.group.assign(n, 0);
  for (std::size_t j = 0; j < m; ++j) {
    const bool in_l = entries[j].upper != (j < best_state);
    result.group[entries[j].index] = in_l == l_is_a ? 0 : 1;
  }
  result.valid = true;
  result.residual = std::max(0.0, el.value) + std::max(0.0, er.value);  // rounding can make them -eps
  result.line_a = l_is_a ? dl : dr;
  result.line_b = l_is_a ? dr : dl;
  return result;
}

bool fit_plane(const Points& points, const std::int32_t* ids, std::size_t count, Plane& plane, double* rms,
               const double* weights) {
  FEATLINE_CHECK(ids != nullptr || count <= static_cast<std::size_t>(points.rows()),
                 "fit_plane: count exceeds the number of points");
  auto row = [&](std::size_t k) -> Eigen::Vector3d {
    const Eigen::Index i = ids != nullptr ? ids[k] : static_cast<Eigen::Index>(k);
    assert(i >= 0 && i < points.rows());
    return points.row(i).transpose();
  };
  double total = 0.0;
  int positive = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < count; ++k) {
    const double wk = weights != nullptr ? weights[k] : 1.0;
    assert(wk >= 0.0);
    if (wk == 0.0) continue;  // adds nothing: skipped for speed, same bits
    total += wk;
    ++positive;
    centroid += wk * row(k);
  }
  if (positive < 3 || !(total > 0.0)) return false;
  centroid /= total;
  // Correlation matrix about the centroid (Sec. 4.1 "Projection").
  double sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const double wk = weights != nullptr ? weights[k] : 1.0;
    if (wk == 0.0) continue;
    const Eigen::Vector3d d = row(k) - centroid;
    const Eigen::Vector3d wd = wk * d;
    sxx += wd.x() * d.x();
    sxy += wd.x() * d.y();
    sxz += wd.x() * d.z();
    syy += wd.y() * d.y();
    syz += wd.y() * d.z();
    szz += wd.z() * d.z();
  }
  Eigen::Matrix3d cov;
  cov << sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz;
  Eigen::Vector3d values;
  Eigen::Matrix3d vectors;
  eigen_symmetric3(cov, values, vectors);
  // Coincident or collinear points leave the normal undetermined.
  if (!(values[2] > 0.0) || values[1] <= 1e-10 * values[2]) return false;
  plane.normal = vectors.col(0).normalized();
  plane.offset = plane.normal.dot(centroid);
  if (rms != nullptr) {
    double sum = 0.0;
    for (std::size_t k = 0; k < count; ++k) {
      const double wk = weights != nullptr ? weights[k] : 1.0;
      const double dist = plane.normal.dot(row(k) - centroid);
      sum += wk * dist * dist;
    }
    *rms = std::sqrt(sum / total);
  }
  return true;
}

bool intersect_planes(const Plane& a, const Plane& b, const Eigen::Vector3d& reference, Eigen::Vector3d& point,
                      Eigen::Vector3d& direction, double min_angle) {
  const Eigen::Vector3d& n1 = a.normal;
  const Eigen::Vector3d& n2 = b.normal;
  const Eigen::Vector3d d = n1.cross(n2);
  const double sine = d.norm();
  const double g12 = n1.dot(n2);
  // Angle between the normals' lines, in [0, pi / 2].
  if (!(sine > 0.0) || std::atan2(sine, std::abs(g12)) < min_angle) return false;
  // point = reference + y with n1 . y = e1, n2 . y = e2 and y . d = 0:
  // y = (e1 n2 x d + e2 d x n1) / |d|^2, without the cancellation of the
  // Gram-matrix form when the planes are nearly parallel.
  const double e1 = a.offset - n1.dot(reference), e2 = b.offset - n2.dot(reference);
  point = reference + (e1 * n2.cross(d) + e2 * d.cross(n1)) / (sine * sine);
  direction = d / sine;
  return true;
}

}  // namespace featline
