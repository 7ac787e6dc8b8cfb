#pragma once
/// @file consensus.h
/// Consensus planes (random sample consensus, Fischler & Bolles 1981): the
/// plane through the most points of a set within a band, for a fit whose
/// least-squares start lies between two faces (paper Sec. 4.1, 4.2).

#include <cstdint>
#include <vector>

#include "featline/types.h"

namespace featline {

/// The plane through the most points of `ids` within `band` (length units):
/// planes through `trials` point triples drawn by a splitmix64 generator
/// seeded with `seed` (the same seed gives the same plane), the best one
/// refitted twice by least squares to its points within the band.
/// @return false for fewer than 3 points or no plane with 3 points in the
///         band (`plane` unchanged)
bool consensus_plane(const Points& points, const std::vector<std::int32_t>& ids, double band, int trials,
                     std::uint64_t seed, Plane& plane);

}  // namespace featline
