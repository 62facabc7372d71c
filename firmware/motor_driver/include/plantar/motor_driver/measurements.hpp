// Conversion of raw counts into SI units and the encoder processing: multi-turn motor angle,
// output angle through the gear, velocity by a tracking observer, consistency between the two
// encoders, and the electrical angle with its calibrated offset.
#pragma once

#include "plantar/common/angle.hpp"
#include "plantar/hw/motor_io.hpp"
#include "plantar/motor_driver/config.hpp"

namespace plantar::motor_driver {

struct Measurements {
  float current_A[3];
  float bus_V;
  float winding_C;
  float electrical_angle_rad;  // wrapped, offset-corrected
  float electrical_speed_rad_s;
  float output_angle_rad;  // from the motor encoder through the gear (multi-turn)
  float output_velocity_rad_s;
  float output_encoder_angle_rad;
  bool encoders_valid;
};

// Linear ADC maps: counts 0 .. 2^bits - 1 onto [min, max].
float adc_to_value(std::uint16_t counts, std::int32_t bits, float min_value, float max_value);

class MeasurementProcessor {
 public:
  explicit MeasurementProcessor(const MotorDriverConfig& config);

  // Starts the multi-turn count at the output encoder's absolute angle.
  void initialise(const hw::MotorSensorSample& sample);
  Measurements process(const hw::MotorSensorSample& sample);

  void set_electrical_offset_rad(float offset_rad) { electrical_offset_rad_ = offset_rad; }
  float electrical_offset_rad() const { return electrical_offset_rad_; }
  // Raw (uncorrected) electrical angle p * theta_motor, wrapped: for offset calibration.
  float raw_electrical_angle_rad(const hw::MotorSensorSample& sample) const;
  bool initialised() const { return initialised_; }

 private:
  float motor_angle_rad(std::uint32_t counts) const;
  float output_encoder_angle_rad(std::uint32_t counts) const;

  const MotorDriverConfig* config_;
  AngleUnwrapper<float> motor_turns_;
  AngleTrackingObserver<float> motor_observer_;
  float output_angle_at_start_rad_{0};
  float motor_angle_at_start_rad_{0};
  float electrical_offset_rad_{0};
  bool initialised_{false};
};

}  // namespace plantar::motor_driver
