// The 20 kHz field-oriented current loop: Clarke, Park, d/q PI with back-calculation
// anti-windup and decoupling feed-forward, the voltage-circle limit, inverse Park, SVPWM.
#pragma once

#include "plantar/common/foc.hpp"
#include "plantar/common/pi_controller.hpp"
#include "plantar/motor_driver/config.hpp"

namespace plantar::motor_driver {

struct CurrentLoopInput {
  float current_A[3];
  float bus_V;
  float electrical_angle_rad;
  float electrical_speed_rad_s;
  float id_ref_A;
  float iq_ref_A;
};

struct CurrentLoopOutput {
  float duty[3];
  Dq<float> current_A;  // measured
  Dq<float> voltage_V;  // commanded (after the circle limit)
  bool voltage_limited;
  bool invalid;  // non-finite input: zero-voltage duties
};

class CurrentLoop {
 public:
  explicit CurrentLoop(const MotorDriverConfig& config);
  CurrentLoopOutput step(const CurrentLoopInput& in);
  void reset();

 private:
  const MotorDriverConfig* config_;
  PmsmDqParams<float> motor_;
  PiController<float> pi_d_;
  PiController<float> pi_q_;
};

}  // namespace plantar::motor_driver
