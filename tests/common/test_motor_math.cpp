// Motor-control math: Clarke/Park against balanced three-phase sets, SVPWM against the average
// phase voltages, PI anti-windup and dq decoupling on a simulated R-L / PMSM plant, filters
// against their closed forms, angle wrap/unwrap and the tracking observer. Host and both MCUs.
#include <cmath>
#include <limits>

#include "plantar/common/motor_math.hpp"
#include "plantar_test.hpp"
#include "test_rng.hpp"

namespace {

using plantar::Abc;
using plantar::AlphaBeta;
using plantar::Dq;
using plantar::SinCos;

template <typename T>
constexpr T kPi = T(3.14159265358979323846);

template <typename T>
constexpr T tol() {
  return sizeof(T) == sizeof(float) ? T(2e-5) : T(1e-12);
}

constexpr int samples() {
  return plantar::test::kOnMcu ? 300 : 20000;
}

// ---- Clarke / Park ----------------------------------------------------------------------------

// A balanced set of amplitude X and phase θ is the αβ vector X (cos θ, sin θ); a common-mode
// offset does not change it; the d axis at θ_e = θ sees (X, 0), at θ_e = θ - π/2 sees (0, X).
template <typename T>
void check_clarke_park_balanced() {
  plantar::test::XorShift32 rng(1);
  const T third = T(2) * kPi<T> / T(3);
  for (int i = 0; i < samples(); ++i) {
    const T x = rng.uniform(T(0), T(40));
    const T th = rng.uniform(-kPi<T>, kPi<T>);
    const T common = rng.uniform(T(-5), T(5));
    const Abc<T> abc{x * std::cos(th), x * std::cos(th - third), x * std::cos(th + third)};
    const AlphaBeta<T> ab = plantar::clarke(abc);
    PT_EXPECT_NEAR(ab.alpha, x * std::cos(th), T(40) * tol<T>());
    PT_EXPECT_NEAR(ab.beta, x * std::sin(th), T(40) * tol<T>());
    const AlphaBeta<T> shifted =
        plantar::clarke(Abc<T>{abc.a + common, abc.b + common, abc.c + common});
    PT_EXPECT_NEAR(shifted.alpha, ab.alpha, T(40) * tol<T>());
    PT_EXPECT_NEAR(shifted.beta, ab.beta, T(40) * tol<T>());
    const AlphaBeta<T> two = plantar::clarke_two_phase(abc.a, abc.b);
    PT_EXPECT_NEAR(two.alpha, ab.alpha, T(40) * tol<T>());
    PT_EXPECT_NEAR(two.beta, ab.beta, T(40) * tol<T>());
    const Dq<T> on_d = plantar::park(ab, SinCos<T>::of(th));
    PT_EXPECT_NEAR(on_d.d, x, T(40) * tol<T>());
    PT_EXPECT_NEAR(on_d.q, T(0), T(40) * tol<T>());
    const Dq<T> on_q = plantar::park(ab, SinCos<T>::of(th - kPi<T> / T(2)));
    PT_EXPECT_NEAR(on_q.d, T(0), T(40) * tol<T>());
    PT_EXPECT_NEAR(on_q.q, x, T(40) * tol<T>());
  }
}

PT_TEST(MotorMath, ClarkeParkBalancedSetFloat) {
  check_clarke_park_balanced<float>();
}
PT_TEST(MotorMath, ClarkeParkBalancedSetDouble) {
  check_clarke_park_balanced<double>();
}

// Round trips: inverse_clarke ∘ clarke is the identity on zero-sum sets, clarke ∘ inverse_clarke
// on αβ; inverse_park ∘ park is the identity.
template <typename T>
void check_round_trips() {
  plantar::test::XorShift32 rng(2);
  for (int i = 0; i < samples(); ++i) {
    const T a = rng.uniform(T(-30), T(30));
    const T b = rng.uniform(T(-30), T(30));
    const Abc<T> abc{a, b, -a - b};
    const Abc<T> back = plantar::inverse_clarke(plantar::clarke(abc));
    PT_EXPECT_NEAR(back.a, abc.a, T(30) * tol<T>());
    PT_EXPECT_NEAR(back.b, abc.b, T(30) * tol<T>());
    PT_EXPECT_NEAR(back.c, abc.c, T(30) * tol<T>());
    const AlphaBeta<T> ab{rng.uniform(T(-30), T(30)), rng.uniform(T(-30), T(30))};
    const AlphaBeta<T> ab2 = plantar::clarke(plantar::inverse_clarke(ab));
    PT_EXPECT_NEAR(ab2.alpha, ab.alpha, T(30) * tol<T>());
    PT_EXPECT_NEAR(ab2.beta, ab.beta, T(30) * tol<T>());
    const SinCos<T> sc = SinCos<T>::of(rng.uniform(T(-10), T(10)));
    const AlphaBeta<T> ab3 = plantar::inverse_park(plantar::park(ab, sc), sc);
    PT_EXPECT_NEAR(ab3.alpha, ab.alpha, T(30) * tol<T>());
    PT_EXPECT_NEAR(ab3.beta, ab.beta, T(30) * tol<T>());
  }
}

PT_TEST(MotorMath, RoundTripsFloat) {
  check_round_trips<float>();
}
PT_TEST(MotorMath, RoundTripsDouble) {
  check_round_trips<double>();
}

// ---- SVPWM -----------------------------------------------------------------------------------

// αβ of the average pole voltages d·V_bus, by the amplitude-invariant Clarke written out here.
template <typename T>
AlphaBeta<T> average_alpha_beta(const plantar::SvpwmResult<T>& r, T v_bus) {
  const T va = r.duty_a * v_bus, vb = r.duty_b * v_bus, vc = r.duty_c * v_bus;
  return {(T(2) * va - vb - vc) / T(3), (vb - vc) / std::sqrt(T(3))};
}

// Linear region |v| <= V_bus/√3: the duties reproduce the command, stay in [0, 1], and min-max
// injection centres them (d_max + d_min = 1).
template <typename T>
void check_svpwm_linear() {
  plantar::test::XorShift32 rng(3);
  const T v_bus = T(48);
  for (int i = 0; i < samples(); ++i) {
    const T mag = rng.uniform(T(0), T(0.9999)) * v_bus / std::sqrt(T(3));
    const T ang = rng.uniform(-kPi<T>, kPi<T>);
    const AlphaBeta<T> v{mag * std::cos(ang), mag * std::sin(ang)};
    const plantar::SvpwmResult<T> r = plantar::svpwm(v, v_bus);
    PT_EXPECT_FALSE(r.saturated);
    PT_EXPECT_FALSE(r.invalid_input);
    const AlphaBeta<T> avg = average_alpha_beta(r, v_bus);
    PT_EXPECT_NEAR(avg.alpha, v.alpha, T(50) * tol<T>());
    PT_EXPECT_NEAR(avg.beta, v.beta, T(50) * tol<T>());
    const T d_hi = std::fmax(r.duty_a, std::fmax(r.duty_b, r.duty_c));
    const T d_lo = std::fmin(r.duty_a, std::fmin(r.duty_b, r.duty_c));
    PT_EXPECT_GE(d_lo, T(0));
    PT_EXPECT_LE(d_hi, T(1));
    PT_EXPECT_NEAR(d_hi + d_lo, T(1), tol<T>());
  }
  // On the β axis (normal to a hexagon side) |v| = V_bus/√3 is the edge of the linear region:
  // inverse Clarke gives b - c = V_bus, the full bus between phases b and c, and a centred.
  const plantar::SvpwmResult<T> edge =
      plantar::svpwm(AlphaBeta<T>{T(0), v_bus / std::sqrt(T(3))}, v_bus);
  PT_EXPECT_NEAR(edge.duty_b - edge.duty_c, T(1), tol<T>());
  PT_EXPECT_NEAR(edge.duty_a, T(0.5), tol<T>());
}

PT_TEST(MotorMath, SvpwmLinearRegionFloat) {
  check_svpwm_linear<float>();
}
PT_TEST(MotorMath, SvpwmLinearRegionDouble) {
  check_svpwm_linear<double>();
}

// Beyond V_bus/√3 the vector is scaled onto the circle, keeping its angle; the reported applied
// voltage is what the duties produce.
template <typename T>
void check_svpwm_saturation() {
  const T v_bus = T(24);
  const T limit = v_bus / std::sqrt(T(3));
  for (const T ang : {T(0), T(0.3), T(1.0), T(2.5), T(-2.0)}) {
    const AlphaBeta<T> v{T(2) * limit * std::cos(ang), T(2) * limit * std::sin(ang)};
    const plantar::SvpwmResult<T> r = plantar::svpwm(v, v_bus);
    PT_EXPECT_TRUE(r.saturated);
    PT_EXPECT_NEAR(r.applied_V.alpha, limit * std::cos(ang), T(20) * tol<T>());
    PT_EXPECT_NEAR(r.applied_V.beta, limit * std::sin(ang), T(20) * tol<T>());
    const AlphaBeta<T> avg = average_alpha_beta(r, v_bus);
    PT_EXPECT_NEAR(avg.alpha, r.applied_V.alpha, T(20) * tol<T>());
    PT_EXPECT_NEAR(avg.beta, r.applied_V.beta, T(20) * tol<T>());
  }
}

PT_TEST(MotorMath, SvpwmSaturationFloat) {
  check_svpwm_saturation<float>();
}
PT_TEST(MotorMath, SvpwmSaturationDouble) {
  check_svpwm_saturation<double>();
}

PT_TEST(MotorMath, SvpwmNonFiniteGivesZeroDutiesAndFlag) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const AlphaBeta<float> bad[] = {{nan, 1.0f}, {1.0f, inf}, {-inf, 0.0f}};
  for (const AlphaBeta<float>& v : bad) {
    const plantar::SvpwmResult<float> r = plantar::svpwm(v, 48.0f);
    PT_EXPECT_TRUE(r.invalid_input);
    PT_EXPECT_EQ(r.duty_a, 0.0f);
    PT_EXPECT_EQ(r.duty_b, 0.0f);
    PT_EXPECT_EQ(r.duty_c, 0.0f);
  }
  for (const float bus : {nan, 0.0f, -1.0f, inf}) {
    const plantar::SvpwmResult<float> r = plantar::svpwm(AlphaBeta<float>{1.0f, 1.0f}, bus);
    PT_EXPECT_TRUE(r.invalid_input);
    PT_EXPECT_EQ(r.duty_a + r.duty_b + r.duty_c, 0.0f);
  }
}

