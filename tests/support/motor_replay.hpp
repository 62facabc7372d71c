// Replay of a recorded motor-driver run: the raw sensor samples the driver's ISR received, the
// node controls and joint commands it was sent (with the period before whose ISR each arrived)
// and the outputs it computed. The same replay loop runs on the host (recorder self-check, host
// benchmark) and on the MCUs under QEMU (tests/arm/test_motor_driver_replay.cpp): a fresh
// MotorDriver fed the same inputs must produce the same outputs. Firmware subset: no heap.
#pragma once

#include <cstdint>

#include "plantar/hw/motor_io.hpp"
#include "plantar/motor_driver/motor_driver.hpp"

namespace plantar::test::replay {

enum class EventKind : std::uint8_t { kControl = 0, kCommand = 1 };

// Delivered before the ISR of `period` (0-based index into the samples).
struct Event {
  std::uint32_t period;
  EventKind kind;
  std::uint8_t control;  // motor_driver::NodeControl, for kControl
  std::uint8_t result;   // the ControlResult / CommandResult the host got
  float position_rad;    // kCommand: the JointReference
  float velocity_rad_s;
  float torque_ff_Nm;
};

// A period in which the joint loop ran, and its outputs after that period's ISR.
struct JointRecord {
  std::uint32_t period;
  float torque_Nm;
  float iq_ref_A;
};

// Delivers the events due before `period`, starting at events[next]; returns the new `next`.
// on_result(event, result) sees each result (to compare with the recorded one).
template <typename OnResult>
std::uint32_t deliver_events(motor_driver::MotorDriver& driver, const Event* events,
                             std::uint32_t event_count, std::uint32_t next, std::uint32_t period,
                             OnResult&& on_result) {
  while (next < event_count && events[next].period == period) {
    const Event& e = events[next];
    std::uint8_t result = 0;
    if (e.kind == EventKind::kControl) {
      result = static_cast<std::uint8_t>(
          driver.control(static_cast<motor_driver::NodeControl>(e.control)));
    } else {
      result = static_cast<std::uint8_t>(
          driver.command({e.position_rad, e.velocity_rad_s, e.torque_ff_Nm}));
    }
    on_result(e, result);
    ++next;
  }
  return next;
}

// Replays periods [0, period_count): events, then the ISR; on_period(k, command) after each.
template <typename OnResult, typename OnPeriod>
void run(motor_driver::MotorDriver& driver, const hw::MotorSensorSample* samples,
         std::uint32_t period_count, const Event* events, std::uint32_t event_count,
         OnResult&& on_result, OnPeriod&& on_period) {
  std::uint32_t next = 0;
  for (std::uint32_t k = 0; k < period_count; ++k) {
    next = deliver_events(driver, events, event_count, next, k, on_result);
    const hw::PwmCommand command = driver.on_pwm_period(samples[k]);
    on_period(k, command);
  }
}

// Deviation of a replayed value from the recorded one, in units of the tolerance
// max(relative |expected|, absolute) (1e-5 and 1e-6 by default): <= 1 passes.
inline float tolerance_ratio(float actual, float expected, float relative = 1e-5f,
                             float absolute = 1e-6f) {
  const float diff = actual > expected ? actual - expected : expected - actual;
  const float magnitude = expected < 0.0f ? -expected : expected;
  const float tolerance = relative * magnitude > absolute ? relative * magnitude : absolute;
  return diff / tolerance;
}

}  // namespace plantar::test::replay
