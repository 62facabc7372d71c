// The motor driver's impedance mode in its joint loop (firmware/motor_driver impedance.hpp,
// joint_loop.cpp), on the host and on QEMU: the torque law against hand-computed values, the
// crossfade at mode switches against its closed form (a step D between the laws becomes D/40
// per joint period), a switch back mid-crossfade, and the gain slew. No plant: the measurements
// are held constant, so each law's torque is known in closed form and any step is the ramp's.
#include <cmath>

#include "plantar/motor_driver/config_defaults.hpp"
#include "plantar/motor_driver/joint_loop.hpp"
#include "plantar_test.hpp"

namespace md = plantar::motor_driver;

namespace {

// The default limit (20 A) in torque: the clamp never acts in these tests.
constexpr float kCurrentLimitA = 20.0f;

// The U-K position law holding q with the joint at rest at q: e = de = 0, so beta = 0 and the
// law is its nominal bias alone, p1 = g_bar sin(q) (viscous and Coulomb terms vanish at rest).
float uk_hold_torque_Nm(const md::MotorDriverConfig& c, float q) {
  return c.nominal_gravity_torque_Nm * std::sin(q);
}

// Runs n joint periods at a constant measurement; returns the largest step between
// consecutive torques (starting from `previous`) and leaves the last torque in `previous`.
float run_periods(md::JointLoop& loop, int n, float q, float dq, float& previous) {
  float largest = 0.0f;
  for (int k = 0; k < n; ++k) {
    const md::JointLoopOutput out = loop.step(q, dq, kCurrentLimitA);
    PT_EXPECT_TRUE(out.valid);
    largest = std::fmax(largest, std::fabs(out.torque_Nm - previous));
    previous = out.torque_Nm;
  }
  return largest;
}

}  // namespace

PT_TEST(ImpedanceLaw, TorqueAgainstHandComputedValue) {
  // kp (q_ref - q) + kd (dq_ref - dq) + tau_ff = 100 * 0.1 + 5 * 0.3 + 3 = 14.5 N m
  const md::ImpedanceReference r{0.5f, 0.2f, 3.0f, 100.0f, 5.0f};
  PT_EXPECT_NEAR(md::impedance_torque_Nm(r, 0.4f, -0.1f), 14.5, 1e-5);
  // With zero gains it is a pure torque command.
  PT_EXPECT_NEAR(md::impedance_torque_Nm({0.5f, 0.2f, -7.0f, 0.0f, 0.0f}, 2.0f, 9.0f), -7.0, 1e-6);
}

PT_TEST(ImpedanceLaw, JointLoopReachesTheLawAndItsCurrent) {
  const md::MotorDriverConfig& c = md::kDefaultConfig;
  md::JointLoop loop(c);
  loop.reset(0.4f);
  loop.set_impedance({0.5f, 0.2f, 3.0f, 100.0f, 5.0f});
  float last = 0.0f;
  run_periods(loop, md::kModeBlendPeriods, 0.4f, -0.1f, last);
  PT_EXPECT_FALSE(loop.blending());
  const md::JointLoopOutput out = loop.step(0.4f, -0.1f, kCurrentLimitA);
  PT_EXPECT_NEAR(out.torque_Nm, 14.5, 1e-4);
  // Into the current loop through K_t = 1.5 p psi_f = 0.63 N m/A and the gear N = 36.
  PT_EXPECT_NEAR(out.iq_ref_A, 14.5 / (1.5 * 14 * 0.03 * 36), 1e-5);
  // The output is clamped to the present current limit: 1 A -> 22.68 N m.
  loop.set_impedance({2.0f, 0.0f, 0.0f, 2000.0f, 0.0f});
  for (int k = 0; k < md::kModeBlendPeriods; ++k) loop.step(0.4f, 0.0f, 1.0f);
  const md::JointLoopOutput limited = loop.step(0.4f, 0.0f, 1.0f);
  PT_EXPECT_TRUE(limited.torque_limited);
  PT_EXPECT_NEAR(limited.torque_Nm, 22.68, 1e-3);
}

PT_TEST(ImpedanceRamp, PositionToImpedanceToPositionHasNoStep) {
  const md::MotorDriverConfig& c = md::kDefaultConfig;
  md::JointLoop loop(c);
  const float q = 0.1f;
  loop.reset(q);
  float last = uk_hold_torque_Nm(c, q);
  // Position mode holding q: a constant torque, the bias (no step from the expected value).
  PT_EXPECT_LE(run_periods(loop, 200, q, 0.0f, last), 1e-4f);
  PT_EXPECT_NEAR(last, uk_hold_torque_Nm(c, q), 1e-4);

  // To impedance: tau_imp = 100 (0.3 - 0.1) = 20 N m. Without the crossfade that is a step of
  // D = 20 - 1.997 = 18.0 N m; with it, D/40 = 0.450 N m per period.
  const float tau_imp = 100.0f * (0.3f - q);
  const float d = tau_imp - uk_hold_torque_Nm(c, q);
  loop.set_impedance({0.3f, 0.0f, 0.0f, 100.0f, 0.0f});
  PT_EXPECT_TRUE(loop.blending());
  const float up = run_periods(loop, md::kModeBlendPeriods, q, 0.0f, last);
  PT_EXPECT_NEAR(up, d / md::kModeBlendPeriods, 1e-4);
  PT_EXPECT_NEAR(last, tau_imp, 1e-4);
  PT_EXPECT_FALSE(loop.blending());
  PT_EXPECT_LE(run_periods(loop, 100, q, 0.0f, last), 1e-5f);

  // Back to position, holding where the joint is: the U-K starts at the measured state (bias
  // only) and the crossfade brings the torque down by the same D/40 per period.
  loop.set_target({q, 0.0f, 0.0f});
  const float down = run_periods(loop, md::kModeBlendPeriods, q, 0.0f, last);
  PT_EXPECT_NEAR(down, d / md::kModeBlendPeriods, 1e-4);
  PT_EXPECT_NEAR(last, uk_hold_torque_Nm(c, q), 1e-4);
  PT_EXPECT_TRUE(loop.mode() == md::JointMode::kPosition);
}

