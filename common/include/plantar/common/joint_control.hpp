// Joint control laws: the Udwadia-Kalaba robust constraint-following law of DESIGN.md §5 (Chen's
// construction), in general matrix form and for a single joint, and a PID baseline.
//
// Plant M(q) q̈ + C q̇ + G + F = τ with nominal M̄, C̄, Ḡ, F̄; servo constraint A q̇ = c, second-
// order form A q̈ = b (b = ċ - Ȧ q̇), constraint-following error β = A q̇ - c, weight P > 0:
//   p1 = M̄^{1/2} (A M̄^{-1/2})⁺ [b + A M̄⁻¹ (C̄ q̇ + Ḡ + F̄)]        nominal constraint force
//   p2 = -κ M̄ Aᵀ (A Aᵀ)⁻¹ P⁻¹ β                                     initial-condition deviation
//   p3 = -γ M̄ Aᵀ (A Aᵀ)⁻¹ P⁻¹ μ ρ,  μ = β ρ,                         robust term
//        γ = 1/((1+ρ_E)‖μ‖) if ‖μ‖ > ε, else 1/((1+ρ_E) ε)
// ρ >= the bound of the lumped uncertainty (as an acceleration along the constraint), ρ_E > -1
// the lower bound of the inertia uncertainty (M̄ M⁻¹ = I + E, ½ λ_min(E + Eᵀ) >= ρ_E). Then
// V = βᵀ P β satisfies V̇ <= -2κ(1+ρ_E)‖β‖² + ε/2 and, for P = I, β is uniformly ultimately
// bounded by √(ε / (4κ(1+ρ_E))) (ultimate_bound()).
//
// A must have full row rank: p2 and p3 need (A Aᵀ)⁻¹, so redundant constraints are rejected.
// Bad input (non-finite numbers, M̄ not positive definite, A Aᵀ singular, settings out of range)
// gives valid = false and zero torques: the caller decides what a safe output is.
// The matrix form costs three small eigen-decompositions per call (host, planners); firmware
// joints use UkJointController, a few dozen flops.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace plantar {

template <typename T>
struct UkGains {
  T kappa_per_s{T(10)};  // κ > 0: decay rate of β
  T epsilon{T(0.1)};     // ε > 0: boundary-layer width on ‖μ‖ = ρ‖β‖
  T rho_E{T(0)};         // ρ_E > -1: inertia-uncertainty lower bound
};

template <typename T>
bool is_valid(const UkGains<T>& g) {
  return std::isfinite(g.kappa_per_s) && std::isfinite(g.epsilon) && std::isfinite(g.rho_E) &&
         g.kappa_per_s > T(0) && g.epsilon > T(0) && g.rho_E > T(-1);
}

// √(ε / (4κ(1+ρ_E))): the ultimate bound of ‖β‖ for P = I.
template <typename T>
T ultimate_bound(const UkGains<T>& g) {
  return std::sqrt(g.epsilon / (T(4) * g.kappa_per_s * (T(1) + g.rho_E)));
}

// γ of p3, with the boundary layer.
template <typename T>
T uk_gamma(const UkGains<T>& g, T mu_norm) {
  return T(1) / ((T(1) + g.rho_E) * std::max(mu_norm, g.epsilon));
}

// ---------------------------------------------------------------------------------------------
// General form: N coordinates, K constraints
// ---------------------------------------------------------------------------------------------

template <typename T, int N, int K>
struct UkInput {
  Eigen::Matrix<T, N, N> mass_nominal;       // M̄(q)
  Eigen::Matrix<T, N, 1> bias_nominal;       // C̄ q̇ + Ḡ + F̄
  Eigen::Matrix<T, K, N> constraint_matrix;  // A(q, t)
  Eigen::Matrix<T, K, 1> constraint_rhs;     // b = ċ - Ȧ q̇
  Eigen::Matrix<T, K, 1> constraint_error;   // β = A q̇ - c
  T rho{0};                                  // uncertainty bound ρ >= 0
};

template <typename T, int N, int K>
struct UkOutput {
  Eigen::Matrix<T, N, 1> tau = Eigen::Matrix<T, N, 1>::Zero();
  Eigen::Matrix<T, N, 1> p1 = Eigen::Matrix<T, N, 1>::Zero();
  Eigen::Matrix<T, N, 1> p2 = Eigen::Matrix<T, N, 1>::Zero();
  Eigen::Matrix<T, N, 1> p3 = Eigen::Matrix<T, N, 1>::Zero();
  T mu_norm{0};  // ‖μ‖ = ρ‖β‖
  bool in_boundary_layer{false};
  bool valid{false};
};

