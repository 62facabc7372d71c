// The motor driver's CAN node on the sim bus, against the simulated joint: periodic frames at
// the DBC's rates, the state machine and joint commands over CAN, E2E rejection, parameters
// (typed, range-checked, persisted, restored) and the encoder offset calibration.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "motor_node_rig.hpp"
#include "plantar/common/angle.hpp"
#include "plantar/motor_driver/parameters.hpp"

namespace {

namespace can = plantar::can;
namespace md = plantar::motor_driver;
using plantar::hw::sim::SimFlashStorage;
using plantar::test::MotorNodeRig;
using Op = can::Operation;
using VT = can::ValueType;

constexpr std::size_t kFlashBytes = 16384;

std::uint32_t f32(float v) {
  return std::bit_cast<std::uint32_t>(v);
}

void send_position(MotorNodeRig& rig, float position_rad, can::Mode mode = can::Mode::kPosition) {
  can::MotorCommand m{};
  m.mode = mode;
  m.position_rad = position_rad;
  rig.send(m, rig.node.node_id());
}

std::uint32_t diagnostic(MotorNodeRig& rig, md::DiagnosticIndex which) {
  const auto r =
      rig.param(Op::kRead, md::kParamDiagnostics, static_cast<std::uint8_t>(which), VT::kU32);
  EXPECT_EQ(r.result, can::Result::kOk);
  return r.value_raw;
}

struct Feedback {
  int count = 0;
  int counter_errors = 0;
  can::MotorFeedback last{};
};

}  // namespace

TEST(MotorCanNode, SendsFeedbackStatusAndHeartbeatAtTheDbcRates) {
  SimFlashStorage flash(kFlashBytes);
  MotorNodeRig rig(flash);
  ASSERT_EQ(rig.node.boot(), plantar::node::StoreResult::kEmpty);
  rig.run(1.0);
  Feedback fb;
  int status = 0, heartbeat = 0;
  int previous_counter = -1;
  can::Heartbeat hb{};
  rig.drain([&](const can::Frame& f) {
    can::MotorFeedback m{};
    can::MotorStatus s{};
    if (can::decode(f, m).ok()) {
      ++fb.count;
      if (previous_counter >= 0 && m.alive_counter != (previous_counter + 1) % 16) {
        ++fb.counter_errors;
      }
      previous_counter = m.alive_counter;
      fb.last = m;
    } else if (can::decode(f, s).ok()) {  // CRC checked: E2E-protected since issue 12
      EXPECT_EQ(s.alive_counter, status % 16) << "status " << status;
      ++status;
      EXPECT_NEAR(s.bus_voltage_V, 48.0, 0.5);
    } else if (can::decode(f, hb).ok()) {  // CRC checked: E2E-protected since issue 12
      EXPECT_EQ(hb.alive_counter, heartbeat % 16) << "heartbeat " << heartbeat;
      ++heartbeat;
    }
    EXPECT_EQ(f.id & can::kNodeIdMask, 1u);
  });
  // Node polled at 10 kHz: one frame per due period, from t = 0 inclusive.
  EXPECT_NEAR(fb.count, 1000, 1);
  EXPECT_NEAR(status, 100, 1);
  EXPECT_NEAR(heartbeat, 10, 1);
  EXPECT_EQ(fb.counter_errors, 0);
  EXPECT_EQ(fb.last.state, can::State::kSwitchOnDisabled);
  EXPECT_EQ(hb.node_type, can::NodeType::kMotorDriver);
  EXPECT_EQ(hb.node_state, can::NodeState::kPreOperational);
  EXPECT_EQ(hb.fw_major, 1);
  EXPECT_EQ(hb.fw_patch, 3);
}

TEST(MotorCanNode, RejectsCommandsUntilEnabledThenTracksThem) {
  SimFlashStorage flash(kFlashBytes);
  MotorNodeRig rig(flash);
  rig.node.boot();
  send_position(rig, 0.3f);
  rig.run(0.01);
  EXPECT_EQ(diagnostic(rig, md::DiagnosticIndex::kLastCommandResult),
            static_cast<std::uint32_t>(md::CommandOutcome::kRejectedNotEnabled));
  EXPECT_EQ(diagnostic(rig, md::DiagnosticIndex::kRejectedCommands), 1u);

  rig.control(can::Command::kEnable);
  rig.run(2.0, [&] { send_position(rig, 0.3f); });
  Feedback fb;
  rig.drain([&](const can::Frame& f) {
    if (can::decode(f, fb.last).ok()) ++fb.count;
  });
  EXPECT_EQ(fb.last.state, can::State::kOperationEnabled);
  EXPECT_NEAR(fb.last.position_rad, 0.3, 0.002);  // feedback resolution 1e-4 rad
  EXPECT_NEAR(rig.output_angle_rad(), 0.3, 0.002);
  EXPECT_EQ(rig.node.counters().e2e_errors, 0u);
}

