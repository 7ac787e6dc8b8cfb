#include "featline/mesher/crease_graph.h"

#include <algorithm>
#include <limits>

#include "geometry/plane.h"

namespace featline::mesher {

namespace {

enum class Cut { Keep, Crease, Sector, Mixed };

}  // namespace

NeighborGraph crease_aware_graph(const Points& points, const NeighborGraph& graph, const FeatureResult& result,
                                 CreaseGraphStats* stats) {
  const std::size_t n = graph.num_vertices();
  FEATLINE_CHECK(result.recovered, "crease_aware_graph needs a result with recovery");
  FEATLINE_CHECK(static_cast<std::size_t>(points.rows()) == n && result.recovery.side.size() == n,
                 "points, graph and result differ in size");
  const RecoveryResult& rec = result.recovery;
  const std::vector<std::int32_t>& side = rec.side;
  const std::int32_t strip_ids = rec.sector_base.empty() ? std::numeric_limits<std::int32_t>::max()
                                                         : rec.sector_base.front();
  // Junction of a sector label: the last base not above it.
  auto junction_of = [&](std::int32_t label) {
    const auto it = std::upper_bound(rec.sector_base.begin(), rec.sector_base.end(), label);
    return static_cast<std::size_t>(it - rec.sector_base.begin()) - 1;
  };
  // Junction index of each junction point id, for the strips' ends.
  std::vector<std::int32_t> junction_at(n, -1);
  for (std::size_t j = 0; j < rec.junctions.size(); ++j) junction_at[static_cast<std::size_t>(rec.junctions[j])] =
      static_cast<std::int32_t>(j);
  auto strip_ends_at = [&](std::size_t s, std::size_t j) {
    const Strip& st = result.strips[s];
    if (st.vertices.empty() || st.closed) return false;
    return junction_at[static_cast<std::size_t>(st.vertices.front())] == static_cast<std::int32_t>(j) ||
           junction_at[static_cast<std::size_t>(st.vertices.back())] == static_cast<std::int32_t>(j);
  };
  const double mu = result.mean_density > 0 ? result.mean_density : 1.0;
  auto decide = [&](std::int32_t i, std::int32_t k) {
    const std::int32_t a = side[static_cast<std::size_t>(i)], b = side[static_cast<std::size_t>(k)];
    if (a < 0 || b < 0 || a == b) return Cut::Keep;
    const bool a_strip = a < strip_ids, b_strip = b < strip_ids;
    if (a_strip && b_strip) return a / 2 == b / 2 ? Cut::Crease : Cut::Keep;
    if (!a_strip && !b_strip) return junction_of(a) == junction_of(b) ? Cut::Sector : Cut::Keep;
    const std::int32_t strip_label = a_strip ? a : b, sector_label = a_strip ? b : a;
    const std::int32_t strip_point = a_strip ? i : k;
    const std::size_t s = static_cast<std::size_t>(strip_label / 2), j = junction_of(sector_label);
    if (j >= rec.corner_planes.size() || rec.corner_planes[j].empty() || !strip_ends_at(s, j)) return Cut::Keep;
    const auto& planes = rec.corner_planes[j];
    const int t = nearest_plane(points.row(strip_point).transpose(), planes.data(), planes.size(), 0.1 * mu);
    return t >= 0 && t != sector_label - rec.sector_base[j] ? Cut::Mixed : Cut::Keep;
  };

  NeighborGraph out;
  out.offsets.assign(n + 1, 0);
  std::vector<std::int32_t> targets;
  targets.reserve(graph.targets.size());
  CreaseGraphStats st;
  for (std::size_t i = 0; i < n; ++i) {
    for (const std::int32_t* k = graph.begin(i); k != graph.end(i); ++k) {
      const Cut c = decide(static_cast<std::int32_t>(i), *k);
      const bool once = static_cast<std::size_t>(*k) > i;  // count each undirected edge once
      if (once) ++st.edges;
      if (c == Cut::Keep) {
        targets.push_back(*k);
        continue;
      }
      if (!once) continue;
      if (c == Cut::Crease) ++st.cut_crease;
      if (c == Cut::Sector) ++st.cut_sector;
      if (c == Cut::Mixed) ++st.cut_mixed;
    }
    out.offsets[i + 1] = static_cast<std::int64_t>(targets.size());
  }
  out.targets = std::move(targets);
  if (stats) *stats = st;
  return out;
}

}  // namespace featline::mesher
