// Parameters of the SoftFoot simulator (seed 001): the shared sagittal model (geometry, springs,
// tendon, pads, IMU placement: common/softfoot_model.hpp) plus what only the simulator needs
// (pad compliance, IMU noise, solver settings). Loaded from config/softfoot.toml, the one file
// that holds them.
#pragma once

#include <array>
#include <string>

#include "plantar/common/softfoot_model.hpp"
#include "plantar/sim/config_error.hpp"

namespace plantar::sim {

// Rubber pads on flat-topped posts: f = 0 for penetration d <= 0, k d² / (2 d0) for d < d0,
// k (d - d0/2) beyond (C¹, so Newton sees a continuous stiffness).
struct SoftFootContactParams {
  double stiffness_N_per_m = 0;
  double onset_m = 0;
};

// MPU-9250-class IMU (DESIGN.md §6) and the Madgwick filter the IMU board runs on it.
struct SoftFootImuParams {
  double sample_rate_Hz = 0;
  double noise_bandwidth_Hz = 0;  // white-noise density * sqrt(bandwidth) = per-sample sigma
  double accel_noise_ug_per_sqrtHz = 0;
  double accel_lsb_per_g = 0;
  double gyro_noise_deg_s_per_sqrtHz = 0;
  double gyro_lsb_per_deg_s = 0;
  double gyro_bias_max_deg_s = 0;      // initial bias, uniform in +-max per axis
  double mounting_error_max_deg = 0;   // uniform in +-max about each axis
  double gyro_bias_calibration_s = 0;  // start-up gyro average at rest (0: none)
  double madgwick_beta = 0;
  double settle_time_s = 0;  // Madgwick run per static measurement
  double gravity_m_s2 = 0;
};

struct SoftFootSolverParams {
  int load_steps = 0;             // continuation steps from the placed zero-load posture
  int max_newton_iterations = 0;  // per KINSOL solve
  double force_tolerance_N = 0;   // residual of every force / moment-over-length row
  double length_scale_m = 0;      // moments are compared as force * this length
};

struct SoftFootParams {
  softfoot::SoftFootModel model;
  SoftFootContactParams contact;
  SoftFootImuParams imu;
  SoftFootSolverParams solver;
  // The tendon's pretension in the zero-load posture; SoftFootSimulator derives the rest length
  // model.tendon_rest_length_m from it.
  double zero_load_tendon_tension_N = 0;
  // Issue 26 (not in the TOML file; 0 = the model's H-3): each pad touches at its centre shifted
  // by this along its body's x axis, |offset| <= 10 mm, checked by SoftFootSimulator.
  std::array<double, softfoot::kPadCount> contact_offset_x_m{};
  // Issue 26 (not in the TOML file; 0 = frictionless, H-1): Coulomb friction of the pads on the
  // posts, 0..2, through a tangential stick stiffness 1e2..1e7 N/m (checked by the simulator).
  double pad_friction_coefficient = 0;
  double pad_tangential_stiffness_N_per_m = 2e4;
  // Issue 26: dry friction in the pins and Rolamite pairs (hysteresis of the joints), a torque
  // 0..1 N m reached through a stick stiffness 1e-2..1e4 N m/rad; 0 = frictionless joints.
  double joint_friction_torque_Nm = 0;
  double joint_friction_stiffness_Nm_per_rad = 50;
};

// Reads and validates every key (all are required). Throws ConfigError.
SoftFootParams load_softfoot_params(const std::string& path);

// The repository's file (config/softfoot.toml), located at build time.
std::string default_softfoot_config_path();

// The same foot reflected in x -> -x (heel at the front): for symmetry checks.
softfoot::SoftFootModel mirrored(const softfoot::SoftFootModel& model);

}  // namespace plantar::sim
