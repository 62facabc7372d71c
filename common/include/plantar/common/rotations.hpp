// Rotations: unit quaternion <-> rotation matrix, SO(3) exp/log, the roll-pitch-yaw convention of
// seed 000, and the projection of a 3-D orientation onto a plane angle (seed 001 §IV).
//
// Conventions (shared with quaternion.hpp):
//   - A rotation R (or unit quaternion q) is the orientation of a body frame B in a world frame W:
//     v_W = R v_B = q ⊗ (0, v_B) ⊗ q*. World axes: x forward, y left, z up.
//   - Rotation vectors (SO(3) exp/log) are axis * angle_rad, right-handed.
//   - Roll-pitch-yaw is the Z-Y-X intrinsic sequence R = Rz(yaw) Ry(pitch) Rx(roll). Seed 000
//     parametrises the sole orientation as Υ = (θ, φ, ψ) and names ψ the yaw and (θ, φ) the roll
//     and pitch, in that order, without writing the matrix; we read it as the usual humanoid
//     (HRP / OpenHRP) rpy convention: θ = roll about x, φ = pitch about y, ψ = yaw about z, and
//     R(θ, φ, ψ) = Rz(ψ) Ry(φ) Rx(θ). RollPitchYaw{roll, pitch, yaw} below is exactly that Υ.
//
// Pure conversions never produce NaN from finite input; non-finite input gives the identity
// (via Quaternion::normalized) and should be rejected upstream (Madgwick flags it).
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "plantar/common/quaternion.hpp"

