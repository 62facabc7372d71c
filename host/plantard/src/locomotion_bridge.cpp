#include "plantar/plantard/locomotion_bridge.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace plantar::plantard {

LocomotionBridge::LocomotionBridge(const LocomotionSchedule& schedule, const std::vector<NodeConfig>& nodes,
                                   double tick_period_s)
    : schedule_(schedule), tick_period_s_(tick_period_s) {
  for (int j = 0; j < locomotion::kJoints; ++j) {
    for (const NodeConfig& n : nodes) {
      if (n.kind == NodeKind::kMotorDriver && n.joint == schedule.joints[j]) limits_[j] = n.limits;
    }
  }
  gait::GaitFile g = *schedule.loaded;
  if (schedule.steps > 0) g.gait.steps = schedule.steps;
  if (schedule.mpc_state_weights) {
    for (int k = 0; k < 12; ++k) g.mpc.state_weights(k) = (*schedule.mpc_state_weights)[k];
  }
  plan_ = std::make_unique<gait::GaitPlan>(g.gait, g.robot, g.control_period_s);
  gait::ControllerParams c;
  c.swing = g.swing;
  c.vmc = g.vmc;
  c.mpc = g.mpc;
  estimation::FloatingBaseKfParams kf;
  kf.leg = g.robot.leg;
  kf.gravity_mps2 = g.robot.gravity_mps2;
  locomotion::LocomotionParams p;
  p.mode = schedule.mode == "vmc" ? gait::StanceMode::kVmc : gait::StanceMode::kMpc;
  stack_ = std::make_unique<locomotion::WalkingStack>(*plan_, c, kf, p);
}

bool LocomotionBridge::is_trunk_imu(const std::string& bus, const can::Frame& f) const {
  return bus == schedule_.trunk_imu_bus &&
         f.id == (can::TrunkImu::kInfo.base_id | static_cast<std::uint32_t>(schedule_.trunk_imu_node));
}

void LocomotionBridge::on_trunk_imu(const can::Frame& f, std::int64_t now_ns) {
  can::TrunkImu m{};
  if (!can::decode(f, m).ok()) {  // CRC or a value out of its range
    ++counters_.imu_frames_refused;
    return;
  }
  ++counters_.imu_frames;
  gyro_ = Eigen::Vector3d(m.gyro_x_rad_s, m.gyro_y_rad_s, m.gyro_z_rad_s);
  accel_ = Eigen::Vector3d(m.accel_x_mps2, m.accel_y_mps2, m.accel_z_mps2);
  imu_ns_ = now_ns;
}

locomotion::LocomotionInput LocomotionBridge::input(
    std::int64_t now_ns, const std::array<LocomotionJointSample, locomotion::kJoints>& j) const {
  locomotion::LocomotionInput in;
  in.t_s = static_cast<double>(now_ns) * 1e-9;
  in.gyro_body_rad_s = gyro_.value_or(Eigen::Vector3d::Zero());
  in.accel_body_mps2 = accel_.value_or(Eigen::Vector3d::Zero());
  for (int k = 0; k < locomotion::kJoints; ++k) {
    in.q_rad[k] = j[k].position_rad + schedule_.joint_offsets_rad[k];
    in.qd_rad_s[k] = j[k].velocity_rad_s;
  }
  return in;
}

bool LocomotionBridge::tick(std::int64_t now_ns,
                            const std::array<LocomotionJointSample, locomotion::kJoints>& joints) {
  const bool imu_fresh = gyro_.has_value() &&
                         static_cast<double>(now_ns - imu_ns_) * 1e-9 <= schedule_.trunk_imu_timeout_s;
  const bool all_enabled =
      std::all_of(joints.begin(), joints.end(), [](const LocomotionJointSample& s) { return s.enabled; });
  if (!started_) {
    if (!imu_fresh || !all_enabled) return false;
    const locomotion::LocomotionInput in = input(now_ns, joints);
    started_ = stack_->start(in, in.q_rad);  // stand where the drives hold the robot
    if (!started_) return false;
  } else {
    const auto t0 = std::chrono::steady_clock::now();
    const locomotion::LocomotionInput in = input(now_ns, joints);
    if (!imu_fresh) {
      stack_->go_safe("trunk IMU lost");
    } else if (!all_enabled) {
      stack_->go_safe("a drive was lost or disabled");
    }
    stack_->step(in);
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    counters_.step_us_max = std::max(counters_.step_us_max, us);
    if (us > tick_period_s_ * 1e6) ++counters_.deadline_misses;
    ++counters_.steps;
  }
  convert_targets(stack_->output());
  counters_.phase = locomotion::to_string(stack_->output().phase);
  counters_.safe_reason = stack_->output().safe_reason;
  return true;
}

void LocomotionBridge::convert_targets(const locomotion::LocomotionOutput& out) {
  for (int k = 0; k < locomotion::kJoints; ++k) {
    const locomotion::JointImpedance& c = out.joints[k];
    double q = c.q_ref_rad - schedule_.joint_offsets_rad[k];
    const double lo = limits_[k].position_min_rad, hi = limits_[k].position_max_rad;
    if (c.kp_Nm_per_rad > 0 && (q < lo || q > hi)) {
      q = std::clamp(q, lo, hi);
      ++counters_.targets_clamped;
    }
    targets_[k] = can::JointImpedanceTarget{q, c.qd_ref_rad_s, c.tau_ff_Nm, c.kp_Nm_per_rad, c.kd_Nms_per_rad};
  }
}

}  // namespace plantar::plantard
