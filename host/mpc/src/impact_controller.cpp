#include <plantar/mpc/impact_controller.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace plantar::mpc {

namespace {

// The limits the MPC plans with: those the task controller keeps (margin), the accelerations
// further scaled by plan_margin (the bounds are taken constant over the preview, the arm's
// deceleration capacity is not).
JointLimits<double, 7> planning_limits(const JointLimits<double, 7>& limits, double margin,
                                       double plan_margin) {
  JointLimits<double, 7> l = limits;
  l.qd_max_rad_s *= margin;
  l.qdd_max_rad_s2 *= margin * plan_margin;
  l.tau_max_Nm *= margin;
  return l;
}

}  // namespace

bool ContactTracker::update(const Eigen::Vector3d& tool_m, const Eigen::Vector3d& normal,
                            double z_dot_mps, double force_N) {
  bool detected = false;
  if (!in_contact_ && force_N >= threshold_N_) {
    in_contact_ = true;
    contact_point_ = tool_m;
    detected = true;
  }
  z_m_ = in_contact_ ? normal.dot(tool_m - contact_point_) : 0.0;
  z_dot_mps_ = z_dot_mps;
  if (in_contact_ && !detected && force_N < 0.5 * threshold_N_ && z_m_ < 0.0) {
    in_contact_ = false;
  }
  return detected;
}

const char* to_string(ControllerStatus status) {
  switch (status) {
    case ControllerStatus::kOk:
      return "ok";
    case ControllerStatus::kFallback:
      return "fallback";
    case ControllerStatus::kBadSensor:
      return "bad_sensor";
    case ControllerStatus::kSaturated:
      return "saturated";
  }
  return "?";
}

ImpactController::ImpactController(const SerialArmDynamics<double, 7>& model,
                                   const JointLimits<double, 7>& limits,
                                   const ImpactControllerConfig& config, const Vector7& home,
                                   const Pose3<double>& hold)
    : model_(model),
      config_(config),
      bounds_(planning_limits(limits, config.gains.limit_margin, config.plan_acceleration_margin),
              config.bounds),
      mpc_(config.mpc),
      task_(limits, config.gains, config.dt_s),
      rls_(config.rls),
      tracker_(config.contact_threshold_N) {
  static const TaskCommand kNoCommand{};
  command_ = &kNoCommand;
  if (!(config.normal.norm() > 0) || !(config.admittance_damping_Ns_per_m > 0) ||
      !(config.fallback_deceleration_mps2 > 0) || !(config.prior_stiffness_N_per_m > 0) ||
      !(config.prior_damping_Ns_per_m >= 0) ||
      !(config.plan_acceleration_margin > 0 && config.plan_acceleration_margin <= 1)) {
    throw std::invalid_argument("ImpactController: bad configuration");
  }
  config_.normal.normalize();
  reference_.hold = hold;
  reference_.posture = home;
}

// The RLS estimate once it exists and is physical, otherwise the prior.
KelvinVoigtParams<double> ImpactController::material(double effective_mass_kg) const {
  KelvinVoigtParams<double> m{config_.prior_stiffness_N_per_m, config_.prior_damping_Ns_per_m,
                              effective_mass_kg};
  if (rls_.has_estimate() && rls_.estimate()(0) > 0 && rls_.estimate()(1) >= 0) {
    m.stiffness_N_per_m = rls_.estimate()(0);
    m.damping_Ns_per_m = rls_.estimate()(1);
  }
  return m;
}

// Before contact: the MPC's bound (or the baseline's slow-down), or a deceleration if the
// plan failed this cycle.
double ImpactController::approach_velocity(const Pose3<double>& tool, double v_normal) {
  if (config_.approach == ApproachMode::kSlowDown) {
    const BaselineApproach& b = config_.baseline;
    const double d = std::max(0.0, config_.normal.dot(b.surface_point_m - tool.translation()));
    return std::min(b.cruise_mps, b.touch_mps + b.slope_per_s * d);
  }
  if (out_.status == ControllerStatus::kFallback) {
    return std::max(0.0, v_normal - config_.fallback_deceleration_mps2 * config_.dt_s);
  }
  return velocity_bound_mps_;
}

