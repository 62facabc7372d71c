#include "plantar/motor_driver/fault_monitor.hpp"

#include <cmath>

#include "plantar/common/angle.hpp"

namespace plantar::motor_driver {
namespace {

// Phase currents of a star-connected motor sum to zero; more than this means a bad ADC channel.
constexpr float kCurrentSumTolerance_A = 3.0f;
constexpr float kOvercurrentFactor = 1.25f;

}  // namespace

FaultMonitor::FaultMonitor(const MotorDriverConfig& config) : config_(&config) {}

void FaultMonitor::reset() {
  i2t_A2_ = 0.0f;
}

float FaultMonitor::derated_current_limit_A(float winding_C) const {
  const MotorDriverConfig& c = *config_;
  if (winding_C <= c.temperature_derate_C) {
    return c.phase_current_limit_A;
  }
  const float span = c.temperature_fault_C - c.temperature_derate_C;
  const float fraction = 1.0f - (winding_C - c.temperature_derate_C) / span;
  return c.phase_current_limit_A * std::fmax(0.0f, fraction);
}

FaultCheck FaultMonitor::check(const Measurements& m) {
  const MotorDriverConfig& c = *config_;
  FaultBits bits = 0;
  const auto raise = [&bits](Fault f) { bits = static_cast<FaultBits>(bits | fault_bit(f)); };

  float peak_A = 0.0f;
  float square_sum_A2 = 0.0f;
  for (const float i : m.current_A) {
    peak_A = std::fmax(peak_A, std::fabs(i));
    square_sum_A2 += i * i;
  }
  if (!(peak_A <= kOvercurrentFactor * c.phase_current_limit_A)) {
    raise(Fault::kOvercurrent);
  }
  if (std::fabs(m.current_A[0] + m.current_A[1] + m.current_A[2]) > kCurrentSumTolerance_A) {
    raise(Fault::kInvalidSensorData);
  }
  // First-order filter of the rms-equivalent current squared (2/3 of the phase square sum).
  const float alpha = c.pwm_period_s() / c.i2t_time_constant_s;
  i2t_A2_ += alpha * ((2.0f / 3.0f) * square_sum_A2 - i2t_A2_);
  if (i2t_A2_ > c.i2t_current_A * c.i2t_current_A) {
    raise(Fault::kI2t);
  }
  if (m.bus_V > c.bus_overvoltage_V) {
    raise(Fault::kOvervoltage);
  }
  if (m.bus_V < c.bus_undervoltage_V) {
    raise(Fault::kUndervoltage);
  }
  if (m.winding_C >= c.temperature_fault_C) {
    raise(Fault::kOvertemperature);
  }
  if (!m.encoders_valid) {
    raise(Fault::kEncoderFault);
  } else if (std::fabs(angle_difference_rad(m.output_angle_rad, m.output_encoder_angle_rad)) >
             c.encoder_disagreement_rad) {
    raise(Fault::kEncoderDisagreement);
  }

  Fault first = Fault::kNone;
  for (unsigned code = 1; code <= 16u && first == Fault::kNone; ++code) {
    if ((bits & (1u << (code - 1u))) != 0u) {
      first = static_cast<Fault>(code);
    }
  }
  return {bits, first, derated_current_limit_A(m.winding_C)};
}

}  // namespace plantar::motor_driver