namespace plantar {

// ---------------------------------------------------------------------------------------------
// Quaternion <-> rotation matrix
// ---------------------------------------------------------------------------------------------

// Rotation matrix of a unit quaternion; R v equals q.rotate(v).
template <typename T>
Eigen::Matrix<T, 3, 3> rotation_matrix(const Quaternion<T>& q) {
  const T w = q.w, x = q.x, y = q.y, z = q.z;
  Eigen::Matrix<T, 3, 3> r;
  r << T(1) - T(2) * (y * y + z * z), T(2) * (x * y - w * z), T(2) * (x * z + w * y),
      T(2) * (x * y + w * z), T(1) - T(2) * (x * x + z * z), T(2) * (y * z - w * x),
      T(2) * (x * z - w * y), T(2) * (y * z + w * x), T(1) - T(2) * (x * x + y * y);
  return r;
}

// Shepperd's method: divide by the largest of 4w², 4x², 4y², 4z² so no branch loses precision
// near 180° rotations. Returns the representative with w >= 0.
template <typename T>
Quaternion<T> quaternion_from_rotation_matrix(const Eigen::Matrix<T, 3, 3>& r) {
  const T trace = r(0, 0) + r(1, 1) + r(2, 2);
  Quaternion<T> q;
  if (trace >= r(0, 0) && trace >= r(1, 1) && trace >= r(2, 2)) {
    const T s = T(2) * std::sqrt(T(1) + trace);  // 4w
    q = {s / T(4), (r(2, 1) - r(1, 2)) / s, (r(0, 2) - r(2, 0)) / s, (r(1, 0) - r(0, 1)) / s};
  } else if (r(0, 0) >= r(1, 1) && r(0, 0) >= r(2, 2)) {
    const T s = T(2) * std::sqrt(T(1) + r(0, 0) - r(1, 1) - r(2, 2));  // 4x
    q = {(r(2, 1) - r(1, 2)) / s, s / T(4), (r(0, 1) + r(1, 0)) / s, (r(0, 2) + r(2, 0)) / s};
  } else if (r(1, 1) >= r(2, 2)) {
    const T s = T(2) * std::sqrt(T(1) + r(1, 1) - r(0, 0) - r(2, 2));  // 4y
    q = {(r(0, 2) - r(2, 0)) / s, (r(0, 1) + r(1, 0)) / s, s / T(4), (r(1, 2) + r(2, 1)) / s};
  } else {
    const T s = T(2) * std::sqrt(T(1) + r(2, 2) - r(0, 0) - r(1, 1));  // 4z
    q = {(r(1, 0) - r(0, 1)) / s, (r(0, 2) + r(2, 0)) / s, (r(1, 2) + r(2, 1)) / s, s / T(4)};
  }
  if (q.w < T(0)) {
    q = {-q.w, -q.x, -q.y, -q.z};
  }
  return q.normalized();
}

// ---------------------------------------------------------------------------------------------
// SO(3) exponential and logarithm
// ---------------------------------------------------------------------------------------------

template <typename T>
Eigen::Matrix<T, 3, 3> skew(const Eigen::Matrix<T, 3, 1>& v) {
  Eigen::Matrix<T, 3, 3> k;
  k << T(0), -v.z(), v.y(), v.z(), T(0), -v.x(), -v.y(), v.x(), T(0);
  return k;
}

// Below this angle sin(θ/2)/θ is replaced by its Taylor series (the division would be 0/0).
template <typename T>
constexpr T small_angle_rad() {
  return T(1e-4);
}

// exp of a rotation vector as a unit quaternion: (cos(θ/2), sin(θ/2) axis).
template <typename T>
Quaternion<T> quaternion_exp(const Eigen::Matrix<T, 3, 1>& rotation_vector_rad) {
  const T angle_rad = rotation_vector_rad.norm();
  const T half = angle_rad / T(2);
  // sin(θ/2)/θ -> 1/2 - θ²/48 for small θ.
  const T k = angle_rad < small_angle_rad<T>() ? T(0.5) - angle_rad * angle_rad / T(48)
                                               : std::sin(half) / angle_rad;
  return {std::cos(half), k * rotation_vector_rad.x(), k * rotation_vector_rad.y(),
          k * rotation_vector_rad.z()};
}

// log of a unit quaternion as a rotation vector with angle in [0, π] (q and -q give the same).
// atan2 keeps full precision both near 0 and near π.
template <typename T>
Eigen::Matrix<T, 3, 1> quaternion_log(const Quaternion<T>& q_in) {
  const Quaternion<T> q = q_in.w < T(0) ? Quaternion<T>{-q_in.w, -q_in.x, -q_in.y, -q_in.z} : q_in;
  const Eigen::Matrix<T, 3, 1> v = q.vec();
  const T sin_half = v.norm();
  if (sin_half < small_angle_rad<T>() * q.w) {
    // θ/sin(θ/2) -> 2/w (1 + |v|²/(3w²)) for small |v|.
    return (T(2) / q.w) * (T(1) + sin_half * sin_half / (T(3) * q.w * q.w)) * v;
  }
  const T angle_rad = T(2) * std::atan2(sin_half, q.w);
  return (angle_rad / sin_half) * v;
}

template <typename T>
Eigen::Matrix<T, 3, 3> so3_exp(const Eigen::Matrix<T, 3, 1>& rotation_vector_rad) {
  return rotation_matrix(quaternion_exp(rotation_vector_rad));
}

template <typename T>
Eigen::Matrix<T, 3, 1> so3_log(const Eigen::Matrix<T, 3, 3>& r) {
  return quaternion_log(quaternion_from_rotation_matrix(r));
}

// Angle of the relative rotation a^-1 b, in [0, π].
template <typename T>
T angular_distance_rad(const Quaternion<T>& a, const Quaternion<T>& b) {
  return quaternion_log(a.conjugate() * b).norm();
}

// ---------------------------------------------------------------------------------------------
// Roll-pitch-yaw (Z-Y-X), seed 000's Υ = (θ, φ, ψ)
// ---------------------------------------------------------------------------------------------

template <typename T>
struct RollPitchYaw {
  T roll_rad{0};   // θ in seed 000, about x
  T pitch_rad{0};  // φ in seed 000, about y
  T yaw_rad{0};    // ψ in seed 000, about z
};

template <typename T>
Eigen::Matrix<T, 3, 3> rotation_from_rpy(const RollPitchYaw<T>& e) {
  const T cr = std::cos(e.roll_rad), sr = std::sin(e.roll_rad);
  const T cp = std::cos(e.pitch_rad), sp = std::sin(e.pitch_rad);
  const T cy = std::cos(e.yaw_rad), sy = std::sin(e.yaw_rad);
  Eigen::Matrix<T, 3, 3> r;
  r << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return r;
}

// q = qz(yaw) ⊗ qy(pitch) ⊗ qx(roll), expanded.
template <typename T>
Quaternion<T> quaternion_from_rpy(const RollPitchYaw<T>& e) {
  const T cr = std::cos(e.roll_rad / T(2)), sr = std::sin(e.roll_rad / T(2));
  const T cp = std::cos(e.pitch_rad / T(2)), sp = std::sin(e.pitch_rad / T(2));
  const T cy = std::cos(e.yaw_rad / T(2)), sy = std::sin(e.yaw_rad / T(2));
  return {cy * cp * cr + sy * sp * sr, cy * cp * sr - sy * sp * cr, cy * sp * cr + sy * cp * sr,
          sy * cp * cr - cy * sp * sr};
}

// Inverse of rotation_from_rpy with pitch in [-π/2, π/2]. At gimbal lock (|pitch| = π/2) only
// yaw ∓ roll is defined; we report roll = 0 and put the whole rotation into yaw.
template <typename T>
RollPitchYaw<T> rpy_from_rotation(const Eigen::Matrix<T, 3, 3>& r) {
  const T cos_pitch = std::sqrt(r(0, 0) * r(0, 0) + r(1, 0) * r(1, 0));
  RollPitchYaw<T> e;
  e.pitch_rad = std::atan2(-r(2, 0), cos_pitch);
  if (cos_pitch > T(16) * std::numeric_limits<T>::epsilon()) {
    e.roll_rad = std::atan2(r(2, 1), r(2, 2));
    e.yaw_rad = std::atan2(r(1, 0), r(0, 0));
  } else {
    e.roll_rad = T(0);
    e.yaw_rad = std::atan2(-r(0, 1), r(1, 1));
  }
  return e;
}

template <typename T>
RollPitchYaw<T> rpy_from_quaternion(const Quaternion<T>& q) {
  return rpy_from_rotation(rotation_matrix(q));
}

// ---------------------------------------------------------------------------------------------
// Projection of an orientation onto a plane angle (seed 001 §IV: "simple projection of the 3D
// rigid body rotation to the plane on which the joints move")
// ---------------------------------------------------------------------------------------------

template <typename T>
struct PlaneAngle {
  T angle_rad{0};      // atan2 of the projected axis in the plane basis, in (-π, π]
  T in_plane_norm{0};  // length of the projected unit axis: 1 in the plane, 0 along the normal
  bool valid{false};   // false when the axis is (nearly) normal to the plane: angle undefined
};

// The body axis `body_axis` (unit, body frame) is rotated into the world and projected onto the
// plane spanned by the orthonormal world vectors (plane_x, plane_y); the angle is measured from
// plane_x towards plane_y. Components out of the plane (e.g. a foot link rolled sideways) are
// ignored, which is what "projection" means; in_plane_norm says how much of the axis was left.
template <typename T>
PlaneAngle<T> plane_angle(const Quaternion<T>& orientation, const Eigen::Matrix<T, 3, 1>& body_axis,
                          const Eigen::Matrix<T, 3, 1>& plane_x,
                          const Eigen::Matrix<T, 3, 1>& plane_y, T min_in_plane_norm = T(1e-3)) {
  const Eigen::Matrix<T, 3, 1> axis_world = orientation.rotate(body_axis);
  const T u = axis_world.dot(plane_x);
  const T v = axis_world.dot(plane_y);
  PlaneAngle<T> out;
  out.in_plane_norm = std::sqrt(u * u + v * v);
  out.valid = std::isfinite(out.in_plane_norm) && out.in_plane_norm >= min_in_plane_norm;
  out.angle_rad = out.valid ? std::atan2(v, u) : T(0);
  return out;
}

// Sagittal angle as seed 001 draws it: the plane x (forward) - z (up) of the world, seen from the
// robot's right side (from -y), angles counter-clockwise from forward, i.e. positive when the
// link's x axis points upwards. For a pure pitch R = Ry(φ) this is -φ (a positive pitch about +y
// turns x downwards).
template <typename T>
PlaneAngle<T> sagittal_angle(const Quaternion<T>& orientation, T min_in_plane_norm = T(1e-3)) {
  const Eigen::Matrix<T, 3, 1> forward = Eigen::Matrix<T, 3, 1>::UnitX();
  const Eigen::Matrix<T, 3, 1> up = Eigen::Matrix<T, 3, 1>::UnitZ();
  return plane_angle(orientation, forward, forward, up, min_in_plane_norm);
}

// Twist angle of q about a unit axis, from the swing-twist decomposition q = swing ⊗ twist where
// twist = normalize(w, (v·n) n) is the rotation about n: the rotation about the plane normal with
// the out-of-plane swing removed, in (-π, π]. Agrees with plane_angle for rotations about the
// normal only; differs (and is the better-conditioned choice) when the body is also swung out of
// the plane.
template <typename T>
T twist_angle_rad(const Quaternion<T>& q, const Eigen::Matrix<T, 3, 1>& unit_axis) {
  const T along = q.vec().dot(unit_axis);
  const T angle = T(2) * std::atan2(along, q.w);
  // 2·atan2 spans (-2π, 2π]; fold into (-π, π].
  const T pi = T(3.14159265358979323846);
  if (angle > pi) {
    return angle - T(2) * pi;
  }
  if (angle <= -pi) {
    return angle + T(2) * pi;
  }
  return angle;
}

}  // namespace plantar
