// Parameters of the walking stack. The one source of the values is config/gait.toml (loaded by
// tests/support/gait_config.hpp); the defaults here are the same numbers, for tests. Units are
// in the names; frames: world x forward, y left, z up, ground z = 0.
#pragma once

#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "plantar/common/leg4.hpp"

namespace plantar::gait {

// Bad parameters or input the stack cannot work with (the message says which).
class GaitError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct RobotParams {
  double mass_kg = 40;
  Eigen::Vector3d inertia_diag_kgm2 = Eigen::Vector3d(3.9, 3.5, 0.75);  // body frame, at COM
  Leg4Geometry<double> leg;                                             // DESIGN.md §6
  double com_height_m = 0.9;                                            // DESIGN.md §6
  double foot_heel_m = 0.08;  // ankle to heel along the foot
  double foot_toe_m = 0.12;   // ankle to toe
  double friction_coefficient = 0.6;
  double gravity_mps2 = 9.81;
  double joint_armature_kgm2 = 0.194;  // J_m N^2, for the swing leg's feed-forward
};

struct GaitParams {
  int steps = 12;                 // swings; the last one brings the feet side by side
  double step_length_m = 0.15;    // seed §5.3: advance per step
  double step_width_m = 0.30;     // between the feet's centre lines (2 (d + l1))
  double step_height_m = 0.05;    // seed §5.3: swing apex
  double single_support_s = 0.4;  // with double_support_s: 0.5 s per step, 0.3 m/s
  double double_support_s = 0.1;
  double initial_double_support_s = 1.0;  // initial posture: COM shifts onto the first stance
  double final_double_support_s = 1.5;    // stopping
  double swing_end_depth_m = 0.01;        // swing curve ends this far below ground: sure touch-down
};

struct SwingPdParams {
  Eigen::Vector3d kp_N_per_m = Eigen::Vector3d(2500, 2500, 2500);
  Eigen::Vector3d kd_Ns_per_m = Eigen::Vector3d(80, 80, 80);
  double ankle_kp_Nm_per_rad = 50;  // keeps the swing sole parallel to the ground
  double ankle_kd_Nms_per_rad = 3;
};

struct VmcParams {
  Eigen::Vector3d kp_pos_per_s2 = Eigen::Vector3d(60, 60, 200);
  Eigen::Vector3d kd_pos_per_s = Eigen::Vector3d(15, 15, 30);
  Eigen::Vector3d kp_rot_Nm_per_rad = Eigen::Vector3d(400, 400, 100);
  Eigen::Vector3d kd_rot_Nms_per_rad = Eigen::Vector3d(60, 60, 20);
};

struct MpcParams {
  double horizon_s = 1.0;  // seed §5.3
  int knots = 20;          // 50 ms each: the dense condensed QP then solves in < 1 ms
  // Diagonal state weights: roll, pitch, yaw, x, y, z, omega (3), v (3).
  Eigen::Matrix<double, 12, 1> state_weights =
      (Eigen::Matrix<double, 12, 1>() << 500, 500, 50, 200, 200, 2000, 5, 5, 1, 20, 20, 20)
          .finished();
  double force_weight_per_N2 = 1e-5;
  double moment_weight_per_N2m2 = 1e-4;
  double fz_min_N = 10;  // seed §4.2: 0 < F_z,min <= F_z <= F_z,max
  double fz_max_N = 1000;
  double friction_coefficient = 0.5;  // planning value, below the ground's (margin)
  double tilt_limit_deg = 0;          // > 0: hard |roll|, |pitch| bound on every knot
  int max_iterations = 0;             // QP active-set changes, 0: the solver's default
};

// Seed 000's walking pattern generator (eq. 1): weights of the COM force against the ankle
// torques (lambda) and of the feet's ZMP accelerations in double support (epsilon).
struct WpgParams {
  double lambda = 0.6;    // seed 000 §V
  double epsilon = 15.0;  // seed 000 §V
  double sample_period_s = 0.01;
  double foot_half_width_m = 0.05;  // the sole's half width (ZMP bound across the foot)
};

}  // namespace plantar::gait
