#include "plantar/hw/sim/sim_motor_board.hpp"

namespace plantar::hw::sim {

SimMotorBoard::SimMotorBoard(const plantar::sim::PmsmJointParams& params,
                             const plantar::sim::PmsmJointState& initial, std::uint32_t seed,
                             double motor_encoder_offset_rad)
    : plant_(params, initial),
      sensors_(params.sensors, seed, motor_encoder_offset_rad),
      period_s_(1.0 / params.inverter.pwm_frequency_Hz),
      bus_V_(params.inverter.bus_voltage_V) {}

MotorSensorSample SimMotorBoard::sample() {
  const plantar::sim::JointSensorReadings r = sensors_.read(plant_, bus_V_);
  return {{r.current_counts[0], r.current_counts[1], r.current_counts[2]},
          r.bus_voltage_counts,
          r.temperature_counts,
          r.motor_encoder_counts,
          r.output_encoder_counts,
          r.motor_encoder_valid,
          r.output_encoder_valid};
}

void SimMotorBoard::apply(const PwmCommand& command) {
  plant_.set_bus_voltage(bus_V_);
  plant_.set_bridge_enabled(pending_.bridge_enabled);
  plant_.set_duties({pending_.duty[0], pending_.duty[1], pending_.duty[2]});
  plant_.advance(period_s_);
  pending_ = command;
}

}  // namespace plantar::hw::sim