TEST(MotorCanNode, GroupCommandAddressesThisNodesSlot) {
  SimFlashStorage flash(kFlashBytes);
  MotorNodeRig::Options options;
  options.config.can_node_id = 9;  // right leg, group 2, slot 2
  MotorNodeRig rig(flash, options);
  rig.node.boot();
  rig.control(can::Command::kEnable);
  rig.run(1.5, [&] {
    can::JointCommandGroup g{};
    g.mode = can::Mode::kPosition;
    g.j2_position_rad = -0.2f;
    g.j1_position_rad = 1.0f;  // another joint's slot
    rig.send(g, 2);
  });
  EXPECT_NEAR(rig.output_angle_rad(), -0.2, 0.002);
  EXPECT_GE(rig.node.counters().commands, 1500u);  // one group frame per ms, all for slot 2
  EXPECT_EQ(rig.node.counters().rejected, 0u);
}

TEST(MotorCanNode, OutOfLimitCommandsAreClampedAndFlagged) {
  SimFlashStorage flash(kFlashBytes);
  MotorNodeRig rig(flash);
  rig.node.boot();
  rig.control(can::Command::kEnable);
  rig.run(0.01);
  send_position(rig, 3.0f);  // beyond limits.position_max_rad = 2.5
  rig.run(0.01);
  EXPECT_EQ(diagnostic(rig, md::DiagnosticIndex::kLastCommandResult),
            static_cast<std::uint32_t>(md::CommandOutcome::kClamped));
  EXPECT_EQ(diagnostic(rig, md::DiagnosticIndex::kClampedCommands), 1u);
  can::MotorCommand velocity{};
  velocity.mode = can::Mode::kVelocity;
  rig.send(velocity, 1);
  rig.run(0.01);
  EXPECT_EQ(diagnostic(rig, md::DiagnosticIndex::kLastCommandResult),
            static_cast<std::uint32_t>(md::CommandOutcome::kRejectedUnsupportedMode));
}

TEST(MotorCanNode, DropsCorruptedAndReplayedCommandFrames) {
  SimFlashStorage flash(kFlashBytes);
  MotorNodeRig rig(flash);
  rig.node.boot();
  can::NodeControl enable{};
  enable.command = can::Command::kEnable;
  enable.alive_counter = 0;
  can::Frame good{};
  ASSERT_TRUE(can::encode(enable, good, 1).ok());
  can::Frame corrupted = good;
  corrupted.data[2] ^= 0x01;  // enable -> a different command, CRC now wrong
  rig.send_raw(corrupted);
  rig.run(0.01);
  EXPECT_EQ(rig.app.driver().status().state, md::DriveState::kSwitchOnDisabled);
  EXPECT_EQ(rig.node.counters().e2e_errors, 1u);
  // A frame for node 1 re-sent under node 2's id fails the CRC bound to the id.
  can::Frame other_id = good;
  other_id.id = (good.id & ~can::kNodeIdMask) | 2u;
  MotorNodeRig::Options options;
  options.config.can_node_id = 2;
  SimFlashStorage flash2(kFlashBytes);
  MotorNodeRig rig2(flash2, options);
  rig2.send_raw(other_id);
  rig2.run(0.01);
  EXPECT_EQ(rig2.app.driver().status().state, md::DriveState::kSwitchOnDisabled);
  EXPECT_EQ(rig2.node.counters().e2e_errors, 1u);

  rig.send_raw(good);
  rig.counters[static_cast<int>(can::NodeControl::kKind)].next();  // the rig's stream used 0
  rig.run(0.01);
  EXPECT_EQ(rig.app.driver().status().state, md::DriveState::kOperationEnabled);
  rig.control(can::Command::kDisable);  // counter 1
  rig.run(0.01);
  EXPECT_EQ(rig.app.driver().status().state, md::DriveState::kReadyToSwitchOn);
  can::NodeControl replay = enable;
  replay.alive_counter = 1;  // same counter as the last accepted frame: a replay
  can::Frame replayed{};
  ASSERT_TRUE(can::encode(replay, replayed, 1).ok());
  rig.send_raw(replayed);
  rig.run(0.01);
  EXPECT_EQ(rig.app.driver().status().state, md::DriveState::kReadyToSwitchOn);
  EXPECT_EQ(rig.node.counters().e2e_errors, 2u);
}

