#include "plantar/locomotion/walking_stack.hpp"

#include <algorithm>
#include <cmath>

#include "plantar/common/rotations.hpp"

namespace plantar::locomotion {
namespace {

constexpr std::array<LegSide, 2> kSides{LegSide::kLeft, LegSide::kRight};

bool finite(const LocomotionInput& in) {
  bool ok = std::isfinite(in.t_s) && in.gyro_body_rad_s.allFinite() && in.accel_body_mps2.allFinite();
  for (int j = 0; j < kJoints; ++j) ok = ok && std::isfinite(in.q_rad[j]) && std::isfinite(in.qd_rad_s[j]);
  return ok;
}

Eigen::Vector4d leg_of(const std::array<double, kJoints>& a, int leg) {
  return Eigen::Vector4d(a[4 * leg], a[4 * leg + 1], a[4 * leg + 2], a[4 * leg + 3]);
}

estimation::FloatingBaseInput estimator_input(const LocomotionInput& in, const std::array<bool, 2>& contact) {
  estimation::FloatingBaseInput e;
  e.t_s = in.t_s;
  e.gyro_body_rad_s = in.gyro_body_rad_s;
  e.accel_body_mps2 = in.accel_body_mps2;
  for (int leg = 0; leg < 2; ++leg) {
    e.q_rad[leg] = leg_of(in.q_rad, leg);
    e.qd_rad_s[leg] = leg_of(in.qd_rad_s, leg);
  }
  e.contact = contact;
  return e;
}

}  // namespace

const char* to_string(LocomotionPhase p) {
  switch (p) {
    case LocomotionPhase::kIdle: return "idle";
    case LocomotionPhase::kStand: return "stand";
    case LocomotionPhase::kWalk: return "walk";
    case LocomotionPhase::kDone: return "done";
    case LocomotionPhase::kSafe: return "safe";
  }
  return "?";
}

WalkingStack::WalkingStack(const gait::GaitPlan& plan, const gait::ControllerParams& controller,
                           const estimation::FloatingBaseKfParams& estimator,
                           const LocomotionParams& params)
    : plan_(plan),
      params_(params),
      kf_(estimator),
      controller_(plan, [&] {
        gait::ControllerParams c = controller;
        c.mode = params.mode;
        return c;
      }()),
      legs_(plan.robot().leg) {}

bool WalkingStack::start(const LocomotionInput& in, const std::array<double, kJoints>& q_stand_rad) {
  bool stand_ok = true;
  for (double q : q_stand_rad) stand_ok = stand_ok && std::isfinite(q);
  if (!finite(in) || !stand_ok || !kf_.initialise(estimator_input(in, {true, true}))) {
    go_safe("non-finite input at start");
    return false;
  }
  q_stand_ = q_stand_rad;
  start_s_ = in.t_s;
  last_t_s_ = in.t_s;
  out_.phase = LocomotionPhase::kStand;
  out_.safe_reason.clear();
  hold_posture();
  return true;
}

void WalkingStack::go_safe(const std::string& reason) {
  if (out_.phase != LocomotionPhase::kSafe) out_.safe_reason = reason;
  out_.phase = LocomotionPhase::kSafe;
  for (JointImpedance& j : out_.joints) j = JointImpedance{0, 0, 0, 0, params_.safe_kd_Nms_per_rad};
}

void WalkingStack::hold_posture() {
  for (int j = 0; j < kJoints; ++j) {
    out_.joints[j] = JointImpedance{q_stand_[j], 0, 0, params_.stand_kp_Nm_per_rad,
                                    params_.stand_kd_Nms_per_rad};
  }
}

// The controller's contact: the plan one tick late (it lifts a foot on the first tick of the
// planned swing only while the foot still reads as in contact, controller.hpp). The estimator's
// (`loaded`): planned and, where the feet's loads are measured, carrying weight: a foot that
// lands late must not be taken as fixed to the ground.
std::array<bool, 2> WalkingStack::contact(const LocomotionInput& in, double plan_t_s,
                                          std::array<bool, 2>& loaded) const {
  std::array<bool, 2> c{};
  for (const LegSide side : kSides) {
    const auto s = static_cast<std::size_t>(leg_index(side));
    c[s] = plan_.stance(side, plan_t_s - 1e-3) != nullptr;
    loaded[s] = c[s] && (!in.foot_force_valid || in.foot_force_N[s] > params_.contact_force_N);
  }
  return c;
}

const LocomotionOutput& WalkingStack::step(const LocomotionInput& in,
                                            const estimation::FloatingBaseEstimate* state_override) {
  if (out_.phase == LocomotionPhase::kIdle || out_.phase == LocomotionPhase::kSafe) return out_;
  if (!finite(in)) {
    go_safe("non-finite input");
    return out_;
  }
  const double plan_t = in.t_s - start_s_ - params_.stand_s;
  out_.plan_time_s = plan_t;
  std::array<bool, 2> loaded{true, true};
  out_.contact = plan_t < 0 ? std::array<bool, 2>{true, true} : contact(in, plan_t, loaded);
  if (!kf_.update(estimator_input(in, loaded)) || !kf_.estimate().valid) {
    go_safe("estimator refused its input");
    return out_;
  }
  out_.estimate = state_override != nullptr ? *state_override : kf_.estimate();
  const Eigen::Matrix3d& r = out_.estimate.rotation;
  const double tilt = std::acos(std::clamp(r(2, 2), -1.0, 1.0));
  if (tilt > params_.fall_tilt_rad) {
    go_safe("trunk tilt beyond fall_tilt_rad");
    return out_;
  }
  if (plan_t < 0) {
    out_.phase = LocomotionPhase::kStand;
    hold_posture();  // rigid and still: the estimator calibrates the trunk gyro's bias
  } else if (plan_t > plan_.duration_s()) {
    out_.phase = LocomotionPhase::kDone;
    walk(in);  // keep balancing on both feet after the plan ends
  } else {
    out_.phase = LocomotionPhase::kWalk;
    walk(in);
  }
  for (const JointImpedance& j : out_.joints) {  // nothing non-finite reaches a drive
    if (!std::isfinite(j.q_ref_rad) || !std::isfinite(j.qd_ref_rad_s) || !std::isfinite(j.tau_ff_Nm)) {
      go_safe("non-finite controller output");
      break;
    }
  }
  last_t_s_ = in.t_s;
  return out_;
}

void WalkingStack::walk(const LocomotionInput& in) {
  const estimation::FloatingBaseEstimate& e = out_.estimate;
  gait::RobotMeasurement m;
  m.t_s = std::clamp(out_.plan_time_s, 0.0, plan_.duration_s());
  m.com_m = e.position_m;
  m.com_velocity_mps = e.velocity_mps;
  m.rotation = e.rotation;
  m.omega_world_rad_s = e.omega_world_rad_s;
  for (int leg = 0; leg < 2; ++leg) {
    m.q_rad[leg] = leg_of(in.q_rad, leg);
    m.qd_rad_s[leg] = leg_of(in.qd_rad_s, leg);
    m.contact[leg] = out_.contact[leg];
    m.foot_m[leg] = e.position_m + e.rotation * legs_.foot_position(kSides[leg], m.q_rad[leg]);
  }
  out_.control = controller_.step(m);
  const gait::ControlCommand& c = out_.control;
  const double dt = std::max(in.t_s - last_t_s_, 1e-4);
  const int n_stance = static_cast<int>(c.stance[0]) + static_cast<int>(c.stance[1]);
  const Eigen::Vector3d omega_body = e.rotation.transpose() * e.omega_world_rad_s;
  const double roll = rpy_from_rotation(e.rotation).roll_rad;
  const Eigen::Vector3d roll_moment_body =
      n_stance == 0 ? Eigen::Vector3d::Zero()
                    : Eigen::Vector3d(-(params_.stance_roll_kp_Nm_per_rad * roll +
                                        params_.stance_roll_kd_Nms_per_rad * omega_body.x()) /
                                          n_stance,
                                      0, 0);
  for (int leg = 0; leg < 2; ++leg) {
    const auto s = static_cast<std::size_t>(leg);
    if (c.stance[s] || !c.tau_Nm[s].allFinite()) {
      swing_prev_valid_[s] = false;
      const Eigen::Vector4d roll_tau =
          c.stance[s] ? Eigen::Vector4d(-legs_.jacobian(kSides[leg], m.q_rad[s]).bottomRows<3>().transpose() *
                                        roll_moment_body)
                      : Eigen::Vector4d::Zero();
      for (int j = 0; j < 4; ++j) {
        out_.joints[4 * leg + j] = JointImpedance{m.q_rad[s](j), 0, c.tau_Nm[s](j) + roll_tau(j), 0,
                                                  params_.stance_kd_Nms_per_rad};
      }
      continue;
    }
    // Swing: the controller's target (on the Bezier, reachable) through IK.
    const Eigen::Vector3d target_b = e.rotation.transpose() * (c.swing_target_m[s] - e.position_m);
    const Leg4AnalyticIk<double> ik = legs_.ik(kSides[leg], target_b, KneeBranch::kPositive);
    Eigen::Vector4d q_ref = ik.q_rad;
    q_ref(3) = -q_ref(1) - q_ref(2);  // sole parallel to the trunk's x-y plane
    const Eigen::Vector4d qd_ref =
        swing_prev_valid_[s] ? Eigen::Vector4d((q_ref - swing_q_prev_[s]) / dt) : Eigen::Vector4d::Zero();
    swing_q_prev_[s] = q_ref;
    swing_prev_valid_[s] = true;
    for (int j = 0; j < 4; ++j) {
      out_.joints[4 * leg + j] = JointImpedance{
          q_ref(j), qd_ref(j), params_.swing_cartesian_feedforward ? c.tau_Nm[s](j) : 0.0,
          params_.swing_kp_Nm_per_rad, params_.swing_kd_Nms_per_rad};
    }
  }
}

}  // namespace plantar::locomotion
