#include "detect/fillets.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "detail/parallel.h"
#include "detect/neighborhoods.h"
#include "detect/patterns.h"

namespace featline {

void FilletOptions::validate() const {
  FEATLINE_CHECK(window > 0 && std::isfinite(window), "window must be finite and > 0");
  FEATLINE_CHECK(faces_from >= 0 && faces_to > faces_from && std::isfinite(faces_to),
                 "faces_from and faces_to must satisfy 0 <= faces_from < faces_to");
  FEATLINE_CHECK(rings >= 1 && rings <= 16, "rings must lie in [1, 16]");
  FEATLINE_CHECK(face_deg > 0 && face_deg < 90, "face_deg must lie in (0, 90)");
  FEATLINE_CHECK(face_rms >= 0 && std::isfinite(face_rms) && face_noise >= 0 && std::isfinite(face_noise),
                 "face_rms and face_noise must be finite and >= 0");
  FEATLINE_CHECK(noise_band >= 0 && std::isfinite(noise_band), "noise_band must be finite and >= 0");
  FEATLINE_CHECK(max_share > 0 && max_share <= 1, "max_share must lie in (0, 1]");
  FEATLINE_CHECK(stride >= 1, "stride must be >= 1");
}

double middle_share(const Points& normals, const std::vector<std::int32_t>& ids, double margin,
                    Eigen::Vector3d* ends) {
  constexpr double kTwoPi = 6.283185307179586;
  if (ids.size() < 8) return -1.0;
  // Across a crease or a fillet the normals lie about perpendicular to its
  // direction: the two largest axes of their scatter span their plane.
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  for (const std::int32_t i : ids) {
    const Eigen::Vector3d n = normals.row(i).transpose();
    s += n * n.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(s);
  const Eigen::Vector3d e1 = eig.eigenvectors().col(2), e2 = eig.eigenvectors().col(1);
  // Unoriented normals: the doubled angle is a position on a circle.
  std::vector<double> psi;
  psi.reserve(ids.size());
  for (const std::int32_t i : ids) {
    const Eigen::Vector3d n = normals.row(i).transpose();
    double a = 2.0 * std::atan2(n.dot(e2), n.dot(e1));
    if (a < 0) a += kTwoPi;
    psi.push_back(a);
  }
  std::sort(psi.begin(), psi.end());
  const std::size_t m = psi.size();
  std::size_t start = 0;  // the arc starts after the widest gap
  double widest = psi[0] + kTwoPi - psi[m - 1];
  for (std::size_t k = 1; k < m; ++k)
    if (psi[k] - psi[k - 1] > widest) {
      widest = psi[k] - psi[k - 1];
      start = k;
    }
  std::vector<double> pos(m);
  for (std::size_t k = 0; k < m; ++k) {
    double p = psi[(start + k) % m] - psi[start];
    if (p < 0) p += kTwoPi;
    pos[k] = p;
  }
  // The ends at the 5th and 95th percentiles, so that a stray normal does
  // not stretch the arc.
  const double lo = pos[static_cast<std::size_t>(0.05 * static_cast<double>(m - 1))];
  const double hi = pos[static_cast<std::size_t>(0.95 * static_cast<double>(m - 1))];
  if (ends) {
    const double a0 = 0.5 * (psi[start] + lo), a1 = 0.5 * (psi[start] + hi);
    ends[0] = std::cos(a0) * e1 + std::sin(a0) * e2;
    ends[1] = std::cos(a1) * e1 + std::sin(a1) * e2;
  }
  const double band = std::max(0.25 * (hi - lo), margin);
  if (hi - lo <= 2.0 * band) return 0.0;
  std::size_t inside = 0;
  for (const double p : pos) inside += (p > lo + band && p < hi - band) ? 1 : 0;
  return static_cast<double>(inside) / static_cast<double>(m);
}

namespace {

// Whether the points of `faces` whose normals lie within `gate` (radians)
// of either end of the arc, and nearer it than the other, fit a plane per
// end with an RMS residual of at most `max_rms`, with at least 8 points
// each: the two faces a fillet joins. Beside the rim of a small hole, or
// on a curved part, one of them is no plane and the station does not count.
bool flat_faces(const Points& points, const Points& normals, const std::vector<std::int32_t>& faces,
                const Eigen::Vector3d* ends, double gate, double max_rms) {
  const double cos_gate = std::cos(gate);
  for (int side = 0; side < 2; ++side) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    std::size_t count = 0;
    for (const std::int32_t q : faces) {
      const Eigen::Vector3d nq = normals.row(q).transpose();
      const double here = std::abs(nq.dot(ends[side])), there = std::abs(nq.dot(ends[1 - side]));
      if (here < cos_gate || here < there) continue;
      const Eigen::Vector3d x = points.row(q).transpose() - points.row(faces.front()).transpose();
      c += x;
      m += x * x.transpose();
      ++count;
    }
    if (count < 8) return false;
    c /= static_cast<double>(count);
    const Eigen::Matrix3d cov = m / static_cast<double>(count) - c * c.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov, Eigen::EigenvaluesOnly);
    if (std::sqrt(std::max(0.0, eig.eigenvalues()[0])) > max_rms) return false;
  }
  return true;
}

}  // namespace

