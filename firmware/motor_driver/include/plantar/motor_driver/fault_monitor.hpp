// Fault detection from one period's measurements: which conditions are present now, and the
// current limit after thermal derating. Latching is the driver's job (motor_driver.hpp).
#pragma once

#include "plantar/motor_driver/config.hpp"
#include "plantar/motor_driver/faults.hpp"
#include "plantar/motor_driver/measurements.hpp"

namespace plantar::motor_driver {

struct FaultCheck {
  FaultBits active;       // conditions present in this period
  Fault first;            // the highest-priority one, kNone if none
  float current_limit_A;  // phase limit after thermal derating
};

class FaultMonitor {
 public:
  explicit FaultMonitor(const MotorDriverConfig& config);
  FaultCheck check(const Measurements& m);
  void reset();
  float i2t_filtered_A2() const { return i2t_A2_; }

 private:
  float derated_current_limit_A(float winding_C) const;

  const MotorDriverConfig* config_;
  float i2t_A2_{0};
};

}  // namespace plantar::motor_driver
