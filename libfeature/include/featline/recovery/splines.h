#pragma once
/// @file splines.h
/// Least-squares B-spline smoothing of feature strips and loops (paper
/// Sec. 4.1, "spline smoothing"): chord-length parameters t_p, smoothed
/// positions s(t_p) and directions s'(t_p).

#include <Eigen/Core>
#include <vector>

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

/// A uniform B-spline curve on the parameter domain [t_begin, t_end].
///
/// With m spans of length h = (t_end - t_begin) / m and degree p, `knots`
/// always holds m + 2p + 1 ascending values:
/// - open (clamped): p + 1 copies of t_begin, t_begin + i h (i = 1..m-1),
///   p + 1 copies of t_end; m + p control points.
/// - closed (periodic): knots[j] = t_begin + (j - p) h, j = 0..m+2p; m control
///   points, the j-th B-spline (j = 0..m+p-1) weighs control.row(j mod m), so
///   the curve is C^(p-1) across the seam t_begin == t_end.
/// A curve of zero length (all vertices coincident) has degree 0, one
/// control point and t_begin == t_end; it is that constant point. (If the
/// least-squares solve ever failed, fit_spline returns the same constant at
/// the centroid over the full domain.)
struct Spline {
  int degree = 3;                 ///< p
  bool closed = false;            ///< periodic (a loop)
  std::vector<double> knots;      ///< m + 2p + 1 values, see above
  Points control;                 ///< (m + p) x 3 (open) or m x 3 (closed)
  double t_begin = 0, t_end = 0;  ///< parameter domain (chord length); closed: period = t_end - t_begin

  /// Number of spans m.
  int spans() const { return static_cast<int>(knots.size()) - 2 * degree - 1; }
  /// s(t). Closed: t wraps around the period; open: t is clamped to the domain.
  Eigen::Vector3d position(double t) const;
  /// First derivative ds/dt (about unit length for chord-length parameters),
  /// with the same handling of t as position(). Zero for a constant curve.
  Eigen::Vector3d derivative(double t) const;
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

/// Points along the spline about `step` apart in arc length: an integer
/// number of equal arc-length pieces, the count rounded from length / step.
/// Open curves include both ends (at least 2 points); closed curves do not
/// repeat the first point (at least 3 points). A zero-length curve gives
/// its one point.
/// @param[in] step > 0, length units
/// @return K x 3 positions in curve order, starting at s(t_begin)
Points sample_spline(const Spline& spline, double step);

}  // namespace featline