std::vector<Edge> drop_fillets(const Points& points, const NeighborGraph& graph, const std::vector<Edge>& pattern,
                               const Points& normals, double mu, double sigma, const FilletOptions& opt,
                               std::size_t* dropped) {
  opt.validate();
  const auto n = static_cast<std::size_t>(points.rows());
  FEATLINE_CHECK(graph.num_vertices() == n && static_cast<std::size_t>(normals.rows()) == n,
                 "drop_fillets: points, graph and normals differ in size");
  FEATLINE_CHECK(mu > 0 && std::isfinite(mu) && sigma >= 0 && std::isfinite(sigma),
                 "drop_fillets: mu must be > 0 and sigma >= 0");
  if (dropped) *dropped = 0;
  if (pattern.empty()) return pattern;
  const std::vector<Strip> strips = decompose_strips(n, pattern, FeatureKind::Crease);
  std::vector<int> degree(n, 0);
  for (const Edge& e : pattern) {
    ++degree[static_cast<std::size_t>(e.a)];
    ++degree[static_cast<std::size_t>(e.b)];
  }
  const double window2 = opt.window * opt.window * mu * mu;
  const double from2 = opt.faces_from * opt.faces_from * mu * mu, to2 = opt.faces_to * opt.faces_to * mu * mu;
  const double margin = 2.0 * opt.noise_band * sigma;  // doubled angles
  const double gate = std::max(opt.face_deg * 3.14159265358979323846 / 180.0, 3.0 * sigma);
  const double max_rms = (opt.face_rms + opt.face_noise * sigma) * mu;
  std::vector<char> fillet(strips.size(), 0);
  const int threads = detail::resolve_threads(opt.threads);
#pragma omp parallel num_threads(threads)
  {
    RingCollector collector(n);
    std::vector<std::int32_t> ring, near, faces;
    std::vector<double> shares;
#pragma omp for schedule(dynamic, 4)
    for (std::int64_t s = 0; s < static_cast<std::int64_t>(strips.size()); ++s) {
      const Strip& strip = strips[static_cast<std::size_t>(s)];
      shares.clear();
      std::size_t stations = 0;
      for (std::size_t k = 0; k < strip.vertices.size(); k += static_cast<std::size_t>(opt.stride)) {
        const std::int32_t c = strip.vertices[k];
        // Next to a junction a third face is in view.
        bool by_junction = false;
        if (!strip.closed)
          for (const std::int32_t end : {strip.vertices.front(), strip.vertices.back()})
            by_junction = by_junction || (degree[static_cast<std::size_t>(end)] >= 3 &&
                                          (points.row(end) - points.row(c)).squaredNorm() < to2);
        if (by_junction) continue;
        ++stations;
        collector.collect(graph, c, opt.rings, ring);
        near.clear();
        faces.clear();
        for (const std::int32_t q : ring) {
          const double d2 = (points.row(q) - points.row(c)).squaredNorm();
          if (d2 <= window2) near.push_back(q);
          if (d2 >= from2 && d2 <= to2) faces.push_back(q);
        }
        Eigen::Vector3d ends[2];
        const double share = middle_share(normals, near, margin, ends);
        if (share >= 0 && flat_faces(points, normals, faces, ends, gate, max_rms)) shares.push_back(share);
      }
      if (shares.size() < 2 || 2 * shares.size() < stations) continue;
      const std::size_t mid = shares.size() / 2;
      std::nth_element(shares.begin(), shares.begin() + static_cast<std::ptrdiff_t>(mid), shares.end());
      fillet[static_cast<std::size_t>(s)] = shares[mid] >= opt.max_share;
    }
  }
  // A strip's edges go with it; strips share only their end vertices.
  std::vector<Edge> gone;
  for (std::size_t s = 0; s < strips.size(); ++s) {
    if (!fillet[s]) continue;
    if (dropped) ++*dropped;
    const auto& v = strips[s].vertices;
    for (std::size_t k = 0; k + 1 < v.size(); ++k) gone.push_back({std::min(v[k], v[k + 1]), std::max(v[k], v[k + 1])});
    if (strips[s].closed && v.size() > 2) gone.push_back({std::min(v.front(), v.back()), std::max(v.front(), v.back())});
  }
  if (gone.empty()) return pattern;
  std::sort(gone.begin(), gone.end());
  std::vector<Edge> out;
  out.reserve(pattern.size());
  for (const Edge& e : pattern)
    if (!std::binary_search(gone.begin(), gone.end(), Edge{std::min(e.a, e.b), std::max(e.a, e.b)})) out.push_back(e);
  return out;
}

}  // namespace featline
