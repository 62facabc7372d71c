// QEMU instruction counts of the motor-driver ISR (issue 5, Measure; label bench, collected by
// ./plantar bench). Inputs: the recorded closed-loop run of replay_data.hpp (real sensor data,
// the same command sequence), so every branch is the one the drive takes in operation.
//   motor_driver_current_loop_isr: on_pwm_period in an enabled period without the joint loop
//   motor_driver_joint_period_isr: on_pwm_period in a period where the joint loop runs
//   motor_driver_joint_loop_step: the difference (the joint loop's share of its period)
//   motor_driver_joint_loop_step_alone: JointLoop::step on its own (same inputs and targets)
// Each call is bracketed by two SysTick reads; the cost of the bracket (measured empty) is
// subtracted and the sums are averaged over every period of the kind.
#include <cstdint>

#include "motor_replay.hpp"
#include "plantar/hw/mcu/instruction_counter.hpp"
#include "plantar/motor_driver/config_defaults.hpp"
#include "replay_data.hpp"

namespace {

namespace md = plantar::motor_driver;
namespace replay = plantar::test::replay;
namespace data = plantar::test::replay_data;
using plantar::hw::mcu::InstructionCounter;

md::MotorDriver g_driver(md::kDefaultConfig);
md::JointLoop g_joint_loop(md::kDefaultConfig);

struct Sum {
  std::uint64_t ticks = 0;
  std::uint32_t calls = 0;
};

std::uint64_t per_call_instructions(const Sum& s, std::uint64_t bracket_ticks_x1000) {
  if (s.calls == 0u) {
    return 0;
  }
  // ticks * 1000 per call, minus the bracket's, then to instructions (1e9 / f per tick).
  const std::uint64_t t = s.ticks * 1000u / s.calls;
  const std::uint64_t net = t > bracket_ticks_x1000 ? t - bracket_ticks_x1000 : 0u;
  return net * 1000000000ull / InstructionCounter::clock_hz() / 1000u;
}

}  // namespace

int main() {
  InstructionCounter::start();
  // The bracket: two reads with nothing between.
  Sum bracket;
  for (std::uint32_t i = 0; i < 4000u; ++i) {
    const std::uint64_t t0 = InstructionCounter::ticks();
    const std::uint64_t t1 = InstructionCounter::ticks();
    bracket.ticks += t1 - t0;
    ++bracket.calls;
  }
  const std::uint64_t bracket_x1000 = bracket.ticks * 1000u / bracket.calls;

  Sum current_only;
  Sum joint_period;
  Sum joint_alone;
  volatile float sink = 0.0f;
  const auto divider = static_cast<std::uint64_t>(md::kDefaultConfig.joint_rate_divider);
  const float current_limit = md::kDefaultConfig.phase_current_limit_A;
  std::uint32_t next = 0;
  bool joint_loop_started = false;
  for (std::uint32_t k = 0; k < data::kPeriods; ++k) {
    next = replay::deliver_events(
        g_driver, data::kEvents, data::kEventCount, next, k,
        [&](const replay::Event& e, std::uint8_t) {
          if (e.kind == replay::EventKind::kCommand) {
            g_joint_loop.set_target({e.position_rad, e.velocity_rad_s, e.torque_ff_Nm});
          }
        });
    const std::uint64_t t0 = InstructionCounter::ticks();
    const plantar::hw::PwmCommand c = g_driver.on_pwm_period(data::kSamples[k]);
    const std::uint64_t t1 = InstructionCounter::ticks();
    sink = c.duty[0];
    const md::DriverStatus s = g_driver.status();
    if (s.state != md::DriveState::kOperationEnabled) {
      continue;
    }
    if (s.periods % divider != 0u) {
      current_only.ticks += t1 - t0;
      ++current_only.calls;
      continue;
    }
    joint_period.ticks += t1 - t0;
    ++joint_period.calls;
    const md::Measurements& m = g_driver.measurements();
    if (!joint_loop_started) {
      g_joint_loop.reset(m.output_angle_rad);
      joint_loop_started = true;
    }
    const std::uint64_t j0 = InstructionCounter::ticks();
    const md::JointLoopOutput out =
        g_joint_loop.step(m.output_angle_rad, m.output_velocity_rad_s, current_limit);
    const std::uint64_t j1 = InstructionCounter::ticks();
    sink = out.torque_Nm;
    joint_alone.ticks += j1 - j0;
    ++joint_alone.calls;
  }
  (void)sink;

  const std::uint64_t isr = per_call_instructions(current_only, bracket_x1000);
  const std::uint64_t joint_isr = per_call_instructions(joint_period, bracket_x1000);
  plantar::hw::mcu::report_instructions("motor_driver_current_loop_isr", isr);
  plantar::hw::mcu::report_instructions("motor_driver_joint_period_isr", joint_isr);
  plantar::hw::mcu::report_instructions("motor_driver_joint_loop_step",
                                        joint_isr > isr ? joint_isr - isr : 0u);
  plantar::hw::mcu::report_instructions("motor_driver_joint_loop_step_alone",
                                        per_call_instructions(joint_alone, bracket_x1000));
  return 0;
}
