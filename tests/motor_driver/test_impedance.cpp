// The motor driver's impedance mode against the simulated joint, commanded over CAN with the
// 48-byte JointCommandGroup: the spring's static equilibrium (closed form with the plant's
// gravity and Coulomb friction), torque continuity at position -> impedance -> position switches
// (within the crossfade's bound), per-field clamping and refusal (counted, visible in the
// diagnostics), the command timeout's damped stop, and impedance refused where the frame has no
// gains (MotorCommand).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "motor_node_rig.hpp"
#include "plantar/can/joint_command_group.hpp"
#include "plantar/motor_driver/parameters.hpp"

namespace {

namespace can = plantar::can;
namespace md = plantar::motor_driver;
using plantar::hw::sim::SimFlashStorage;
using plantar::test::MotorNodeRig;

constexpr std::size_t kFlashBytes = 16384;
// The plant (config/joint_m107.toml): gravity 20 N m sin(q), Coulomb 4 N m.
constexpr double kPlantGravityNm = 20.0;
constexpr double kPlantCoulombNm = 4.0;

void send_group(MotorNodeRig& rig, can::Mode mode, const can::JointSlotCommand& slot0) {
  can::JointCommandGroup g{};
  g.mode = mode;
  can::set_joint_slot(g, 0, slot0);
  rig.send(g, 1);  // node 1: group 1, slot 0
}

std::uint32_t diagnostic(MotorNodeRig& rig, md::DiagnosticIndex which) {
  const auto r = rig.param(can::Operation::kRead, md::kParamDiagnostics,
                           static_cast<std::uint8_t>(which), can::ValueType::kU32);
  EXPECT_EQ(r.result, can::Result::kOk);
  return r.value_raw;
}

// Runs `seconds` sending `command` every ms; appends the joint loop's torque once per joint
// period (every 10 PWM periods) to `torques`.
void run_recording(MotorNodeRig& rig, double seconds, can::Mode mode,
                   const can::JointSlotCommand& command, std::vector<double>& torques) {
  const long n = std::lround(seconds * 20000.0);
  for (long k = 0; k < n; ++k) {
    if (k % 20 == 0) send_group(rig, mode, command);
    rig.step();
    if (rig.periods % 10 == 0) torques.push_back(rig.app.driver().status().torque_Nm);
  }
}

double largest_step(const std::vector<double>& t, std::size_t from, std::size_t to) {
  double largest = 0.0;
  for (std::size_t k = from + 1; k < to && k < t.size(); ++k)
    largest = std::fmax(largest, std::fabs(t[k] - t[k - 1]));
  return largest;
}

struct EnabledRig {
  SimFlashStorage flash{kFlashBytes};
  MotorNodeRig rig{flash};
  EnabledRig() {
    rig.node.boot();
    rig.control(can::Command::kEnable);
    rig.run(0.01);
  }
};

}  // namespace

TEST(MotorImpedance, GroupCommandSettlesAtTheSpringsEquilibrium) {
  EnabledRig r;
  // q_ref 0.3 rad, kp 200, kd 10, tau_ff 6 N m (about the gravity torque at 0.3 rad).
  const can::JointSlotCommand c{0.3f, 0.0f, 6.0f, 200.0f, 10.0f};
  r.rig.run(2.0, [&] { send_group(r.rig, can::Mode::kImpedance, c); });
  const md::DriverStatus s = r.rig.app.driver().status();
  ASSERT_EQ(s.state, md::DriveState::kOperationEnabled);
  // At rest: kp (q_ref - q) + tau_ff - 20 sin q = the friction, |.| <= 4 N m. Linearised at
  // q_ref (q = q_ref + d): d = (tau_ff - 20 sin q_ref -/+ 4) / (kp + 20 cos q_ref).
  const double stiffness = 200.0 + kPlantGravityNm * std::cos(0.3);
  const double bias = 6.0 - kPlantGravityNm * std::sin(0.3);
  const double d = r.rig.output_angle_rad() - 0.3;
  EXPECT_GE(d, (bias - kPlantCoulombNm) / stiffness - 1e-3);
  EXPECT_LE(d, (bias + kPlantCoulombNm) / stiffness + 1e-3);
  // The drive's torque is the law at its own measurement.
  EXPECT_NEAR(s.torque_Nm, 200.0 * (0.3 - s.position_rad) - 10.0 * s.velocity_rad_s + 6.0, 1e-3);
  EXPECT_EQ(r.rig.node.counters().rejected, 0u);
  EXPECT_EQ(diagnostic(r.rig, md::DiagnosticIndex::kJointMode), 1u);  // impedance, settled
}