// ---- PI with back-calculation anti-windup -------------------------------------------------------

// Unsaturated, constant error e: u_k = kp e + ki e dt k (the integrator is updated after use).
PT_TEST(MotorMath, PiClosedFormWhileLinear) {
  plantar::PiController<double> pi(plantar::PiSettings<double>{2.0, 100.0, 50.0, -100.0, 100.0});
  for (int k = 0; k < 5; ++k) {
    const plantar::PiOutput<double> o = pi.update(0.5, 0.01);
    PT_EXPECT_NEAR(o.output, 1.0 + 0.5 * k, 1e-12);
    PT_EXPECT_FALSE(o.saturated);
  }
  PT_EXPECT_FALSE(pi.configure(plantar::PiSettings<double>{1.0, 1.0, 0.0, 1.0, -1.0}));
  PT_EXPECT_FALSE(pi.configure(plantar::PiSettings<double>{-1.0, 1.0, 0.0, -1.0, 1.0}));
  const plantar::PiOutput<double> held = pi.update(std::numeric_limits<double>::quiet_NaN(), 0.01);
  PT_EXPECT_TRUE(held.rejected);
  PT_EXPECT_NEAR(held.output, 3.0, 1e-12);
  PT_EXPECT_TRUE(std::isfinite(pi.integrator()));
}

