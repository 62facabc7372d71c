// Test harness: the motor-driver firmware against the simulated joint, one PWM period a step.
#pragma once

#include <cmath>
#include <functional>

#include "plantar/hw/sim/sim_motor_board.hpp"
#include "plantar/motor_driver/config_defaults.hpp"
#include "plantar/motor_driver/motor_driver.hpp"

namespace plantar::test {

struct ClosedLoop {
  explicit ClosedLoop(const motor_driver::MotorDriverConfig& config = motor_driver::kDefaultConfig,
                      sim::PmsmJointParams plant_params = default_plant(),
                      sim::PmsmJointState initial = {})
      : config_copy(config), driver(config_copy), board(plant_params, initial) {}

  static sim::PmsmJointParams default_plant() {
    return sim::load_pmsm_joint_params(sim::default_joint_config_path());
  }

  void step() { board.apply(driver.on_pwm_period(board.sample())); }

  // Runs for duration_s; reference(t) gives the command, sent every joint period.
  void run(double duration_s,
           const std::function<motor_driver::JointReference(double)>& reference = nullptr,
           const std::function<void(double)>& observe = nullptr) {
    const auto periods = static_cast<long>(std::lround(duration_s / board.period_s()));
    for (long k = 0; k < periods; ++k) {
      if (reference && k % config_copy.joint_rate_divider == 0) {
        driver.command(reference(board.time_s()));
      }
      step();
      if (observe) {
        observe(board.time_s());
      }
    }
  }

  motor_driver::MotorDriverConfig config_copy;
  motor_driver::MotorDriver driver;
  hw::sim::SimMotorBoard board;
};

}  // namespace plantar::test
