// plantard's walking component ([locomotion], issue 25 item 3): the walking stack of
// host/locomotion on the drives' joint states and the trunk IMU's TrunkImu frames, its outputs
// as per-joint impedance targets for the drives' JointCommandGroup (impedance mode).
//
// Owns: the stack, the latest trunk IMU sample, its counters. Touches nothing else: the daemon
// hands it joint states each tick and sends what targets() holds.
// Start: once every joint's drive is operation-enabled with feedback and a trunk IMU sample is
// fresh (until then the daemon's command gate holds the joints in position mode).
// Reactions (documented in host/plantard/README.md): a drive lost or disabled, the trunk IMU
// silent for trunk_imu_timeout_s, or a non-finite estimate put the stack in its safe mode
// (every joint damped, kp 0, tau_ff 0), with the reason on the health topic and in the log.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "plantar/can/joint_command.hpp"
#include "plantar/can/socketcan.hpp"
#include "plantar/gait/plan.hpp"
#include "plantar/locomotion/walking_stack.hpp"
#include "plantar/plantard/config.hpp"

namespace plantar::plantard {

struct LocomotionJointSample {
  double position_rad = 0;  // drive convention
  double velocity_rad_s = 0;
  bool enabled = false;  // alive, operation enabled, feedback received
};

struct LocomotionCounters {
  std::uint64_t steps = 0;
  std::uint64_t deadline_misses = 0;   // a stack step longer than the tick period
  double step_us_max = 0;
  std::uint64_t imu_frames = 0, imu_frames_refused = 0;  // CRC or range
  std::uint64_t targets_clamped = 0;   // q_ref outside the joint's configured limits
  std::string phase = "idle";
  std::string safe_reason;
};

class LocomotionBridge {
 public:
  LocomotionBridge(const LocomotionSchedule& schedule, const std::vector<NodeConfig>& nodes,
                   double tick_period_s);

  bool is_trunk_imu(const std::string& bus, const can::Frame& f) const;
  void on_trunk_imu(const can::Frame& f, std::int64_t now_ns);
  // One tick. Returns true when the drives get targets() this tick (impedance mode).
  bool tick(std::int64_t now_ns, const std::array<LocomotionJointSample, locomotion::kJoints>& joints);

  const std::array<std::string, locomotion::kJoints>& joints() const { return schedule_.joints; }
  // Drive convention, per joint in joints()' order.
  const std::array<can::JointImpedanceTarget, locomotion::kJoints>& targets() const { return targets_; }
  const LocomotionCounters& counters() const { return counters_; }
  const locomotion::LocomotionOutput& output() const { return stack_->output(); }
  bool started() const { return started_; }

 private:
  locomotion::LocomotionInput input(std::int64_t now_ns,
                                    const std::array<LocomotionJointSample, locomotion::kJoints>& j) const;
  void convert_targets(const locomotion::LocomotionOutput& out);

  LocomotionSchedule schedule_;
  double tick_period_s_;
  std::array<JointLimits, locomotion::kJoints> limits_{};
  std::unique_ptr<gait::GaitPlan> plan_;
  std::unique_ptr<locomotion::WalkingStack> stack_;
  std::optional<Eigen::Vector3d> gyro_, accel_;
  std::int64_t imu_ns_ = 0;
  bool started_ = false;
  std::array<can::JointImpedanceTarget, locomotion::kJoints> targets_{};
  LocomotionCounters counters_;
};

}  // namespace plantar::plantard
