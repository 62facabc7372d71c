// The twin standing on the ground under a stiff joint PD (torque level, no Coulomb friction so
// that the applied torques alone hold it): once at rest, its joint torques are compared with the
// host's static map tau = -J^T w (common/biped.hpp, built from gait.toml's lengths) fed with the
// twin's own foot wrenches; the difference is the legs' own weight (massless legs in the host's
// model) and the lateral ankle moment model 3 drops. The feet's total force must equal the
// weight.
#include <mujoco/mujoco.h>

#include <cmath>
#include <fstream>

#include "plantar/common/biped.hpp"
#include "plantar/sim/twin/twin_plant.hpp"
#include "twin_checks.hpp"

namespace plantar::twin_experiment {
namespace tw = plantar::sim::twin;

nlohmann::json check_standing(const fs::path& out, nlohmann::json& contact_sum) {
  double body_height_m = 0;
  const plantar::Leg4Geometry<double> g =
      tw::load_gait_leg_geometry(tw::default_gait_config_path(), &body_height_m);
  const plantar::BipedLegs<double> legs(g);
  tw::TwinConfig c = tw::load_twin_config(tw::default_twin_config_path());
  c.joint_coulomb = false;
  tw::TwinPlant plant(c);
  // gait.toml's stance: B at com_height_m, feet under the hips: the knee bend that makes the
  // hip-to-ankle distance body height - h (law of cosines).
  const double reach = body_height_m - g.hip_height_m;
  const double knee =
      std::acos((reach * reach - g.l2_m * g.l2_m - g.l3_m * g.l3_m) / (2 * g.l2_m * g.l3_m));
  plant.reset_standing(knee);
  const tw::JointArray q_ref = plant.truth().q_rad;
  const double kp = 2000.0, kd = 100.0;  // N m/rad, N m s/rad: chosen, settles in < 1 s
  std::ofstream trace(out / "contact_sum.csv");
  trace << "t_s,force_sum_z_N,weight_N\n";
  const double weight = plant.total_mass_kg() * c.gravity_mps2;
  const int steps = static_cast<int>(std::lround(3.0 / plant.timestep_s()));
  for (int k = 0; k < steps; ++k) {
    const tw::TwinTruth& t = plant.truth();
    tw::JointArray tau{};
    for (std::size_t i = 0; i < tw::kJoints; ++i) {
      tau[i] = kp * (q_ref[i] - t.q_rad[i]) - kd * t.qd_radps[i];
    }
    plant.set_joint_torques_Nm(tau);
    plant.step();
    trace << plant.time_s() << ','
          << plant.truth().feet[0].force_world_N.z() + plant.truth().feet[1].force_world_N.z()
          << ',' << weight << '\n';
  }
  const tw::TwinTruth& t = plant.truth();
  double max_qd = 0;
  for (double v : t.qd_radps) {
    max_qd = std::max(max_qd, std::abs(v));
  }

  const Eigen::Matrix3d r = t.base_quat_world.toRotationMatrix();
  std::ofstream csv(out / "standing_torques.csv");
  csv << "joint,twin_Nm,host_Nm,difference_Nm\n";
  double worst = 0, lateral_moment = 0;
  nlohmann::json joints = nlohmann::json::array();
  for (int s = 0; s < 2; ++s) {
    const auto side = s == 0 ? plantar::LegSide::kLeft : plantar::LegSide::kRight;
    const tw::FootTruth& f = t.feet[static_cast<std::size_t>(s)];
    Eigen::Vector4d q;
    for (int k = 0; k < 4; ++k) {
      q(k) = t.q_rad[tw::joint_index(s, k)];
    }
    const Eigen::Vector3d m_body =
        r.transpose() * (f.cop_world_m - f.ankle_world_m).cross(f.force_world_N);
    const Eigen::Vector3d axis = legs.ankle_axis(side, q);
    plantar::AnkleWrench<double> w;
    w.force_N = r.transpose() * f.force_world_N;
    w.ankle_moment_Nm = m_body.dot(axis);
    lateral_moment = std::max(lateral_moment, (m_body - w.ankle_moment_Nm * axis).norm());
    const Eigen::Vector4d host = legs.stance_torques(side, q, w);
    for (int k = 0; k < 4; ++k) {
      const std::size_t i = tw::joint_index(s, k);
      const double diff = t.tau_applied_Nm[i] - host(k);
      worst = std::max(worst, std::abs(diff));
      csv << tw::kJointNames[i] << ',' << t.tau_applied_Nm[i] << ',' << host(k) << ',' << diff
          << '\n';
      joints.push_back({{"joint", tw::kJointNames[i]},
                        {"twin_Nm", t.tau_applied_Nm[i]},
                        {"host_Nm", host(k)},
                        {"difference_Nm", diff}});
    }
  }
  // Bar: the difference cannot exceed the moment of one leg's own weight over its length.
  const mjModel* m = plant.model();
  double leg_kg = 0;
  for (int b = 2; b < m->nbody; ++b) {
    leg_kg += m->body_mass[b];
  }
  leg_kg /= 2;
  const double bound = leg_kg * c.gravity_mps2 * (g.l2_m + g.l3_m);
  nlohmann::json j =
      bar_entry(worst, bound, "N m", "standing_torques.png",
                "max |tau_twin - tau_host| at rest in gait.toml's stance, tau_host = "
                "-J^T w with the twin's foot wrenches; bar: one leg's weight times "
                "its length (the host's legs are massless)");
  j["joints"] = joints;
  j["knee_bend_rad"] = knee;
  j["max_joint_speed_at_rest_radps"] = max_qd;
  j["lateral_ankle_moment_dropped_Nm"] = lateral_moment;
  j["leg_mass_kg"] = leg_kg;

  const Eigen::Vector3d sum = t.feet[0].force_world_N + t.feet[1].force_world_N;
  const double err = (sum - Eigen::Vector3d(0, 0, weight)).norm() / weight;
  contact_sum = bar_entry(err, 1e-3, "1 (relative)", "contact_sum.png",
                          "|sum of the feet's ground forces - m g e_z| / m g at rest");
  contact_sum["force_sum_N"] = {sum.x(), sum.y(), sum.z()};
  contact_sum["weight_N"] = weight;
  contact_sum["com_height_m"] = t.com_world_m.z();
  contact_sum["sink_m"] = -std::min(t.feet[0].ankle_world_m.z(), t.feet[1].ankle_world_m.z());
  return j;
}

}  // namespace plantar::twin_experiment
