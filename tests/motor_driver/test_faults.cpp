// Faults injected in the simulated joint (scenarios: tests/support/fault_scenarios.hpp): each is
// detected with its own code, the drive reaches its safe state within 2 current-loop periods of
// the detection (the bridge open, or the command timeout's damped stop), the fault stays latched,
// a fault reset is refused while the condition persists and accepted once it has cleared.
#include <gtest/gtest.h>

#include <cmath>

#include "fault_scenarios.hpp"

namespace {

using plantar::motor_driver::CommandResult;
using plantar::motor_driver::ControlResult;
using plantar::motor_driver::DriveState;
using plantar::motor_driver::Fault;
using plantar::motor_driver::fault_bit;
using plantar::motor_driver::kDefaultConfig;
using plantar::motor_driver::NodeControl;
using plantar::test::FaultCase;
using plantar::test::FaultRig;

constexpr long kSafeWithinPeriods = 2;

long periods(double seconds) {
  return static_cast<long>(std::lround(seconds * kDefaultConfig.pwm_frequency_Hz));
}

bool latched(const FaultRig& rig, Fault f) {
  return (rig.last().latched & fault_bit(f)) != 0u;
}

// Runs until the expected fault latches; returns the periods from the injection (the injection's
// own period counts 0), or -1.
long run_until_detected(FaultRig& rig, long max_periods) {
  const Fault f = plantar::test::expected_fault(rig.fault_case());
  for (long k = 0; k < max_periods; ++k) {
    rig.step();
    if (latched(rig, f)) {
      return k;
    }
  }
  return -1;
}

bool in_safe_state(const FaultRig& rig) {
  if (rig.fault_case() == FaultCase::kCanSilence) {  // damped stop: fault state, bridge on
    return rig.last().state == DriveState::kFault && rig.last().bridge_command;
  }
  return !rig.last().bridge_command;
}

// Checks the safe state within 2 periods of the detection (the detecting period counts 0).
void expect_safe_within_two_periods(FaultRig& rig) {
  bool safe = in_safe_state(rig);
  for (long k = 0; k < kSafeWithinPeriods && !safe; ++k) {
    rig.step();
    safe = in_safe_state(rig);
  }
  EXPECT_TRUE(safe) << "no safe state within " << kSafeWithinPeriods << " periods";
}

// With the condition still present: the fault stays latched and the bridge open for hold_s, and
// a reset is refused; then the condition is cleared and after clear_s the reset is accepted.
void expect_latched_until_reset(FaultRig& rig, double hold_s, double clear_s) {
  const Fault f = plantar::test::expected_fault(rig.fault_case());
  for (long k = 0; k < periods(hold_s); ++k) {
    rig.step();
    ASSERT_TRUE(latched(rig, f));
    ASSERT_EQ(rig.last().state, DriveState::kFault);
    ASSERT_FALSE(rig.last().bridge_command);
  }
  EXPECT_EQ(rig.driver().control(NodeControl::kFaultReset), ControlResult::kRejectedFaultActive);
  EXPECT_EQ(rig.driver().control(NodeControl::kEnable), ControlResult::kRejectedInFault);
  rig.clear();
  rig.run(clear_s);
  EXPECT_TRUE(latched(rig, f)) << "a cleared condition must stay latched until the reset";
  EXPECT_EQ(rig.driver().control(NodeControl::kFaultReset), ControlResult::kAccepted);
  EXPECT_EQ(rig.driver().status().state, DriveState::kSwitchOnDisabled);
  EXPECT_EQ(rig.driver().status().latched_faults, 0u);
  rig.run(0.001);
  EXPECT_EQ(rig.driver().status().latched_faults, 0u);
  EXPECT_EQ(rig.driver().control(NodeControl::kEnable), ControlResult::kAccepted);
}

TEST(MotorDriverFaults, PhaseShortTripsOvercurrentAndOpensTheBridge) {
  FaultRig rig(FaultCase::kPhaseShort);
  rig.start(0.05);
  rig.inject();
  // The first sample after the onset sees the short current beyond the trip level.
  const double trip_A = 1.25 * kDefaultConfig.phase_current_limit_A;
  const double per_period_A = rig.short_rise_A_per_s() * kDefaultConfig.pwm_period_s();
  const auto expected = static_cast<long>(std::floor(trip_A / per_period_A)) + 1;
  const long detected = run_until_detected(rig, 100);
  ASSERT_GE(detected, 0);
  EXPECT_EQ(detected, expected);
  EXPECT_EQ(rig.driver().status().first_fault, Fault::kOvercurrent);
  EXPECT_EQ(rig.driver().control(NodeControl::kFaultReset), ControlResult::kRejectedFaultActive);
  expect_safe_within_two_periods(rig);
  expect_latched_until_reset(rig, 0.01, 0.001);
}

TEST(MotorDriverFaults, EncoderDisconnectIsDetectedInTheSamePeriod) {
  FaultRig rig(FaultCase::kEncoderDisconnect);
  rig.start(0.05);
  rig.inject();
  EXPECT_EQ(run_until_detected(rig, 100), 0);
  EXPECT_EQ(rig.driver().status().first_fault, Fault::kEncoderFault);
  EXPECT_EQ(rig.driver().control(NodeControl::kFaultReset), ControlResult::kRejectedFaultActive);
  expect_safe_within_two_periods(rig);
  expect_latched_until_reset(rig, 0.01, 0.001);
}

TEST(MotorDriverFaults, RegenerationTripsOvervoltage) {
  FaultRig rig(FaultCase::kBusOvervoltage);
  rig.start(0.1);
  rig.inject();
  const long detected = run_until_detected(rig, periods(0.3));
  ASSERT_GE(detected, 0);
  EXPECT_EQ(rig.driver().status().first_fault, Fault::kOvervoltage);
  // Detected as the bus crosses the threshold (one ADC step of 15 mV, one period of charging).
  EXPECT_GT(rig.last().bus_V, kDefaultConfig.bus_overvoltage_V);
  EXPECT_LT(rig.last().bus_V, kDefaultConfig.bus_overvoltage_V + 0.1);
  EXPECT_EQ(rig.driver().control(NodeControl::kFaultReset), ControlResult::kRejectedFaultActive);
  expect_safe_within_two_periods(rig);
  // Short hold: the overhauling load falls once the bridge is open (fault_scenarios.hpp).
  expect_latched_until_reset(rig, 0.002, 0.05);
}

TEST(MotorDriverFaults, BlockedRotorTripsI2t) {
  FaultRig rig(FaultCase::kBlockedRotor);
  rig.start(0.02);
  rig.inject();
  const long detected = run_until_detected(rig, periods(3.0));
  ASSERT_GE(detected, 0);
  EXPECT_EQ(rig.driver().status().first_fault, Fault::kI2t);
  // Never sooner than at the full phase limit from the injection on (first-order I2t filter).
  const double i2 = kDefaultConfig.phase_current_limit_A * kDefaultConfig.phase_current_limit_A;
  const double ic2 = kDefaultConfig.i2t_current_A * kDefaultConfig.i2t_current_A;
  const double min_trip_s = kDefaultConfig.i2t_time_constant_s * std::log(i2 / (i2 - ic2));
  EXPECT_GE(static_cast<double>(detected) * kDefaultConfig.pwm_period_s(), min_trip_s);
  // The winding itself is still far from its fault temperature: I2t, not over-temperature.
  EXPECT_LT(rig.last().winding_C, kDefaultConfig.temperature_derate_C);
  // The budget is exceeded in the detecting period: a reset is refused.
  EXPECT_EQ(rig.driver().control(NodeControl::kFaultReset), ControlResult::kRejectedFaultActive);
  expect_safe_within_two_periods(rig);
  // With the bridge open the filtered I2 falls below the budget within periods: the condition
  // has cleared, the reset is accepted.
  rig.run(0.01);
  EXPECT_TRUE(latched(rig, Fault::kI2t));
  EXPECT_FALSE(rig.last().bridge_command);
  EXPECT_EQ(rig.driver().control(NodeControl::kFaultReset), ControlResult::kAccepted);
  EXPECT_EQ(rig.driver().status().latched_faults, 0u);
}

// The I2t filter stands for the winding's heat: a fault reset must not forget it. Re-enabled at
// once against the still-blocked rotor, the drive trips again as soon as the current exceeds the
// continuous rating, well before the first trip's time (a fresh budget would repeat it).
TEST(MotorDriverFaults, I2tBudgetSurvivesAFaultReset) {
  FaultRig rig(FaultCase::kBlockedRotor);
  rig.start(0.02);
  rig.inject();
  const long first = run_until_detected(rig, periods(3.0));
  ASSERT_GE(first, 0);
  rig.run(0.01);
  ASSERT_EQ(rig.driver().control(NodeControl::kFaultReset), ControlResult::kAccepted);
  rig.run(0.001);
  ASSERT_EQ(rig.driver().control(NodeControl::kEnable), ControlResult::kAccepted);
  // Commands resume (the rig sends the move target every joint period).
  const long again = run_until_detected(rig, periods(3.0));
  ASSERT_GE(again, 0);
  EXPECT_EQ(rig.driver().status().first_fault, Fault::kI2t);
  EXPECT_LT(again, first / 2);
  EXPECT_LT(std::abs(rig.last().iq_A), kDefaultConfig.phase_current_limit_A);
}

TEST(MotorDriverFaults, CanSilenceTimesOutIntoADampedStop) {
  FaultRig rig(FaultCase::kCanSilence);
  rig.start(0.1);
  rig.inject();  // the last command: a move, then silence
  const double timeout_s = kDefaultConfig.command_timeout_s;
  const long detected = run_until_detected(rig, periods(2 * timeout_s));
  ASSERT_GE(detected, 0);
  const double last_to_detect_s = rig.last().t_s - rig.last_command_time_s();
  EXPECT_GE(last_to_detect_s, timeout_s - 1e-9);
  EXPECT_LE(last_to_detect_s, timeout_s + 0.001);
  EXPECT_EQ(rig.driver().status().first_fault, Fault::kCommandTimeout);
  // Still moving when the timeout fires (the stale move), then the damped stop.
  EXPECT_GT(std::abs(rig.last().qdot_rad_s), 0.5 * kDefaultConfig.velocity_max_rad_s);
  expect_safe_within_two_periods(rig);
  EXPECT_LE(rig.last().t_s - rig.last_command_time_s(), timeout_s + 0.001);
  // Damped stop, torque -c qdot: the joint comes to rest and stays latched, bridge on.
  rig.run(0.3);
  EXPECT_LT(std::abs(rig.last().qdot_rad_s), 0.01);
  EXPECT_TRUE(latched(rig, Fault::kCommandTimeout));
  EXPECT_TRUE(in_safe_state(rig));
  // Late commands do not restart the drive; only a reset (nothing else active) and an enable.
  EXPECT_EQ(rig.driver().command({0.0f, 0.0f, 0.0f}), CommandResult::kRejectedNotEnabled);
  EXPECT_EQ(rig.driver().control(NodeControl::kEnable), ControlResult::kRejectedInFault);
  EXPECT_EQ(rig.driver().control(NodeControl::kFaultReset), ControlResult::kAccepted);
  EXPECT_EQ(rig.driver().status().latched_faults, 0u);
  rig.run(0.001);
  EXPECT_FALSE(rig.last().bridge_command);  // switch-on disabled: coasting
}

}  // namespace
