#include "featline/feature_lines.h"

#include <algorithm>
#include <cmath>

namespace featline {

namespace {

using Vec3 = Eigen::Vector3d;

// Point at arc length s along the polyline `p` with cumulative lengths `cum`.
Vec3 at_length(const std::vector<Vec3>& p, const std::vector<double>& cum, double s) {
  const auto it = std::upper_bound(cum.begin(), cum.end(), s);
  std::size_t k = static_cast<std::size_t>(it - cum.begin());
  k = std::clamp<std::size_t>(k, 1, p.size() - 1);
  const double len = cum[k] - cum[k - 1];
  const double t = len > 0 ? std::clamp((s - cum[k - 1]) / len, 0.0, 1.0) : 0.0;
  return (1.0 - t) * p[k - 1] + t * p[k];
}

}  // namespace

ResampledLines resample_feature_lines(const Points& points, const FeatureResult& result, double spacing) {
  FEATLINE_CHECK(spacing > 0 && std::isfinite(spacing), "spacing must be positive");
  ResampledLines out;
  std::vector<Vec3> verts;
  const RecoveryResult& rec = result.recovery;
  const bool recovered = result.recovered && rec.lines.size() == result.strips.size();
  // Junction of each point id that is one.
  std::vector<std::int32_t> junction_at(result.labels.size(), -1);
  if (result.recovered)
    for (std::size_t j = 0; j < rec.junctions.size(); ++j)
      junction_at[static_cast<std::size_t>(rec.junctions[j])] = static_cast<std::int32_t>(j);
  out.junction_vertex.assign(rec.junctions.size(), -1);
  auto end_vertex = [&](std::int32_t point, const Vec3& at) {
    const std::int32_t j = junction_at[static_cast<std::size_t>(point)];
    if (j >= 0) {
      std::int32_t& v = out.junction_vertex[static_cast<std::size_t>(j)];
      if (v < 0) {
        v = static_cast<std::int32_t>(verts.size());
        verts.push_back(rec.corners[static_cast<std::size_t>(j)]);
      }
      return v;
    }
    verts.push_back(at);
    return static_cast<std::int32_t>(verts.size() - 1);
  };
  for (std::size_t s = 0; s < result.strips.size(); ++s) {
    const Strip& strip = result.strips[s];
    std::vector<Vec3> p;
    for (std::size_t i = 0; i < strip.vertices.size(); ++i)
      p.push_back(recovered ? Vec3(rec.lines[s].row(static_cast<Eigen::Index>(i)).transpose())
                            : Vec3(points.row(strip.vertices[i]).transpose()));
    // Recovered positions are projections onto fitted lines, which need
    // not advance monotonically along the strip: drop the steps back.
    if (p.size() >= 3) {
      std::vector<Vec3> kept{p.front()};
      const std::size_t n = p.size();
      for (std::size_t i = 1; i + 1 < n; ++i) {
        const Vec3 t = p[std::min(i + 2, n - 1)] - p[i >= 2 ? i - 2 : 0];
        if ((p[i] - kept.back()).dot(t) > 0 && (strip.closed || (p.back() - p[i]).dot(t) > 0)) kept.push_back(p[i]);
      }
      kept.push_back(p.back());
      p.swap(kept);
    }
    if (strip.closed && !p.empty()) p.push_back(p.front());
    std::vector<std::int32_t> chain;
    if (p.size() >= 2) {
      std::vector<double> cum(p.size(), 0.0);
      for (std::size_t i = 1; i < p.size(); ++i) cum[i] = cum[i - 1] + (p[i] - p[i - 1]).norm();
      const double length = cum.back();
      const auto segments =
          std::max<std::size_t>(strip.closed ? 3 : 1, static_cast<std::size_t>(std::lround(length / spacing)));
      if (strip.closed) {
        for (std::size_t k = 0; k < segments; ++k) {
          chain.push_back(static_cast<std::int32_t>(verts.size()));
          verts.push_back(at_length(p, cum, length * static_cast<double>(k) / static_cast<double>(segments)));
        }
      } else {
        chain.push_back(end_vertex(strip.vertices.front(), p.front()));
        for (std::size_t k = 1; k < segments; ++k) {
          chain.push_back(static_cast<std::int32_t>(verts.size()));
          verts.push_back(at_length(p, cum, length * static_cast<double>(k) / static_cast<double>(segments)));
        }
        chain.push_back(end_vertex(strip.vertices.back(), p.back()));
      }
    }
    out.chains.push_back(std::move(chain));
    out.closed.push_back(strip.closed);
    out.kind.push_back(strip.kind);
  }
  out.vertices.resize(static_cast<Eigen::Index>(verts.size()), 3);
  for (std::size_t i = 0; i < verts.size(); ++i) out.vertices.row(static_cast<Eigen::Index>(i)) = verts[i].transpose();
  return out;
}

}  // namespace featline
