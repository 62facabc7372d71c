// The SoftFoot's 13 IMUs as the IMU board would report them (seed 001 §IV-V, DESIGN.md §6): each
// MPU-9250-class IMU sits on its body with a small unknown mounting error, measures the specific
// force and the rotation rate with white noise, a gyro bias and 16-bit quantisation; the board
// removes the gyro bias it averaged at start-up (imu.gyro_bias_calibration_s, 0 = none), runs the
// 6-axis Madgwick filter (common/madgwick.hpp, float as on the MCU) and sends the orientation as
// Q15 quaternions (CAN ImuQuatA/B/C). The output is the estimator's input type, so a frame decoded
// from the board's CAN messages can take its place unchanged.
//
// Frames: the earth frame has z up; the foot's sagittal plane is its x-z plane turned by a heading
// about z (Madgwick's yaw is arbitrary anyway). An IMU's x axis lies along its link, y along the
// joint axes, z up at zero angle: orientation = Rz(heading) Ry(-(β_body + mounting)) R_error.
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include "plantar/common/quaternion.hpp"
#include "plantar/common/softfoot_model.hpp"
#include "plantar/sim/softfoot_params.hpp"

namespace plantar::sim {

// One physical IMU: what stays the same from sample to sample.
struct SoftFootImuDevice {
  Quaterniond mounting_error{};  // IMU frame in its nominal frame
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d board_bias_estimate_rad_s = Eigen::Vector3d::Zero();  // after start_up()
};

// A touchdown (issue 26: IMUs in motion): the foot goes from one posture to another in a
// smoothstep over transition_s, every body then rings about the new posture (a damped sine added
// to its angle, a phase of its own per body, starting from zero), and the sole's impact adds a decaying vertical acceleration; the frame is taken
// measure_after_s after the touchdown starts, the filters having converged on the first posture.
struct SoftFootTouchdown {
  double transition_s = 0.02;
  double ringing_amplitude_rad = 0.035;  // 2 deg
  double ringing_frequency_Hz = 30.0;
  double ringing_decay_s = 0.03;
  double vertical_accel_peak_m_s2 = 20.0;  // ~2 g at impact, decaying with ringing_decay_s
  double measure_after_s = 0.1;
};

class SoftFootImuSimulator {
 public:
  // Draws every device's mounting error and gyro bias from `seed`.
  SoftFootImuSimulator(const SoftFootParams& params, std::uint64_t seed, double heading_rad = 0);

  // The board's start-up with the foot at rest in `angles`: averages each gyro over
  // imu.gyro_bias_calibration_s and keeps the mean as the bias to subtract.
  void start_up(const softfoot::BodyAngles& angles);

  // A static measurement: the foot at rest in `angles` for imu.settle_time_s, each Madgwick filter
  // started from its first accelerometer sample; the last orientations, quantised to Q15.
  softfoot::ImuFrame measure(const softfoot::BodyAngles& angles, double time_s);

  // IMUs in motion: the foot at rest in `before`, then a touchdown into `after` (see
  // SoftFootTouchdown); the frame measure_after_s into it. Throws std::invalid_argument for a
  // negative or non-finite touchdown field (naming it).
  softfoot::ImuFrame measure_touchdown(const softfoot::BodyAngles& before,
                                       const softfoot::BodyAngles& after, double time_s,
                                       const SoftFootTouchdown& touchdown);

  // The exact orientations of ideal IMUs (no noise, no mounting error, not quantised).
  static softfoot::ImuFrame ideal_frame(const softfoot::SoftFootModel& model,
                                        const softfoot::BodyAngles& angles, double heading_rad = 0,
                                        double time_s = 0);

  const std::array<SoftFootImuDevice, softfoot::kImuCount>& devices() const { return devices_; }

 private:
  struct Sample {
    Eigen::Vector3d gyro_rad_s;
    Eigen::Vector3d accel_m_s2;
  };
  Quaterniond true_orientation(const softfoot::BodyAngles& angles, int imu) const;
  Sample sample_at_rest(const Quaterniond& orientation, int imu);
  // Body rate omega (IMU frame) and the IMU's linear acceleration (earth frame) added.
  Sample sample(const Quaterniond& orientation, const Eigen::Vector3d& omega_rad_s,
                const Eigen::Vector3d& accel_world_m_s2, int imu);

  SoftFootParams params_;
  double heading_rad_;
  std::mt19937_64 rng_;
  std::array<SoftFootImuDevice, softfoot::kImuCount> devices_{};
};

// Rounds each component to Q15 (as the CAN signals carry it), w >= 0.
Quaterniond quantise_q15(const Quaterniond& q);

}  // namespace plantar::sim
