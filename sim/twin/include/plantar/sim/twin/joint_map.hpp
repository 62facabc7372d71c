// The one place that maps the twin's joints between the URDF/MuJoCo convention and the host's
// leg4 convention (seed 003 D-H angles, common/leg4.hpp, biped.hpp).
//
// biped.urdf's zero pose is the straight stance, where leg4's angles are (-pi/2, 0, 0, 0) for
// both legs, and its joint axes are leg4's D-H z axes there (the right leg's mirrored: -M a).
// Hence q_host = q_urdf + kHostOffset_rad[i], and the sign is +1 for every joint: velocities
// and torques are the same numbers in both conventions. tests/sim/test_twin_model.cpp checks
// this against leg4/biped at random angles (ankle positions and Jacobians).
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

namespace plantar::sim::twin {

inline constexpr int kJoints = 8;  // L hip roll, L hip pitch, L knee, L ankle pitch, R same
using JointArray = std::array<double, kJoints>;

inline constexpr double kHalfPi = 1.57079632679489661923;
inline constexpr JointArray kHostOffset_rad{-kHalfPi, 0, 0, 0, -kHalfPi, 0, 0, 0};

// Joint names in biped.urdf, in the twin's order (checked when the model loads).
inline constexpr std::array<std::string_view, kJoints> kJointNames{
    "l_hip_roll", "l_hip_pitch", "l_knee", "l_ankle_pitch",
    "r_hip_roll", "r_hip_pitch", "r_knee", "r_ankle_pitch"};
inline constexpr std::string_view kTrunkLink = "trunk";
inline constexpr std::array<std::string_view, 2> kFootLinks{"l_foot", "r_foot"};

// Element k of row i in one of MuJoCo's row-major arrays of row width `width` (size_t
// arithmetic), and joint k (0..3) of leg 0 (left) / 1 (right) in the twin's order.
inline constexpr std::size_t mj_index(int i, int width, int k = 0) {
  return static_cast<std::size_t>(i) * static_cast<std::size_t>(width) +
         static_cast<std::size_t>(k);
}
inline constexpr std::size_t joint_index(int leg, int k) {
  return mj_index(leg, 4, k);
}

inline constexpr double host_from_urdf(int joint, double q_urdf_rad) {
  return q_urdf_rad + kHostOffset_rad[static_cast<std::size_t>(joint)];
}
inline constexpr double urdf_from_host(int joint, double q_host_rad) {
  return q_host_rad - kHostOffset_rad[static_cast<std::size_t>(joint)];
}

// The motor drivers' (and CAN's) angle is the URDF's: zero at the straight stance, same sign
// (plantard.toml's limits, e.g. hip roll +-0.5 rad, knee 0..2.2 rad, are in this convention).
inline constexpr double drive_from_host(int joint, double q_host_rad) {
  return urdf_from_host(joint, q_host_rad);
}
inline constexpr double host_from_drive(int joint, double q_drive_rad) {
  return host_from_urdf(joint, q_drive_rad);
}

}  // namespace plantar::sim::twin
