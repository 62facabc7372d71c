// Joint control laws: U-K matrix form against a second closed form and the constraint algebra,
// the single-joint law on a simulated 1-DOF joint (DESIGN.md §6 parameters) with ±30 % inertia
// error, and the PID baseline against hand-derived recursions. Host and both MCUs.
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "plantar/common/joint_control.hpp"
#include "plantar_test.hpp"
#include "test_rng.hpp"

namespace {

using plantar::UkGains;

template <typename T>
constexpr T kPi = T(3.14159265358979323846);

// ---- general matrix form ------------------------------------------------------------------------

template <typename T, int N, int K>
struct RandomProblem {
  plantar::UkInput<T, N, K> in;
  Eigen::Matrix<T, K, K> weight;
};

template <typename T, int N, int K>
RandomProblem<T, N, K> random_problem(plantar::test::XorShift32& rng, T rho) {
  RandomProblem<T, N, K> p;
  Eigen::Matrix<T, N, N> g;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      g(i, j) = rng.uniform(T(-1), T(1));
    }
  }
  p.in.mass_nominal = g * g.transpose() + T(0.5) * Eigen::Matrix<T, N, N>::Identity();
  for (int i = 0; i < N; ++i) {
    p.in.bias_nominal(i) = rng.uniform(T(-20), T(20));
  }
  for (int i = 0; i < K; ++i) {
    for (int j = 0; j < N; ++j) {
      p.in.constraint_matrix(i, j) = rng.uniform(T(-1), T(1));
    }
    p.in.constraint_rhs(i) = rng.uniform(T(-5), T(5));
    p.in.constraint_error(i) = rng.uniform(T(-0.5), T(0.5));
  }
  p.in.constraint_matrix.row(0)(0) += T(2);  // keep A well away from rank deficiency
  Eigen::Matrix<T, K, K> h;
  for (int i = 0; i < K; ++i) {
    for (int j = 0; j < K; ++j) {
      h(i, j) = rng.uniform(T(-1), T(1));
    }
  }
  p.weight = h * h.transpose() + Eigen::Matrix<T, K, K>::Identity();
  p.in.rho = rho;
  return p;
}

// For full-row-rank A, M̄^{1/2}(A M̄^{-1/2})⁺ = Aᵀ(A M̄⁻¹ Aᵀ)⁻¹ (no matrix roots): p1 by that
// second route; then the nominal acceleration q̈ = M̄⁻¹(p1 - h̄) satisfies A q̈ = b; and each
// correction moves the constraint acceleration by exactly A M̄⁻¹ p2 = -κ P⁻¹ β,
// A M̄⁻¹ p3 = -γ ρ² P⁻¹ β.
template <int N, int K>
void check_uk_matrix_algebra() {
  using T = double;
  plantar::test::XorShift32 rng(N * 10 + K);
  const UkGains<T> gains{7.0, 0.3, -0.2};
  const int n = plantar::test::kOnMcu ? 30 : 500;
  for (int i = 0; i < n; ++i) {
    const T rho = rng.uniform(T(0), T(3));
    const RandomProblem<T, N, K> p = random_problem<T, N, K>(rng, rho);
    const plantar::UkOutput<T, N, K> out = plantar::uk_control(p.in, gains, p.weight);
    PT_ASSERT_TRUE(out.valid);
    const Eigen::Matrix<T, N, N> m_inv = p.in.mass_nominal.inverse();
    const Eigen::Matrix<T, K, N>& a = p.in.constraint_matrix;
    const Eigen::Matrix<T, K, K> s = a * m_inv * a.transpose();
    const Eigen::Matrix<T, N, 1> p1 =
        a.transpose() * s.inverse() * (p.in.constraint_rhs + a * m_inv * p.in.bias_nominal);
    for (int j = 0; j < N; ++j) {
      PT_EXPECT_NEAR(out.p1(j), p1(j), 1e-9 * (1 + std::abs(p1(j))));
    }

    const Eigen::Matrix<T, K, 1> acc = a * m_inv * (out.p1 - p.in.bias_nominal);
    const Eigen::Matrix<T, K, K> p_inv = p.weight.inverse();
    const Eigen::Matrix<T, K, 1> d2 = a * m_inv * out.p2;
    const Eigen::Matrix<T, K, 1> d3 = a * m_inv * out.p3;
    const Eigen::Matrix<T, K, 1> expect2 = -gains.kappa_per_s * (p_inv * p.in.constraint_error);
    const T mu = rho * p.in.constraint_error.norm();
    const T gamma = 1.0 / ((1.0 + gains.rho_E) * (mu > gains.epsilon ? mu : gains.epsilon));
    const Eigen::Matrix<T, K, 1> expect3 = -gamma * rho * rho * (p_inv * p.in.constraint_error);
    PT_EXPECT_EQ(out.in_boundary_layer, !(mu > gains.epsilon));
    for (int j = 0; j < K; ++j) {
      PT_EXPECT_NEAR(acc(j), p.in.constraint_rhs(j), 1e-9);
      PT_EXPECT_NEAR(d2(j), expect2(j), 1e-9);
      PT_EXPECT_NEAR(d3(j), expect3(j), 1e-9);
    }
    for (int j = 0; j < N; ++j) {
      PT_EXPECT_NEAR(out.tau(j), out.p1(j) + out.p2(j) + out.p3(j), 1e-9);
    }
  }
}

