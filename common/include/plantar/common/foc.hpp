// Field-oriented-control transforms: Clarke (amplitude-invariant), Park / inverse Park, space-
// vector PWM by min-max zero-sequence injection, and the dq decoupling feed-forward of a PMSM.
//
// Conventions: phases a, b, c 120° apart (a on the α axis); θ_e is the electrical angle of the
// d axis (rotor flux) from α. Amplitude-invariant Clarke: a balanced set of amplitude X gives
// |αβ| = X. Voltages in V, currents in A, angles in rad.
#pragma once

#include <algorithm>
#include <cmath>

namespace plantar {

template <typename T>
struct Abc {
  T a{0};
  T b{0};
  T c{0};
};

template <typename T>
struct AlphaBeta {
  T alpha{0};
  T beta{0};
};

template <typename T>
struct Dq {
  T d{0};
  T q{0};
};

// sin/cos of θ_e computed once and shared by Park and inverse Park.
template <typename T>
struct SinCos {
  T sin{0};
  T cos{1};
  static SinCos of(T angle_rad) { return {std::sin(angle_rad), std::cos(angle_rad)}; }
};

namespace foc_constants {
template <typename T>
inline constexpr T kSqrt3 = T(1.7320508075688772935);
template <typename T>
inline constexpr T kInvSqrt3 = T(0.57735026918962576451);
}  // namespace foc_constants

// Amplitude-invariant Clarke of all three phases; any common-mode part is discarded:
// α = (2a - b - c)/3, β = (b - c)/√3.
template <typename T>
AlphaBeta<T> clarke(const Abc<T>& x) {
  return {(T(2) * x.a - x.b - x.c) / T(3), (x.b - x.c) * foc_constants::kInvSqrt3<T>};
}

// Two-sensor Clarke assuming a + b + c = 0: α = a, β = (a + 2b)/√3.
template <typename T>
AlphaBeta<T> clarke_two_phase(T a, T b) {
  return {a, (a + T(2) * b) * foc_constants::kInvSqrt3<T>};
}

// Inverse of clarke for a zero-sum set.
template <typename T>
Abc<T> inverse_clarke(const AlphaBeta<T>& v) {
  const T half_sqrt3_beta = T(0.5) * foc_constants::kSqrt3<T> * v.beta;
  return {v.alpha, -T(0.5) * v.alpha + half_sqrt3_beta, -T(0.5) * v.alpha - half_sqrt3_beta};
}

// Rotation of αβ by -θ_e into the rotor frame.
template <typename T>
Dq<T> park(const AlphaBeta<T>& v, const SinCos<T>& sc) {
  return {v.alpha * sc.cos + v.beta * sc.sin, -v.alpha * sc.sin + v.beta * sc.cos};
}

template <typename T>
AlphaBeta<T> inverse_park(const Dq<T>& v, const SinCos<T>& sc) {
  return {v.d * sc.cos - v.q * sc.sin, v.d * sc.sin + v.q * sc.cos};
}

template <typename T>
struct SvpwmResult {
  T duty_a{0};  // high-side on-time fractions in [0, 1]
  T duty_b{0};
  T duty_c{0};
  AlphaBeta<T> applied_V{};   // the αβ voltage the duties produce (differs when saturated)
  bool saturated{false};      // command exceeded V_bus/√3 and was scaled back onto that circle
  bool invalid_input{false};  // non-finite voltage or non-positive/non-finite V_bus: duties 0
};

// Min-max zero-sequence injection: the phase references of inverse Clarke are shifted by
// -(max + min)/2 so they are centred in the bus, giving the same line-to-line voltages as
// classic SVPWM. Linear while |v_αβ| <= V_bus/√3 (the hexagon's inscribed circle, reachable at
// every angle); beyond it the vector is scaled back onto the circle, keeping its angle, so the
// current loop sees a consistent, reported limit (use applied_V for anti-windup).
// Average pole voltage of phase x over a PWM period = duty_x · V_bus.
template <typename T>
SvpwmResult<T> svpwm(const AlphaBeta<T>& v_V, T v_bus_V) {
  SvpwmResult<T> out;
  if (!std::isfinite(v_V.alpha) || !std::isfinite(v_V.beta) || !std::isfinite(v_bus_V) ||
      !(v_bus_V > T(0))) {
    out.invalid_input = true;
    return out;
  }
  AlphaBeta<T> v = v_V;
  const T v_max = v_bus_V * foc_constants::kInvSqrt3<T>;
  const T mag2 = v.alpha * v.alpha + v.beta * v.beta;
  if (mag2 > v_max * v_max) {
    const T scale = v_max / std::sqrt(mag2);
    v = {v.alpha * scale, v.beta * scale};
    out.saturated = true;
  }
  const Abc<T> phase = inverse_clarke(v);
  const T v_hi = std::max(phase.a, std::max(phase.b, phase.c));
  const T v_lo = std::min(phase.a, std::min(phase.b, phase.c));
  const T offset = -T(0.5) * (v_hi + v_lo);
  const T inv_bus = T(1) / v_bus_V;
  // The clamp only removes rounding at the circle's touch points with the hexagon.
  const auto duty = [&](T p) { return std::clamp(T(0.5) + (p + offset) * inv_bus, T(0), T(1)); };
  out.duty_a = duty(phase.a);
  out.duty_b = duty(phase.b);
  out.duty_c = duty(phase.c);
  out.applied_V = v;
  return out;
}

// PMSM dq model: v_d = R i_d + L_d di_d/dt - ω_e L_q i_q,
//                v_q = R i_q + L_q di_q/dt + ω_e (L_d i_d + ψ_f).
template <typename T>
struct PmsmDqParams {
  T resistance_Ohm{0};
  T inductance_d_H{0};
  T inductance_q_H{0};
  T flux_linkage_Wb{0};  // ψ_f (permanent magnet)
};

// The speed-dependent cross-coupling and back-EMF terms of the model above; adding them to the
// PI outputs leaves each current loop the plain R-L plant it was tuned for.
template <typename T>
Dq<T> dq_decoupling_feedforward(T omega_e_rad_s, const Dq<T>& current_A, const PmsmDqParams<T>& p) {
  return {-omega_e_rad_s * p.inductance_q_H * current_A.q,
          omega_e_rad_s * (p.inductance_d_H * current_A.d + p.flux_linkage_Wb)};
}

}  // namespace plantar
