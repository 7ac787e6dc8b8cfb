/// @file delaunay_qhull.cpp
/// The Delaunay triangulation of delaunay_graph (Sec. 1.1) by reentrant
/// Qhull, silenced, read back as simplices with their neighbors.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "detect/delaunay_internal.h"
#include "detect/delaunay.h"

extern "C" {
#include <libqhull_r/libqhull_r.h>
}

namespace featline::detect {
namespace {

// Qhull's joggle (option QJ) as a fraction of the extent: large enough that
// Qhull does not restart with a larger one on surface samples (each restart
// costs a whole run), far below any sample spacing of interest.
constexpr double kJoggle = 1e-7;

// One reentrant Qhull instance whose messages go to a memory buffer, so
// that the library prints nothing.
class QhullRun {
 public:
  QhullRun() : qh_(std::make_unique<qhT>()) {
    err_ = open_memstream(&buf_, &len_);
    if (!err_) err_ = std::fopen("/dev/null", "w");
    qh_zero(qh_.get(), err_);
  }
  ~QhullRun() { release(); }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;

  // Runs Qhull on n points of dimension dim; returns Qhull's exit code.
  int run(int dim, int n, double* coords, const std::string& options) {
    std::string cmd = "qhull " + options;
    started_ = true;
    return qh_new_qhull(qh_.get(), dim, n, coords, False, cmd.data(), nullptr, err_);
  }
  qhT* qh() { return qh_.get(); }

  // Qhull's error line (the first one naming an error), on one line.
  std::string error_line() {
    if (!err_) return "no message";
    std::fflush(err_);
    const std::string text = buf_ ? std::string(buf_, len_) : std::string();
    std::string first;
    std::size_t pos = 0;
    while (pos < text.size()) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string::npos) end = text.size();
      std::string line = text.substr(pos, end - pos);
      pos = end + 1;
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
      if (line.empty()) continue;
      if (first.empty()) first = line;
      if (line.find("error") != std::string::npos) return line;
    }
    return first.empty() ? "no message" : first;
  }

  // Frees Qhull's memory.
  void release() {
    if (started_) {
      int curlong = 0;
      int totlong = 0;
      qh_freeqhull(qh_.get(), !qh_ALL);
      qh_memfreeshort(qh_.get(), &curlong, &totlong);
      started_ = false;
    }
    if (err_) std::fclose(err_);
    err_ = nullptr;
    std::free(buf_);
    buf_ = nullptr;
  }

 private:
  std::unique_ptr<qhT> qh_;
  FILE* err_ = nullptr;
  char* buf_ = nullptr;
  std::size_t len_ = 0;
  bool started_ = false;
};

std::string qhull_options(double extent) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "d Qbb Qc QJ%.3g", std::max(kJoggle * extent, 1e-300));
  return buf;
}

}  // namespace

