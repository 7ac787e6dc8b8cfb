#pragma once
/// @file line_smoothing.h
/// Smoothing of the recovered crease lines along their strips (this
/// project's addition to Sec. 4.1): each wedge fit places its crease point
/// from a neighborhood of its own, so the recovered points scatter about
/// the line by the fits' noise; a local regression along the strip averages
/// it out.

#include <vector>

#include "featline/types.h"

namespace featline {

/// Options of smooth_polyline.
struct LineSmoothingOptions {
  double half_width = 1.0;    ///< of the kernel, in parameter (length) units, > 0
  int robust_iterations = 2;  ///< reweighting rounds (bisquare), 0 .. 100
  /// Throws std::invalid_argument unless half_width is positive and finite
  /// and robust_iterations lies in [0, 100].
  void validate() const;
};

/// Locally weighted quadratic regression (LOESS, Cleveland 1979) of the
/// vertices of a polyline against their parameters: vertex i moves to the
/// value at t_i of the quadratic in t fitted, per coordinate, to the
/// vertices with |t_j - t_i| < h under the tricube weight (1 - |u|^3)^3,
/// u = (t_j - t_i) / h. Then `robust_iterations` times: each vertex is
/// weighted by the bisquare (1 - (e / 6 s)^2)^2 of its distance e from its
/// smoothed position, s the median of these distances, and the fits are
/// repeated (a far-off vertex drops out).
///
/// A vertex whose window does not determine a quadratic (fewer than 3
/// distinct parameters with positive weight) keeps its position, as do the
/// `fixed` vertices (which still count as data).
///
/// @param positions m x 3
/// @param params    m parameters, non-decreasing (chord length along the line)
/// @param closed    the polyline is a loop: parameters wrap around with `period`
/// @param period    length of the loop (> params.back() - params.front()); ignored when open
/// @param fixed     empty, or m flags: nonzero keeps the vertex in place
/// Throws std::invalid_argument on sizes that differ, parameters that are not
/// finite or decrease, a period that does not exceed their span, or invalid options.
Points smooth_polyline(const Points& positions, const std::vector<double>& params, bool closed, double period,
                       const std::vector<char>& fixed, const LineSmoothingOptions& opt);

}  // namespace featline
