#include "plantar/motor_driver/current_loop.hpp"

#include <cmath>

namespace plantar::motor_driver {
namespace {

constexpr float kTwoPi = 6.28318530717958648f;
constexpr float kInvSqrt3 = 0.57735026918962576f;

// kp = L w_bw, ki = R w_bw: the PI zero cancels the R-L pole, leaving a first-order closed loop
// of bandwidth w_bw. Anti-windup tracks with the integral time.
PiSettings<float> pi_settings(float inductance_H, float resistance_ohm, float bandwidth_Hz) {
  const float w = kTwoPi * bandwidth_Hz;
  const float kp = inductance_H * w;
  const float ki = resistance_ohm * w;
  return {kp, ki, ki / kp, -1.0f, 1.0f};
}

}  // namespace

CurrentLoop::CurrentLoop(const MotorDriverConfig& config)
    : config_(&config),
      motor_{config.phase_resistance_ohm, config.inductance_d_H, config.inductance_q_H,
             config.flux_linkage_Wb},
      pi_d_(pi_settings(config.inductance_d_H, config.phase_resistance_ohm,
                        config.current_bandwidth_Hz)),
      pi_q_(pi_settings(config.inductance_q_H, config.phase_resistance_ohm,
                        config.current_bandwidth_Hz)) {}

void CurrentLoop::reset() {
  pi_d_.reset();
  pi_q_.reset();
}

CurrentLoopOutput CurrentLoop::step(const CurrentLoopInput& in) {
  CurrentLoopOutput out{{0.5f, 0.5f, 0.5f}, {}, {}, false, false};
  const float dt = config_->pwm_period_s();
  const float v_max = config_->voltage_margin * in.bus_V * kInvSqrt3;
  if (!std::isfinite(v_max) || !(v_max > 0.0f)) {
    out.invalid = true;
    return out;
  }
  const SinCos<float> sc{std::sin(in.electrical_angle_rad), std::cos(in.electrical_angle_rad)};
  out.current_A = park(clarke(Abc<float>{in.current_A[0], in.current_A[1], in.current_A[2]}), sc);
  const Dq<float> ff = dq_decoupling_feedforward(in.electrical_speed_rad_s, out.current_A, motor_);

  // Each axis may use the whole circle before the vector limit below; its PI is clamped so
  // that the feed-forward plus PI stays inside it.
  pi_d_.set_output_limits(-v_max - ff.d, v_max - ff.d);
  pi_q_.set_output_limits(-v_max - ff.q, v_max - ff.q);
  const PiOutput<float> vd = pi_d_.update(in.id_ref_A - out.current_A.d, dt);
  const PiOutput<float> vq = pi_q_.update(in.iq_ref_A - out.current_A.q, dt);
  Dq<float> v{vd.output + ff.d, vq.output + ff.q};

  // Voltage circle: d keeps priority (field control), q gets what remains.
  const float vd_clamped = std::fmax(-v_max, std::fmin(v_max, v.d));
  const float vq_room = std::sqrt(std::fmax(0.0f, v_max * v_max - vd_clamped * vd_clamped));
  out.voltage_limited = vd.saturated || vq.saturated || std::fabs(v.q) > vq_room;
  v = {vd_clamped, std::fmax(-vq_room, std::fmin(vq_room, v.q))};
  out.voltage_V = v;

  const SvpwmResult<float> pwm = svpwm(inverse_park(v, sc), in.bus_V);
  if (pwm.invalid_input || vd.rejected || vq.rejected) {
    out.invalid = true;
    return out;
  }
  out.duty[0] = pwm.duty_a;
  out.duty[1] = pwm.duty_b;
  out.duty[2] = pwm.duty_c;
  return out;
}

}  // namespace plantar::motor_driver