PT_TEST(JointControl, UkMatrixAlgebra3x2) {
  check_uk_matrix_algebra<3, 2>();
}
PT_TEST(JointControl, UkMatrixAlgebra4x1) {
  check_uk_matrix_algebra<4, 1>();
}
PT_TEST(JointControl, UkMatrixAlgebra2x2) {
  check_uk_matrix_algebra<2, 2>();
}

// The 1x1 matrix form with A = 1, b = q̈_d - k ė, β = ė + k e equals the single-joint law.
template <typename T>
void check_single_joint_is_matrix_form() {
  plantar::test::XorShift32 rng(77);
  const UkGains<T> gains{T(15), T(0.4), T(-0.25)};
  const T k = T(6);
  const plantar::UkJointController<T> joint(k, gains);
  for (int i = 0; i < 200; ++i) {
    plantar::UkJointInput<T> in;
    in.position_rad = rng.uniform(T(-1), T(1));
    in.velocity_rad_s = rng.uniform(T(-2), T(2));
    in.desired_position_rad = rng.uniform(T(-1), T(1));
    in.desired_velocity_rad_s = rng.uniform(T(-2), T(2));
    in.desired_acceleration_rad_s2 = rng.uniform(T(-5), T(5));
    in.inertia_nominal_kgm2 = rng.uniform(T(0.1), T(2));
    in.bias_nominal_Nm = rng.uniform(T(-30), T(30));
    in.rho_rad_s2 = rng.uniform(T(0), T(10));
    const plantar::UkJointOutput<T> single = joint.update(in);
    PT_ASSERT_TRUE(single.valid);

    const T e = in.position_rad - in.desired_position_rad;
    const T e_dot = in.velocity_rad_s - in.desired_velocity_rad_s;
    plantar::UkInput<T, 1, 1> m;
    m.mass_nominal(0, 0) = in.inertia_nominal_kgm2;
    m.bias_nominal(0) = in.bias_nominal_Nm;
    m.constraint_matrix(0, 0) = T(1);
    m.constraint_rhs(0) = in.desired_acceleration_rad_s2 - k * e_dot;
    m.constraint_error(0) = e_dot + k * e;
    m.rho = in.rho_rad_s2;
    const plantar::UkOutput<T, 1, 1> general = plantar::uk_control(m, gains);
    PT_ASSERT_TRUE(general.valid);
    const T scale = T(1) + std::abs(single.tau_Nm);
    const T tolerance = sizeof(T) == sizeof(float) ? T(2e-5) : T(1e-12);
    PT_EXPECT_NEAR(single.p1_Nm, general.p1(0), tolerance * scale);
    PT_EXPECT_NEAR(single.p2_Nm, general.p2(0), tolerance * scale);
    PT_EXPECT_NEAR(single.p3_Nm, general.p3(0), tolerance * scale);
    // DESIGN.md §5's two branches of p3, written out.
    const T beta = e_dot + k * e;
    const T j = in.inertia_nominal_kgm2, rho = in.rho_rad_s2;
    const T p3 = std::abs(beta) * rho > gains.epsilon
                     ? -j * rho * (beta > 0 ? T(1) : T(-1)) / (T(1) + gains.rho_E)
                     : -j * rho * rho * beta / ((T(1) + gains.rho_E) * gains.epsilon);
    PT_EXPECT_NEAR(single.p3_Nm, p3, tolerance * scale);
    PT_EXPECT_NEAR(single.beta_rad_s, beta, tolerance * scale);
  }
}

