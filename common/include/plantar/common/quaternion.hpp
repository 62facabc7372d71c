// Unit quaternions for rotations, Hamilton convention, stored w-x-y-z.
//
// q = w + x i + y j + z k with i² = j² = k² = ijk = −1. A unit quaternion q rotates a vector v
// (frame B -> frame A when q is the orientation of B in A) as v' = q ⊗ (0, v) ⊗ q*.
// Header-only, no heap, no exceptions: usable in firmware and on the host.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()

namespace plantar {

template <typename T>
struct Quaternion {
  T w{1};
  T x{0};
  T y{0};
  T z{0};

  static constexpr Quaternion identity() { return {T(1), T(0), T(0), T(0)}; }

  // Rotation of angle_rad about a unit axis (the axis is not normalised here).
  static Quaternion from_axis_angle(const Eigen::Matrix<T, 3, 1>& unit_axis, T angle_rad) {
    const T half = angle_rad / T(2);
    const T s = std::sin(half);
    return {std::cos(half), unit_axis.x() * s, unit_axis.y() * s, unit_axis.z() * s};
  }

  constexpr Quaternion conjugate() const { return {w, -x, -y, -z}; }

  constexpr T squared_norm() const { return w * w + x * x + y * y + z * z; }

  T norm() const { return std::sqrt(squared_norm()); }

  // Returns the identity for a zero or non-finite quaternion rather than propagating NaN.
  Quaternion normalized() const {
    const T n = norm();
    if (!(n > T(0)) || !std::isfinite(n)) {
      return identity();
    }
    const T inv = T(1) / n;
    return {w * inv, x * inv, y * inv, z * inv};
  }

  Eigen::Matrix<T, 3, 1> vec() const { return {x, y, z}; }

  // v' = q ⊗ (0, v) ⊗ q* for a unit q, by the expanded form v + 2w (u × v) + 2 u × (u × v).
  Eigen::Matrix<T, 3, 1> rotate(const Eigen::Matrix<T, 3, 1>& v) const {
    const Eigen::Matrix<T, 3, 1> u = vec();
    const Eigen::Matrix<T, 3, 1> t = T(2) * u.cross(v);
    return v + w * t + u.cross(t);
  }

  template <typename U>
  constexpr Quaternion<U> cast() const {
    return {static_cast<U>(w), static_cast<U>(x), static_cast<U>(y), static_cast<U>(z)};
  }
};

// Hamilton product a ⊗ b: applying b then a.
template <typename T>
constexpr Quaternion<T> operator*(const Quaternion<T>& a, const Quaternion<T>& b) {
  return {
      a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
      a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

using Quaternionf = Quaternion<float>;
using Quaterniond = Quaternion<double>;

}  // namespace plantar
