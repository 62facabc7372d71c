#include "plantar/sim/joint_sensors.hpp"

#include <algorithm>
#include <cmath>

namespace plantar::sim {
namespace {

constexpr double kTwoPi = 6.283185307179586;

}  // namespace

JointSensorModel::JointSensorModel(const SensorParams& params, std::uint32_t seed,
                                   double motor_encoder_offset_rad)
    : params_(params),
      rng_(seed),
      current_noise_(0.0, params.current_noise_sigma_A),
      motor_encoder_offset_rad_(motor_encoder_offset_rad) {
  validate_encoder_delay(params, "JointSensorModel");
}

// Rounds to the nearest code of a linear converter over [min, max], saturating at the rails.
std::uint16_t JointSensorModel::adc(double value, int bits, double min_value,
                                    double max_value) const {
  const double full_scale = std::ldexp(1.0, bits) - 1.0;
  const double code = std::round((value - min_value) / (max_value - min_value) * full_scale);
  return static_cast<std::uint16_t>(std::clamp(code, 0.0, full_scale));
}

std::uint32_t JointSensorModel::encoder_counts(double angle_rad, int bits) {
  const double turns = angle_rad / kTwoPi;
  const double fraction = turns - std::floor(turns);
  const auto resolution = static_cast<std::uint32_t>(1u) << bits;
  return static_cast<std::uint32_t>(std::floor(fraction * resolution)) % resolution;
}

JointSensorReadings JointSensorModel::read(const PmsmJointPlant& plant, double bus_V) {
  JointSensorReadings r{};
  const auto currents = plant.phase_currents_A();
  const double range = params_.current_adc_range_A;
  for (int k = 0; k < 3; ++k) {
    const double measured = currents[k] + faults_.current_offset_A[k] +
                            (params_.current_noise_sigma_A > 0 ? current_noise_(rng_) : 0.0);
    r.current_counts[k] = adc(measured, params_.current_adc_bits, -range, range);
  }
  r.bus_voltage_counts = adc(bus_V, params_.bus_adc_bits, 0.0, params_.bus_adc_full_scale_V);
  r.temperature_counts = adc(plant.state().winding_C, params_.temperature_adc_bits,
                             params_.temperature_adc_min_C, params_.temperature_adc_max_C);
  encoder_history_.push_back(
      {plant.state().theta_motor_rad + motor_encoder_offset_rad_, plant.output_angle_rad()});
  while (encoder_history_.size() > static_cast<std::size_t>(params_.encoder_delay_periods) + 1) {
    encoder_history_.pop_front();
  }
  const EncoderAngles& seen = encoder_history_.front();  // delay periods old once filled
  r.motor_encoder_counts = encoder_counts(seen.motor_rad, params_.motor_encoder_bits);
  r.output_encoder_counts = encoder_counts(seen.output_rad, params_.output_encoder_bits);
  r.motor_encoder_valid = !faults_.motor_encoder_disconnected;
  r.output_encoder_valid = !faults_.output_encoder_disconnected;
  if (!r.motor_encoder_valid) {
    r.motor_encoder_counts = 0;
  }
  if (!r.output_encoder_valid) {
    r.output_encoder_counts = 0;
  }
  return r;
}

}  // namespace plantar::sim