// Position (U-K holding 0.3 rad) -> impedance (q_ref 0.4, kp 200: ~14 N m more) -> hold (the
// position mode holding where the joint is, as a swing trajectory starts where the foot lifts).
// Per joint period (impedance.hpp), with weight w rising by 1/N:
//   dtau = w dtau_in + (1 - w) dtau_out + (tau_in - tau_out) / N
// so |dtau| <= |tau_in - tau_out| / N + the laws' own change per period. The first term is
// bounded by D/N, D the torque difference between the end and the start of the crossfade; the
// second by 2J, J the largest step in steady operation of either mode (before the switches;
// 2J: the laws move more while the joint does). Without the crossfade the step would be ~D.
// (A position target away from the joint is a new move: the U-K's own q''_d term then steps by
// J_nominal a_max = 24 N m in position mode too, crossfade or not.)
TEST(MotorImpedance, ModeSwitchesKeepTheTorqueContinuous) {
  EnabledRig r;
  std::vector<double> t;
  const can::JointSlotCommand hold{0.3f, 0.0f, 0.0f, 0.0f, 0.0f};
  const can::JointSlotCommand spring{0.4f, 0.0f, 0.0f, 200.0f, 20.0f};
  run_recording(r.rig, 1.5, can::Mode::kPosition, hold, t);
  const std::size_t to_impedance = t.size();
  run_recording(r.rig, 1.5, can::Mode::kImpedance, spring, t);
  const std::size_t to_position = t.size();
  run_recording(r.rig, 1.0, can::Mode::kHold, hold, t);
  const std::size_t n = md::kModeBlendPeriods;
  const std::size_t margin = 10;  // the frame reaches the loop within 1 ms = 2 periods
  const double j = std::fmax(largest_step(t, to_impedance - 1000, to_impedance),
                             largest_step(t, to_position - 1000, to_position));
  for (const std::size_t at : {to_impedance, to_position}) {
    const double d = std::fabs(t[at + n + margin] - t[at - 1]);
    const double bound = d / static_cast<double>(n) + 2.0 * j;
    const double worst = largest_step(t, at - 1, at + n + margin);
    std::printf("switch at %zu: D = %.2f N m, J = %.3f N m, largest step %.3f N m, bound %.3f\n",
                at, d, j, worst, bound);
    EXPECT_LE(worst, bound);
  }
  // Into impedance the laws differ by ~11 N m: a missing crossfade would show as one step.
  const double d_in = std::fabs(t[to_impedance + n + margin] - t[to_impedance - 1]);
  EXPECT_GT(d_in, 8.0);
  EXPECT_LT(d_in / static_cast<double>(n) + 2.0 * j, d_in / 4.0);
  EXPECT_EQ(r.rig.app.driver().status().state, md::DriveState::kOperationEnabled);
  EXPECT_EQ(r.rig.app.driver().joint_loop().mode(), md::JointMode::kPosition);
}

