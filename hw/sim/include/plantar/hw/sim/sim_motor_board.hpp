// The motor driver's board on the host: the SUNDIALS joint plant and its sensor models behind
// the same sample/command exchange the MCU's PWM interrupt has. One period: sample() the
// sensors at the PWM centre, the firmware computes, apply() its command. As on the real timer,
// a command takes effect from the next period (one period of transport delay).
#pragma once

#include <cstdint>

#include "plantar/hw/motor_io.hpp"
#include "plantar/sim/joint_sensors.hpp"
#include "plantar/sim/pmsm_joint_plant.hpp"

namespace plantar::hw::sim {

class SimMotorBoard {
 public:
  SimMotorBoard(const plantar::sim::PmsmJointParams& params,
                const plantar::sim::PmsmJointState& initial, std::uint32_t seed = 1,
                double motor_encoder_offset_rad = 0.0);

  MotorSensorSample sample();
  // Advances the plant one PWM period under the previous command, then latches this one.
  void apply(const PwmCommand& command);

  double period_s() const { return period_s_; }
  double time_s() const { return plant_.time_s(); }
  plantar::sim::PmsmJointPlant& plant() { return plant_; }
  plantar::sim::JointSensorModel& sensors() { return sensors_; }
  void set_bus_voltage(double bus_V) { bus_V_ = bus_V; }

 private:
  plantar::sim::PmsmJointPlant plant_;
  plantar::sim::JointSensorModel sensors_;
  double period_s_;
  double bus_V_;
  PwmCommand pending_{{0.5f, 0.5f, 0.5f}, false};
};

}  // namespace plantar::hw::sim
