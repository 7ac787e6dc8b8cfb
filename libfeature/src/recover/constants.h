#pragma once
/// @file constants.h
/// Tuning constants of the feature recovery (paper Sec. 4), one place for
/// all steps. Lengths are in mu (the local mean point distance) unless said
/// otherwise; each carries the reason for its value.

#include <cstddef>

namespace featline::recover {

constexpr double kTwoPi = 6.283185307179586476925;

// --- Groupings (Sec. 4.1, 4.2) ----------------------------------------------
// A point within this (in mu) of being equally near two planes belongs to
// neither: there the noise, not the geometry, picks the plane.
constexpr double kPlaneMargin = 0.1;
// Neighbors this close to a wedge's apex (in mu) cast no vote: the side of
// a point on the crease line is undetermined.
constexpr double kApexRadius = 0.3;

// --- Mixture fits (this project's addition to Sec. 4.1 and 4.2) -------------
// Largest number of faces of a mixture fit (the sectors of a junction).
constexpr std::size_t kMaxMixture = 16;
// Mixture terms exp(-x) with x above this are taken as 0: negligible
// against the largest term, which is 1.
constexpr double kMaxExponent = 40.0;
// Weights below this are left out of the Ceres refinement's groups: they
// add cost terms but no information.
constexpr double kMinMixtureWeight = 1e-3;
// Floor of a mixture's noise deviation, in mu: exact data gives hard groups.
constexpr double kMinMixtureSigma = 1e-6;
// The mixture assumes Gaussian noise along the normal (residual kurtosis 3).
// Residuals of lower kurtosis are box-like (1.8 for noise uniform across a
// slab, points in a solid shell): there the corner cell belongs to every
// face alike, and the hard groups stay.
constexpr double kMinMixtureKurtosis = 2.4;

// --- Junctions (Sec. 4.2) ---------------------------------------------------
// A junction's axis runs from its neighborhood's centroid to its point;
// where these are closer than this (in mu) the axis is against the strips.
constexpr double kMinAxis = 0.05;
// A junction of 4 or more strips is refined as one corner when the quadric
// corner lies within this many noise deviations of its planes (RMS);
// farther, it may hold two corners or a passing crease.
constexpr double kMergedCornerRms = 1.0;
// A junction is split into two corners where that model leaves the strips'
// spline points inside its neighborhood at most this share of the squared
// distance that one corner leaves them: a clear gain, not noise.
constexpr double kSplitGain = 0.5;
// The band in which a passing crease's two neighboring faces count as one
// face is at least this wide (in mu), whatever the noise.
constexpr double kMinPassingBand = 0.5;
// A junction is fitted on the grow_rings neighborhood where no sector's RMS
// residual there exceeds (1 + this) times the narrow fit's: more points
// lower the corner's variance while every sector stays planar.
constexpr double kJunctionGrowTolerance = 0.3;
// ... and on to the widest_rings neighborhood within (1 + this) of the
// grown fit's: the gain in points is smaller, so is the tolerance.
constexpr double kJunctionWidestTolerance = 0.1;
// A strip vertex near a junction gets a wedge fit of its own only where at
// least this many points of its neighborhood lie nearest the planes of its
// two sectors: fewer do not determine two planes.
constexpr std::size_t kJunctionWedgeMinPoints = 12;

// --- Consensus restarts (Sec. 4.1, 4.2) -------------------------------------
// At a junction of 4 or more strips a sector may hold two faces, and at a
// wedge whose votes give no line a side may hold both faces; the fits start
// again from consensus planes: points within this many noise deviations
// (the deviation taken as at least 0.1 mu) support a plane.
constexpr double kConsensusBand = 2.0;
// The noise deviation of the consensus band, in mu, is at least this, so
// that exact data still has a band.
constexpr double kMinBandNoise = 0.1;
// Point triples drawn per consensus plane: enough to hit a face that holds
// a third of the neighborhood with near certainty.
constexpr int kConsensusTrials = 96;

// --- Wedge fits (Sec. 4.1) --------------------------------------------------
// A grown wedge fit grows on to the widest_rings neighborhood where both
// sides' RMS residuals stay within (1 + this) times the grown fit's.
constexpr double kWidestTolerance = 0.2;
// A wedge's widest fit starts from its grown fit's planes, already close:
// one regrouping and this many rounds of the mixture do.
constexpr int kWidestRounds = 1;
// A crease vertex without a fit of its own takes a neighbor's line only
// where that moves it at most this, in mu: farther, near a corner, the line
// is another crease's.
constexpr double kBorrowedMove = 1.2;
// ... from a neighbor at most this many strip vertices (about 1 mu apart) away.
constexpr std::size_t kBorrowedReach = 4;

// --- The final guard (guard.cpp, Sec. 4) ------------------------------------
// The guard's bounds take this many noise deviations (RecoveryOptions::
// noise, in mu) on top: the detected points and the fits' points are
// displaced by the noise. (A crease point without neighbors along its
// strip to judge it may lie max_move mu, the wedge fits' own bound, plus
// these from its detected point.)
constexpr double kGuardNoiseDeviations = 3.0;
// A corner may lie this much (in mu, plus the noise deviations) beyond the
// bound of its own fit, max_move mu or its neighborhood's radius: a
// detected junction point lies where the crease pattern's strips meet,
// often several spacings from the corner.
constexpr double kGuardCornerMove = 2.0;
// Strip vertices on each side whose local line judges a vertex: about
// 3 mu of the crease each way, short enough to be straight on curved
// creases, with 6 points for a median that ignores 2 thrown ones.
constexpr std::size_t kGuardReach = 3;
// A vertex is off its neighbors' line where it lies farther from it than
// this many times their median distance to it...
constexpr double kGuardSpread = 4.0;
// ... and farther than this (in mu, plus the noise deviations): closer, the
// noise alone may put it there.
constexpr double kGuardOffLine = 1.0;

}  // namespace featline::recover
