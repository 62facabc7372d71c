// Test harness: the motor-driver application on the sim board, one PWM period a step.
#pragma once

#include <cmath>
#include <functional>

#include "plantar/hw/sim/sim_motor_board.hpp"
#include "plantar/motor_driver/app.hpp"
#include "plantar/motor_driver/config_defaults.hpp"

namespace plantar::test {

struct ClosedLoop {
  explicit ClosedLoop(const motor_driver::MotorDriverConfig& config = motor_driver::kDefaultConfig,
                      const sim::PmsmJointParams& plant_params = default_plant(),
                      const sim::PmsmJointState& initial = {})
      : config_copy(config),
        board(plant_params, initial),
        app(config_copy, {board, board, board.motor_encoder(), board.output_encoder()}),
        driver(app.driver()) {}

  static sim::PmsmJointParams default_plant() {
    return sim::load_pmsm_joint_params(sim::default_joint_config_path());
  }

  // Runs for duration_s; reference(t) gives the command, sent every joint period; observe(t)
  // is called after every PWM period.
  void run(double duration_s,
           const std::function<motor_driver::JointReference(double)>& reference = nullptr,
           const std::function<void(double)>& observe = nullptr) {
    const auto periods = static_cast<long>(std::lround(duration_s / board.period_s()));
    for (long k = 0; k < periods; ++k) {
      if (reference && k % config_copy.joint_rate_divider == 0) {
        driver.command(reference(board.time_s()));
      }
      board.run_periods(1);
      if (observe) {
        observe(board.time_s());
      }
    }
  }

  motor_driver::MotorDriverConfig config_copy;
  hw::sim::SimMotorBoard board;
  motor_driver::MotorDriverApp app;
  motor_driver::MotorDriver& driver;
};

}  // namespace plantar::test