// Fault-injection finding (issue 12, tests/faults: host crash): the command receivers stayed
// synchronised to a crashed plantard's counters for ever, so the first NodeControl of the
// restarted daemon (counters from 0 again) was refused as a repeat or out of sequence - the
// operator's fault reset after the restart was silently dropped.
TEST(MotorCanNode, ARestartedMastersFirstControlFrameIsHeard) {
  SimFlashStorage flash(kFlashBytes);
  MotorNodeRig rig(flash);
  rig.node.boot();
  rig.control(can::Command::kEnable);  // the old master: counter 0
  rig.run(0.01);
  ASSERT_EQ(rig.app.driver().status().state, md::DriveState::kOperationEnabled);
  rig.run(0.2);  // it crashed: no commands, the drive times out
  ASSERT_EQ(rig.app.driver().status().state, md::DriveState::kFault);
  can::NodeControl reset{};
  reset.command = can::Command::kFaultReset;
  reset.alive_counter = 0;  // the new master's first frame: the old one's last counter
  can::Frame f{};
  ASSERT_TRUE(can::encode(reset, f, 1).ok());
  rig.send_raw(f);
  rig.run(0.01);
  EXPECT_EQ(rig.app.driver().status().state, md::DriveState::kSwitchOnDisabled);
  EXPECT_EQ(rig.node.counters().e2e_errors, 0u);
}

TEST(MotorCanNode, ParametersAreTypedRangeCheckedAndLeftUnchangedOnError) {
  SimFlashStorage flash(kFlashBytes);
  MotorNodeRig rig(flash);
  rig.node.boot();
  const auto kp = rig.param(Op::kRead, 0x2020, 0, VT::kF32);
  ASSERT_EQ(kp.result, can::Result::kOk);
  EXPECT_EQ(std::bit_cast<float>(kp.value_raw), md::kDefaultConfig.pid_kp_Nm_per_rad);
  EXPECT_EQ(kp.value_type, VT::kF32);

  EXPECT_EQ(rig.param(Op::kWrite, 0x2020, 0, VT::kF32, f32(750.0f)).result, can::Result::kOk);
  EXPECT_EQ(rig.config.pid_kp_Nm_per_rad, 750.0f);

  struct Bad {
    std::uint16_t index;
    std::uint8_t subindex;
    VT type;
    std::uint32_t raw;
    can::Result expected;
  };
  const Bad bad[] = {
      {0x2020, 0, VT::kF32, f32(std::numeric_limits<float>::quiet_NaN()), can::Result::kOutOfRange},
      {0x2020, 0, VT::kF32, f32(-1.0f), can::Result::kOutOfRange},
      {0x2020, 0, VT::kI32, 750u, can::Result::kTypeMismatch},
      {0x3000, 0, VT::kI32, 7u, can::Result::kReadOnly},           // pole pairs
      {0x2200, 0, VT::kF32, f32(3.0f), can::Result::kOutOfRange},  // min above max
      {0x2000, 0, VT::kU32, 2u, can::Result::kOutOfRange},         // no controller 2
      {0x5555, 0, VT::kF32, 0u, can::Result::kUnknownIndex},
      {md::kParamStore, 1, VT::kU32, 0x12345678u, can::Result::kOutOfRange},  // not "save"
  };
  for (const Bad& b : bad) {
    const md::MotorDriverConfig before = rig.config;
    const auto r = rig.param(Op::kWrite, b.index, b.subindex, b.type, b.raw);
    EXPECT_EQ(r.result, b.expected) << std::hex << b.index;
    EXPECT_EQ(std::memcmp(&before, &rig.config, sizeof before), 0) << std::hex << b.index;
  }
  EXPECT_EQ(std::bit_cast<float>(rig.param(Op::kRead, 0x2020, 0, VT::kF32).value_raw), 750.0f);

  // With the power stage on, writes and saves are refused (busy) and change nothing.
  rig.control(can::Command::kEnable);
  rig.run(0.01, [&] { send_position(rig, 0.0f); });
  EXPECT_EQ(rig.param(Op::kWrite, 0x2020, 0, VT::kF32, f32(800.0f)).result, can::Result::kBusy);
  EXPECT_EQ(rig.param(Op::kWrite, md::kParamStore, 1, VT::kU32, md::kStoreSignature).result,
            can::Result::kBusy);
  EXPECT_EQ(rig.config.pid_kp_Nm_per_rad, 750.0f);
  EXPECT_EQ(flash.erase_count(), 0u);
}