// The current loop of one phase: L di/dt = u - R i (DESIGN.md §6 motor, R = 0.12 Ω,
// L = 0.25 mH), discretised exactly for the held voltage, PI at 20 kHz tuned by pole-zero
// cancellation for 1 kHz (kp = L ωc, ki = R ωc), k_aw = ki/kp, voltage limit ±u_max.
template <typename T>
struct CurrentLoop {
  T r = T(0.12), l = T(0.25e-3), dt = T(50e-6);
  T wc = T(2) * kPi<T> * T(1000);
  plantar::PiController<T> pi;
  T current_A = T(0);
  CurrentLoop(T u_max, bool anti_windup) {
    const T kp = l * wc, ki = r * wc;
    pi.configure(plantar::PiSettings<T>{kp, ki, anti_windup ? ki / kp : T(0), -u_max, u_max});
  }
  bool step(T reference_A) {  // returns whether the PI saturated
    const plantar::PiOutput<T> o = pi.update(reference_A - current_A, dt);
    const T a = std::exp(-r * dt / l);
    current_A = a * current_A + (T(1) - a) * o.output / r;
    return o.saturated;
  }
};

// Large step that saturates a 3 V limit for ~3 ms (the steady state needs 2.4 V): with
// anti-windup the current arrives without overshoot (the linear loop's own discretisation
// overshoot is ~0.05 %); without it the wound-up integrator overshoots by > 10 %.
template <typename T>
void check_pi_step_recovery() {
  for (const bool aw : {true, false}) {
    CurrentLoop<T> loop(T(3), aw);
    T peak = 0;
    int saturated_steps = 0;
    for (int k = 0; k < 4000; ++k) {
      saturated_steps += loop.step(T(20)) ? 1 : 0;
      peak = std::fmax(peak, loop.current_A);
    }
    PT_EXPECT_GT(saturated_steps, 0);
    PT_EXPECT_NEAR(loop.current_A, T(20), T(1e-3));
    if (aw) {
      PT_EXPECT_LT(peak, T(20) * T(1.001));
    } else {
      PT_EXPECT_GT(peak, T(20) * T(1.1));
    }
  }
}

