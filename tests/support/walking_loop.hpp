// The closed loop of the walking experiment and its tests: the SUNDIALS walking body
// (sim/walking_body_plant.hpp) under the walking controller (host/gait) at the control period,
// with an optional push, stopped when the robot falls.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <vector>

#include "gait_config.hpp"
#include "plantar/common/rotations.hpp"
#include "plantar/gait/controller.hpp"
#include "plantar/gait/plan.hpp"
#include "plantar/sim/walking_body_plant.hpp"

namespace plantar::test {

struct Push {
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();
  double start_s = 0;
  double duration_s = 0;
  bool active(double t) const { return t >= start_s && t < start_s + duration_s; }
};

struct WalkSample {
  double t_s = 0;
  Eigen::Vector3d com_m, com_ref_m, velocity_mps;
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
  std::array<Eigen::Vector3d, 2> force_N;   // what the ground gave (world)
  std::array<Eigen::Vector3d, 2> wanted_N;  // what the controller asked
  std::array<Eigen::Vector3d, 2> foot_m;
  std::array<bool, 2> stance{false, false};
  std::array<bool, 2> limited{false, false};  // the ground cut the wrench (slip, tip, unload)
  gait::MpcStatus mpc = gait::MpcStatus::kNoStance;
  gait::GaitPhase phase = gait::GaitPhase::kInitialDoubleSupport;
  double control_us = 0;
};

struct WalkRun {
  std::vector<WalkSample> samples;
  std::vector<sim::TouchdownEvent> touchdowns;
  bool fallen = false;
  double fall_time_s = 0;
  int fallbacks = 0;        // MPC steps that held the last feasible forces
  int limited_steps = 0;    // control steps where the ground cut a stance wrench
  double max_tilt_deg = 0;  // angle between body z and world z
  double roll_max_deg = 0, pitch_max_deg = 0;
  double com_rmse_m = 0;  // |COM - reference| over the walk (initial posture to the end)
  double speed_mps = 0;   // cruise: COM advance from the 2nd to the (n-1)th lift-off / time
  double mean_control_us = 0, max_control_us = 0;
};

inline gait::RobotMeasurement measure(const sim::WalkingBodyPlant& plant) {
  gait::RobotMeasurement m;
  const sim::WalkingBodyState s = plant.state();
  m.t_s = plant.time_s();
  m.com_m = s.com_m;
  m.com_velocity_mps = s.com_velocity_mps;
  m.rotation = s.orientation.toRotationMatrix();
  m.omega_world_rad_s = m.rotation * s.omega_body_rad_s;
  for (const LegSide side : {LegSide::kLeft, LegSide::kRight}) {
    const auto i = static_cast<std::size_t>(side);
    m.q_rad[i] = plant.q(side);
    m.qd_rad_s[i] = plant.qd(side);
    m.contact[i] = plant.in_stance(side);
    m.foot_m[i] = plant.foot_position_m(side);
  }
  return m;
}

// The plant standing on the plan's first two footsteps with the COM at the reference.
inline sim::WalkingBodyState initial_state(const gait::GaitPlan& plan) {
  sim::WalkingBodyState s;
  s.com_m = plan.com(0.0).position_m;
  return s;
}

inline std::array<Eigen::Vector3d, 2> initial_feet(const gait::GaitPlan& plan) {
  std::array<Eigen::Vector3d, 2> feet;
  for (const auto& f : {plan.footsteps()[0], plan.footsteps()[1]}) {
    feet[static_cast<std::size_t>(f.side)] = {f.xy_m.x(), f.xy_m.y(), 0.0};
  }
  return feet;
}

inline WalkRun run_walk(const GaitConfig& config, gait::StanceMode mode, const Push& push,
                        double extra_time_s = 0.0) {
  using Clock = std::chrono::steady_clock;
  const gait::GaitPlan plan(config.gait, config.robot, config.control_period_s);
  gait::ControllerParams cp = config.controller;
  cp.mode = mode;
  gait::WalkingController controller(plan, cp);
  sim::WalkingBodyPlant plant(config.body, initial_state(plan), initial_feet(plan));
  WalkRun run;
  const double dt = config.control_period_s;
  const double end = plan.duration_s() + extra_time_s;
  double err2 = 0, control_sum = 0;
  double x_start = 0, x_end = 0;
  const double period = config.gait.single_support_s + config.gait.double_support_s;
  const double cruise_start = plan.walk_start_s() + period;
  const double cruise_end = plan.walk_start_s() + (config.gait.steps - 2) * period;
  const double fall_tilt = config.experiment.fall_tilt_deg * std::numbers::pi / 180.0;
  while (plant.time_s() < end - 0.5 * dt) {
    const gait::RobotMeasurement m = measure(plant);
    const auto t0 = Clock::now();
    const gait::ControlCommand cmd = controller.step(m);
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    for (const LegSide side : {LegSide::kLeft, LegSide::kRight}) {
      if (cmd.lift[static_cast<std::size_t>(side)]) {
        plant.lift(side);
      }
    }
    plant.set_torques(cmd.tau_Nm);
    plant.set_push(push.active(m.t_s) ? push.force_N : Eigen::Vector3d::Zero());
    WalkSample s;
    s.t_s = m.t_s;
    s.com_m = m.com_m;
    s.velocity_mps = m.com_velocity_mps;
    s.com_ref_m = cmd.reference.position_m;
    const RollPitchYaw<double> e = rpy_from_rotation(m.rotation);
    s.roll_rad = e.roll_rad;
    s.pitch_rad = e.pitch_rad;
    s.yaw_rad = e.yaw_rad;
    for (const LegSide side : {LegSide::kLeft, LegSide::kRight}) {
      const auto i = static_cast<std::size_t>(side);
      const sim::FootContactReport c = plant.contact_report(side);
      s.force_N[i] = c.wrench_world.force_N;
      s.wanted_N[i] = cmd.wrench_world[i].force_N;
      s.foot_m[i] = m.foot_m[i];
      s.stance[i] = c.stance;
      s.limited[i] = c.stance && (c.slipped || c.tipped || c.unloaded || c.singular);
    }
    s.mpc = cmd.mpc_status;
    s.phase = cmd.phase;
    s.control_us = us;
    run.samples.push_back(s);
    run.fallbacks += gait::is_fallback(cmd.mpc_status) ? 1 : 0;
    run.limited_steps += (s.limited[0] || s.limited[1]) ? 1 : 0;
    control_sum += us;
    run.max_control_us = std::max(run.max_control_us, us);
    err2 += (m.com_m - cmd.reference.position_m).squaredNorm();
    const double tilt = std::acos(std::clamp(m.rotation(2, 2), -1.0, 1.0));
    run.max_tilt_deg = std::max(run.max_tilt_deg, tilt * 180.0 / std::numbers::pi);
    run.roll_max_deg = std::max(run.roll_max_deg, std::abs(e.roll_rad) * 180.0 / std::numbers::pi);
    run.pitch_max_deg =
        std::max(run.pitch_max_deg, std::abs(e.pitch_rad) * 180.0 / std::numbers::pi);
    if (m.t_s <= cruise_start) {
      x_start = m.com_m.x();
    }
    if (m.t_s <= cruise_end) {
      x_end = m.com_m.x();
    }
    if (tilt > fall_tilt || m.com_m.z() < config.experiment.fall_height_m) {
      run.fallen = true;
      run.fall_time_s = m.t_s;
      break;
    }
    plant.advance(dt);
  }
  const double n = static_cast<double>(std::max<std::size_t>(run.samples.size(), 1));
  run.com_rmse_m = std::sqrt(err2 / n);
  run.mean_control_us = control_sum / n;
  run.speed_mps = (x_end - x_start) / (cruise_end - cruise_start);
  run.touchdowns = plant.touchdowns();
  return run;
}

}  // namespace plantar::test
