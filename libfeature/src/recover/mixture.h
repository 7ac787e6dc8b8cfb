#pragma once
/// @file mixture.h
/// Groupings of a neighborhood by planes for the wedge and corner fits
/// (paper Sec. 4.1, 4.2): hard regrouping by the nearest plane or a wedge's
/// bisector, the soft groups of the mixture model (this project's
/// addition), their residual statistics, and the side groups from votes.

#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "featline/types.h"
#include "geometry/quadratic_patch.h"
#include "recover/context.h"

namespace featline::recover {

// RMS distance of the points `ids` to `plane` (infinity for none).
double plane_rms(const Points& points, const std::vector<std::int32_t>& ids, const Plane& plane);

// Sum over `hood` of the squared distance to the nearest plane, each term
// capped at cap^2: how well a set of planes explains a neighborhood.
double truncated_cost(const Points& points, const std::vector<std::int32_t>& hood, const std::vector<Plane>& planes,
                      double cap);

// Assigns each point of `hood` to the nearest of `k` planes (k-plane
// regrouping); points within `margin` of being equally near two planes
// stay out. groups[0..k) are cleared and refilled.
void regroup(const Points& points, const std::vector<std::int32_t>& hood, const Plane* planes, std::size_t k,
             double margin, std::vector<std::int32_t>* groups);

// Regroups the neighbors of a wedge by the side of its two planes'
// bisector (Sec. 4.1); groups[0] and groups[1] are refilled.
void regroup_wedge(const Points& points, const std::vector<std::int32_t>& hood, const Plane* fitted,
                   std::vector<std::int32_t>* groups);

// Soft groups of the mixture model over `k` planes (k = 2: a wedge) with
// noise deviation `sigma` and a background term at `outlier` sigma; with
// `patches`, the distances to the k faces are those to their patches.
// Fills weights[t][j] for the hood's point j; false where the callers keep
// the hard fit.
bool mixture_weights(const Points& points, const std::vector<std::int32_t>& hood, const Plane* planes, std::size_t k,
                     double sigma, double outlier, std::vector<std::vector<double>>& weights,
                     const QuadraticPatch* patches = nullptr);

// Expectation-maximization of the mixture: `iterations` rounds of weights
// and weighted plane fits. `planes` is left unchanged on failure.
bool fit_mixture(const Points& points, const std::vector<std::int32_t>& hood, Plane* planes, std::size_t k,
                 double sigma, double outlier, int iterations);

// The points of `hood` with weight above kMinMixtureWeight for each face,
// and their weights: the weighted groups of the Ceres refinement.
void weighted_groups(const std::vector<std::int32_t>& hood, const std::vector<std::vector<double>>& weights,
                     std::vector<std::vector<std::int32_t>>& groups, std::vector<std::vector<double>>& group_weights);

// RMS distance of the points of groups[0 .. k) to their planes (0 for none).
double groups_rms(const Points& points, const std::vector<std::int32_t>* groups, const Plane* planes, std::size_t k);

// Kurtosis m4 / m2^2 of the distances of groups[0 .. k) to their planes:
// 3 for Gaussian noise, 1.8 for noise uniform across a slab.
double groups_kurtosis(const Points& points, const std::vector<std::int32_t>* groups, const Plane* planes,
                       std::size_t k);

// Groups from summed votes (point -> (vote, total weight)): the sign of the
// vote where it is at least `margin` of the weight, sorted by point.
SideGroups groups_from_votes(const std::unordered_map<std::int32_t, std::pair<double, double>>& votes, double margin);

// Which group (0/1) a point got from strip work `w`, or -1.
int group_of(const StripWork& w, std::int32_t q);

}  // namespace featline::recover
