// The whole robot in MuJoCo 2.2.2 (issue 24): seed 003's lower limb from config/biped.urdf on a
// floating base, 8 torque-driven joints, foot-ground contact, a trunk IMU and a push input.
//
// Conventions (sim/twin/README.md has the table):
//   - joint order kJoints = 8: L hip roll, L hip pitch, L knee, L ankle pitch, R the same;
//   - angles, velocities and torques in the HOST's leg4 convention (seed D-H angles, standing
//     straight = (-pi/2, 0, 0, 0) for both legs; right leg mirrored as biped.hpp):
//     q_host = q_urdf + kHostOffset_rad, torque and velocity signs equal (joint_map.hpp);
//   - trunk frame = the host's body frame B (x forward, y left, z up); world z up, ground z = 0.
// Every error (bad model, non-finite state/torque/sensor) is a TwinError naming the component,
// the file/element or the simulated time and the reason; nothing is clamped.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "plantar/sim/twin/joint_map.hpp"
#include "plantar/sim/twin/twin_config.hpp"

struct mjModel_;
struct mjData_;
using mjModel = mjModel_;
using mjData = mjData_;

namespace plantar::sim::twin {

struct FootTruth {
  bool in_contact = false;
  Eigen::Vector3d force_world_N = Eigen::Vector3d::Zero();  // ground on foot, summed
  Eigen::Vector3d cop_world_m = Eigen::Vector3d::Zero();  // on the ground; ankle x-y when airborne
  Eigen::Vector3d ankle_world_m = Eigen::Vector3d::Zero();
};

struct TwinTruth {
  double t_s = 0;
  Eigen::Vector3d base_pos_world_m = Eigen::Vector3d::Zero();           // origin of B
  Eigen::Quaterniond base_quat_world = Eigen::Quaterniond::Identity();  // B -> world
  Eigen::Vector3d base_vel_world_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d base_omega_body_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_world_m = Eigen::Vector3d::Zero();  // whole robot
  Eigen::Vector3d com_vel_world_mps = Eigen::Vector3d::Zero();
  JointArray q_rad{}, qd_radps{}, tau_applied_Nm{};  // host convention
  std::array<FootTruth, 2> feet{};                   // 0 left, 1 right
};

struct ImuSample {
  double t_s = 0;
  Eigen::Vector3d gyro_body_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_body_mps2 = Eigen::Vector3d::Zero();  // specific force
};

// Base pose for set_joint_state: world position of B's origin and its orientation.
struct BasePose {
  Eigen::Vector3d pos_world_m = Eigen::Vector3d(0, 0, 1);
  Eigen::Quaterniond quat_world = Eigen::Quaterniond::Identity();
};

class TwinPlant {
 public:
  // TwinError on a bad model. Starts standing (reset_standing(0.3)). Installs a MuJoCo error
  // handler that throws TwinError (MuJoCo's default exits the process).
  explicit TwinPlant(const TwinConfig& config);
  ~TwinPlant();
  TwinPlant(const TwinPlant&) = delete;
  TwinPlant& operator=(const TwinPlant&) = delete;

  // Both soles flat on the ground at rest, hip roll straight (-pi/2), ankles keeping the sole
  // level, knee bent by knee_bend_rad with the feet under the hips; base height from the
  // kinematics (sole bottom at z = 0), time 0. Velocities and torques zero.
  void reset_standing(double knee_bend_rad);
  // Joint state (host convention) and base pose; zero base velocity unless given.
  void set_joint_state(const JointArray& q_rad, const JointArray& qd_radps, const BasePose& base,
                       const Eigen::Matrix<double, 6, 1>& base_vel =
                           Eigen::Matrix<double, 6, 1>::Zero());  // (v world, omega body)

  // Output-side joint torques, host signs; held until the next call. TwinError if non-finite.
  void set_joint_torques_Nm(const JointArray& tau_Nm);
  // A force on the trunk's COM (world frame) for duration_s from now.
  void apply_push_world_N(const Eigen::Vector3d& force_N, double duration_s);

  void step();  // one MuJoCo step; TwinError naming "twin" and the time on a non-finite state
  void step_for(double dt_s);  // whole steps: round(dt / timestep)

  const TwinTruth& truth() const { return truth_; }
  // The trunk IMU (MPU-9250 noise model of imu_mpu9250.toml, seeded): the body's motion at
  // the trunk origin B over the last step, plus bias and white noise (sim/twin/README.md).
  ImuSample trunk_imu();
  const Eigen::Vector3d& trunk_gyro_bias_radps() const { return gyro_bias_radps_; }  // this seed's

  double time_s() const;
  double timestep_s() const;
  double total_mass_kg() const;
  const TwinConfig& config() const { return config_; }
  const mjModel* model() const { return model_; }
  const mjData* data() const { return data_; }
  mjModel* mutable_model() { return model_; }  // for checks (damping/contact off); re-reset after
  mjData* mutable_data() { return data_; }
  void refresh_truth();  // recompute truth() after editing data() directly (and mj_forward)

 private:
  void check_finite_state(const char* where) const;
  void compute_foot_truth();

  TwinConfig config_;
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  std::array<int, kJoints> qpos_adr_{}, dof_adr_{};
  int trunk_body_ = -1;
  std::array<int, 2> foot_body_{};
  JointArray tau_host_Nm_{};
  Eigen::Vector3d push_N_ = Eigen::Vector3d::Zero();
  double push_until_s_ = -1;
  TwinTruth truth_;
  Eigen::Vector3d last_accel_world_mps2_ = Eigen::Vector3d::Zero();
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector3d gyro_bias_radps_ = Eigen::Vector3d::Zero();
  double last_imu_t_s_ = -1;
  Eigen::Vector3d last_imu_vel_world_mps_ = Eigen::Vector3d::Zero();  // B's velocity at the last sample
};

}  // namespace plantar::sim::twin
