// The firmware-in-the-loop coupling (sim/twin/twin_robot.hpp) measured: the robot squats on
// the ground (knees 0.6 -> 0.9 -> 0.6 rad in 2 s, hips and ankles keeping the feet under the
// hips and the soles flat), the eight drives' firmware (PID joint loop at 2 kHz, current loop at
// 20 kHz) tracking it on their PMSM plants. The same run at MuJoCo 0.5 ms (10 PWM periods per
// step, the default) and 1 ms (20) against the finest coupling, MuJoCo at 50 us (one PWM period
// per step); and the ideal-current fidelity against the PMSM one at the default step.
#include <chrono>
#include <cmath>
#include <fstream>
#include <vector>

#include "plantar/sim/twin/twin_robot.hpp"
#include "twin_checks.hpp"

namespace plantar::twin_experiment {
namespace tw = plantar::sim::twin;
namespace md = plantar::motor_driver;

namespace {

constexpr double kDuration_s = 2.0;
constexpr double kThigh_m = 0.4, kShank_m = 0.5;  // only shape the reference

struct Trace {
  std::vector<tw::JointArray> q_rad;  // every ms, host convention
  std::vector<tw::JointArray> tau_Nm;
  std::vector<double> base_z_m;
  double wall_s = 0;
};

// Drive-convention reference at t: knee 0.6 + 0.15 (1 - cos(pi t)), feet under the hips.
std::array<md::JointReference, tw::kJoints> squat(double t) {
  const double w = 3.14159265358979323846;
  const double knee = 0.6 + 0.15 * (1 - std::cos(w * t));
  const double knee_d = 0.15 * w * std::sin(w * t);
  const auto hip_of = [](double k) {
    return std::atan2(-kShank_m * std::sin(k), kThigh_m + kShank_m * std::cos(k));
  };
  const double hip = hip_of(knee);
  const double hip_d = (hip_of(knee + 1e-6) - hip_of(knee - 1e-6)) / 2e-6 * knee_d;
  std::array<md::JointReference, tw::kJoints> r{};
  for (int s = 0; s < 2; ++s) {
    r[tw::joint_index(s, 0)] = {0.0f, 0.0f, 0.0f};
    r[tw::joint_index(s, 1)] = {static_cast<float>(hip), static_cast<float>(hip_d), 0.0f};
    r[tw::joint_index(s, 2)] = {static_cast<float>(knee), static_cast<float>(knee_d), 0.0f};
    r[tw::joint_index(s, 3)] = {static_cast<float>(-hip - knee),
                                static_cast<float>(-hip_d - knee_d), 0.0f};
  }
  return r;
}

Trace run(tw::DriveFidelity fidelity, double timestep_s) {
  tw::TwinRobotConfig c = tw::default_twin_robot_config();
  c.fidelity = fidelity;
  c.plant.timestep_s = timestep_s;
  c.drive.controller = md::JointController::kPid;  // model-free (the U-K model is the test joint's)
  tw::TwinRobot robot(c);
  robot.reset_standing(0.6);
  robot.step_period_1ms();
  robot.enable_all();
  Trace tr;
  const auto start = std::chrono::steady_clock::now();
  const int ms = static_cast<int>(std::lround(kDuration_s * 1e3));
  for (int k = 0; k < ms; ++k) {
    robot.command_all(squat(robot.time_s()));
    robot.step_period_1ms();
    tr.q_rad.push_back(robot.truth().q_rad);
    tr.tau_Nm.push_back(robot.drive_torque_Nm());
    tr.base_z_m.push_back(robot.truth().base_pos_world_m.z());
  }
  tr.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return tr;
}

struct Difference {
  double max_q_rad = 0, max_base_m = 0, rms_tau_Nm = 0;
};

Difference compare(const Trace& a, const Trace& b) {
  Difference d;
  double tau_sq = 0;
  for (std::size_t k = 0; k < a.q_rad.size(); ++k) {
    for (std::size_t i = 0; i < tw::kJoints; ++i) {
      d.max_q_rad = std::max(d.max_q_rad, std::abs(a.q_rad[k][i] - b.q_rad[k][i]));
      tau_sq += std::pow(a.tau_Nm[k][i] - b.tau_Nm[k][i], 2);
    }
    d.max_base_m = std::max(d.max_base_m, std::abs(a.base_z_m[k] - b.base_z_m[k]));
  }
  d.rms_tau_Nm = std::sqrt(tau_sq / static_cast<double>(a.q_rad.size() * tw::kJoints));
  return d;
}

nlohmann::json to_json(const Difference& d) {
  return {{"max_joint_difference_rad", d.max_q_rad},
          {"max_base_height_difference_m", d.max_base_m},
          {"rms_torque_difference_Nm", d.rms_tau_Nm}};
}

}  // namespace

nlohmann::json check_coupling(const fs::path& out) {
  const Trace fine = run(tw::DriveFidelity::kFirmwarePmsm, 50e-6);
  const Trace coarse = run(tw::DriveFidelity::kFirmwarePmsm, 0.5e-3);
  const Trace coarser = run(tw::DriveFidelity::kFirmwarePmsm, 1e-3);
  const Trace ideal = run(tw::DriveFidelity::kIdealCurrent, 0.5e-3);
  std::ofstream csv(out / "coupling.csv");
  csv << "t_s,knee_fine_rad,knee_0p5ms_rad,knee_1ms_rad,knee_ideal_rad,"
         "knee_tau_fine_Nm,knee_tau_0p5ms_Nm,knee_tau_ideal_Nm\n";
  for (std::size_t k = 0; k < fine.q_rad.size(); ++k) {
    csv << static_cast<double>(k + 1) * 1e-3 << ',' << fine.q_rad[k][2] << ',' << coarse.q_rad[k][2]
        << ',' << coarser.q_rad[k][2] << ',' << ideal.q_rad[k][2] << ',' << fine.tau_Nm[k][2] << ','
        << coarse.tau_Nm[k][2] << ',' << ideal.tau_Nm[k][2] << '\n';
  }
  const Difference d05 = compare(coarse, fine);
  nlohmann::json j = bar_entry(d05.max_q_rad, 1e-3, "rad", "coupling.png",
                               "max joint-angle difference over a 2 s squat, firmware on PMSM "
                               "plants, MuJoCo at 0.5 ms (10 PWM periods a step) vs 50 us (1)");
  j["mujoco_0p5ms_vs_50us"] = to_json(d05);
  j["mujoco_1ms_vs_50us"] = to_json(compare(coarser, fine));
  j["ideal_current_vs_pmsm_at_0p5ms"] = to_json(compare(ideal, coarse));
  j["wall_s_for_2s"] = {{"pmsm_50us", fine.wall_s},
                        {"pmsm_0p5ms", coarse.wall_s},
                        {"pmsm_1ms", coarser.wall_s},
                        {"ideal_0p5ms", ideal.wall_s}};
  return j;
}

}  // namespace plantar::twin_experiment