PT_TEST(MotorMath, PiAntiWindupStepRecoveryFloat) {
  check_pi_step_recovery<float>();
}
PT_TEST(MotorMath, PiAntiWindupStepRecoveryDouble) {
  check_pi_step_recovery<double>();
}

// Unreachable reference (40 A needs 4.8 V > 3 V) for 20 ms, then 15 A: with anti-windup the
// current leaves the 25 A saturation level at once and settles onto 15 A from above without
// undershooting it; without, it stays stuck at 25 A for > 10 ms and settles 4x later.
template <typename T>
void check_pi_unreachable_recovery() {
  for (const bool aw : {true, false}) {
    CurrentLoop<T> loop(T(3), aw);
    for (int k = 0; k < 400; ++k) {
      loop.step(T(40));
    }
    PT_EXPECT_NEAR(loop.current_A, T(25), T(0.1));
    T lowest = T(100);
    int stuck_steps = 0;
    int settle_step = -1;
    for (int k = 0; k < 4000; ++k) {
      loop.step(T(15));
      lowest = std::fmin(lowest, loop.current_A);
      if (loop.current_A > T(24.5)) {
        ++stuck_steps;
      }
      if (settle_step < 0 && std::fabs(loop.current_A - T(15)) < T(0.15)) {
        settle_step = k;
      }
    }
    if (aw) {
      PT_EXPECT_GT(lowest, T(15) * T(0.999));
      PT_EXPECT_LT(stuck_steps, 10);
      PT_EXPECT_LT(settle_step, 100);  // 5 ms, against the 2 ms electrical time constant
    } else {
      PT_EXPECT_GT(stuck_steps, 200);
      PT_EXPECT_GT(settle_step, 400);
    }
  }
}

PT_TEST(MotorMath, PiAntiWindupUnreachableSetpointFloat) {
  check_pi_unreachable_recovery<float>();
}
PT_TEST(MotorMath, PiAntiWindupUnreachableSetpointDouble) {
  check_pi_unreachable_recovery<double>();
}

// ---- dq decoupling feed-forward -----------------------------------------------------------------

PT_TEST(MotorMath, DecouplingFeedforwardHandValues) {
  const plantar::PmsmDqParams<double> p{0.12, 0.2e-3, 0.25e-3, 0.03};
  const Dq<double> v = plantar::dq_decoupling_feedforward(600.0, Dq<double>{2.0, 10.0}, p);
  PT_EXPECT_NEAR(v.d, -600.0 * 0.25e-3 * 10.0, 1e-12);        // -ω L_q i_q = -1.5 V
  PT_EXPECT_NEAR(v.q, 600.0 * (0.2e-3 * 2.0 + 0.03), 1e-12);  // ω (L_d i_d + ψ) = 18.24 V
}

