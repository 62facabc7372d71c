// Floating-base state estimation for the biped (issue 25 item 2): the linear Kalman filter of
// Bledt et al., "MIT Cheetah 3", IROS 2018 (DESIGN.md §9.4), on the trunk IMU, the legs'
// kinematics (biped.hpp, the host's seed-003 model) and the feet's contact state.
//
//   orientation  R (body in world) from a 6-axis Madgwick filter on the trunk IMU: an input to
//                the filter, not a state (as Bledt et al.); yaw drifts with the gyro's bias;
//   state        x = (p, v, p_L, p_R): trunk origin and velocity and the two ankle points, all
//                in the world frame (18 states);
//   prediction   p += v dt + a dt^2 / 2, v += a dt with a = R f + g (f the accelerometer's
//                specific force, g = (0, 0, -g)); feet constant, with a small random walk in
//                stance and a large one in swing (a swinging foot is free);
//   measurement  for each foot: p_i - p = R r_i(q) (leg kinematics), and for a stance foot
//                -v = R (J_i(q) q_dot + omega x r_i) (the foot does not slide) and p_i,z = 0
//                (it stands on the ground). A swinging foot's rows get a huge noise.
//
// The body frame B is the one of biped.hpp (x forward, y left, z up; the hips at (0, +-d, -h)).
// The IMU is taken at B's origin (the twin puts it there: sim/twin/README.md).
// Non-finite input is refused (false, state untouched, counted); a covariance that loses its
// positive definiteness resets the filter to its last good state and is reported.
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "plantar/common/biped.hpp"
#include "plantar/common/madgwick.hpp"

namespace plantar::estimation {

struct FloatingBaseKfParams {
  Leg4Geometry<double> leg;
  double gravity_mps2 = 9.81;
  double madgwick_beta = 0.03;                // trunk attitude filter gain (1 kHz IMU)
  double accel_noise_mps2 = 0.5;              // process noise on v per sqrt(Hz) (incl. model)
  double base_position_noise_m = 1e-3;        // process noise on p per sqrt(Hz)
  double stance_foot_noise_m = 2e-3;          // random walk of a stance foot per sqrt(Hz)
  double swing_foot_noise_m = 1.0;            // of a swinging foot
  double kinematics_noise_m = 5e-3;           // leg kinematics (encoders, link tolerances)
  double foot_velocity_noise_mps = 0.05;      // a stance foot's slip and the joint velocities
  double foot_height_noise_m = 5e-3;          // ground height under a stance foot
  double swing_measurement_noise_scale = 1e3; // swing rows: noise times this
  // The robot stands still for this long after initialise(): the gyro's mean over it is its
  // bias (an MPU-9250's is up to 5 deg/s, more than Madgwick's beta can pull back), and the
  // attitude comes from the mean accelerometer reading meanwhile. 0: no calibration.
  // The attitude filter sees the accelerometer minus the trunk's linear acceleration (the KF
  // velocity's derivative, low-passed with this time constant): walking's +-1 m/s^2 would
  // otherwise tilt the gravity it corrects towards. 0: off.
  double linear_accel_filter_s = 0.02;
  double gyro_bias_settle_s = 0.4;        // first the robot settles: attitude by Madgwick at
  double settle_madgwick_beta = 0.5;      // this gain on the raw gyro, nothing averaged
  double gyro_bias_calibration_s = 0.5;   // then the averaging window
};

struct FloatingBaseInput {
  double t_s = 0;
  Eigen::Vector3d gyro_body_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_body_mps2 = Eigen::Vector3d::Zero();  // specific force
  std::array<Eigen::Vector4d, 2> q_rad{Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero()};
  std::array<Eigen::Vector4d, 2> qd_rad_s{Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero()};
  std::array<bool, 2> contact{true, true};  // index: leg_index(LegSide)
};

struct FloatingBaseEstimate {
  double t_s = 0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // body in world
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    // trunk origin, world
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  // world
  Eigen::Vector3d omega_world_rad_s = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 2> foot_m{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Eigen::Vector3d position_sigma_m = Eigen::Vector3d::Zero();  // sqrt of the diagonal
  Eigen::Vector3d velocity_sigma_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();  // calibrated at rest
  bool calibrating = false;  // still within gyro_bias_calibration_s of the start
  bool valid = false;  // initialised and every update so far finite
};

struct FloatingBaseCounters {
  std::uint64_t updates = 0;
  std::uint64_t refused_inputs = 0;    // non-finite or time not increasing
  std::uint64_t covariance_resets = 0; // the innovation covariance was not positive definite
};

class FloatingBaseKf {
 public:
  static constexpr int kStates = 18;
  using StateVec = Eigen::Matrix<double, kStates, 1>;
  using StateMat = Eigen::Matrix<double, kStates, kStates>;

  explicit FloatingBaseKf(const FloatingBaseKfParams& params = {});

  // Start with both feet on flat ground at z = 0, the trunk at rest: the attitude from the
  // accelerometer (yaw 0), the trunk's height from the legs' kinematics, x-y at `xy_m`.
  // Returns false (not initialised) on non-finite input.
  bool initialise(const FloatingBaseInput& in, const Eigen::Vector2d& xy_m = Eigen::Vector2d::Zero());

  // One tick. dt is taken from the input's time (first call after initialise: 1 ms if equal).
  // Returns false and leaves the state untouched on refused input.
  bool update(const FloatingBaseInput& in);

  const FloatingBaseEstimate& estimate() const { return estimate_; }
  const FloatingBaseCounters& counters() const { return counters_; }
  bool initialised() const { return initialised_; }

 private:
  void predict(double dt_s, const Eigen::Vector3d& accel_world_mps2, const std::array<bool, 2>& contact);
  bool correct(const FloatingBaseInput& in, const Eigen::Vector3d& omega_world);
  void publish(double t_s, const Eigen::Vector3d& omega_world);
  bool update_attitude(const FloatingBaseInput& in, double dt_s, Eigen::Vector3d& gyro_rad_s);

  FloatingBaseKfParams params_;
  BipedLegs<double> legs_;
  Madgwick<double> attitude_;
  StateVec x_ = StateVec::Zero();
  StateMat p_ = StateMat::Identity();
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();
  double t_s_ = 0;
  double t_start_s_ = 0;
  bool initialised_ = false;
  bool calibrating_ = false;
  Eigen::Vector3d gyro_sum_ = Eigen::Vector3d::Zero(), accel_sum_ = Eigen::Vector3d::Zero();
  long calibration_samples_ = 0;
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d linear_accel_world_ = Eigen::Vector3d::Zero();  // low-passed dv/dt
  FloatingBaseEstimate estimate_;
  FloatingBaseCounters counters_;
};

}  // namespace plantar::estimation