const ControllerOutput& ImpactController::step(const Vector7& q, const Vector7& qd,
                                               double measured_force_N) {
  return run(q, qd, measured_force_N, nullptr);
}

const ControllerOutput& ImpactController::step_with_velocity(const Vector7& q, const Vector7& qd,
                                                             double measured_force_N,
                                                             double velocity_mps) {
  return run(q, qd, measured_force_N, &velocity_mps);
}

const ControllerOutput& ImpactController::run(const Vector7& q, const Vector7& qd,
                                              double measured_force_N,
                                              const double* velocity_override) {
  out_.contact_detected_now = false;
  if (!q.allFinite() || !qd.allFinite() || !std::isfinite(measured_force_N) ||
      (velocity_override != nullptr && !std::isfinite(*velocity_override))) {
    out_.status = ControllerStatus::kBadSensor;  // out_.tau keeps the previous torques
    return out_;
  }
  ArmState state;
  Pose3<double> tool;
  state.M = model_.mass_matrix(q);
  state.h = model_.bias_forces(q, qd);
  model_.tool_kinematics(q, qd, tool, state.J, state.jdot_qdot);
  state.normal = config_.normal;
  const double v_normal = config_.normal.dot(state.J.topRows<3>() * qd);
  out_.normal_velocity_mps = v_normal;

  // 1. contact and learning (eq. 19-21)
  out_.contact_detected_now =
      tracker_.update(tool.translation(), config_.normal, v_normal, measured_force_N);
  if (tracker_.in_contact() && config_.online_learning) {
    rls_.add_sample(tracker_.state(), measured_force_N);
  }
  out_.phase = tracker_.in_contact() ? ControlPhase::kContact : ControlPhase::kApproach;

  // 2-4. bounds and plan
  out_.status = ControllerStatus::kOk;
  ArmState planning_state = state;
  if (config_.plan_at_rest) {
    planning_state.h = model_.gravity_torques(q);
    planning_state.jdot_qdot.setZero();
  }
  const ContactBoundsResult& b = bounds_.compute(planning_state);
  out_.bounds_status = b.status;
  if (b.status == BoundsStatus::kOk) {
    out_.effective_mass_kg = b.effective_mass_kg;
    out_.material = material(b.effective_mass_kg);
    const MpcPlan& plan = mpc_.plan(out_.material, b.bounds);
    out_.mpc_status = plan.status;
    if (plan.status == MpcStatus::kOk) {
      velocity_bound_mps_ = plan.pre_impact_velocity_mps;
      out_.velocity_bound_mps = velocity_bound_mps_;
    } else {
      out_.status = ControllerStatus::kFallback;
    }
  } else {
    out_.status = ControllerStatus::kFallback;
  }

  // 5. velocity reference along the normal
  if (velocity_override != nullptr) {
    out_.velocity_reference_mps = *velocity_override;
  } else if (out_.phase == ControlPhase::kApproach) {
    out_.velocity_reference_mps = approach_velocity(tool, v_normal);
  } else {
    out_.velocity_reference_mps =
        (config_.desired_force_N - measured_force_N) / config_.admittance_damping_Ns_per_m;
  }
  reference_.normal_velocity_mps = out_.velocity_reference_mps;

  // 6. torques. The contact force they must hold comes from the learned model at the FK state
  // (smooth, exact at the samples); the noisy measurement feeds only the admittance and the
  // RLS (fed back into the torques, its noise would shake the light wrist joints).
  double model_force_N = 0.0;
  if (tracker_.in_contact()) {
    model_force_N = std::max(0.0, kelvin_voigt_linear_force_N(out_.material, tracker_.state()));
  }
  const TaskCommand& cmd = task_.compute(state, tool, q, qd, model_force_N, reference_);
  command_ = &cmd;
  out_.tau = cmd.tau;
  if (cmd.saturated && out_.status == ControllerStatus::kOk) {
    out_.status = ControllerStatus::kSaturated;
  }
  return out_;
}

}  // namespace plantar::mpc
