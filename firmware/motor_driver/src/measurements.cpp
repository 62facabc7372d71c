#include "plantar/motor_driver/measurements.hpp"

#include <cmath>

namespace plantar::motor_driver {
namespace {

constexpr float kTwoPi = angle_constants::kTwoPi<float>;

float counts_to_turn_fraction(std::uint32_t counts, std::int32_t bits) {
  const std::uint32_t mask = (std::uint32_t{1} << bits) - 1u;
  return static_cast<float>(counts & mask) / static_cast<float>(std::uint32_t{1} << bits);
}

}  // namespace

float adc_to_value(std::uint16_t counts, std::int32_t bits, float min_value, float max_value) {
  const float full_scale = static_cast<float>((std::int32_t{1} << bits) - 1);
  return min_value + (max_value - min_value) * (static_cast<float>(counts) / full_scale);
}

MeasurementProcessor::MeasurementProcessor(const MotorDriverConfig& config) : config_(&config) {
  // Observer bandwidth: well above the joint loop's, well below the sampling rate.
  motor_observer_.configure({2000.0f, config.pwm_period_s()});
}

float MeasurementProcessor::motor_angle_rad(std::uint32_t counts) const {
  return wrap_to_pi(kTwoPi * counts_to_turn_fraction(counts, config_->motor_encoder_bits));
}

float MeasurementProcessor::output_encoder_angle_rad(std::uint32_t counts) const {
  return wrap_to_pi(kTwoPi * counts_to_turn_fraction(counts, config_->output_encoder_bits));
}

float MeasurementProcessor::raw_electrical_angle_rad(const hw::MotorSensorSample& sample) const {
  return wrap_to_pi(static_cast<float>(config_->pole_pairs) *
                    motor_angle_rad(sample.motor_encoder_counts));
}

void MeasurementProcessor::initialise(const hw::MotorSensorSample& sample) {
  const float motor = motor_angle_rad(sample.motor_encoder_counts);
  motor_turns_.reset(motor);
  motor_observer_.reset(motor, 0.0f);
  motor_angle_at_start_rad_ = motor;
  output_angle_at_start_rad_ = output_encoder_angle_rad(sample.output_encoder_counts);
  initialised_ = sample.motor_encoder_valid && sample.output_encoder_valid;
}

Measurements MeasurementProcessor::process(const hw::MotorSensorSample& sample) {
  Measurements m{};
  const MotorDriverConfig& c = *config_;
  for (int k = 0; k < 3; ++k) {
    m.current_A[k] = adc_to_value(sample.current_counts[k], c.current_adc_bits,
                                  -c.current_adc_range_A, c.current_adc_range_A);
  }
  m.bus_V = adc_to_value(sample.bus_voltage_counts, c.bus_adc_bits, 0.0f, c.bus_adc_full_scale_V);
  m.winding_C = adc_to_value(sample.temperature_counts, c.temperature_adc_bits,
                             c.temperature_adc_min_C, c.temperature_adc_max_C);
  m.encoders_valid = sample.motor_encoder_valid && sample.output_encoder_valid;
  m.output_encoder_angle_rad = output_encoder_angle_rad(sample.output_encoder_counts);
  if (sample.motor_encoder_valid) {
    const float motor = motor_angle_rad(sample.motor_encoder_counts);
    motor_turns_.update(motor);
    motor_observer_.update(motor);
  }
  const float motor_travel_rad = motor_turns_.unwrapped_rad() - motor_angle_at_start_rad_;
  m.output_angle_rad = output_angle_at_start_rad_ + motor_travel_rad / c.gear_ratio;
  m.output_velocity_rad_s = motor_observer_.velocity_rad_s() / c.gear_ratio;
  const float pole_pairs = static_cast<float>(c.pole_pairs);
  m.electrical_angle_rad =
      wrap_to_pi(pole_pairs * motor_turns_.wrapped_rad() - electrical_offset_rad_);
  m.electrical_speed_rad_s = pole_pairs * motor_observer_.velocity_rad_s();
  return m;
}

}  // namespace plantar::motor_driver
