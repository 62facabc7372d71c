#include "plantar/motor_driver/joint_loop.hpp"

#include <cmath>

namespace plantar::motor_driver {
namespace {

constexpr float kTwoPi = 6.28318530717958648f;

float clamp(float value, float magnitude) {
  return std::fmax(-magnitude, std::fmin(magnitude, value));
}

}  // namespace

ReferenceGenerator::ReferenceGenerator(float bandwidth_Hz, float velocity_max_rad_s,
                                       float acceleration_max_rad_s2, float dt_s)
    : w_(kTwoPi * bandwidth_Hz),
      v_max_(velocity_max_rad_s),
      a_max_(acceleration_max_rad_s2),
      dt_(dt_s) {}

void ReferenceGenerator::reset(float position_rad, float velocity_rad_s) {
  target_ = {position_rad, 0.0f, 0.0f};
  position_rad_ = position_rad;
  velocity_rad_s_ = clamp(velocity_rad_s, v_max_);
  acceleration_rad_s2_ = 0.0f;
}

void ReferenceGenerator::set_target(const JointReference& target) {
  target_ = target;
}

void ReferenceGenerator::step() {
  const float e = target_.position_rad - position_rad_;
  const float approach = std::fmin(w_ * std::fabs(e), std::sqrt(2.0f * a_max_ * std::fabs(e)));
  const float v_demand = clamp(target_.velocity_rad_s + std::copysign(approach, e), v_max_);
  // The velocity follows the demand as fast as the acceleration limit allows: near the target
  // the error then obeys e' = -w e exactly (no overshoot), and a command inside the limits is
  // tracked with e -> 0.
  const float v_next = velocity_rad_s_ + clamp(v_demand - velocity_rad_s_, a_max_ * dt_);
  acceleration_rad_s2_ = (v_next - velocity_rad_s_) / dt_;
  velocity_rad_s_ = v_next;
  position_rad_ += dt_ * velocity_rad_s_;
}

JointLoop::JointLoop(const MotorDriverConfig& config)
    : config_(&config),
      controller_(config.controller),
      reference_(config.reference_bandwidth_Hz, config.velocity_max_rad_s,
                 config.acceleration_max_rad_s2, config.joint_period_s()),
      uk_(config.uk_constraint_rate_per_s,
          UkGains<float>{config.uk_kappa_per_s, config.uk_epsilon, config.uk_rho_E}) {
  const float torque_max = config.phase_current_limit_A * config.output_torque_per_A();
  pid_.configure({config.pid_kp_Nm_per_rad, config.pid_ki_Nm_per_rad_s, config.pid_kd_Nms_per_rad,
                  config.pid_derivative_filter_s,
                  config.pid_ki_Nm_per_rad_s / config.pid_kp_Nm_per_rad, -torque_max, torque_max});
}

void JointLoop::reset(float position_rad) {
  reference_.reset(position_rad);
  torque_ff_Nm_ = 0.0f;
  pid_.reset();
  mode_ = JointMode::kPosition;
  blend_.finish();
  steady_position_ = true;
}

void JointLoop::set_target(const JointReference& target) {
  if (mode_ == JointMode::kImpedance) {
    // The position mode takes over from where the joint is and how it moves: in steady
    // impedance mode its reference has followed the joint (step()). In a crossfade it has been
    // running on, and goes on undisturbed.
    if (!blend_.active()) {
      pid_.reset();
    }
    mode_ = JointMode::kPosition;
    blend_.start();
  }
  steady_position_ = !blend_.active();
  reference_.set_target(target);
  torque_ff_Nm_ = target.torque_ff_Nm;
}

void JointLoop::set_impedance(const ImpedanceReference& reference) {
  if (mode_ == JointMode::kPosition) {
    mode_ = JointMode::kImpedance;
    if (!blend_.active()) {
      // Entering from steady position mode the crossfade makes the full gains continuous; back
      // during a crossfade the impedance law has been running and its gains slew on.
      gains_.reset(reference.kp_Nm_per_rad, reference.kd_Nms_per_rad);
    }
    blend_.start();
    steady_position_ = false;
  }
  impedance_ = reference;
}

void JointLoop::select(JointController controller) {
  if (controller != controller_) {
    controller_ = controller;
    pid_.reset();
  }
}

float JointLoop::nominal_bias_Nm(float position_rad, float velocity_rad_s) const {
  const MotorDriverConfig& c = *config_;
  return c.nominal_viscous_Nms_per_rad * velocity_rad_s +
         c.nominal_coulomb_Nm * std::tanh(velocity_rad_s / c.nominal_coulomb_smoothing_rad_s) +
         c.nominal_gravity_torque_Nm * std::sin(position_rad);
}

// Inlined into both callers: the steady position mode is the ISR's budget (a call here cost 34
// instructions per joint period on the M4F, bench_motor_driver).
[[gnu::always_inline]] inline bool JointLoop::position_torque(float position_rad,
                                                              float velocity_rad_s,
                                                              float& torque_Nm) {
  reference_.step();
  if (controller_ == JointController::kUk) {
    const UkJointOutput<float> uk = uk_.update(
        {position_rad, velocity_rad_s, reference_.position_rad(), reference_.velocity_rad_s(),
         reference_.acceleration_rad_s2(), config_->nominal_inertia_kgm2,
         nominal_bias_Nm(position_rad, velocity_rad_s), config_->uk_rho_rad_s2});
    if (!uk.valid) {
      return false;
    }
    torque_Nm = uk.tau_Nm + torque_ff_Nm_;
    return true;
  }
  const PidOutput<float> pid =
      pid_.update(reference_.position_rad(), position_rad, config_->joint_period_s());
  if (pid.rejected) {
    return false;
  }
  // The PID differentiates the measurement (no set-point kick); adding kd times the
  // reference velocity makes its derivative act on the error, as a textbook PID does.
  torque_Nm = pid.output + config_->pid_kd_Nms_per_rad * reference_.velocity_rad_s() + torque_ff_Nm_;
  return true;
}

float JointLoop::impedance_torque(float position_rad, float velocity_rad_s) {
  gains_.step(impedance_.kp_Nm_per_rad, impedance_.kd_Nms_per_rad);
  ImpedanceReference in_effect = impedance_;
  in_effect.kp_Nm_per_rad = gains_.kp_Nm_per_rad();
  in_effect.kd_Nms_per_rad = gains_.kd_Nms_per_rad();
  return impedance_torque_Nm(in_effect, position_rad, velocity_rad_s);
}

JointLoopOutput JointLoop::step(float position_rad, float velocity_rad_s, float current_limit_A) {
  JointLoopOutput out{0.0f, 0.0f, 0.0f, false, false};
  float torque = 0.0f;
  if (steady_position_) [[likely]] {
    // The steady position mode: exactly the U-K/PID loop (the path the ISR budget is set by).
    if (!position_torque(position_rad, velocity_rad_s, torque)) {
      return out;
    }
    out.tracking_error_rad = position_rad - reference_.position_rad();
  } else if (!blend_.active()) {
    torque = impedance_torque(position_rad, velocity_rad_s);
    // The position reference follows the joint, so that a switch back starts where it is.
    reference_.reset(position_rad, velocity_rad_s);
    out.tracking_error_rad = position_rad - impedance_.position_rad;
  } else if (!blended_torque(position_rad, velocity_rad_s, torque)) {
    return out;
  } else {
    out.tracking_error_rad = position_rad - (mode_ == JointMode::kImpedance
                                                 ? impedance_.position_rad
                                                 : reference_.position_rad());
  }
  const float torque_max = current_limit_A * config_->output_torque_per_A();
  out.torque_limited = std::fabs(torque) > torque_max;
  out.torque_Nm = std::fmax(-torque_max, std::fmin(torque_max, torque));
  out.iq_ref_A = out.torque_Nm / config_->output_torque_per_A();
  out.valid = std::isfinite(out.iq_ref_A);
  return out;
}

// During a crossfade both laws run undisturbed (the outgoing one as it would have gone on).
bool JointLoop::blended_torque(float position_rad, float velocity_rad_s, float& torque_Nm) {
  const float incoming = blend_.step();
  float position_Nm = 0.0f;
  if (!position_torque(position_rad, velocity_rad_s, position_Nm)) {
    return false;
  }
  const float impedance_Nm = impedance_torque(position_rad, velocity_rad_s);
  const float w_impedance = mode_ == JointMode::kImpedance ? incoming : 1.0f - incoming;
  torque_Nm = (1.0f - w_impedance) * position_Nm + w_impedance * impedance_Nm;
  steady_position_ = mode_ == JointMode::kPosition && !blend_.active();
  return true;
}

}  // namespace plantar::motor_driver
