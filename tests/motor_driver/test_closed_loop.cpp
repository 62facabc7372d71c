// The motor-driver firmware closed around the simulated joint: enabling, holding, stepping and
// tracking, against the plant's true state (not the firmware's own estimate).
#include <gtest/gtest.h>

#include <cmath>

#include "joint_closed_loop.hpp"

namespace {

using plantar::motor_driver::CommandResult;
using plantar::motor_driver::ControlResult;
using plantar::motor_driver::DriveState;
using plantar::motor_driver::JointController;
using plantar::motor_driver::JointReference;
using plantar::motor_driver::NodeControl;
using plantar::test::ClosedLoop;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(MotorDriverClosedLoop, StartsDisabledAndCoasting) {
  ClosedLoop loop;
  loop.run(0.01);
  EXPECT_EQ(loop.driver.status().state, DriveState::kSwitchOnDisabled);
  EXPECT_EQ(loop.driver.status().latched_faults, 0u);
  // Coasting under gravity from q = 0: the link stays (sin 0 = 0), no current flows.
  EXPECT_NEAR(loop.board.plant().state().i_q_A, 0.0, 1e-9);
}

TEST(MotorDriverClosedLoop, CommandsAreRejectedUntilEnabled) {
  ClosedLoop loop;
  loop.run(0.001);
  EXPECT_EQ(loop.driver.command({0.1f, 0.0f, 0.0f}), CommandResult::kRejectedNotEnabled);
  ASSERT_EQ(loop.driver.control(NodeControl::kEnable), ControlResult::kAccepted);
  EXPECT_EQ(loop.driver.command({0.1f, 0.0f, 0.0f}), CommandResult::kAccepted);
  EXPECT_EQ(loop.driver.command({10.0f, 0.0f, 0.0f}), CommandResult::kClamped);
  EXPECT_EQ(loop.driver.command({NAN, 0.0f, 0.0f}), CommandResult::kRejectedNotFinite);
}

void expect_step_settles(JointController controller, double tolerance_deg) {
  ClosedLoop loop;
  loop.driver.select_controller(controller);
  loop.run(0.001);
  ASSERT_EQ(loop.driver.control(NodeControl::kEnable), ControlResult::kAccepted);
  const JointReference target{static_cast<float>(30 * kDeg), 0.0f, 0.0f};
  loop.run(2.0, [&](double) { return target; });
  EXPECT_EQ(loop.driver.status().latched_faults, 0u);
  EXPECT_EQ(loop.driver.status().state, DriveState::kOperationEnabled);
  EXPECT_NEAR(loop.board.plant().output_angle_rad(), 30 * kDeg, tolerance_deg * kDeg);
  EXPECT_NEAR(loop.board.plant().output_velocity_rad_s(), 0.0, 0.01);
}

TEST(MotorDriverClosedLoop, UkStepOf30DegreesSettles) {
  expect_step_settles(JointController::kUk, 0.1);
}

TEST(MotorDriverClosedLoop, PidStepOf30DegreesSettles) {
  expect_step_settles(JointController::kPid, 0.5);
}

TEST(MotorDriverClosedLoop, UkTracksASine) {
  ClosedLoop loop;
  loop.run(0.001);
  ASSERT_EQ(loop.driver.control(NodeControl::kEnable), ControlResult::kAccepted);
  const double amplitude = 20 * kDeg;
  const double w = 2 * 3.14159265358979323846 * 0.5;
  const auto sine = [&](double t) {
    return JointReference{static_cast<float>(amplitude * std::sin(w * t)),
                          static_cast<float>(amplitude * w * std::cos(w * t)), 0.0f};
  };
  double max_error = 0;
  loop.run(4.0, sine, [&](double t) {
    if (t > 1.0) {  // after the start-up transient
      max_error = std::max(
          max_error, std::abs(loop.board.plant().output_angle_rad() - amplitude * std::sin(w * t)));
    }
  });
  EXPECT_EQ(loop.driver.status().latched_faults, 0u);
  EXPECT_LT(max_error / kDeg, 1.0);
  RecordProperty("uk_sine_max_error_deg", std::to_string(max_error / kDeg));
}

}  // namespace
