// The robot with its firmware in the loop (sim/twin/twin_robot.hpp), both fidelities: the
// drives hold the standing posture on the ground, the feet carry the weight, the firmware's
// feedback frames reach the bus, and the ideal-current fidelity agrees with the PMSM one.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "plantar/can/messages.hpp"
#include "plantar/node/can_port.hpp"

#include "plantar/sim/twin/twin_robot.hpp"

namespace tw = plantar::sim::twin;
namespace md = plantar::motor_driver;

namespace {

constexpr double kKneeBend_rad = 0.6;

tw::TwinRobotConfig config_for(tw::DriveFidelity fidelity) {
  tw::TwinRobotConfig c = tw::default_twin_robot_config();
  c.fidelity = fidelity;
  c.drive.controller =
      md::JointController::kPid;  // model-free: the U-K nominal model is the test joint's
  return c;
}

std::array<md::JointReference, tw::kJoints> hold(const tw::TwinTruth& t) {
  std::array<md::JointReference, tw::kJoints> r{};
  for (int i = 0; i < tw::kJoints; ++i) {
    r[static_cast<std::size_t>(i)] = {
        static_cast<float>(tw::drive_from_host(i, t.q_rad[static_cast<std::size_t>(i)])), 0.0f,
        0.0f};
  }
  return r;
}

struct StandResult {
  double base_drop_m;
  double force_sum_N;
  double max_joint_error_rad;
  tw::TwinTruth truth;
};

StandResult stand(tw::DriveFidelity fidelity, double seconds) {
  tw::TwinRobot robot(config_for(fidelity));
  robot.reset_standing(kKneeBend_rad);
  const tw::TwinTruth start = robot.truth();
  const auto ref = hold(start);
  robot.step();
  robot.enable_all();
  const int ms = static_cast<int>(std::lround(seconds * 1e3));
  for (int k = 0; k < ms; ++k) {
    robot.command_all(ref);
    robot.step_period_1ms();
  }
  StandResult r{};
  r.truth = robot.truth();
  r.base_drop_m = start.base_pos_world_m.z() - r.truth.base_pos_world_m.z();
  r.force_sum_N = r.truth.feet[0].force_world_N.z() + r.truth.feet[1].force_world_N.z();
  for (std::size_t i = 0; i < tw::kJoints; ++i) {
    r.max_joint_error_rad =
        std::max(r.max_joint_error_rad, std::abs(r.truth.q_rad[i] - start.q_rad[i]));
  }
  return r;
}

TEST(TwinRobot, FirmwareHoldsTheStanceOnPmsmPlants) {
  const StandResult r = stand(tw::DriveFidelity::kFirmwarePmsm, 1.0);
  RecordProperty("base_drop_m", std::to_string(r.base_drop_m));
  RecordProperty("max_joint_error_rad", std::to_string(r.max_joint_error_rad));
  EXPECT_LT(std::abs(r.base_drop_m), 0.01);
  EXPECT_LT(r.max_joint_error_rad, 0.02);
  EXPECT_NEAR(r.force_sum_N, 40.0 * 9.81, 0.05 * 40.0 * 9.81);  // at rest: the weight
}

TEST(TwinRobot, IdealCurrentFidelityAgreesWithPmsm) {
  const StandResult pmsm = stand(tw::DriveFidelity::kFirmwarePmsm, 0.5);
  const StandResult ideal = stand(tw::DriveFidelity::kIdealCurrent, 0.5);
  RecordProperty("ideal_minus_pmsm_base_m", std::to_string(ideal.truth.base_pos_world_m.z() -
                                                           pmsm.truth.base_pos_world_m.z()));
  EXPECT_NEAR(ideal.truth.base_pos_world_m.z(), pmsm.truth.base_pos_world_m.z(), 2e-3);
  for (std::size_t i = 0; i < tw::kJoints; ++i) {
    EXPECT_NEAR(ideal.truth.q_rad[i], pmsm.truth.q_rad[i], 5e-3) << tw::kJointNames[i];
  }
}

TEST(TwinRobot, DrivesSendTheirFeedbackOnTheInternalBus) {
  tw::TwinRobot robot(config_for(tw::DriveFidelity::kIdealCurrent));
  plantar::hw::sim::SimCanEndpoint& host = robot.internal_bus().attach();
  robot.reset_standing(kKneeBend_rad);
  for (int k = 0; k < 20; ++k) {
    robot.step_period_1ms();
  }
  int frames = 0;
  plantar::hw::CanFrame f{};
  while (host.receive(f)) {
    ++frames;
  }
  // MotorFeedback at 1 kHz from 8 drives over 20 ms, plus status and heartbeats.
  EXPECT_GE(frames, 8 * 19);
}

// The CAN path: a host on the robot's internal bus enables every drive with NodeControl and
// commands them with E2E-protected MotorCommands; the left knee steps +0.05 rad; its
// MotorFeedback and the twin's truth follow (drive angle = URDF angle = host angle for a knee).
class Host {
 public:
  explicit Host(plantar::hw::sim::SimCanEndpoint& ep) : ep_(ep) {}
  template <typename Message>
  void send(Message m, std::uint8_t to) {
    if constexpr (Message::kInfo.e2e) {
      m.alive_counter = counters_[{to, static_cast<int>(Message::kKind)}].next();
    }
    plantar::can::Frame f{};
    ASSERT_TRUE(plantar::can::encode(m, f, to).ok());
    ASSERT_TRUE(ep_.send(plantar::node::to_link(f)));
  }
  plantar::hw::sim::SimCanEndpoint& ep_;
  std::map<std::pair<int, int>, plantar::can::E2eCounter> counters_;
};

TEST(TwinRobot, HostEnablesAndCommandsTheDrivesOverCan) {
  tw::TwinRobot robot(config_for(tw::DriveFidelity::kIdealCurrent));
  Host host(robot.internal_bus().attach(1 << 16));
  robot.reset_standing(kKneeBend_rad);
  robot.step_period_1ms();
  const auto ref = hold(robot.truth());
  const std::array<std::uint8_t, tw::kJoints> ids{1, 2, 3, 4, 7, 8, 9, 10};
  for (std::uint8_t id : ids) {
    plantar::can::NodeControl c{};
    c.command = plantar::can::Command::kEnable;
    host.send(c, id);
  }
  plantar::can::MotorFeedback knee_feedback{};
  int knee_frames = 0;
  for (int ms = 0; ms < 800; ++ms) {
    for (std::size_t i = 0; i < tw::kJoints; ++i) {
      plantar::can::MotorCommand m{};
      m.mode = plantar::can::Mode::kPosition;
      m.position_rad = ref[i].position_rad + (i == 2 && ms >= 100 ? 0.05f : 0.0f);
      host.send(m, ids[i]);
    }
    robot.step_period_1ms();
    plantar::hw::CanFrame raw{};
    while (host.ep_.receive(raw)) {
      const plantar::can::Frame f = plantar::node::to_protocol(raw);
      if (f.id == (plantar::can::MotorFeedback::kInfo.base_id | 3u) &&
          plantar::can::decode(f, knee_feedback).ok()) {
        ++knee_frames;
      }
    }
  }
  for (int i = 0; i < tw::kJoints; ++i) {
    EXPECT_EQ(robot.driver(i).status().state, md::DriveState::kOperationEnabled) << i;
  }
  EXPECT_GE(knee_frames, 790);  // 1 kHz
  // The feedback is the twin's knee (16-bit encoding at 1e-4 rad, one ms old at most) ...
  EXPECT_NEAR(knee_feedback.position_rad, robot.truth().q_rad[2], 1e-3);
  // ... which went to the target; the PID's integral (T_i = kp / ki = 0.6 s) is still
  // removing the load's share after 0.7 s (12 mrad here).
  EXPECT_NEAR(robot.truth().q_rad[2], ref[2].position_rad + 0.05, 0.02);
  EXPECT_GT(robot.truth().q_rad[2] - ref[2].position_rad, 0.04);
}

}  // namespace
