// diag_enrich: where the Delaunay filter (Sec. 2.1) of the enriched cloud
// (Sec. 5.2) loses true sharp edges that the raw cloud's keeps, and where
// its false sharp edges lie (issue 24).
//
//   diag_enrich [N=20000] [noise=0] [fandisk|cube] [tol_mu=1]
//   DUMP_AT=x,y,z diag_enrich ...   also lists the points (kind, offset in
//                                   mu, surface distance, side label), the
//                                   kept triangles and the sharp edges
//                                   within 1.5 mu of (x, y, z), and the
//                                   Gabriel triangles (before the umbrella
//                                   filter) within 1 mu, kept or not
//   POLES=1 (with DUMP_AT)          also the Delaunay pole direction of each
//                                   point within 1 mu (what the umbrella
//                                   filter winds its fan around)
//   DROP_MU=d diag_enrich ...       only: the 1 mu share of the enriched
//                                   cloud without the input points within
//                                   d mu of a resampled line vertex
//
// Prints: the true sharp length covered raw but not enriched ("lost") and
// the reverse, the lost pieces in clusters (position, distance to the
// nearest crease end, to the nearest resampled line vertex, the true
// dihedral, the points of each kind within 1 mu), the number of flat
// (area < 1e-3 mu^2) triangles, the surface distance of the added points
// by kind near (< 3 mu) and far from the true creases, and the false sharp
// edges (farther than 2 mu from every true crease). Brute force: for
// shapes of a few 10k points.
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>
#include <algorithm>
#include <cmath>
#include "detect/delaunay.h"
#include "detect/delaunay_internal.h"
#include "featline/enrich.h"
#include "featline/io.h"
#include "featline/extract.h"
#include "featline/feature_lines.h"
#include "mesh_metrics.h"
#include "metrics.h"
#include "shapes.h"
namespace ft = featline::testing;
using V = Eigen::Vector3d;
static double segd(const V& p, const ft::Segment& s) { return ft::point_segment_distance(p, s); }
// sharp edges along truth within tol
static std::vector<ft::Segment> along(const featline::Points& P, const featline::DelaunayResult& d, const std::vector<ft::Segment>& truth, double tol) {
  std::vector<ft::Segment> out;
  auto nearT = [&](const V& p) { for (auto& t : truth) if (segd(p, t) <= tol) return true; return false; };
  for (auto& e : ft::sharp_mesh_edges(P, d.triangles, 30.0))
    if (nearT(e.a) && nearT(e.b) && nearT(0.5 * (e.a + e.b))) out.push_back(e);
  return out;
}
int main(int argc, char** argv) {
  std::size_t n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 20000;
  double noise = argc > 2 ? std::atof(argv[2]) : 0.0;
  std::string shape = argc > 3 ? argv[3] : "fandisk";
  double tolmu = argc > 4 ? std::atof(argv[4]) : 1.0;
  const featline::TriangleMesh mesh = featline::read_triangle_mesh(FEATLINE_DATA "/fandisk.off");
  ft::Shape s = shape == "cube" ? ft::sample_cube_surface(n, 1, noise) : ft::sample_mesh(mesh, n, 1, noise);
  auto f = featline::extract_features(s.cloud);
  auto e = featline::enrich_point_cloud(s.cloud, f);
  double mu = f.mean_density, tol = tolmu * mu;
  auto raw = featline::delaunay_graph(s.cloud.points);
  auto enr = featline::delaunay_graph(e.points);
  if (const char* dm = std::getenv("DROP_MU")) {
    const double drop = std::atof(dm) * mu;
    auto rl = featline::resample_feature_lines(s.cloud.points, f, 0.5 * mu);
    std::vector<Eigen::Index> keep;
    for (Eigen::Index i = 0; i < e.points.rows(); ++i) {
      bool near = false;
      if (i < s.cloud.points.rows())
        for (Eigen::Index j = 0; j < rl.vertices.rows() && !near; ++j) near = (e.points.row(i) - rl.vertices.row(j)).norm() < drop;
      if (!near) keep.push_back(i);
    }
    featline::Points q(static_cast<Eigen::Index>(keep.size()), 3);
    for (std::size_t i = 0; i < keep.size(); ++i) q.row(static_cast<Eigen::Index>(i)) = e.points.row(keep[i]);
    auto d2 = featline::delaunay_graph(q);
    std::printf("DROP %g mu: dropped %zu, share 1mu raw %.4f enriched %.4f dropped %.4f\n", std::atof(dm), (size_t)(e.points.rows() - (Eigen::Index)keep.size()),
      ft::sharp_edge_share(s.cloud.points, raw.triangles, s.creases, mu, 30.0, 1.0), ft::sharp_edge_share(e.points, enr.triangles, s.creases, mu, 30.0, 1.0),
      ft::sharp_edge_share(q, d2.triangles, s.creases, mu, 30.0, 1.0));
    return 0;
  }
  auto ar = along(s.cloud.points, raw, s.creases, tol), ae = along(e.points, enr, s.creases, tol);
  auto lines = featline::resample_feature_lines(s.cloud.points, f, 0.5 * mu);
  // degree of truth endpoints
  std::map<std::tuple<long,long,long>, int> deg;
  auto key = [](const V& p) { return std::make_tuple(std::lround(p[0]*1e6), std::lround(p[1]*1e6), std::lround(p[2]*1e6)); };
  for (auto& t : s.creases) { deg[key(t.a)]++; deg[key(t.b)]++; }
  std::vector<V> ends;
  for (auto& t : s.creases) { for (V p : {t.a, t.b}) if (deg[key(p)] != 2) ends.push_back(p); }
  // dihedral per truth segment from mesh
  std::printf("mu %g creases %zu ends %zu enriched added %zu\n", mu, s.creases.size(), ends.size(), e.num_added());
  // dihedral per truth segment
  std::map<std::pair<std::tuple<long,long,long>,std::tuple<long,long,long>>, std::vector<V>> en;
  for (Eigen::Index fi = 0; fi < mesh.faces.rows(); ++fi) {
    V a = mesh.vertices.row(mesh.faces(fi,0)).transpose(), b = mesh.vertices.row(mesh.faces(fi,1)).transpose(), c = mesh.vertices.row(mesh.faces(fi,2)).transpose();
    V nn = (b - a).cross(c - a).normalized();
    V vs[3] = {a, b, c};
    for (int j = 0; j < 3; ++j) { auto k1 = key(vs[j]), k2 = key(vs[(j+1)%3]); if (k2 < k1) std::swap(k1, k2); en[{k1,k2}].push_back(nn); }
  }
  auto dihedral = [&](const ft::Segment& t) { auto k1 = key(t.a), k2 = key(t.b); if (k2 < k1) std::swap(k1, k2); auto it = en.find({k1,k2}); if (it == en.end() || it->second.size() != 2) return -1.0; return std::acos(std::clamp(it->second[0].dot(it->second[1]), -1.0, 1.0)) * 180 / M_PI; };
  struct Lost { V p; double dend, dline; int kinds[4]; double dih; };
  std::vector<Lost> lost;
  double total = 0, lostlen = 0, gainlen = 0;
  for (auto& t : s.creases) {
    V d = t.b - t.a; double len = d.norm(); total += len;
    int pieces = std::max(1, (int)std::ceil(len / (0.25 * tol)));
    for (int k = 0; k < pieces; ++k) {
      V p = t.a + (k + 0.5) / pieces * d;
      bool cr = false, ce = false;
      for (auto& x : ar) if (segd(p, x) <= tol) { cr = true; break; }
      for (auto& x : ae) if (segd(p, x) <= tol) { ce = true; break; }
      if (cr && !ce) {
        Lost L; L.p = p; L.dih = dihedral(t); lostlen += len / pieces;
        L.dend = 1e9; for (auto& q : ends) L.dend = std::min(L.dend, (q - p).norm());
        L.dline = 1e9; for (Eigen::Index i = 0; i < lines.vertices.rows(); ++i) L.dline = std::min(L.dline, (lines.vertices.row(i).transpose() - p).norm());
        for (int q = 0; q < 4; ++q) L.kinds[q] = 0;
        for (Eigen::Index i = 0; i < e.points.rows(); ++i) if ((e.points.row(i).transpose() - p).norm() < mu) L.kinds[e.added[(size_t)i]]++;
        lost.push_back(L);
      }
      if (!cr && ce) gainlen += len / pieces;
    }
  }
  std::printf("lost %.2f mu gained %.2f mu of total %.1f mu\n", lostlen / mu, gainlen / mu, total / mu);
  // cluster lost
  std::vector<int> cl(lost.size(), -1); int nc = 0;
  for (size_t i = 0; i < lost.size(); ++i) {
    if (cl[i] >= 0) continue;
    std::vector<size_t> st{i}; cl[i] = nc;
    while (!st.empty()) { size_t a = st.back(); st.pop_back();
      for (size_t j = 0; j < lost.size(); ++j) if (cl[j] < 0 && (lost[j].p - lost[a].p).norm() < 1.0 * mu) { cl[j] = nc; st.push_back(j); } }
    ++nc;
  }
  for (int c = 0; c < nc; ++c) {
    int cnt = 0; V m = V::Zero(); double dend = 1e9, dline = 0; int kinds[4] = {0,0,0,0}; double dih = 0;
    for (size_t i = 0; i < lost.size(); ++i) if (cl[i] == c) { ++cnt; m += lost[i].p; dih = lost[i].dih; dend = std::min(dend, lost[i].dend); dline = std::max(dline, lost[i].dline); for (int q=0;q<4;++q) kinds[q]+=lost[i].kinds[q]; }
    m /= cnt;
    std::printf("cluster %d: %d samples (%.2f mu) at %.4f %.4f %.4f  dend %.2f mu  max dline %.2f mu dih %.0f kinds/sample orig %.1f line %.1f cp %.1f kp %.1f\n", c, cnt, cnt * 0.25 * tolmu, m[0], m[1], m[2], dend / mu, dline / mu, dih,
      (double)kinds[0]/cnt, (double)kinds[1]/cnt, (double)kinds[2]/cnt, (double)kinds[3]/cnt);
  }
  ft::SurfaceDistance sd(mesh);
  {
    int flat = 0, flatline = 0; for (auto& t : enr.triangles) { V a = e.points.row(t[0]).transpose(), b = e.points.row(t[1]).transpose(), c = e.points.row(t[2]).transpose();
      double area = 0.5 * (b - a).cross(c - a).norm(); if (area < 1e-3 * mu * mu) { ++flat; int nl = 0; for (int j = 0; j < 3; ++j) nl += e.added[(size_t)t[j]] == 1; flatline += nl == 3; } }
    int rflat = 0; for (auto& t : raw.triangles) { V a = s.cloud.points.row(t[0]).transpose(), b = s.cloud.points.row(t[1]).transpose(), c = s.cloud.points.row(t[2]).transpose(); if (0.5 * (b - a).cross(c - a).norm() < 1e-3 * mu * mu) ++rflat; }
    std::printf("flat triangles enriched %d (all line points %d) raw %d of %zu\n", flat, flatline, rflat, enr.triangles.size());
  }
  if (const char* at = std::getenv("DUMP_AT")) {
    V c; std::sscanf(at, "%lf,%lf,%lf", &c[0], &c[1], &c[2]);
    for (Eigen::Index i = 0; i < e.points.rows(); ++i) { V p = e.points.row(i).transpose(); if ((p - c).norm() < 1.5 * mu) std::printf("pt %ld kind %d rel %.3f %.3f %.3f n %.2f %.2f %.2f sd %.3f side %d\n", (long)i, e.added[(size_t)i], (p-c)[0]/mu, (p-c)[1]/mu, (p-c)[2]/mu, e.normals(i,0), e.normals(i,1), e.normals(i,2), sd.distance(p)/mu, i < s.cloud.points.rows() ? f.recovery.side[(size_t)i] : -9); }
    for (auto& t : enr.triangles) { bool in = true; for (int j = 0; j < 3; ++j) in = in && (e.points.row(t[j]).transpose() - c).norm() < 1.5 * mu; if (in) std::printf("tri %d %d %d\n", t[0], t[1], t[2]); }
    if (std::getenv("POLES")) {
      namespace fd = featline::detect;
      fd::Frame fr;
      V lo = e.points.colwise().minCoeff().transpose(), hi = e.points.colwise().maxCoeff().transpose();
      V ctr = 0.5 * (lo + hi); double ext = (hi - lo).maxCoeff() * 0.5;
      fr.q.resize(e.points.rows(), 3);
      for (Eigen::Index i = 0; i < e.points.rows(); ++i) fr.q.row(i) = (e.points.row(i) - ctr.transpose()) / ext;
      fr.axes = Eigen::Matrix3d::Identity(); fr.thickness[0] = fr.thickness[1] = 1.0; fr.lo = lo; fr.hi = hi; fr.extent = 1.0;
      fd::Gabriel gb = fd::gabriel_triangles(fr, 1, 2);
      for (Eigen::Index i = 0; i < e.points.rows(); ++i) { V p = e.points.row(i).transpose(); if ((p - c).norm() < 1.0 * mu) { V d = gb.poles.dir[(size_t)i]; if (d.norm() > 0) d.normalize(); std::printf("pole %ld kind %d %.2f %.2f %.2f hull %d\n", (long)i, e.added[(size_t)i], d[0], d[1], d[2], gb.poles.on_hull[(size_t)i]); } }
    }
    {
      featline::DelaunayOptions go; go.umbrella = false;
      auto gab = featline::delaunay_graph(e.points, go);
      for (auto& t : gab.triangles) { bool in = true; for (int j = 0; j < 3; ++j) in = in && (e.points.row(t[j]).transpose() - c).norm() < 1.0 * mu; if (!in) continue;
        bool kept = std::binary_search(enr.triangles.begin(), enr.triangles.end(), t);
        V a = e.points.row(t[0]).transpose(), b = e.points.row(t[1]).transpose(), cc = e.points.row(t[2]).transpose(); V nn = (b - a).cross(cc - a).normalized();
        std::printf("gab %d %d %d kept %d n %.2f %.2f %.2f\n", t[0], t[1], t[2], (int)kept, nn[0], nn[1], nn[2]); }
    }
    for (auto& x : ft::sharp_mesh_edges(e.points, enr.triangles, 30.0)) if ((0.5*(x.a+x.b) - c).norm() < 1.5 * mu) std::printf("sharp rel %.3f %.3f %.3f -> %.3f %.3f %.3f\n", (x.a-c)[0]/mu, (x.a-c)[1]/mu, (x.a-c)[2]/mu, (x.b-c)[0]/mu, (x.b-c)[1]/mu, (x.b-c)[2]/mu);
  }
  {
    // added points: surface distance by kind and near/far truth
    std::vector<double> dist[4][2];
    for (Eigen::Index i = s.cloud.points.rows(); i < e.points.rows(); ++i) {
      V p = e.points.row(i).transpose(); double best = 1e9; for (auto& t : s.creases) best = std::min(best, segd(p, t));
      dist[e.added[(size_t)i]][best > 3 * mu].push_back(sd.distance(p) / mu);
    }
    for (int k = 1; k < 4; ++k) for (int fr = 0; fr < 2; ++fr) { auto& v = dist[k][fr]; if (v.empty()) continue; std::sort(v.begin(), v.end());
      std::printf("kind %d far %d: n %zu median %.3f p90 %.3f p99 %.3f max %.3f  >0.25: %zu\n", k, fr, v.size(), v[v.size()/2], v[v.size()*9/10], v[v.size()*99/100], v.back(), (size_t)(v.end() - std::upper_bound(v.begin(), v.end(), 0.25))); }
  }
  // false sharp edges enriched
  int fc = 0;
  for (auto& x : ft::sharp_mesh_edges(e.points, enr.triangles, 30.0)) {
    V mm = 0.5 * (x.a + x.b); double best = 1e9; for (auto& t : s.creases) best = std::min(best, segd(mm, t));
    if (best > 2 * mu) { double dl = 1e9; for (Eigen::Index i = 0; i < lines.vertices.rows(); ++i) dl = std::min(dl, (lines.vertices.row(i).transpose() - mm).norm());
      int ka = -1, kb = -1; for (Eigen::Index i = 0; i < e.points.rows(); ++i) { if ((e.points.row(i).transpose() - x.a).norm() < 1e-12) ka = e.added[(size_t)i]; if ((e.points.row(i).transpose() - x.b).norm() < 1e-12) kb = e.added[(size_t)i]; }
      if (fc++ < 400) std::printf("false %.4f %.4f %.4f len %.2f dtruth %.2f dline %.2f kinds %d %d sd %.2f %.2f\n", mm[0], mm[1], mm[2], (x.b - x.a).norm() / mu, best / mu, dl / mu, ka, kb, sd.distance(x.a)/mu, sd.distance(x.b)/mu); }
  }
  return 0;
}