PT_TEST(JointControl, SingleJointIsMatrixFormFloat) {
  check_single_joint_is_matrix_form<float>();
}
PT_TEST(JointControl, SingleJointIsMatrixFormDouble) {
  check_single_joint_is_matrix_form<double>();
}

PT_TEST(JointControl, UkRejectsBadInput) {
  using T = double;
  plantar::test::XorShift32 rng(3);
  const UkGains<T> gains{};
  RandomProblem<T, 3, 2> p = random_problem<T, 3, 2>(rng, 1.0);
  PT_EXPECT_TRUE(plantar::uk_control(p.in, gains).valid);

  RandomProblem<T, 3, 2> not_spd = p;
  not_spd.in.mass_nominal(0, 0) = -5.0;
  const plantar::UkOutput<T, 3, 2> o1 = plantar::uk_control(not_spd.in, gains);
  PT_EXPECT_FALSE(o1.valid);
  PT_EXPECT_EQ(o1.tau.norm(), 0.0);

  RandomProblem<T, 3, 2> rank_deficient = p;
  rank_deficient.in.constraint_matrix.row(1) = 2.0 * rank_deficient.in.constraint_matrix.row(0);
  PT_EXPECT_FALSE(plantar::uk_control(rank_deficient.in, gains).valid);

  RandomProblem<T, 3, 2> nan_beta = p;
  nan_beta.in.constraint_error(1) = std::numeric_limits<T>::quiet_NaN();
  PT_EXPECT_FALSE(plantar::uk_control(nan_beta.in, gains).valid);

  PT_EXPECT_FALSE(plantar::uk_control(p.in, UkGains<T>{1.0, 0.1, -1.0}).valid);  // ρ_E <= -1
  PT_EXPECT_FALSE(plantar::uk_control(p.in, UkGains<T>{0.0, 0.1, 0.0}).valid);   // κ = 0

  const plantar::UkJointController<T> joint(5.0, gains);
  plantar::UkJointInput<T> in;
  in.velocity_rad_s = std::numeric_limits<T>::infinity();
  PT_EXPECT_FALSE(joint.update(in).valid);
  PT_EXPECT_EQ(joint.update(in).tau_Nm, 0.0);
  in.velocity_rad_s = 0.0;
  in.inertia_nominal_kgm2 = 0.0;
  PT_EXPECT_FALSE(joint.update(in).valid);
  plantar::UkJointController<T> bad;
  PT_EXPECT_FALSE(bad.configure(-1.0, gains));
}

// ---- single joint on a simulated plant ---------------------------------------------------------

// DESIGN.md §6 joint, output side: J = 0.6 + J_m N² = 0.6 + 1.5e-4 · 36² kg·m², viscous
// 0.8 N·m·s/rad, gravity 20 sin q N·m, Coulomb 4 N·m (smoothed by tanh over 0.01 rad/s so the
// integrator sees a Lipschitz plant).
template <typename T>
struct JointPlant {
  T inertia = T(0.6) + T(1.5e-4) * T(36 * 36);
  T viscous = T(0.8);
  T gravity = T(20);
  T coulomb = T(4);
  T bias(T q, T dq) const {
    return viscous * dq + gravity * std::sin(q) + coulomb * std::tanh(dq / T(0.01));
  }
};

template <typename T>
struct JointState {
  T q, dq;
};