PT_TEST(ImpedanceRamp, SwitchBackMidCrossfadeContinuesFromTheMix) {
  const md::MotorDriverConfig& c = md::kDefaultConfig;
  md::JointLoop loop(c);
  const float q = 0.1f;
  loop.reset(q);
  float last = uk_hold_torque_Nm(c, q);
  run_periods(loop, 10, q, 0.0f, last);
  const float d = 100.0f * (0.3f - q) - uk_hold_torque_Nm(c, q);
  loop.set_impedance({0.3f, 0.0f, 0.0f, 100.0f, 0.0f});
  run_periods(loop, 10, q, 0.0f, last);  // a quarter of the way
  PT_EXPECT_NEAR(last, uk_hold_torque_Nm(c, q) + d * 10.0f / md::kModeBlendPeriods, 1e-4);
  loop.set_target({q, 0.0f, 0.0f});
  // Back down from the quarter mix, never a step larger than D/40; done after 10 periods.
  PT_EXPECT_LE(run_periods(loop, 10, q, 0.0f, last), d / md::kModeBlendPeriods + 1e-4f);
  PT_EXPECT_FALSE(loop.blending());
  PT_EXPECT_NEAR(last, uk_hold_torque_Nm(c, q), 1e-4);
}

PT_TEST(ImpedanceRamp, BackToImpedanceMidCrossfadeSlewsToTheNewGains) {
  const md::MotorDriverConfig& c = md::kDefaultConfig;
  md::JointLoop loop(c);
  const float q = 0.1f;
  loop.reset(q);
  loop.set_impedance({0.3f, 0.0f, 0.0f, 100.0f, 0.0f});  // 20 N m
  float last = uk_hold_torque_Nm(c, q);
  run_periods(loop, md::kModeBlendPeriods, q, 0.0f, last);
  loop.set_target({q, 0.0f, 0.0f});
  run_periods(loop, 10, q, 0.0f, last);  // a quarter of the way down
  // Back to impedance with kp 400: the impedance law has been running, so its gains slew on
  // from 100. Per period: w dtau_imp + dw (tau_imp - tau_pos) <= 50 N m/rad * 0.2 rad + (80 -
  // 2.0) / 40 = 11.95 N m; taken at once the gains would add 0.75 * 300 * 0.2 = 45 N m.
  loop.set_impedance({0.3f, 0.0f, 0.0f, 400.0f, 0.0f});
  const float worst = run_periods(loop, md::kModeBlendPeriods, q, 0.0f, last);
  const float d_max = 400.0f * (0.3f - q) - uk_hold_torque_Nm(c, q);
  PT_EXPECT_LE(worst, md::kKpSlewPerPeriod * 0.2f + d_max / md::kModeBlendPeriods + 1e-3f);
  PT_EXPECT_GE(worst, md::kKpSlewPerPeriod * 0.2f * 0.75f);  // the slew, not more and not less
  PT_EXPECT_NEAR(last, 400.0 * 0.2, 1e-3);
}

PT_TEST(ImpedanceRamp, GainJumpsAreSlewed) {
  const md::MotorDriverConfig& c = md::kDefaultConfig;
  md::JointLoop loop(c);
  loop.reset(0.0f);
  loop.set_impedance({0.1f, 0.0f, 0.0f, 0.0f, 0.0f});  // kp = 0: zero torque
  float last = 0.0f;
  run_periods(loop, md::kModeBlendPeriods, 0.0f, 0.0f, last);
  PT_EXPECT_NEAR(last, 0.0, 1e-6);
  // kp 0 -> 2000 with an error of 0.1 rad: 200 N m at once without the slew; with it, kp rises
  // 50 N m/rad per period, so the torque by 5 N m per period and reaches 200 after 40.
  loop.set_impedance({0.1f, 0.0f, 0.0f, 2000.0f, 0.0f});
  PT_EXPECT_FALSE(loop.blending());  // same mode: no crossfade, only the gain slew
  PT_EXPECT_NEAR(run_periods(loop, md::kModeBlendPeriods, 0.0f, 0.0f, last), 5.0, 1e-3);
  PT_EXPECT_NEAR(last, 200.0, 1e-3);
  PT_EXPECT_NEAR(loop.gains().kp_Nm_per_rad(), 2000.0, 1e-3);
  // kd 0 -> 100 at 1 rad/s of velocity error: 2.5 N m per period.
  loop.set_impedance({0.1f, 1.0f, 0.0f, 2000.0f, 100.0f});
  PT_EXPECT_NEAR(run_periods(loop, md::kModeBlendPeriods, 0.0f, 0.0f, last), 2.5, 1e-3);
  PT_EXPECT_NEAR(last, 300.0, 1e-3);
}
