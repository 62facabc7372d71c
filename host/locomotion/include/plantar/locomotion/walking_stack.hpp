// The walking stack as the daemon runs it (issue 25 item 3): the floating-base estimator on the
// trunk IMU and the joint encoders, seed 003's walking controller (SRB MPC or the VMC baseline)
// on that estimate, and the drives' commands in impedance form (DESIGN.md §9.3):
//   tau = kp (q_ref - q) + kd (qd_ref - qd) + tau_ff, evaluated on the drive.
//
// Which mode each phase uses (seed 003 §4.2):
//   stand     the initial posture held by stiff joint position tracking, no torques, while the
//             estimator calibrates the trunk gyro's bias (the robot must stand still);
//   stance    the MPC's (or VMC's) ground wrench as joint torques tau = -J^T w in tau_ff, with a
//             small kd (damping) and no kp: a stance leg must not fight the wrench it produces;
//   swing     joint position tracking of the IK of the 6th-order Bezier foot curve (q_ref, qd_ref
//             from the IK at t and t + dt), moderate kp, kd, the curve's joint torques in tau_ff;
//   safe      non-finite estimate, a fall (trunk tilt past a limit) or the plan done: every joint
//             in damping only (kp 0, kd safe_kd, tau_ff 0): the drives' own damped stop.
// Contact: the plan's for the controller; for the estimator the plan's gated by the measured foot
// load (SoftFoot pads), where there is one.
// The same object runs in plantard (fed from CAN) and in-process on the twin: one code path.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "plantar/estimation/floating_base_kf.hpp"
#include "plantar/gait/controller.hpp"
#include "plantar/gait/plan.hpp"

namespace plantar::locomotion {

inline constexpr int kJoints = 8;  // L hip roll, L hip pitch, L knee, L ankle, R the same

struct JointImpedance {
  double q_ref_rad = 0;
  double qd_ref_rad_s = 0;
  double tau_ff_Nm = 0;
  double kp_Nm_per_rad = 0;
  double kd_Nms_per_rad = 0;
};

// Torque the drive produces for an impedance command (DESIGN.md §9.3), for simulations with an
// ideal drive; the firmware evaluates the same law.
inline double impedance_torque_Nm(const JointImpedance& c, double q_rad, double qd_rad_s) {
  return c.kp_Nm_per_rad * (c.q_ref_rad - q_rad) + c.kd_Nms_per_rad * (c.qd_ref_rad_s - qd_rad_s) +
         c.tau_ff_Nm;
}

struct LocomotionParams {
  // Stiff and damped (the drive's impedance limits, can_defs/README.md: kp <= 2000, kd <= 100):
  // the robot stands still while the gyro calibrates; the ankles would rock at ~2 Hz otherwise.
  double stand_kp_Nm_per_rad = 2000;
  double stand_kd_Nms_per_rad = 100;
  double stance_kd_Nms_per_rad = 2;
  double swing_kp_Nm_per_rad = 300;
  double swing_kd_Nms_per_rad = 10;
  bool swing_cartesian_feedforward = true;  // the controller's swing torques (J^T F) in tau_ff
  double safe_kd_Nms_per_rad = 20;
  // Trunk roll held through the stance legs: the moment -(kp roll + kd omega_x) about the trunk's
  // x axis, shared by the stance feet, as joint torques -J_ang^T M (the SRB MPC's line feet give
  // no roll moment; the real sole is 0.1 m wide). Off (0) by default: on the twin with ideal
  // drives kp 800, kd 60 (the best of kp {100, 300, 600, 800, 1000} x kd {10, 30, 60, 100}) kept
  // the trunk within +-3.1 deg over 20 steps, but through the firmware drives in lock-step the
  // right knee's drive tripped its overcurrent fault at 12 s (docs/walking_twin.md).
  double stance_roll_kp_Nm_per_rad = 0;
  double stance_roll_kd_Nms_per_rad = 0;
  double contact_force_N = 40;        // a foot carrying more is in contact (when forces are known)
  double fall_tilt_rad = 0.5;         // trunk roll or pitch beyond this: a fall
  double stand_s = 1.0;               // posture held (gyro calibration) before the plan starts
  gait::StanceMode mode = gait::StanceMode::kMpc;
};

struct LocomotionInput {
  double t_s = 0;  // the robot's clock (the simulation's in lock-step)
  Eigen::Vector3d gyro_body_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_body_mps2 = Eigen::Vector3d::Zero();
  std::array<double, kJoints> q_rad{};
  std::array<double, kJoints> qd_rad_s{};
  std::array<double, 2> foot_force_N{};  // vertical load per foot
  bool foot_force_valid = false;
};

enum class LocomotionPhase : std::uint8_t { kIdle, kStand, kWalk, kDone, kSafe };
const char* to_string(LocomotionPhase p);

struct LocomotionOutput {
  std::array<JointImpedance, kJoints> joints{};
  LocomotionPhase phase = LocomotionPhase::kIdle;
  std::string safe_reason;  // why the stack is in kSafe
  estimation::FloatingBaseEstimate estimate;
  gait::ControlCommand control;
  std::array<bool, 2> contact{true, true};
  double plan_time_s = 0;
};

class WalkingStack {
 public:
  // The plan must outlive the stack.
  WalkingStack(const gait::GaitPlan& plan, const gait::ControllerParams& controller,
               const estimation::FloatingBaseKfParams& estimator, const LocomotionParams& params);

  // Start: the estimator initialised from this sample (feet on flat ground), the posture in
  // `q_stand_rad` held for stand_s, then the plan runs. Returns false on non-finite input.
  bool start(const LocomotionInput& in, const std::array<double, kJoints>& q_stand_rad);

  // One control period. `state_override` (tests and experiments only): the controller acts on
  // this state (a simulation's truth) instead of the estimate; the estimator still runs.
  const LocomotionOutput& step(const LocomotionInput& in,
                               const estimation::FloatingBaseEstimate* state_override = nullptr);

  const LocomotionOutput& output() const { return out_; }
  const estimation::FloatingBaseKf& estimator() const { return kf_; }
  const LocomotionParams& params() const { return params_; }
  const gait::WalkingController& controller() const { return controller_; }

  // Into the safe mode (every joint damped) with this reason; it stays there.
  void go_safe(const std::string& reason);

 private:
  void hold_posture();
  void walk(const LocomotionInput& in);
  std::array<bool, 2> contact(const LocomotionInput& in, double plan_t_s, std::array<bool, 2>& loaded) const;

  const gait::GaitPlan& plan_;
  LocomotionParams params_;
  estimation::FloatingBaseKf kf_;
  gait::WalkingController controller_;
  BipedLegs<double> legs_;
  std::array<double, kJoints> q_stand_{};
  double start_s_ = 0;
  std::array<Eigen::Vector4d, 2> swing_q_prev_{Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero()};
  std::array<bool, 2> swing_prev_valid_{false, false};
  double last_t_s_ = 0;
  LocomotionOutput out_;
};

}  // namespace plantar::locomotion
