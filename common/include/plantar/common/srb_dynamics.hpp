// Single-rigid-body (SRB) model of a walking robot (seed 003 §4.2), linearised as in MIT
// Cheetah's convex MPC (Di Carlo et al. 2018): small roll and pitch, inertia rotated by yaw only.
//
// State (13, gravity as a constant state so the model is linear, not affine):
//   x = [Theta (roll, pitch, yaw) [rad], p (COM, world) [m], omega (world) [rad/s],
//        v (COM velocity, world) [m/s], g [m/s^2]]
// Input per foot (4): the ground's force on the foot f (world) [N] and its moment m_a about the
// foot's ankle axis a [N m] (the leg cannot take a moment about the foot's x axis, biped.hpp).
//   Theta_dot = Rz(yaw)^T omega,    p_dot = v,
//   omega_dot = I_W^-1 sum (r_i x f_i + a_i m_ai),    v_dot = sum f_i / m - (0, 0, g),
// with r_i = foot_i - COM and I_W = Rz I_B Rz^T. A_c is nilpotent (A^3 = 0), so the zero-order
// hold discretisation over dt is exact with three terms:
//   A_d = I + A dt + A^2 dt^2 / 2,   B_d = (I dt + A dt^2 / 2) B      (A^2 B = 0).
// Fixed-size, no heap.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/LU>

#include "plantar/common/rotations.hpp"  // skew

namespace plantar {

inline constexpr int kSrbStates = 13;
inline constexpr int kSrbInputsPerFoot = 4;

namespace srb {
inline constexpr int kTheta = 0;
inline constexpr int kPos = 3;
inline constexpr int kOmega = 6;
inline constexpr int kVel = 9;
inline constexpr int kGravity = 12;
}  // namespace srb

template <typename T>
using SrbState = Eigen::Matrix<T, kSrbStates, 1>;
template <typename T>
using SrbMatrix = Eigen::Matrix<T, kSrbStates, kSrbStates>;
template <typename T>
using SrbFootInput = Eigen::Matrix<T, kSrbStates, kSrbInputsPerFoot>;

template <typename T>
struct SrbBody {
  T mass_kg{40};
  Eigen::Matrix<T, 3, 3> inertia_body_kgm2 = Eigen::Matrix<T, 3, 3>::Identity();
  T gravity_mps2{T(9.81)};
};

template <typename T>
Eigen::Matrix<T, 3, 3> yaw_rotation(T yaw_rad) {
  const T c = std::cos(yaw_rad);
  const T s = std::sin(yaw_rad);
  Eigen::Matrix<T, 3, 3> r;
  r << c, -s, T(0), s, c, T(0), T(0), T(0), T(1);
  return r;
}

template <typename T>
SrbMatrix<T> srb_continuous_a(T yaw_rad) {
  SrbMatrix<T> a = SrbMatrix<T>::Zero();
  a.template block<3, 3>(srb::kTheta, srb::kOmega) = yaw_rotation(yaw_rad).transpose();
  a.template block<3, 3>(srb::kPos, srb::kVel).setIdentity();
  a(srb::kVel + 2, srb::kGravity) = T(-1);
  return a;
}

// Inverse world inertia I_W^-1 = Rz I_B^-1 Rz^T.
template <typename T>
Eigen::Matrix<T, 3, 3> srb_inverse_world_inertia(const SrbBody<T>& body, T yaw_rad) {
  const Eigen::Matrix<T, 3, 3> rz = yaw_rotation(yaw_rad);
  return rz * body.inertia_body_kgm2.inverse() * rz.transpose();
}

// Continuous input block of one foot with lever r (foot - COM, world) and ankle axis a (world).
template <typename T>
SrbFootInput<T> srb_continuous_b(const SrbBody<T>& body, const Eigen::Matrix<T, 3, 3>& inv_iw,
                                 const Eigen::Matrix<T, 3, 1>& lever_m,
                                 const Eigen::Matrix<T, 3, 1>& ankle_axis) {
  SrbFootInput<T> b = SrbFootInput<T>::Zero();
  b.template block<3, 3>(srb::kOmega, 0) = inv_iw * skew(lever_m);
  b.template block<3, 1>(srb::kOmega, 3) = inv_iw * ankle_axis;
  b.template block<3, 3>(srb::kVel, 0) = Eigen::Matrix<T, 3, 3>::Identity() / body.mass_kg;
  return b;
}

// Exact zero-order-hold discretisation (see the header comment).
template <typename T>
SrbMatrix<T> srb_discrete_a(const SrbMatrix<T>& a_c, T dt_s) {
  return SrbMatrix<T>::Identity() + a_c * dt_s + (a_c * a_c) * (T(0.5) * dt_s * dt_s);
}

template <typename T>
SrbFootInput<T> srb_discrete_b(const SrbMatrix<T>& a_c, const SrbFootInput<T>& b_c, T dt_s) {
  return b_c * dt_s + a_c * b_c * (T(0.5) * dt_s * dt_s);
}

}  // namespace plantar
