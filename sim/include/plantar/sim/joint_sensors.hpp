// Sensor models of the joint module: phase-current ADC (quantisation, Gaussian noise, offsets),
// bus-voltage and temperature ADCs, motor and output absolute encoders (quantisation, mounting
// offset, optional delay of whole PWM periods), with fault injection (disconnected encoder, current
// offsets).
#pragma once

#include <cstdint>
#include <deque>
#include <random>

#include "plantar/sim/pmsm_joint_plant.hpp"

namespace plantar::sim {

struct JointSensorReadings {
  std::uint16_t current_counts[3];
  std::uint16_t bus_voltage_counts;
  std::uint16_t temperature_counts;
  std::uint32_t motor_encoder_counts;
  std::uint32_t output_encoder_counts;
  bool motor_encoder_valid;
  bool output_encoder_valid;
};

struct JointSensorFaults {
  bool motor_encoder_disconnected = false;
  bool output_encoder_disconnected = false;
  double current_offset_A[3] = {0, 0, 0};
};

class JointSensorModel {
 public:
  // motor_encoder_offset_rad: mechanical angle the motor encoder reads at rotor angle zero (its
  // mounting), which the firmware's offset calibration must find.
  JointSensorModel(const SensorParams& params, std::uint32_t seed,
                   double motor_encoder_offset_rad = 0.0);

  JointSensorReadings read(const PmsmJointPlant& plant, double bus_V);
  JointSensorFaults& faults() { return faults_; }

 private:
  std::uint16_t adc(double value, int bits, double min_value, double max_value) const;
  static std::uint32_t encoder_counts(double angle_rad, int bits);

  SensorParams params_;
  std::mt19937 rng_;
  std::normal_distribution<double> current_noise_;
  double motor_encoder_offset_rad_;
  JointSensorFaults faults_;
  struct EncoderAngles {
    double motor_rad, output_rad;
  };
  std::deque<EncoderAngles> encoder_history_;  // newest last; delay + 1 entries
};

}  // namespace plantar::sim