int qhull_delaunay(const Points& q, const std::vector<std::int32_t>& ids, int dim, const Vec3& u, const Vec3& v,
                   double extent, int threads, Simplices* out, std::string* message) {
  const int n = static_cast<int>(ids.size());
  std::vector<double> coords(ids.size() * static_cast<std::size_t>(dim));
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const Vec3 p = q.row(ids[k]).transpose();
    if (dim == 3) {
      for (int d = 0; d < 3; ++d) coords[3 * k + static_cast<std::size_t>(d)] = p[d];
    } else {
      coords[2 * k] = p.dot(u);
      coords[2 * k + 1] = p.dot(v);
    }
  }
  QhullRun run;
  const int code = run.run(dim, n, coords.data(), qhull_options(extent));
  if (code != qh_ERRnone) {
    *message = run.error_line();
    return code;
  }
  qhT* qh = run.qh();
  const int nv = dim + 1;
  const coordT* first = qh->first_point;
  const std::ptrdiff_t span = static_cast<std::ptrdiff_t>(qh->num_points) * qh->hull_dim;
  auto vertex_id = [&](const vertexT* vx) -> std::int32_t {
    const std::ptrdiff_t off = vx->point - first;
    return off >= 0 && off < span ? ids[static_cast<std::size_t>(off / qh->hull_dim)] : -1;
  };
  // One walk over Qhull's facet list numbers the lower (Delaunay) facets
  // through their visitid (free once Qhull is done) and copies their vertex
  // and neighbor pointers; a second, flat pass resolves them (independent
  // loads instead of a pointer chase per facet).
  const auto snv = static_cast<std::size_t>(nv);
  std::vector<const vertexT*> vp;
  std::vector<const facetT*> fp;
  vp.reserve(static_cast<std::size_t>(qh->num_facets) * snv);
  fp.reserve(static_cast<std::size_t>(qh->num_facets) * snv);
  std::size_t count = 0;
  facetT* facet;
  FORALLfacets {
    if (facet->upperdelaunay) continue;
    if (!facet->simplicial || qh_setsize(qh, facet->vertices) != nv || qh_setsize(qh, facet->neighbors) != nv) {
      *message = "non-simplicial Delaunay facet despite option QJ";
      return qh_ERRqhull;
    }
    facet->visitid = static_cast<unsigned int>(count++);
    for (std::size_t i = 0; i < snv; ++i) {
      vp.push_back(static_cast<const vertexT*>(SETelem_(facet->vertices, i)));
      fp.push_back(static_cast<const facetT*>(SETelem_(facet->neighbors, i)));
    }
  }
  out->dim = dim;
  out->v.resize(count * snv);
  out->nb.resize(count * snv);
  bool inside = true;
  // The k-th neighbor of a simplicial facet is opposite its k-th vertex.
#pragma omp parallel for num_threads(threads) schedule(static) reduction(&& : inside)
  for (std::int64_t j = 0; j < static_cast<std::int64_t>(count * snv); ++j) {
    const auto sj = static_cast<std::size_t>(j);
    const std::int32_t id = vertex_id(vp[sj]);
    inside = inside && id >= 0;
    out->v[sj] = id;
    out->nb[sj] = fp[sj]->upperdelaunay ? -1 : static_cast<std::int32_t>(fp[sj]->visitid);
  }
  if (!inside) {
    *message = "Delaunay facet with a vertex outside the input";
    return qh_ERRqhull;
  }
  // Points Qhull left out (none are expected with QJ): option Qc keeps them
  // with a facet; attach each to the nearest vertex of that facet.
  if (qh->num_vertices < n) {
    std::vector<std::uint8_t> is_vertex(static_cast<std::size_t>(n), 0);
    vertexT* vertex;
    FORALLvertices {
      const std::ptrdiff_t off = vertex->point - first;
      if (off >= 0 && off < span) is_vertex[static_cast<std::size_t>(off / qh->hull_dim)] = 1;
    }
    std::vector<std::uint8_t> done(static_cast<std::size_t>(n), 0);
    FORALLfacets {
      if (!facet->coplanarset) continue;
      for (int k = 0, ks = qh_setsize(qh, facet->coplanarset); k < ks; ++k) {
        const std::ptrdiff_t off = static_cast<pointT*>(SETelem_(facet->coplanarset, k)) - first;
        if (off < 0 || off >= span) continue;
        const auto pk = static_cast<std::size_t>(off / qh->hull_dim);
        if (is_vertex[pk] || done[pk]) continue;
        done[pk] = 1;
        const std::int32_t p = ids[pk];
        std::int32_t best = -1;
        double best_d = std::numeric_limits<double>::infinity();
        for (int i = 0, vs = qh_setsize(qh, facet->vertices); i < vs; ++i) {
          const std::int32_t w = vertex_id(static_cast<vertexT*>(SETelem_(facet->vertices, i)));
          if (w < 0) continue;
          const double d = (q.row(p) - q.row(w)).squaredNorm();
          if (d < best_d || (d == best_d && w < best)) {
            best_d = d;
            best = w;
          }
        }
        out->left_out.push_back({p, best});
      }
    }
    for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k)
      if (!is_vertex[k] && !done[k]) out->left_out.push_back({ids[k], -1});
  }
  return qh_ERRnone;
}

[[noreturn]] void throw_qhull(int code, const std::string& message) {
  throw DelaunayError("delaunay_graph: Qhull failed (exit code " + std::to_string(code) + "): " + message);
}

}  // namespace featline::detect