// Reference q_d = A sin(ω t).
template <typename T>
struct SineReference {
  T amplitude = T(0.5), omega = kPi<T>;
  T pos(T t) const { return amplitude * std::sin(omega * t); }
  T vel(T t) const { return amplitude * omega * std::cos(omega * t); }
  T acc(T t) const { return -amplitude * omega * omega * std::sin(omega * t); }
};

// One RK4 step of J q̈ = τ(t, x) - h(x) with τ given by `torque(t, state)`.
template <typename T, typename Torque>
JointState<T> rk4_step(const JointPlant<T>& plant, JointState<T> x, T t, T h,
                       const Torque& torque) {
  const auto f = [&](T tt, const JointState<T>& s) {
    return JointState<T>{s.dq, (torque(tt, s) - plant.bias(s.q, s.dq)) / plant.inertia};
  };
  const JointState<T> k1 = f(t, x);
  const JointState<T> k2 = f(t + h / 2, {x.q + h / 2 * k1.q, x.dq + h / 2 * k1.dq});
  const JointState<T> k3 = f(t + h / 2, {x.q + h / 2 * k2.q, x.dq + h / 2 * k2.dq});
  const JointState<T> k4 = f(t + h, {x.q + h * k3.q, x.dq + h * k3.dq});
  return {x.q + h / 6 * (k1.q + 2 * k2.q + 2 * k3.q + k4.q),
          x.dq + h / 6 * (k1.dq + 2 * k2.dq + 2 * k3.dq + k4.dq)};
}

template <typename T>
plantar::UkJointInput<T> joint_input(const JointState<T>& x, T t, const SineReference<T>& ref,
                                     const JointPlant<T>& nominal, bool model_coulomb, T rho) {
  plantar::UkJointInput<T> in;
  in.position_rad = x.q;
  in.velocity_rad_s = x.dq;
  in.desired_position_rad = ref.pos(t);
  in.desired_velocity_rad_s = ref.vel(t);
  in.desired_acceleration_rad_s2 = ref.acc(t);
  in.inertia_nominal_kgm2 = nominal.inertia;
  in.bias_nominal_Nm = model_coulomb ? nominal.bias(x.q, x.dq)
                                     : nominal.viscous * x.dq + nominal.gravity * std::sin(x.q);
  in.rho_rad_s2 = rho;
  return in;
}

// p1 alone on the nominal plant, started on the constraint (β(0) = 0), control evaluated inside
// the integrator (continuous law): β stays 0 and e(t) = e(0) exp(-k t) exactly.
template <typename T>
void check_p1_exact_on_nominal() {
  const JointPlant<T> plant;
  const SineReference<T> ref;
  const T k = T(5);
  const plantar::UkJointController<T> law(k, UkGains<T>{T(20), T(0.5), T(0)});
  const T e0 = T(0.2);
  JointState<T> x{ref.pos(0) + e0, ref.vel(0) - k * e0};
  const auto p1_only = [&](T t, const JointState<T>& s) {
    return law.update(joint_input(s, t, ref, plant, true, T(0))).p1_Nm;
  };
  const T h = T(1e-3);
  const int steps = plantar::test::kOnMcu ? 1000 : 3000;
  T worst_beta = 0, worst_e = 0;
  for (int i = 0; i < steps; ++i) {
    x = rk4_step(plant, x, h * T(i), h, p1_only);
    const T t = h * T(i + 1);
    const T e = x.q - ref.pos(t);
    const T beta = x.dq - ref.vel(t) + k * e;
    worst_beta = std::fmax(worst_beta, std::fabs(beta));
    worst_e = std::fmax(worst_e, std::fabs(e - e0 * std::exp(-k * t)));
  }
  const bool is_float = sizeof(T) == sizeof(float);
  PT_EXPECT_LT(worst_beta, is_float ? T(2e-4) : T(1e-9));
  PT_EXPECT_LT(worst_e, is_float ? T(2e-4) : T(1e-9));
}

