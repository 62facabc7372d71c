// config/gait.toml -> the walking stack's parameter structs (gait, sim, experiment). Every key is
// required; errors name the file and key (plantar::gait::GaitError for [robot], [gait] and
// [mpc], read by gait::load_gait_file; plantar::sim::ConfigError for the rest).
#pragma once

#include <string>

#include <Eigen/Core>

#include "plantar/gait/config.hpp"
#include "plantar/gait/controller.hpp"
#include "plantar/gait/params.hpp"
#include "plantar/sim/toml_reader.hpp"
#include "plantar/sim/walking_body_plant.hpp"

namespace plantar::test {

struct WalkingExperimentParams {
  Eigen::Vector3d push_force_N = Eigen::Vector3d::Zero();
  double push_duration_s = 0;
  double push_start_s = 0;
  double fall_tilt_deg = 20;
  double fall_height_m = 0.6;
};

struct GaitConfig {
  gait::RobotParams robot;
  gait::GaitParams gait;
  gait::ControllerParams controller;
  double control_period_s = 0.001;
  sim::WalkingBodyParams body;
  gait::WpgParams wpg;
  WalkingExperimentParams experiment;
};

inline std::string default_gait_config_path() {
  return PLANTAR_CONFIG_DIR "/gait.toml";
}

inline Eigen::Vector3d vec3(const sim::TableReader& r, const char* key) {
  const auto a = r.numbers<3>(key);
  return {a[0], a[1], a[2]};
}

inline GaitConfig load_gait_config(const std::string& path = default_gait_config_path()) {
  const toml::table root = sim::parse_config_file(path);
  const sim::TableReader r(root, path);
  GaitConfig c;
  // [robot], [gait], [mpc]: the walking stack's own loader (plantard reads the same file).
  const gait::GaitFile file = gait::load_gait_file(path);
  c.robot = file.robot;
  c.gait = file.gait;
  c.controller.mpc = file.mpc;
  c.control_period_s = file.control_period_s;
  const gait::RobotParams& rb = c.robot;

  gait::SwingPdParams& sw = c.controller.swing;
  sw.kp_N_per_m = vec3(r, "swing.kp_N_per_m");
  sw.kd_Ns_per_m = vec3(r, "swing.kd_Ns_per_m");
  sw.ankle_kp_Nm_per_rad = r.non_negative("swing.ankle_kp_Nm_per_rad");
  sw.ankle_kd_Nms_per_rad = r.non_negative("swing.ankle_kd_Nms_per_rad");

  gait::VmcParams& v = c.controller.vmc;
  v.kp_pos_per_s2 = vec3(r, "vmc.kp_pos_per_s2");
  v.kd_pos_per_s = vec3(r, "vmc.kd_pos_per_s");
  v.kp_rot_Nm_per_rad = vec3(r, "vmc.kp_rot_Nm_per_rad");
  v.kd_rot_Nms_per_rad = vec3(r, "vmc.kd_rot_Nms_per_rad");

  sim::WalkingBodyParams& b = c.body;
  b.mass_kg = rb.mass_kg;
  b.inertia_diag_kgm2 = rb.inertia_diag_kgm2;
  b.leg = rb.leg;
  b.gravity_mps2 = rb.gravity_mps2;
  b.friction_coefficient = rb.friction_coefficient;
  b.foot_heel_m = rb.foot_heel_m;
  b.foot_toe_m = rb.foot_toe_m;
  b.joint_armature_kgm2 = rb.joint_armature_kgm2;
  b.joint_damping_Nms_per_rad = r.non_negative("robot.joint_damping_Nms_per_rad");
  b.yaw_stiffness_Nm_per_rad = r.non_negative("sim.yaw_stiffness_Nm_per_rad");
  b.yaw_damping_Nms_per_rad = r.non_negative("sim.yaw_damping_Nms_per_rad");
  b.yaw_friction_radius_m = r.non_negative("sim.yaw_friction_radius_m");
  b.arm_height_m = r.positive("sim.arm_height_m");
  b.relative_tolerance = r.positive("sim.relative_tolerance");

  WalkingExperimentParams& e = c.experiment;
  e.push_force_N = vec3(r, "experiment.push_force_N");
  e.push_duration_s = r.non_negative("experiment.push_duration_s");
  e.push_start_s = r.non_negative("experiment.push_start_s");
  e.fall_tilt_deg = r.positive("experiment.fall_tilt_deg");
  e.fall_height_m = r.positive("experiment.fall_height_m");

  c.wpg.lambda = r.non_negative("wpg.lambda");
  if (c.wpg.lambda > 1) {
    r.fail("wpg.lambda", "must be in [0, 1]");
  }
  c.wpg.epsilon = r.non_negative("wpg.epsilon");
  c.wpg.sample_period_s = r.positive("wpg.sample_period_s");
  return c;
}

}  // namespace plantar::test