TEST(MotorCanNode, SavedParametersSurviveARebootAndRestoreGoesBackToDefaults) {
  SimFlashStorage flash(kFlashBytes);
  {
    MotorNodeRig rig(flash);
    rig.node.boot();
    ASSERT_EQ(rig.param(Op::kWrite, 0x2204, 0, VT::kF32, f32(0.25f)).result, can::Result::kOk);
    ASSERT_EQ(rig.param(Op::kWrite, 0x2000, 0, VT::kU32, 1u).result, can::Result::kOk);  // PID
    ASSERT_EQ(rig.param(Op::kWrite, md::kParamStore, 1, VT::kU32, md::kStoreSignature).result,
              can::Result::kOk);
  }
  MotorNodeRig rebooted(flash);
  EXPECT_EQ(rebooted.node.boot(), plantar::node::StoreResult::kOk);
  EXPECT_EQ(rebooted.config.command_timeout_s, 0.25f);
  EXPECT_EQ(rebooted.config.controller, md::JointController::kPid);
  EXPECT_EQ(diagnostic(rebooted, md::DiagnosticIndex::kParamStoreStatus), 0u);

  ASSERT_EQ(
      rebooted.param(Op::kWrite, md::kParamRestore, 1, VT::kU32, md::kRestoreSignature).result,
      can::Result::kOk);
  EXPECT_EQ(rebooted.config.command_timeout_s, md::kDefaultConfig.command_timeout_s);

  // A flipped bit in the stored set: the next boot keeps the defaults and says why.
  flash.bytes()[plantar::node::kParamHeaderSize + 4] ^= 0x01;
  MotorNodeRig corrupted(flash);
  EXPECT_EQ(corrupted.node.boot(), plantar::node::StoreResult::kCorrupt);
  EXPECT_EQ(corrupted.config.command_timeout_s, md::kDefaultConfig.command_timeout_s);
}

TEST(MotorCanNode, EncoderCalibrationRecoversTheMountingOffset) {
  // The motor encoder reads 0.3 rad at rotor angle zero: electrical offset p * 0.3 (wrapped).
  const double mount_rad = 0.3;
  const double expected = plantar::wrap_to_pi(md::kDefaultConfig.pole_pairs * mount_rad);
  SimFlashStorage flash(kFlashBytes);
  MotorNodeRig::Options options;
  options.motor_encoder_offset_rad = mount_rad;
  MotorNodeRig rig(flash, options);
  rig.node.boot();
  ASSERT_EQ(rig.param(Op::kWrite, md::kParamCalibration, 1, VT::kU32, 1u).result, can::Result::kOk);
  const double duration_s =
      md::kDefaultConfig.calibration_align_s + 2.0 * md::kDefaultConfig.calibration_sweep_s + 0.05;
  rig.run(duration_s);
  EXPECT_EQ(rig.param(Op::kRead, md::kParamCalibration, 2, VT::kU32).value_raw,
            static_cast<std::uint32_t>(md::CalibrationStatus::kSucceeded));
  const float offset = std::bit_cast<float>(rig.param(Op::kRead, 0x2301, 0, VT::kF32).value_raw);
  const double error_deg = std::fabs(plantar::wrap_to_pi(offset - expected)) * 180.0 / M_PI;
  EXPECT_LT(error_deg, 2.0) << "offset " << offset << " expected " << expected;
  std::printf(
      "encoder calibration: offset %.4f rad, expected %.4f rad, error %.3f deg (electrical)\n",
      static_cast<double>(offset), expected, error_deg);

  // With the measured offset the joint tracks as it does with a perfectly mounted encoder.
  rig.control(can::Command::kEnable);
  rig.run(1.5, [&] { send_position(rig, 0.3f); });
  EXPECT_NEAR(rig.output_angle_rad(), 0.3, 0.002);
}

TEST(MotorCanNode, CalibrationWithAWrongPoleCountFailsAndLatchesTheFault) {
  SimFlashStorage flash(kFlashBytes);
  MotorNodeRig::Options options;
  options.config.pole_pairs = 7;  // the motor has 14: it travels half the expected angle
  MotorNodeRig rig(flash, options);
  rig.node.boot();
  ASSERT_EQ(rig.param(Op::kWrite, md::kParamCalibration, 1, VT::kU32, 1u).result, can::Result::kOk);
  rig.run(md::kDefaultConfig.calibration_align_s + 2.0 * md::kDefaultConfig.calibration_sweep_s +
          0.05);
  EXPECT_EQ(rig.app.driver().status().state, md::DriveState::kFault);
  EXPECT_EQ(rig.app.driver().status().first_fault, md::Fault::kCalibrationFailed);
  EXPECT_EQ(rig.config.encoder_electrical_offset_rad, 0.0f);  // parameter untouched
}

TEST(MotorCanNode, RebootIsOnlyRequestedWithThePowerStageOff) {
  SimFlashStorage flash(kFlashBytes);
  MotorNodeRig rig(flash);
  rig.node.boot();
  rig.control(can::Command::kEnable);
  rig.run(0.005, [&] { send_position(rig, 0.0f); });
  rig.control(can::Command::kReboot);
  rig.run(0.005, [&] { send_position(rig, 0.0f); });
  EXPECT_EQ(rig.node.pending_request(), md::NodeRequest::kNone);
  rig.control(can::Command::kDisable);
  rig.control(can::Command::kReboot);
  rig.run(0.005);
  EXPECT_EQ(rig.node.pending_request(), md::NodeRequest::kReboot);
}
