// config/gait.toml -> the walking stack's parameter structs (gait, sim, experiment). Every key is
// required; errors are plantar::sim::ConfigError naming the file and key.
#pragma once

#include <string>

#include <Eigen/Core>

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
  gait::RobotParams& rb = c.robot;
  rb.mass_kg = r.positive("robot.mass_kg");
  rb.inertia_diag_kgm2 = vec3(r, "robot.inertia_diag_kgm2");
  if (!(rb.inertia_diag_kgm2.minCoeff() > 0)) {
    r.fail("robot.inertia_diag_kgm2", "must be > 0");
  }
  rb.leg.hip_height_m = r.positive("robot.hip_height_m");
  rb.leg.hip_width_m = r.positive("robot.hip_width_m");
  rb.leg.l1_m = r.positive("robot.l1_m");
  rb.leg.l2_m = r.positive("robot.l2_m");
  rb.leg.l3_m = r.positive("robot.l3_m");
  rb.com_height_m = r.positive("robot.com_height_m");
  rb.foot_heel_m = r.non_negative("robot.foot_heel_m");
  rb.foot_toe_m = r.non_negative("robot.foot_toe_m");
  rb.friction_coefficient = r.positive("robot.friction_coefficient");
  rb.gravity_mps2 = r.positive("robot.gravity_mps2");
  rb.joint_armature_kgm2 = r.positive("robot.joint_armature_kgm2");

  gait::GaitParams& g = c.gait;
  g.steps = r.positive_integer("gait.steps");
  g.step_length_m = r.non_negative("gait.step_length_m");
  g.step_width_m = r.positive("gait.step_width_m");
  g.step_height_m = r.positive("gait.step_height_m");
  g.single_support_s = r.positive("gait.single_support_s");
  g.double_support_s = r.positive("gait.double_support_s");
  g.initial_double_support_s = r.positive("gait.initial_double_support_s");
  g.final_double_support_s = r.positive("gait.final_double_support_s");
  g.swing_end_depth_m = r.non_negative("gait.swing_end_depth_m");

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

  gait::MpcParams& m = c.controller.mpc;
  m.horizon_s = r.positive("mpc.horizon_s");
  m.knots = r.positive_integer("mpc.knots");
  c.control_period_s = r.positive("mpc.control_period_s");
  const auto w = r.numbers<12>("mpc.state_weights");
  for (int i = 0; i < 12; ++i) {
    m.state_weights(i) = w[static_cast<std::size_t>(i)];
  }
  if (!(m.state_weights.minCoeff() >= 0)) {
    r.fail("mpc.state_weights", "must be >= 0");
  }
  m.force_weight_per_N2 = r.positive("mpc.force_weight_per_N2");
  m.moment_weight_per_N2m2 = r.positive("mpc.moment_weight_per_N2m2");
  m.fz_min_N = r.non_negative("mpc.fz_min_N");
  m.fz_max_N = r.positive("mpc.fz_max_N");
  if (!(m.fz_max_N > m.fz_min_N)) {
    r.fail("mpc.fz_max_N", "must be > mpc.fz_min_N");
  }
  m.friction_coefficient = r.positive("mpc.friction_coefficient");
  m.tilt_limit_deg = r.non_negative("mpc.tilt_limit_deg");
  const double iterations = r.non_negative("mpc.max_iterations");
  m.max_iterations = static_cast<int>(iterations);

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
