#pragma once
// Shared helpers of the mesher's private parts: the vector type, edge keys
// of triangle lists and the smallest angle of a triangle.

#include <Eigen/Core>
#include <cstdint>
#include <utility>

namespace featline::mesher::detail {

using Vec3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

// Key of the undirected edge a - b.
inline std::uint64_t edge_key(std::int32_t a, std::int32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

// Smallest angle of the triangle (a, b, c), radians.
double smallest_angle(const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace featline::mesher::detail
