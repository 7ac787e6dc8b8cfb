#pragma once
/// @file feature_lines.h
/// The recovered feature lines resampled by arc length, junctions shared by
/// the strips that meet there: the mesher's constrained edges (Sec. 5.1)
/// and the enrichment's line samples (Sec. 5.2).

#include <cstdint>
#include <vector>

#include "featline/result.h"
#include "featline/types.h"

namespace featline {

/// Resampled feature lines.
struct ResampledLines {
  Points vertices;  ///< M x 3
  /// Per strip of the result (same order): its vertex chain; a closed strip
  /// does not repeat its first vertex.
  std::vector<std::vector<std::int32_t>> chains;
  std::vector<bool> closed;       ///< per strip
  std::vector<FeatureKind> kind;  ///< per strip
  /// Vertex of each junction (RecoveryResult::junctions order), the
  /// recovered corner; -1 for a junction no strip ends at.
  std::vector<std::int32_t> junction_vertex;
};

/// Resamples each strip of `result` (its recovered line when the result has
/// a recovery, else its detected points) into segments of about `spacing`
/// (at least one segment per strip, three per loop). Strip ends at the same
/// junction share one vertex at the recovered corner; other ends keep their
/// own. Deterministic.
/// @throws std::invalid_argument unless spacing > 0.
ResampledLines resample_feature_lines(const Points& points, const FeatureResult& result, double spacing);

}  // namespace featline