// PMSM dq currents at ω_e = 600 rad/s (back-EMF 18 V), both loops PI-tuned for the bare R-L
// plant: a 10 A step on i_q disturbs i_d through -ω L_q i_q. With the feed-forward the coupling
// is cancelled up to one sample of delay, so i_d moves an order of magnitude less.
template <typename T>
T peak_id_during_iq_step(bool feedforward) {
  const plantar::PmsmDqParams<T> p{T(0.12), T(0.25e-3), T(0.25e-3), T(0.03)};
  const T omega = T(600), dt = T(50e-6), wc = T(2) * kPi<T> * T(500);
  const plantar::PiSettings<T> s{p.inductance_d_H * wc, p.resistance_Ohm * wc,
                                 p.resistance_Ohm / p.inductance_d_H, T(-27), T(27)};
  plantar::PiController<T> pi_d(s), pi_q(s);
  Dq<T> i{T(0), T(0)};
  // Start in the steady state i = 0: the q loop holds the back-EMF.
  if (feedforward) {
    pi_q.reset(T(0));
  } else {
    pi_q.reset(omega * p.flux_linkage_Wb);
  }
  T peak = 0;
  const int substeps = 10;
  for (int k = 0; k < 2000; ++k) {
    Dq<T> v{pi_d.update(T(0) - i.d, dt).output, pi_q.update(T(10) - i.q, dt).output};
    if (feedforward) {
      const Dq<T> ff = plantar::dq_decoupling_feedforward(omega, i, p);
      v = {v.d + ff.d, v.q + ff.q};
    }
    // The plant, integrated by explicit Euler on a 5 µs grid (its time constants are >= 2 ms).
    const T h = dt / T(substeps);
    for (int j = 0; j < substeps; ++j) {
      const T did =
          (v.d - p.resistance_Ohm * i.d + omega * p.inductance_q_H * i.q) / p.inductance_d_H;
      const T diq =
          (v.q - p.resistance_Ohm * i.q - omega * (p.inductance_d_H * i.d + p.flux_linkage_Wb)) /
          p.inductance_q_H;
      i = {i.d + h * did, i.q + h * diq};
    }
    peak = std::fmax(peak, std::fabs(i.d));
  }
  PT_EXPECT_NEAR(i.q, T(10), T(1e-2));
  PT_EXPECT_NEAR(i.d, T(0), T(1e-2));
  return peak;
}

template <typename T>
void check_decoupling() {
  const T with_ff = peak_id_during_iq_step<T>(true);
  const T without_ff = peak_id_during_iq_step<T>(false);
  PT_EXPECT_GT(without_ff, T(0.5));
  PT_EXPECT_LT(with_ff, T(0.1) * without_ff);
}

PT_TEST(MotorMath, DecouplingCancelsCrossCouplingFloat) {
  check_decoupling<float>();
}
PT_TEST(MotorMath, DecouplingCancelsCrossCouplingDouble) {
  check_decoupling<double>();
}

// ---- low-pass filters -------------------------------------------------------------------------

// First order: the unit step response after n samples is 1 - exp(-2π f_c n / f_s).
template <typename T>
void check_first_order_step() {
  plantar::FirstOrderLowPass<T> f;
  PT_ASSERT_TRUE(f.configure(T(50), T(1000)));
  f.reset(T(0));
  for (int n = 1; n <= 200; ++n) {
    PT_ASSERT_TRUE(f.update(T(1)));
    PT_EXPECT_NEAR(f.output(), T(1) - std::exp(-T(2) * kPi<T> * T(50) * T(n) / T(1000)),
                   sizeof(T) == sizeof(float) ? T(2e-6) : T(1e-13));
  }
  PT_EXPECT_FALSE(f.update(std::numeric_limits<T>::quiet_NaN()));
  PT_EXPECT_TRUE(std::isfinite(f.output()));
  PT_EXPECT_FALSE(f.configure(T(600), T(1000)));  // above Nyquist
  PT_EXPECT_FALSE(f.configure(T(0), T(1000)));
}

PT_TEST(MotorMath, FirstOrderLowPassStepFloat) {
  check_first_order_step<float>();
}
PT_TEST(MotorMath, FirstOrderLowPassStepDouble) {
  check_first_order_step<double>();
}

// Steady-state amplitude of the filter's response to a unit sine at f, by projecting the last
// whole periods onto sin and cos.
template <typename T, typename Filter>
T measured_gain(Filter& f, T freq, T fs) {
  f.reset(T(0));
  const int period = static_cast<int>(fs / freq + T(0.5));
  const int settle = 40 * period, measure = 20 * period;
  T s = 0, c = 0;
  for (int n = 0; n < settle + measure; ++n) {
    const T ph = T(2) * kPi<T> * freq * T(n) / fs;
    f.update(std::sin(ph));
    if (n >= settle) {
      s += f.output() * std::sin(ph);
      c += f.output() * std::cos(ph);
    }
  }
  return T(2) * std::sqrt(s * s + c * c) / T(measure);
}