namespace uk_detail {

template <typename Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

// Symmetric matrix functions through one eigen-decomposition (fixed size: no heap).
template <typename T, int N>
struct SpdRoots {
  Eigen::Matrix<T, N, N> sqrt_m;
  Eigen::Matrix<T, N, N> inv_sqrt_m;
  Eigen::Matrix<T, N, N> inv_m;
  bool ok{false};
};

template <typename T, int N>
SpdRoots<T, N> spd_roots(const Eigen::Matrix<T, N, N>& m) {
  SpdRoots<T, N> r;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<T, N, N>> eig(m);
  if (eig.info() != Eigen::Success) {
    return r;
  }
  const auto& lambda = eig.eigenvalues();
  const T floor = T(N) * std::numeric_limits<T>::epsilon() * std::abs(lambda(N - 1));
  if (!(lambda(0) > floor)) {
    return r;  // not positive definite (or NaN)
  }
  const auto& v = eig.eigenvectors();
  const Eigen::Matrix<T, N, 1> s = lambda.cwiseSqrt();
  r.sqrt_m = v * s.asDiagonal() * v.transpose();
  r.inv_sqrt_m = v * s.cwiseInverse().asDiagonal() * v.transpose();
  r.inv_m = v * lambda.cwiseInverse().asDiagonal() * v.transpose();
  r.ok = true;
  return r;
}

// Moore-Penrose pseudo-inverse X⁺ = Xᵀ (X Xᵀ)⁺, which holds for any X; (X Xᵀ)⁺ by eigen-
// decomposition with the usual relative cut-off, so redundant constraints are handled.
template <typename T, int K, int N>
Eigen::Matrix<T, N, K> pseudo_inverse(const Eigen::Matrix<T, K, N>& x) {
  const Eigen::Matrix<T, K, K> g = x * x.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<T, K, K>> eig(g);
  const auto& lambda = eig.eigenvalues();
  const T cutoff = T(std::max(K, N)) * std::numeric_limits<T>::epsilon() * std::abs(lambda(K - 1));
  Eigen::Matrix<T, K, 1> inv = Eigen::Matrix<T, K, 1>::Zero();
  for (int i = 0; i < K; ++i) {
    if (lambda(i) > cutoff) {
      inv(i) = T(1) / lambda(i);
    }
  }
  const auto& v = eig.eigenvectors();
  return x.transpose() * (v * inv.asDiagonal() * v.transpose());
}

}  // namespace uk_detail

