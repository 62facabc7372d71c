// Kelvin-Voigt soft-contact model of seed 002 (Dehio & Kheddar), continuous and discretised.
//
// Sign convention (DESIGN.md §5), stated once here and used by everything in this header:
//   z  >= 0  penetration depth along the contact normal [m] (z = 0 at first touch),
//   z_dot    its rate [m/s], positive while penetrating deeper,
//   f = alpha z + beta z_dot  force the material pushes back with [N], f >= 0 (unilateral),
//   z_ddot = -(alpha z + beta z_dot) / m + u,
// with m the effective mass (J1 M^-1 J1^T)^-1 [kg] and u = J1 M^-1 (tau - h) the commanded
// contact-space acceleration [m/s^2]. The seed's eq. (4) prints "+ m^-1 alpha z"; physically the
// material opposes penetration, hence the minus signs. With s = [z, z_dot]^T:
//   s_dot = A_c s + B_c u,   A_c = [[0, 1], [-alpha/m, -beta/m]],   B_c = [0, 1]^T.
//
// Discretisation is the exact zero-order hold: A_d = exp(A_c dt), B_d = (int_0^dt exp(A_c t) dt)
// B_c, computed by scaling and squaring of a Taylor series (no case split between under-, over-
// and critically damped, and no division by alpha: alpha = 0 is free flight or a pure damper).
// C and D follow seed 002's appendix: z_ddot_i = (z_dot_{i+1} - z_dot_i)/dt = C s_i + D u_i.
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace plantar {

template <typename T>
struct KelvinVoigtParams {
  T stiffness_N_per_m{0};  // alpha
  T damping_Ns_per_m{0};   // beta
  T effective_mass_kg{1};  // m
};

template <typename T>
inline bool is_valid(const KelvinVoigtParams<T>& p) {
  // Negative alpha/beta are mathematically allowed (an estimate may be slightly negative); a
  // non-positive or non-finite mass is not.
  return std::isfinite(p.stiffness_N_per_m) && std::isfinite(p.damping_Ns_per_m) &&
         std::isfinite(p.effective_mass_kg) && p.effective_mass_kg > T(0);
}

template <typename T>
using KvState = Eigen::Matrix<T, 2, 1>;  // [z_m, z_dot_mps]

// Linear model force E s = alpha z + beta z_dot [N], as used by the MPC (may be negative).
template <typename T>
inline T kelvin_voigt_linear_force_N(const KelvinVoigtParams<T>& p, const KvState<T>& s) {
  return p.stiffness_N_per_m * s(0) + p.damping_Ns_per_m * s(1);
}

// Physical contact force [N]: zero out of contact (z < 0) and never pulling (f >= 0).
template <typename T>
inline T kelvin_voigt_contact_force_N(const KelvinVoigtParams<T>& p, const KvState<T>& s) {
  if (!(s(0) >= T(0))) {
    return T(0);
  }
  const T f = kelvin_voigt_linear_force_N(p, s);
  return f > T(0) ? f : T(0);
}

template <typename T>
inline Eigen::Matrix<T, 2, 2> kelvin_voigt_continuous_A(const KelvinVoigtParams<T>& p) {
  Eigen::Matrix<T, 2, 2> a;
  a << T(0), T(1), -p.stiffness_N_per_m / p.effective_mass_kg,
      -p.damping_Ns_per_m / p.effective_mass_kg;
  return a;
}

template <typename T>
inline Eigen::Matrix<T, 2, 1> kelvin_voigt_continuous_B() {
  return Eigen::Matrix<T, 2, 1>(T(0), T(1));
}

// s_{i+1} = A_d s_i + B_d u_i and z_ddot_i = C s_i + D u_i (seed 002 eq. 6, 7 and appendix).
template <typename T>
struct KelvinVoigtDiscrete {
  Eigen::Matrix<T, 2, 2> A_d = Eigen::Matrix<T, 2, 2>::Identity();
  Eigen::Matrix<T, 2, 1> B_d = Eigen::Matrix<T, 2, 1>::Zero();
  Eigen::Matrix<T, 1, 2> C = Eigen::Matrix<T, 1, 2>::Zero();
  T D{0};
  T dt_s{0};
  bool valid{false};  // false: bad parameters or dt, or the exponential overflowed

  KvState<T> step(const KvState<T>& s, T u_mps2) const { return A_d * s + B_d * u_mps2; }
  T acceleration_mps2(const KvState<T>& s, T u_mps2) const { return (C * s)(0) + D * u_mps2; }
};

namespace detail {

// Taylor terms after scaling to ||A dt|| <= 1/2: truncation error 0.5^(n+1)/(n+1)! is below
// the scalar's epsilon (float: 8 terms -> 5e-9, double: 14 terms -> 2e-17).
template <typename T>
constexpr int zoh_taylor_terms() {
  return std::numeric_limits<T>::digits > 24 ? 14 : 8;
}

template <typename T>
inline T inf_norm(const Eigen::Matrix<T, 2, 2>& m) {
  const T r0 = std::abs(m(0, 0)) + std::abs(m(0, 1));
  const T r1 = std::abs(m(1, 0)) + std::abs(m(1, 1));
  return r0 > r1 ? r0 : r1;
}

// Exact ZOH of s_dot = A s + b u over dt: Phi = exp(A dt), gamma = int_0^dt exp(A t) dt b.
// Works on the augmented matrix [[A dt, b dt], [0, 0]] without forming it: squaring
// [[Phi, g], [0, 1]] gives [[Phi^2, Phi g + g], [0, 1]].
template <typename T>
inline bool zoh_exponential(const Eigen::Matrix<T, 2, 2>& a, const Eigen::Matrix<T, 2, 1>& b,
                            T dt_s, Eigen::Matrix<T, 2, 2>& phi, Eigen::Matrix<T, 2, 1>& gamma) {
  constexpr int kMaxHalvings = 64;
  int halvings = 0;
  T h = dt_s;
  while (inf_norm<T>(a * h) > T(0.5) && halvings < kMaxHalvings) {
    h /= T(2);
    ++halvings;
  }
  if (inf_norm<T>(a * h) > T(0.5)) {
    return false;
  }
  // Series: Phi = sum (A h)^k / k!,  gamma = sum (A h)^k h / (k+1)! b.
  const Eigen::Matrix<T, 2, 2> ah = a * h;
  Eigen::Matrix<T, 2, 2> term = Eigen::Matrix<T, 2, 2>::Identity();  // (A h)^k / k!
  phi = term;
  Eigen::Matrix<T, 2, 2> integral = term * h;  // sum (A h)^k h / (k+1)!
  for (int k = 1; k <= zoh_taylor_terms<T>(); ++k) {
    term = (term * ah) / static_cast<T>(k);
    phi += term;
    integral += term * (h / static_cast<T>(k + 1));
  }
  gamma = integral * b;
  for (int i = 0; i < halvings; ++i) {
    gamma = phi * gamma + gamma;
    phi = phi * phi;
  }
  return phi.allFinite() && gamma.allFinite();
}

}  // namespace detail

// Exact zero-order-hold discretisation over dt_s > 0. Returns valid = false (identity A_d, zero
// B_d, C, D) for invalid parameters, a non-positive or non-finite dt, or overflow.
template <typename T>
inline KelvinVoigtDiscrete<T> discretize_kelvin_voigt(const KelvinVoigtParams<T>& p, T dt_s) {
  KelvinVoigtDiscrete<T> out;
  if (!is_valid(p) || !std::isfinite(dt_s) || !(dt_s > T(0))) {
    return out;
  }
  Eigen::Matrix<T, 2, 2> phi;
  Eigen::Matrix<T, 2, 1> gamma;
  if (!detail::zoh_exponential<T>(kelvin_voigt_continuous_A(p), kelvin_voigt_continuous_B<T>(),
                                  dt_s, phi, gamma)) {
    return out;
  }
  out.A_d = phi;
  out.B_d = gamma;
  out.C << phi(1, 0) / dt_s, (phi(1, 1) - T(1)) / dt_s;
  out.D = gamma(1) / dt_s;
  out.dt_s = dt_s;
  out.valid = true;
  return out;
}

}  // namespace plantar