PT_TEST(JointControl, UkP1ExactOnNominalPlantFloat) {
  check_p1_exact_on_nominal<float>();
}
PT_TEST(JointControl, UkP1ExactOnNominalPlantDouble) {
  check_p1_exact_on_nominal<double>();
}

struct RobustRun {
  double bound;
  double enter_time_s;  // first time |β| <= bound (-1: never)
  double worst_after;   // max |β| from then on
  double worst_late;    // max |β| over the second half of the run
};

// True inertia J̄ (1 + δ), Coulomb friction unmodelled (f̄ = 0), control sampled at 2 kHz with a
// zero-order hold, plant by RK4 at 20 kHz. Uncertainty bound from what the controller knows:
// J β̇ = (J̄ - J) b + (h̄ - h) - κ J̄ β + p3, so ρ = (0.3 J̄ |b| + 4 N·m) / (0.7 J̄) bounds the
// lumped uncertainty as an acceleration, and 1 + ρ_E = min J̄/J = 1/1.3.
template <typename T>
RobustRun run_robust(T delta, bool use_p3, T duration_s) {
  const JointPlant<T> nominal;
  JointPlant<T> truth = nominal;
  truth.inertia = nominal.inertia * (T(1) + delta);
  const SineReference<T> ref;
  const T k = T(5);
  const UkGains<T> gains{T(20), T(0.5), T(1) / T(1.3) - T(1)};
  const plantar::UkJointController<T> law(k, gains);
  const T dt = T(5e-4);
  const int substeps = 10;
  JointState<T> x{T(0.2), T(0)};
  RobustRun run{static_cast<double>(plantar::ultimate_bound(gains)), -1.0, 0.0, 0.0};
  const int steps = static_cast<int>(duration_s / dt);
  for (int i = 0; i < steps; ++i) {
    const T t = dt * T(i);
    const T e_dot = x.dq - ref.vel(t);
    const T b = ref.acc(t) - k * e_dot;
    const T rho = use_p3 ? (T(0.3) * nominal.inertia * std::fabs(b) + nominal.coulomb) /
                               (T(0.7) * nominal.inertia)
                         : T(0);
    const plantar::UkJointOutput<T> u = law.update(joint_input(x, t, ref, nominal, false, rho));
    const T tau = use_p3 ? u.tau_Nm : u.p1_Nm + u.p2_Nm;
    const auto held = [tau](T, const JointState<T>&) { return tau; };
    for (int j = 0; j < substeps; ++j) {
      x = rk4_step(truth, x, t + dt * T(j) / T(substeps), dt / T(substeps), held);
    }
    const T t1 = t + dt;
    const double beta = static_cast<double>(x.dq - ref.vel(t1) + k * (x.q - ref.pos(t1)));
    if (run.enter_time_s < 0 && std::fabs(beta) <= run.bound) {
      run.enter_time_s = static_cast<double>(t1);
    }
    if (run.enter_time_s >= 0) {
      run.worst_after = std::fmax(run.worst_after, std::fabs(beta));
    }
    if (2 * i >= steps) {
      run.worst_late = std::fmax(run.worst_late, std::fabs(beta));
    }
  }
  return run;
}

// β enters √(ε/(4κ(1+ρ_E))) quickly and never leaves, for J 30 % above and below nominal.
template <typename T>
void check_robust_bound() {
  const T duration = plantar::test::kOnMcu ? T(1.5) : T(4);
  for (const T delta : {T(0.3), T(-0.3)}) {
    const RobustRun run = run_robust<T>(delta, true, duration);
    PT_EXPECT_GE(run.enter_time_s, 0.0);
    PT_EXPECT_LT(run.enter_time_s, 0.5);
    PT_EXPECT_LE(run.worst_after, run.bound);
    PT_EXPECT_LT(run.worst_late, run.bound);
  }
}

PT_TEST(JointControl, UkUltimateBoundWithInertiaErrorFloat) {
  check_robust_bound<float>();
}
PT_TEST(JointControl, UkUltimateBoundWithInertiaErrorDouble) {
  check_robust_bound<double>();
}

