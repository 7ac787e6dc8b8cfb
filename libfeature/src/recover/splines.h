#pragma once
/// @file splines.h
/// Least-squares B-spline smoothing of feature strips and loops (paper
/// Sec. 4.1, "spline smoothing"): chord-length parameters t_p, smoothed
/// positions s(t_p) and directions s'(t_p).

#include <Eigen/Core>
#include <vector>

#include "featline/result.h"
#include "featline/types.h"

namespace featline {

/// Options of fit_spline.
struct SplineOptions {
  int degree = 3;             ///< B-spline degree, in [1, 7] (Sec. 4.1: low degree)
  double knot_spacing = 4.0;  ///< knot distance along the curve, in units of `unit` (the sampling density mu)
  /// Weight of a second-difference penalty on the control points, relative
  /// to the data term (dimensionless, >= 0). Keeps spans with few or no
  /// vertices well posed; values below 1e-9 act as 1e-9.
  double smoothing = 1e-3;
  void validate() const;
};

/// Result of fit_spline.
struct SplineFit {
  Spline spline;
  std::vector<double> params;  ///< #vertices: chord-length parameter t_p of every input vertex, ascending
  double rms = 0;              ///< RMS distance of the vertices to s(params), length units
};

/// Least-squares B-spline through an ordered polyline (Sec. 4.1).
///
/// Parameters are cumulative chord lengths from vertex 0 (t_0 = 0). The
/// number of spans is about length / (knot_spacing * unit), at least 1, at
/// most what the distinct vertices determine; the degree drops for 2-3
/// distinct vertices (2: a line, 3: a parabola through them). Open curves
/// get clamped uniform knots over [0, L]; loops periodic uniform knots over
/// [0, L_total], L_total including the closing segment. The control points
/// minimize sum_p |s(t_p) - p|^2 + smoothing * (N / #control) * sum_j
/// |c_(j-1) - 2 c_j + c_(j+1)|^2. Cost O(N) (banded normal equations).
/// Coincident consecutive vertices (zero chords) are allowed; a single
/// vertex or a zero-length curve gives a constant spline.
/// @param[in] vertices N x 3, N >= 1, finite, in curve order. For a loop each
///                     vertex is listed once; the segment last -> first is implied.
/// @param[in] closed   fit a periodic spline (loop)
/// @param[in] unit     > 0, length unit of opt.knot_spacing (the sampling density mu)
SplineFit fit_spline(const Points& vertices, bool closed, double unit, const SplineOptions& opt = {});

}  // namespace featline
