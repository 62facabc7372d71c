// The walking stack (host/locomotion: estimator + controller, impedance commands) closed around
// the MuJoCo twin in process, with ideal drives: each MuJoCo step applies the drive's law
// tau = kp (q_ref - q) + kd (qd_ref - qd) + tau_ff to the latest command, clamped to the drive's
// torque limit (counted). The twin's multibody model, contact and IMU noise are independent of
// the controller's single-rigid-body model and the estimator's kinematics-only model.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <vector>

#include "plantar/common/rotations.hpp"
#include "plantar/locomotion/walking_stack.hpp"
#include "plantar/sim/twin/twin_plant.hpp"

namespace plantar::test {

struct TwinWalkOptions {
  double control_period_s = 0.001;
  double knee_bend_rad = 1.18;       // the stance at which B is at gait.toml's COM height
  double torque_limit_Nm = 360;      // DESIGN.md §6: 20 A phase current
  double extra_time_s = 1.0;         // after the plan's end
  Eigen::Vector3d push_force_N = Eigen::Vector3d::Zero();
  double push_start_s = -1;          // plan time; < 0: no push
  double push_duration_s = 0.1;
  double fall_height_m = 0.6;        // B below this: fallen
  bool truth_state = false;          // controller on the twin's truth instead of the estimate
  bool foot_forces = true;           // the feet's vertical loads (as the SoftFoot estimator gives)
};

struct TwinWalkSample {
  double t_s = 0, plan_t_s = 0;
  Eigen::Vector3d base_m, base_est_m, vel_mps, vel_est_mps, com_ref_m;
  double roll_rad = 0, pitch_rad = 0, roll_est_rad = 0, pitch_est_rad = 0;
  std::array<Eigen::Vector3d, 2> force_N;
  std::array<bool, 2> contact{};
  std::array<double, sim::twin::kJoints> tau_Nm{};
  locomotion::LocomotionPhase phase = locomotion::LocomotionPhase::kIdle;
};

struct TwinWalkRun {
  std::vector<TwinWalkSample> samples;
  bool fallen = false;
  double fall_time_s = -1;
  std::string safe_reason;
  long torque_clamps = 0;
  double roll_max_deg = 0, pitch_max_deg = 0;
  double velocity_rmse_mps = 0, height_error_rms_m = 0, orientation_error_rms_deg = 0;
  double distance_m = 0, drift_m = 0;
  double cruise_speed_mps = 0;  // trunk x advance from the first lift-off to the last touch-down
  double mean_step_us = 0, max_step_us = 0;
};

inline locomotion::LocomotionInput twin_input(sim::twin::TwinPlant& plant) {
  locomotion::LocomotionInput in;
  const sim::twin::TwinTruth& t = plant.truth();
  const sim::twin::ImuSample imu = plant.trunk_imu();
  in.t_s = t.t_s;
  in.gyro_body_rad_s = imu.gyro_body_radps;
  in.accel_body_mps2 = imu.accel_body_mps2;
  in.q_rad = t.q_rad;
  in.qd_rad_s = t.qd_radps;
  return in;
}

inline void roll_pitch(const Eigen::Matrix3d& r, double& roll, double& pitch) {
  const RollPitchYaw<double> rpy = rpy_from_rotation(r);
  roll = rpy.roll_rad;
  pitch = rpy.pitch_rad;
}

inline TwinWalkRun run_twin_walk(sim::twin::TwinPlant& plant, locomotion::WalkingStack& stack,
                                 const gait::GaitPlan& plan, const TwinWalkOptions& o,
                                 const std::function<void(const TwinWalkSample&)>& progress = {}) {
  TwinWalkRun run;
  plant.reset_standing(o.knee_bend_rad);
  const locomotion::LocomotionInput first = twin_input(plant);
  stack.start(first, first.q_rad);
  const double stand_s = stack.params().stand_s;
  const double end_s = stand_s + plan.duration_s() + o.extra_time_s;
  const int substeps = std::max(1, static_cast<int>(std::lround(o.control_period_s / plant.timestep_s())));
  bool pushed = false;
  double sum_v2 = 0, sum_h2 = 0, sum_o2 = 0;
  long n_err = 0;
  const Eigen::Vector3d start_base = plant.truth().base_pos_world_m;
  const Eigen::Vector3d start_est = stack.estimator().estimate().position_m;
  while (plant.time_s() < end_s) {
    locomotion::LocomotionInput in = twin_input(plant);
    if (o.foot_forces) {
      for (int f = 0; f < 2; ++f) in.foot_force_N[f] = plant.truth().feet[f].force_world_N.z();
      in.foot_force_valid = true;
    }
    const auto t0 = std::chrono::steady_clock::now();
    estimation::FloatingBaseEstimate truth_state;
    {
      const sim::twin::TwinTruth& t = plant.truth();
      truth_state.t_s = t.t_s;
      truth_state.rotation = t.base_quat_world.toRotationMatrix();
      truth_state.position_m = t.base_pos_world_m - start_base + start_est;
      truth_state.velocity_mps = t.base_vel_world_mps;
      truth_state.omega_world_rad_s = truth_state.rotation * t.base_omega_body_radps;
      truth_state.valid = true;
    }
    const locomotion::LocomotionOutput& out = stack.step(in, o.truth_state ? &truth_state : nullptr);
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    run.mean_step_us += us;
    run.max_step_us = std::max(run.max_step_us, us);
    if (!pushed && o.push_start_s >= 0 && out.plan_time_s >= o.push_start_s) {
      plant.apply_push_world_N(o.push_force_N, o.push_duration_s);
      pushed = true;
    }
    const sim::twin::TwinTruth& truth = plant.truth();
    TwinWalkSample s;
    for (int k = 0; k < substeps; ++k) {
      const sim::twin::TwinTruth& t = plant.truth();
      sim::twin::JointArray tau{};
      for (int j = 0; j < sim::twin::kJoints; ++j) {
        double v = locomotion::impedance_torque_Nm(out.joints[j], t.q_rad[j], t.qd_radps[j]);
        if (std::abs(v) > o.torque_limit_Nm) {
          v = std::copysign(o.torque_limit_Nm, v);
          ++run.torque_clamps;
        }
        tau[j] = v;
      }
      plant.set_joint_torques_Nm(tau);
      s.tau_Nm = tau;
      plant.step();
    }
    s.t_s = truth.t_s;
    s.plan_t_s = out.plan_time_s;
    s.base_m = truth.base_pos_world_m;
    s.vel_mps = truth.base_vel_world_mps;
    const estimation::FloatingBaseEstimate& kf = stack.estimator().estimate();  // the KF's own
    s.base_est_m = kf.position_m - start_est + start_base;
    s.vel_est_mps = kf.velocity_mps;
    s.com_ref_m = out.control.reference.position_m;
    roll_pitch(truth.base_quat_world.toRotationMatrix(), s.roll_rad, s.pitch_rad);
    roll_pitch(kf.rotation, s.roll_est_rad, s.pitch_est_rad);
    for (int f = 0; f < 2; ++f) s.force_N[f] = truth.feet[f].force_world_N;
    s.contact = out.contact;
    s.phase = out.phase;
    run.samples.push_back(s);
    if (progress) progress(s);
    if (out.phase == locomotion::LocomotionPhase::kWalk || out.phase == locomotion::LocomotionPhase::kDone) {
      run.roll_max_deg = std::max(run.roll_max_deg, std::abs(s.roll_rad) * 180 / M_PI);
      run.pitch_max_deg = std::max(run.pitch_max_deg, std::abs(s.pitch_rad) * 180 / M_PI);
      sum_v2 += (s.vel_est_mps - s.vel_mps).squaredNorm();
      sum_h2 += std::pow(s.base_est_m.z() - s.base_m.z(), 2);
      const Eigen::Matrix3d dr = kf.rotation.transpose() * truth.base_quat_world.toRotationMatrix();
      // roll/pitch error only: yaw is unobservable without a magnetometer
      double er, ep;
      roll_pitch(dr, er, ep);
      sum_o2 += er * er + ep * ep;
      ++n_err;
    }
    if (truth.base_pos_world_m.z() < o.fall_height_m || out.phase == locomotion::LocomotionPhase::kSafe) {
      run.fallen = true;
      run.fall_time_s = truth.t_s;
      run.safe_reason = out.safe_reason;
      break;
    }
  }
  if (n_err > 0) {
    run.velocity_rmse_mps = std::sqrt(sum_v2 / n_err);
    run.height_error_rms_m = std::sqrt(sum_h2 / n_err);
    run.orientation_error_rms_deg = std::sqrt(sum_o2 / n_err) * 180 / M_PI;
  }
  if (!run.samples.empty()) {
    run.mean_step_us /= run.samples.size();
    const TwinWalkSample& last = run.samples.back();
    run.distance_m = (last.base_m - start_base).head<2>().norm();
    run.drift_m = (last.base_est_m - last.base_m).head<2>().norm();
    const TwinWalkSample* a = nullptr;
    const TwinWalkSample* b = nullptr;
    for (const TwinWalkSample& s : run.samples) {
      if (a == nullptr && s.plan_t_s >= plan.walk_start_s()) a = &s;
      if (s.plan_t_s <= plan.walk_end_s()) b = &s;
    }
    if (a != nullptr && b != nullptr && b->t_s > a->t_s) {
      run.cruise_speed_mps = (b->base_m.x() - a->base_m.x()) / (b->t_s - a->t_s);
    }
  }
  return run;
}

}  // namespace plantar::test
