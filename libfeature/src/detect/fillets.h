#pragma once
/// @file fillets.h
/// Crease strips that are fillets: round edges between two flat faces,
/// across which the one-sided normals turn gradually, where across a crease
/// they turn in one step (docs/design.md#fillets).

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "detect/neighbor_graph.h"
#include "featline/types.h"

namespace featline {

/// Options of drop_fillets. Lengths in mu (the mean sampling density).
struct FilletOptions {
  double window = 2.0;       ///< the normals read at a station lie within this
  double faces_from = 2.5;   ///< the faces are read from this far from a station ...
  double faces_to = 4.0;     ///< ... to this far
  int rings = 6;             ///< graph rings gathered around a station (to reach faces_to)
  double face_deg = 10.0;    ///< a face's points: normals within this of an end of the arc (or 3 sigma)
  double face_rms = 0.05;    ///< a face is flat: its plane's RMS residual at most this ...
  double face_noise = 1.5;   ///< ... plus this many noise sigmas
  double noise_band = 5.0;   ///< the middle of the arc stays this many noise sigmas (radians) off its ends
  double max_share = 0.2;    ///< a strip whose stations' median middle share reaches this is a fillet
  int stride = 2;            ///< every stride-th strip vertex is a station
  int threads = 0;           ///< 0: OpenMP's default
  void validate() const;
};

/// The one-sided normals `ids` seen along the feature: the doubled angle of
/// each in the plane of their scatter's two main axes puts them on an arc
/// (the widest gap between them is where the arc is not). Returns the share
/// of them in the arc's middle half, its ends at the 5th and 95th
/// percentiles, each end's margin at least `margin` (radians of doubled
/// angle); -1 for fewer than 8 normals. `ends`, if given, gets the arc's two
/// end normals.
double middle_share(const Points& normals, const std::vector<std::int32_t>& ids, double margin,
                    Eigen::Vector3d* ends = nullptr);

/// Drops the crease strips that are fillets. A station (every `stride`-th
/// vertex of a strip, none within faces_to of a junction, where a third
/// face is in view) counts where the points between faces_from and faces_to
/// of it whose normals are near either end of the arc fit a plane per end
/// (the two faces); its value is middle_share of the normals within
/// `window`. A strip whose counting stations are at least two and half of
/// its stations, with a median share of at least max_share, is a fillet: at
/// a crease the normals sit at the arc's ends (each side's points take its
/// plane, those on the crease a blend of both), across a fillet they spread
/// over it.
/// @param normals  N x 3, the one-sided normals (normal_jumps)
/// @param mu       mean sampling density
/// @param sigma    the noise estimate's sigma (residual per mu)
/// @param dropped  if given, gets the number of strips dropped
/// @return the pattern less the fillets' edges, in its order
std::vector<Edge> drop_fillets(const Points& points, const NeighborGraph& graph, const std::vector<Edge>& pattern,
                               const Points& normals, double mu, double sigma, const FilletOptions& opt = {},
                               std::size_t* dropped = nullptr);

}  // namespace featline