// The bound is not vacuous: without p3 the unmodelled Coulomb friction alone pushes β outside.
PT_TEST(JointControl, UkWithoutRobustTermLeavesTheBound) {
  const RobustRun run = run_robust<double>(0.3, false, plantar::test::kOnMcu ? 1.5 : 4.0);
  PT_EXPECT_GT(run.worst_after, run.bound);
}

// ---- PID baseline -------------------------------------------------------------------------------

// Derivative on a measurement ramp y = s t (setpoint 0, kp = ki = 0): backward-Euler filter
// D_k = a D_{k-1} - kd s (1 - a), a = T_f/(T_f + dt), from D_0 = 0: D_k = -kd s (1 - a^k).
template <typename T>
void check_pid_derivative() {
  const T kd = T(2), tf = T(0.01), dt = T(0.001), slope = T(3);
  plantar::Pid<T> pid(plantar::PidSettings<T>{T(0), T(0), kd, tf, T(0), T(-100), T(100)});
  const T a = tf / (tf + dt);
  PT_EXPECT_NEAR(pid.update(T(0), T(0), dt).output, T(0), T(0));  // first sample: no kick
  for (int k = 1; k <= 100; ++k) {
    const plantar::PidOutput<T> o = pid.update(T(0), slope * dt * T(k), dt);
    PT_EXPECT_NEAR(o.output, -kd * slope * (T(1) - std::pow(a, T(k))),
                   sizeof(T) == sizeof(float) ? T(1e-4) : T(1e-10));
  }
}

PT_TEST(JointControl, PidFilteredDerivativeFloat) {
  check_pid_derivative<float>();
}
PT_TEST(JointControl, PidFilteredDerivativeDouble) {
  check_pid_derivative<double>();
}

// Held in saturation with a constant error e and a constant measurement (D = 0), the integrator
// settles where the back-calculation balances the integral action:
//   ki e + k_aw (u_max - kp e - I*) = 0  =>  I* = u_max - kp e + ki e / k_aw.
// Without anti-windup it grows without bound (ki e dt per step).
PT_TEST(JointControl, PidAntiWindupFixedPoint) {
  const double kp = 2, ki = 50, kaw = 20, u_max = 5, e = 4, dt = 1e-3;
  plantar::Pid<double> pid(plantar::PidSettings<double>{kp, ki, 0.1, 0.01, kaw, -u_max, u_max});
  for (int k = 0; k < 20000; ++k) {
    const plantar::PidOutput<double> o = pid.update(e, 0.0, dt);
    PT_EXPECT_TRUE(o.saturated);
    PT_EXPECT_EQ(o.output, u_max);
  }
  PT_EXPECT_NEAR(pid.integrator(), u_max - kp * e + ki * e / kaw, 1e-9);

  plantar::Pid<double> no_aw(plantar::PidSettings<double>{kp, ki, 0.1, 0.01, 0.0, -u_max, u_max});
  for (int k = 0; k < 1000; ++k) {
    no_aw.update(e, 0.0, dt);
  }
  PT_EXPECT_NEAR(no_aw.integrator(), ki * e * dt * 1000, 1e-9);
}

PT_TEST(JointControl, PidRejectsBadInput) {
  plantar::Pid<float> pid(plantar::PidSettings<float>{1.0f, 1.0f, 0.0f, 0.0f, 0.0f, -10.0f, 10.0f});
  const plantar::PidOutput<float> first = pid.update(1.0f, 0.0f, 0.01f);
  PT_EXPECT_NEAR(first.output, 1.0f, 1e-6);
  const plantar::PidOutput<float> held =
      pid.update(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.01f);
  PT_EXPECT_TRUE(held.rejected);
  PT_EXPECT_EQ(held.output, first.output);
  PT_EXPECT_TRUE(pid.update(1.0f, 0.0f, 0.0f).rejected);  // dt = 0
  PT_EXPECT_NEAR(pid.integrator(), 0.01f, 1e-7);          // only the first step integrated
  PT_EXPECT_FALSE(
      pid.configure(plantar::PidSettings<float>{1.0f, -1.0f, 0.0f, 0.0f, 0.0f, -1.0f, 1.0f}));
}

}  // namespace