// Biquad (bilinear, pre-warped): |H(e^{jω})| = |H_a(j Ω)| with the Butterworth-type prototype
// H_a(s) = 1/(s² + s/Q + 1) and Ω = tan(ω/2)/tan(ω_c/2). At the cut-off |H| = Q; DC gain 1.
template <typename T>
T prototype_gain(T freq, T cutoff, T fs, T q) {
  const T w = std::tan(kPi<T> * freq / fs) / std::tan(kPi<T> * cutoff / fs);
  const T re = T(1) - w * w, im = w / q;
  return T(1) / std::sqrt(re * re + im * im);
}

template <typename T>
void check_biquad() {
  const T fs = T(2000), fc = T(100);
  for (const T q : {T(0.70710678118654752), T(1.5)}) {
    plantar::BiquadLowPass<T> f;
    PT_ASSERT_TRUE(f.configure(fc, fs, q));
    for (const T freq : {T(20), T(100), T(250), T(500)}) {
      PT_EXPECT_NEAR(measured_gain(f, freq, fs), prototype_gain(freq, fc, fs, q), T(2e-3));
    }
    PT_EXPECT_NEAR(prototype_gain(fc, fc, fs, q), q, T(1e-6));
    f.reset(T(3));  // steady state at 3: a constant input 3 keeps the output at 3
    for (int n = 0; n < 50; ++n) {
      f.update(T(3));
    }
    PT_EXPECT_NEAR(f.output(), T(3), T(1e-5));
    PT_EXPECT_FALSE(f.update(std::numeric_limits<T>::infinity()));
    PT_EXPECT_NEAR(f.output(), T(3), T(1e-5));
  }
}

PT_TEST(MotorMath, BiquadMatchesPrewarpedPrototypeFloat) {
  check_biquad<float>();
}
PT_TEST(MotorMath, BiquadMatchesPrewarpedPrototypeDouble) {
  check_biquad<double>();
}

// ---- angles -----------------------------------------------------------------------------------

template <typename T>
void check_wrap() {
  const T pi = kPi<T>;
  PT_EXPECT_NEAR(plantar::wrap_to_pi(T(1.5) * pi), -T(0.5) * pi, tol<T>());
  PT_EXPECT_EQ(plantar::wrap_to_pi(pi), pi);
  PT_EXPECT_NEAR(plantar::wrap_to_pi(-pi), pi, tol<T>());
  PT_EXPECT_GT(plantar::wrap_to_pi(-pi), T(0));
  PT_EXPECT_NEAR(plantar::wrap_to_pi(T(-7)), T(-7) + T(2) * pi, tol<T>());
  // 1000 rad = 159 turns + 0.97353 rad (hand: 1000 - 318π).
  PT_EXPECT_NEAR(plantar::wrap_to_pi(T(1000)), T(1000.0 - 318.0 * 3.14159265358979323846),
                 sizeof(T) == sizeof(float) ? T(1e-4) : T(1e-10));
  PT_EXPECT_NEAR(plantar::wrap_to_two_pi(T(-0.5)), T(2) * pi - T(0.5), tol<T>());
  PT_EXPECT_NEAR(plantar::wrap_to_two_pi(T(7)), T(7) - T(2) * pi, tol<T>());
  PT_EXPECT_NEAR(plantar::angle_difference_rad(T(3), T(-3)), T(6) - T(2) * pi, tol<T>());
  plantar::test::XorShift32 rng(5);
  for (int i = 0; i < samples(); ++i) {
    const T a = rng.uniform(T(-100), T(100));
    const T w = plantar::wrap_to_pi(a);
    PT_EXPECT_GT(w, -pi);
    PT_EXPECT_LE(w, pi);
    // a - w is a whole number of turns.
    const T turns = (a - w) / (T(2) * pi);
    PT_EXPECT_NEAR(turns, std::round(turns), T(1e-4));
    const T w2 = plantar::wrap_to_two_pi(a);
    PT_EXPECT_GE(w2, T(0));
    PT_EXPECT_LT(w2, T(2) * pi);
  }
}