// P is the K×K weight of V = βᵀPβ (symmetric positive definite).
template <typename T, int N, int K>
UkOutput<T, N, K> uk_control(
    const UkInput<T, N, K>& in, const UkGains<T>& gains,
    const Eigen::Matrix<T, K, K>& weight_P = Eigen::Matrix<T, K, K>::Identity()) {
  using uk_detail::all_finite;
  UkOutput<T, N, K> out;
  if (!is_valid(gains) || !std::isfinite(in.rho) || in.rho < T(0) || !all_finite(in.mass_nominal) ||
      !all_finite(in.bias_nominal) || !all_finite(in.constraint_matrix) ||
      !all_finite(in.constraint_rhs) || !all_finite(in.constraint_error) || !all_finite(weight_P)) {
    return out;
  }
  const auto roots = uk_detail::spd_roots<T, N>(in.mass_nominal);
  const auto p_roots = uk_detail::spd_roots<T, K>(weight_P);
  const Eigen::Matrix<T, K, K> a_at = in.constraint_matrix * in.constraint_matrix.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<T, K, K>> a_at_eig(a_at);
  const auto& a_lambda = a_at_eig.eigenvalues();
  const bool full_row_rank =
      a_lambda(0) > T(K) * std::numeric_limits<T>::epsilon() * std::abs(a_lambda(K - 1));
  if (!roots.ok || !p_roots.ok || !full_row_rank) {
    return out;
  }

  const Eigen::Matrix<T, K, N>& a = in.constraint_matrix;
  const Eigen::Matrix<T, N, K> x_pinv = uk_detail::pseudo_inverse<T, K, N>(a * roots.inv_sqrt_m);
  out.p1 = roots.sqrt_m * x_pinv * (in.constraint_rhs + a * roots.inv_m * in.bias_nominal);

  const auto& av = a_at_eig.eigenvectors();
  const Eigen::Matrix<T, K, K> a_at_inv =
      av * a_lambda.cwiseInverse().asDiagonal() * av.transpose();
  // Maps a constraint-space correction to generalised forces: M̄ Aᵀ (A Aᵀ)⁻¹ P⁻¹.
  const Eigen::Matrix<T, N, K> gain_map =
      in.mass_nominal * a.transpose() * a_at_inv * p_roots.inv_m;
  out.p2 = -gains.kappa_per_s * (gain_map * in.constraint_error);

  const Eigen::Matrix<T, K, 1> mu = in.constraint_error * in.rho;
  out.mu_norm = mu.norm();
  out.in_boundary_layer = !(out.mu_norm > gains.epsilon);
  out.p3 = -(uk_gamma(gains, out.mu_norm) * in.rho) * (gain_map * mu);

  out.tau = out.p1 + out.p2 + out.p3;
  if (!all_finite(out.tau)) {
    return UkOutput<T, N, K>{};
  }
  out.valid = true;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Single joint: e = q - q_d, constraint ė + k e = 0, β = ė + k e
//   p1 = J̄ (q̈_d - k ė) + c̄ q̇ + ḡ + f̄,  p2 = -κ J̄ β,
//   p3 = -J̄ ρ sgn(β)/(1+ρ_E) outside the boundary layer, -J̄ ρ² β/((1+ρ_E) ε) inside.
// ---------------------------------------------------------------------------------------------

template <typename T>
struct UkJointInput {
  T position_rad{0};
  T velocity_rad_s{0};
  T desired_position_rad{0};
  T desired_velocity_rad_s{0};
  T desired_acceleration_rad_s2{0};
  T inertia_nominal_kgm2{1};  // J̄
  T bias_nominal_Nm{0};  // c̄ q̇ + ḡ(q) + f̄(q̇), evaluated by the caller's nominal model
  T rho_rad_s2{0};       // ρ: bound of the lumped uncertainty as an acceleration
};

template <typename T>
struct UkJointOutput {
  T tau_Nm{0};
  T p1_Nm{0};
  T p2_Nm{0};
  T p3_Nm{0};
  T beta_rad_s{0};  // β = ė + k e
  bool in_boundary_layer{false};
  bool valid{false};
};

template <typename T>
class UkJointController {
 public:
  UkJointController() = default;
  UkJointController(T k_per_s, const UkGains<T>& gains) { configure(k_per_s, gains); }

  // k > 0 is the rate of the servo constraint ė = -k e.
  bool configure(T k_per_s, const UkGains<T>& gains) {
    if (!std::isfinite(k_per_s) || !(k_per_s > T(0)) || !is_valid(gains)) {
      return false;
    }
    k_per_s_ = k_per_s;
    gains_ = gains;
    return true;
  }

  UkJointOutput<T> update(const UkJointInput<T>& in) const {
    UkJointOutput<T> out;
    const T values[] = {in.position_rad,
                        in.velocity_rad_s,
                        in.desired_position_rad,
                        in.desired_velocity_rad_s,
                        in.desired_acceleration_rad_s2,
                        in.inertia_nominal_kgm2,
                        in.bias_nominal_Nm,
                        in.rho_rad_s2};
    for (const T v : values) {
      if (!std::isfinite(v)) {
        return out;
      }
    }
    if (!(in.inertia_nominal_kgm2 > T(0)) || in.rho_rad_s2 < T(0)) {
      return out;
    }

    const T j = in.inertia_nominal_kgm2;
    const T e = in.position_rad - in.desired_position_rad;
    const T e_dot = in.velocity_rad_s - in.desired_velocity_rad_s;
    out.beta_rad_s = e_dot + k_per_s_ * e;
    out.p1_Nm = j * (in.desired_acceleration_rad_s2 - k_per_s_ * e_dot) + in.bias_nominal_Nm;
    out.p2_Nm = -gains_.kappa_per_s * j * out.beta_rad_s;
    const T mu_norm = std::abs(out.beta_rad_s) * in.rho_rad_s2;
    out.in_boundary_layer = !(mu_norm > gains_.epsilon);
    // Same γ as the matrix form; reduces to the sgn(β) / linear boundary-layer expressions.
    out.p3_Nm = -uk_gamma(gains_, mu_norm) * j * in.rho_rad_s2 * in.rho_rad_s2 * out.beta_rad_s;
    out.tau_Nm = out.p1_Nm + out.p2_Nm + out.p3_Nm;
    out.valid = std::isfinite(out.tau_Nm);
    if (!out.valid) {
      return UkJointOutput<T>{};
    }
    return out;
  }

  T k_per_s() const { return k_per_s_; }
  const UkGains<T>& gains() const { return gains_; }

 private:
  T k_per_s_{T(10)};
  UkGains<T> gains_{};
};

// ---------------------------------------------------------------------------------------------
// PID baseline: derivative on the measurement (no set-point kick) through a first-order filter
// of time constant T_f (backward Euler), back-calculation anti-windup as in pi_controller.hpp:
//   D_k = T_f/(T_f+dt) D_{k-1} - k_d/(T_f+dt) (y_k - y_{k-1})
//   v = k_p e + I + D;  u = clamp(v);  I += dt (k_i e + k_aw (u - v))
// ---------------------------------------------------------------------------------------------

template <typename T>
struct PidSettings {
  T kp{0};
  T ki_per_s{0};
  T kd_s{0};
  T derivative_filter_s{0};  // T_f >= 0; 0 = unfiltered difference
  T anti_windup_per_s{0};
  T output_min{-T(1)};
  T output_max{T(1)};
};

template <typename T>
struct PidOutput {
  T output{0};
  T proportional{0};
  T integral{0};
  T derivative{0};
  bool saturated{false};
  bool rejected{false};  // non-finite input or dt <= 0: last output held, state untouched
};

template <typename T>
class Pid {
 public:
  Pid() = default;
  explicit Pid(const PidSettings<T>& s) { configure(s); }

  bool configure(const PidSettings<T>& s) {
    const T v[] = {s.kp,         s.ki_per_s,  s.kd_s, s.derivative_filter_s, s.anti_windup_per_s,
                   s.output_min, s.output_max};
    for (const T x : v) {
      if (!std::isfinite(x)) {
        return false;
      }
    }
    if (s.kp < T(0) || s.ki_per_s < T(0) || s.kd_s < T(0) || s.derivative_filter_s < T(0) ||
        s.anti_windup_per_s < T(0) || !(s.output_min <= s.output_max)) {
      return false;
    }
    settings_ = s;
    return true;
  }

  void reset(T integrator = T(0)) {
    integrator_ = std::isfinite(integrator) ? integrator : T(0);
    derivative_ = T(0);
    has_previous_ = false;
    last_ = {};
  }

  PidOutput<T> update(T setpoint, T measurement, T dt_s) {
    if (!std::isfinite(setpoint) || !std::isfinite(measurement) || !std::isfinite(dt_s) ||
        !(dt_s > T(0))) {
      return held();
    }
    const T error = setpoint - measurement;
    T derivative = T(0);
    if (has_previous_) {
      const T denom = settings_.derivative_filter_s + dt_s;
      derivative = (settings_.derivative_filter_s / denom) * derivative_ -
                   (settings_.kd_s / denom) * (measurement - previous_measurement_);
    }
    const T proportional = settings_.kp * error;
    const T unsaturated = proportional + integrator_ + derivative;
    const T output = std::clamp(unsaturated, settings_.output_min, settings_.output_max);
    const T next_integrator =
        integrator_ +
        dt_s * (settings_.ki_per_s * error + settings_.anti_windup_per_s * (output - unsaturated));
    if (!std::isfinite(unsaturated) || !std::isfinite(next_integrator)) {
      return held();
    }
    last_ = {output, proportional, integrator_, derivative, unsaturated != output, false};
    integrator_ = next_integrator;
    derivative_ = derivative;
    previous_measurement_ = measurement;
    has_previous_ = true;
    return last_;
  }

  T integrator() const { return integrator_; }
  const PidSettings<T>& settings() const { return settings_; }

 private:
  PidOutput<T> held() const {
    PidOutput<T> h = last_;
    h.rejected = true;
    return h;
  }

  PidSettings<T> settings_{};
  T integrator_{0};
  T derivative_{0};
  T previous_measurement_{0};
  bool has_previous_{false};
  PidOutput<T> last_{};
};

}  // namespace plantar