TEST(MotorImpedance, FieldsAreClampedPerFieldAndRefusedWhenUnsafe) {
  EnabledRig r;
  md::MotorDriver& drive = r.rig.app.driver();
  const md::ImpedanceReference ok{0.0f, 0.0f, 0.0f, 10.0f, 1.0f};
  EXPECT_EQ(drive.command_impedance(ok), md::CommandResult::kAccepted);
  auto with = [&](auto change) {
    md::ImpedanceReference x = ok;
    change(x);
    return drive.command_impedance(x);
  };
  // limits: position +-2.5 rad, velocity 1.5 rad/s, torque 20 A * 22.68 N m/A, kp 2000, kd 100
  EXPECT_EQ(with([](auto& x) { x.position_rad = 3.0f; }), md::CommandResult::kClamped);
  EXPECT_EQ(with([](auto& x) { x.velocity_rad_s = -5.0f; }), md::CommandResult::kClamped);
  EXPECT_EQ(with([](auto& x) { x.torque_ff_Nm = 500.0f; }), md::CommandResult::kClamped);
  EXPECT_EQ(with([](auto& x) { x.kp_Nm_per_rad = 2500.0f; }), md::CommandResult::kClamped);
  EXPECT_EQ(with([](auto& x) { x.kd_Nms_per_rad = 150.0f; }), md::CommandResult::kClamped);
  EXPECT_EQ(with([](auto& x) { x.torque_ff_Nm = 453.0f; }), md::CommandResult::kAccepted);
  const md::CommandClampCounters& n = drive.clamp_counters();
  EXPECT_EQ(n.position, 1u);
  EXPECT_EQ(n.velocity, 1u);
  EXPECT_EQ(n.torque_ff, 1u);
  EXPECT_EQ(n.kp, 1u);
  EXPECT_EQ(n.kd, 1u);
  // A negative gain or a non-finite field is refused whole, and counts no clamp.
  EXPECT_EQ(with([](auto& x) { x.kp_Nm_per_rad = -1.0f; }),
            md::CommandResult::kRejectedNegativeGain);
  EXPECT_EQ(with([](auto& x) { x.kd_Nms_per_rad = -0.1f; }),
            md::CommandResult::kRejectedNegativeGain);
  EXPECT_EQ(with([](auto& x) { x.position_rad = std::numeric_limits<float>::quiet_NaN(); }),
            md::CommandResult::kRejectedNotFinite);
  EXPECT_EQ(with([](auto& x) { x.kd_Nms_per_rad = std::numeric_limits<float>::infinity(); }),
            md::CommandResult::kRejectedNotFinite);
  EXPECT_EQ(n.position + n.velocity + n.torque_ff + n.kp + n.kd, 5u);

  // Over CAN: a q_ref beyond the limit (the DBC carries it, the drive's limit is 2.5 rad).
  send_group(r.rig, can::Mode::kImpedance, {3.0f, 0.0f, 0.0f, 10.0f, 1.0f});
  r.rig.run(0.002);
  EXPECT_EQ(diagnostic(r.rig, md::DiagnosticIndex::kLastCommandResult),
            static_cast<std::uint32_t>(md::CommandOutcome::kClamped));
  EXPECT_EQ(diagnostic(r.rig, md::DiagnosticIndex::kClampedPosition), 2u);
  EXPECT_EQ(diagnostic(r.rig, md::DiagnosticIndex::kClampedKp), 1u);
  EXPECT_EQ(diagnostic(r.rig, md::DiagnosticIndex::kClampedCommands), 1u);  // the CAN ones only
}

TEST(MotorImpedance, CommandTimeoutFallsBackToTheDampedStop) {
  EnabledRig r;
  const can::JointSlotCommand c{0.5f, 0.0f, 0.0f, 200.0f, 10.0f};
  r.rig.run(0.3, [&] { send_group(r.rig, can::Mode::kImpedance, c); });
  ASSERT_EQ(r.rig.app.driver().status().state, md::DriveState::kOperationEnabled);
  r.rig.run(0.09);  // silence, under command_timeout_s = 0.1
  EXPECT_EQ(r.rig.app.driver().status().state, md::DriveState::kOperationEnabled);
  r.rig.run(0.02);
  const md::DriverStatus s = r.rig.app.driver().status();
  EXPECT_EQ(s.state, md::DriveState::kFault);
  EXPECT_EQ(s.first_fault, md::Fault::kCommandTimeout);
  // The damped stop: the current loop still runs, towards -c v / (K_t N).
  EXPECT_TRUE(r.rig.app.driver().last_current_loop().invalid == false);
  const double v = r.rig.app.driver().measurements().output_velocity_rad_s;
  r.rig.run(0.0001);
  const double expected_iq =
      -md::kDefaultConfig.damped_stop_Nms_per_rad * v / md::kDefaultConfig.output_torque_per_A();
  EXPECT_NEAR(r.rig.app.driver().status().iq_A, expected_iq, 1.0);
}

TEST(MotorImpedance, MotorCommandCannotCarryImpedance) {
  EnabledRig r;
  can::MotorCommand m{};
  m.mode = can::Mode::kImpedance;
  r.rig.send(m, 1);
  r.rig.run(0.002);
  EXPECT_EQ(diagnostic(r.rig, md::DiagnosticIndex::kLastCommandResult),
            static_cast<std::uint32_t>(md::CommandOutcome::kRejectedUnsupportedMode));
  EXPECT_EQ(r.rig.app.driver().joint_loop().mode(), md::JointMode::kPosition);
}
