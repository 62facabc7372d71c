// Parameters of experiment `impact`, read from config/impact.toml (every key required; see the
// file for meaning and sources), and the controller configuration built from them.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <plantar/mpc/impact_controller.hpp>

#include "plantar/sim/toml_reader.hpp"

namespace plantar::test {

struct LearningPlan {
  double prior_stiffness_N_per_m, prior_damping_Ns_per_m, regularization;
  double start_gap_m, sine_center_m, sine_duration_s, position_gain_per_s;
  std::array<double, 2> sine_amplitudes_m, sine_frequencies_Hz;
  std::array<double, 5> impact_velocities_mps;
  double impact_hold_s, impact_hold_force_N, retreat_mps;
};

struct ImpactScenario {
  Eigen::Vector3d start_tool_m;
  double drop_to_contact_m, dice_edge_m, dice_mass_kg, duration_s;
  double stiffness_N_per_m, damping_Ns_per_m, max_penetration_m;
  double force_noise_sigma_N;
  int seed;
  mpc::ImpactControllerConfig controller;  // without learning prior and approach mode
  LearningPlan learning;
  mpc::BaselineApproach baseline;
};

inline ImpactScenario load_impact_scenario(const std::string& path) {
  const toml::table root = sim::parse_config_file(path);
  const sim::TableReader r(root, path);
  ImpactScenario s;
  const auto start = r.numbers<3>("scene.start_tool_m");
  s.start_tool_m = {start[0], start[1], start[2]};
  s.drop_to_contact_m = r.positive("scene.drop_to_contact_m");
  s.dice_edge_m = r.positive("scene.dice_edge_m");
  s.dice_mass_kg = r.positive("scene.dice_mass_kg");
  s.duration_s = r.positive("scene.duration_s");
  s.stiffness_N_per_m = r.positive("material.stiffness_N_per_m");
  s.damping_Ns_per_m = r.non_negative("material.damping_Ns_per_m");
  s.max_penetration_m = r.positive("material.max_penetration_m");
  s.force_noise_sigma_N = r.non_negative("sensors.force_noise_sigma_N");
  s.seed = r.positive_integer("sensors.seed");

  mpc::ImpactControllerConfig& c = s.controller;
  c.dt_s = r.positive("controller.dt_s");
  c.contact_threshold_N = r.positive("controller.contact_threshold_N");
  c.desired_force_N = r.positive("controller.desired_force_N");
  c.admittance_damping_Ns_per_m = r.positive("controller.admittance_damping_Ns_per_m");
  c.fallback_deceleration_mps2 = r.positive("controller.fallback_deceleration_mps2");
  c.plan_acceleration_margin = r.positive("mpc.plan_acceleration_margin");
  c.plan_at_rest = r.boolean("mpc.plan_at_rest");
  c.gains.normal_velocity_gain_per_s = r.positive("controller.normal_velocity_gain_per_s");
  c.gains.lateral_kp_per_s2 = r.positive("controller.lateral_kp_per_s2");
  c.gains.lateral_kd_per_s = r.positive("controller.lateral_kd_per_s");
  c.gains.rotation_kp_per_s2 = r.positive("controller.rotation_kp_per_s2");
  c.gains.rotation_kd_per_s = r.positive("controller.rotation_kd_per_s");
  c.gains.posture_kp_per_s2 = r.positive("controller.posture_kp_per_s2");
  c.gains.posture_kd_per_s = r.positive("controller.posture_kd_per_s");
  c.gains.posture_weight = r.positive("controller.posture_weight");
  c.gains.limit_margin = r.positive("controller.limit_margin");
  c.gains.force_uncertainty_N = r.non_negative("controller.force_uncertainty_N");
  c.mpc.horizon_steps = r.positive_integer("mpc.horizon_steps");
  c.mpc.dt_s = r.positive("mpc.dt_s");
  c.mpc.desired_force_N = c.desired_force_N;
  c.mpc.force_scale_N = c.desired_force_N;
  c.mpc.effort_weight = r.positive("mpc.effort_weight");
  c.mpc.polytope_rows = r.positive_integer("mpc.half_planes");
  c.bounds.half_planes = c.mpc.polytope_rows;
  c.bounds.z_max_m = s.max_penetration_m;

  LearningPlan& l = s.learning;
  l.prior_stiffness_N_per_m = r.positive("learning.prior_stiffness_N_per_m");
  l.prior_damping_Ns_per_m = r.non_negative("learning.prior_damping_Ns_per_m");
  l.regularization = r.non_negative("learning.regularization");
  l.start_gap_m = r.positive("learning.start_gap_m");
  l.sine_center_m = r.positive("learning.sine_center_m");
  l.sine_amplitudes_m = r.numbers<2>("learning.sine_amplitudes_m");
  l.sine_frequencies_Hz = r.numbers<2>("learning.sine_frequencies_Hz");
  l.sine_duration_s = r.positive("learning.sine_duration_s");
  l.position_gain_per_s = r.positive("learning.position_gain_per_s");
  l.impact_velocities_mps = r.numbers<5>("learning.impact_velocities_mps");
  l.impact_hold_s = r.positive("learning.impact_hold_s");
  l.impact_hold_force_N = r.positive("learning.impact_hold_force_N");
  l.retreat_mps = r.positive("learning.retreat_mps");
  c.rls.regularization = l.regularization;

  s.baseline.cruise_mps = r.positive("baseline.cruise_mps");
  s.baseline.touch_mps = r.positive("baseline.touch_mps");
  s.baseline.slope_per_s = r.positive("baseline.slope_per_s");
  return s;
}

}  // namespace plantar::test
