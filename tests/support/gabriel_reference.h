#pragma once
/// @file gabriel_reference.h
/// The Gabriel test of one triangle by brute force, written apart from the
/// library's (a reference must not share the code it checks): the smallest
/// sphere through a, b, c is centered at the triangle's circumcenter, here
/// from barycentric weights of the squared side lengths; the triangle is
/// Gabriel when no other point lies strictly inside it (a relative 1e-10 of
/// the squared radius allowed for roundoff, the library's documented
/// contract). A degenerate (collinear) triangle is never Gabriel.

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <stdexcept>

#include "featline/types.h"

namespace featline::testing {

/// See the file comment. @throws std::invalid_argument for ids out of range
/// or not distinct. O(N).
inline bool is_gabriel_reference(const Points& points, std::int32_t a, std::int32_t b, std::int32_t c) {
  const Eigen::Index n = points.rows();
  if (a < 0 || b < 0 || c < 0 || a >= n || b >= n || c >= n)
    throw std::invalid_argument("is_gabriel_reference: ids out of range");
  if (a == b || b == c || a == c) throw std::invalid_argument("is_gabriel_reference: ids must be distinct");
  const Eigen::Vector3d pa = points.row(a).transpose(), pb = points.row(b).transpose(), pc = points.row(c).transpose();
  // Squared side lengths opposite each vertex.
  const double la = (pb - pc).squaredNorm(), lb = (pc - pa).squaredNorm(), lc = (pa - pb).squaredNorm();
  const double wa = la * (lb + lc - la), wb = lb * (lc + la - lb), wc = lc * (la + lb - lc);
  const double sum = wa + wb + wc;  // 16 area^2
  // Collinear: 16 area^2 = 4 |u|^2 |v|^2 sin^2 for two sides u, v; a sine
  // of at most 1e-12 is no triangle.
  if (!(sum > 4.0 * 1e-24 * std::max({la * lb, lb * lc, lc * la}))) return false;
  const Eigen::Vector3d center = (wa * pa + wb * pb + wc * pc) / sum;
  const double r2 = ((center - pa).squaredNorm() + (center - pb).squaredNorm() + (center - pc).squaredNorm()) / 3.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (i == a || i == b || i == c) continue;
    if ((points.row(i).transpose() - center).squaredNorm() < r2 * (1.0 - 1e-10)) return false;
  }
  return true;
}

}  // namespace featline::testing
