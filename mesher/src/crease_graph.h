#pragma once
/// @file crease_graph.h
/// The crease-aware neighbor graph of the mesher (paper Sec. 5.1): the
/// neighbor graph without the edges that join the two sides of a recovered
/// crease or two sectors of a junction, so that no local fit straddles a
/// crease.

#include <cstddef>

#include "featline/result.h"
#include "featline/types.h"

namespace featline::mesher {

/// Counts of crease_aware_graph.
struct CreaseGraphStats {
  std::size_t edges = 0;       ///< undirected edges of the input graph
  std::size_t cut_crease = 0;  ///< cut between the two sides of one crease strip
  std::size_t cut_sector = 0;  ///< cut between two sectors of one junction
  std::size_t cut_mixed = 0;   ///< cut between a strip side and a junction sector at that strip's end
};

/// `graph` (N vertices, input order) without the edges whose end points the
/// recovery put on different sides of one feature (RecoveryResult::side):
/// - both on one crease strip, on its two sides;
/// - both in one junction's neighborhood, in different sectors;
/// - one on a side of a strip, the other in a sector of a junction at an
///   end of that strip, when the junction plane nearest to the first point
///   (by more than 0.1 mu) is not the second point's sector.
/// Points without a side keep their edges, as do points labeled by two
/// different strips (two creases on either side of a narrow face).
/// @param points  N x 3 positions (input order)
/// @param result  a detection result with recovery (result.recovered)
/// @throws std::invalid_argument when the sizes differ or the result has no recovery.
NeighborGraph crease_aware_graph(const Points& points, const NeighborGraph& graph, const FeatureResult& result,
                                 CreaseGraphStats* stats = nullptr);

}  // namespace featline::mesher