PT_TEST(MotorMath, WrapFloat) {
  check_wrap<float>();
}
PT_TEST(MotorMath, WrapDouble) {
  check_wrap<double>();
}

// 100 turns forward then back in 0.3 rad steps, fed wrapped: the unwrapped angle follows.
template <typename T>
void check_unwrap() {
  plantar::AngleUnwrapper<T> u;
  u.reset(T(0));
  const int steps = static_cast<int>(T(200) * kPi<T> / T(0.3));
  for (int k = 1; k <= steps; ++k) {
    PT_ASSERT_TRUE(u.update(plantar::wrap_to_pi(T(0.3) * T(k))));
  }
  PT_EXPECT_NEAR(u.unwrapped_rad(), T(0.3) * T(steps),
                 sizeof(T) == sizeof(float) ? T(1e-3) : T(1e-9));
  PT_EXPECT_EQ(u.turns(), static_cast<std::int32_t>(
                              std::floor((T(0.3) * T(steps) + kPi<T>) / (T(2) * kPi<T>))));
  for (int k = steps - 1; k >= 0; --k) {
    PT_ASSERT_TRUE(u.update(plantar::wrap_to_pi(T(0.3) * T(k))));
  }
  PT_EXPECT_NEAR(u.unwrapped_rad(), T(0), sizeof(T) == sizeof(float) ? T(1e-3) : T(1e-9));
  PT_EXPECT_FALSE(u.update(std::numeric_limits<T>::quiet_NaN()));
  PT_EXPECT_NEAR(u.unwrapped_rad(), T(0), sizeof(T) == sizeof(float) ? T(1e-3) : T(1e-9));
}

PT_TEST(MotorMath, UnwrapFloat) {
  check_unwrap<float>();
}
PT_TEST(MotorMath, UnwrapDouble) {
  check_unwrap<double>();
}

// ---- tracking observer ------------------------------------------------------------------------

// Error recursion for a ramp θ_k = ω0 k dt, derived by hand from predict-correct:
//   ε = θ - θ̂, ν = ω0 - ω̂,  e = ε + dt ν,  ε' = (1 - kp dt) e,  ν' = ν - ki dt e.
// The observer's estimates must follow it exactly, and converge to zero error (type 2).
template <typename T>
void check_observer_ramp() {
  const T bw = T(200), dt = T(1e-4), omega0 = T(150);  // 150 rad/s crosses ±π every ~42 ms
  plantar::AngleTrackingObserver<T> obs;
  PT_ASSERT_TRUE(obs.configure(plantar::TrackingObserverSettings<T>{bw, dt}));
  obs.reset(T(0), T(0));
  const T kp = T(2) * bw, ki = bw * bw;
  T eps = 0, nu = omega0;  // θ̂(0) = θ(0) = 0, ω̂(0) = 0
  const int steps = plantar::test::kOnMcu ? 2000 : 5000;
  for (int k = 1; k <= steps; ++k) {
    PT_ASSERT_TRUE(obs.update(plantar::wrap_to_pi(omega0 * dt * T(k))));
    const T e = eps + dt * nu;
    eps = (T(1) - kp * dt) * e;
    nu = nu - ki * dt * e;
    const T angle_err = plantar::angle_difference_rad(omega0 * dt * T(k), obs.angle_rad());
    PT_EXPECT_NEAR(angle_err, eps, sizeof(T) == sizeof(float) ? T(2e-4) : T(1e-9));
    PT_EXPECT_NEAR(omega0 - obs.velocity_rad_s(), nu,
                   sizeof(T) == sizeof(float) ? T(2e-2) : T(1e-7));
  }
  // Critically damped at 200 rad/s: after 0.2 s (40 time constants) the error is gone.
  PT_EXPECT_NEAR(obs.velocity_rad_s(), omega0, sizeof(T) == sizeof(float) ? T(2e-2) : T(1e-6));
  PT_EXPECT_FALSE(obs.update(std::numeric_limits<T>::quiet_NaN()));
  PT_EXPECT_FALSE(obs.configure(plantar::TrackingObserverSettings<T>{T(1e4), T(1e-3)}));
}

PT_TEST(MotorMath, TrackingObserverRampFloat) {
  check_observer_ramp<float>();
}
PT_TEST(MotorMath, TrackingObserverRampDouble) {
  check_observer_ramp<double>();
}

}  // namespace
