// Experiment joint-tracking's plants and controllers (issue 26): the plant cases (issue 5's model
// errors and the effects the U-K nominal model lacks), the three controllers (U-K, the original
// PID, the fair PID) and the fair PID's model feedforward.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "joint_closed_loop.hpp"
#include "plantar/motor_driver/joint_loop.hpp"

namespace plantar::test::joint_tracking {

using motor_driver::JointController;
using motor_driver::JointReference;
using motor_driver::MotorDriverConfig;

struct PlantCase {
  std::string name;
  bool issue5 = false;  // one of issue 5's cases (the bar's); the others are issue 26's effects
  std::function<void(sim::PmsmJointParams&, sim::PmsmJointState&)> apply;
  // Hardware facts the firmware is configured with (the encoders' resolution), if the case
  // changes them; the controllers' gains and models stay as they are.
  std::function<void(MotorDriverConfig&)> hardware = [](MotorDriverConfig&) {};
};

inline std::vector<PlantCase> plant_cases() {
  using P = sim::PmsmJointParams;
  using S = sim::PmsmJointState;
  const auto scale = [](double inertia, double friction, double load) {
    return [=](P& p, S&) {
      p.load.inertia_kgm2 *= inertia * load;
      p.load.viscous_Nms_per_rad *= friction;
      p.load.coulomb_Nm *= friction;
      p.load.gravity_torque_Nm *= load;
    };
  };
  // Values: a 36:1 planetary of this size has ~5-10 arcmin of backlash (0.002 rad here) and a
  // torsional stiffness of the order of 1e4 N m/rad (first mode ~40 Hz with this link); cogging
  // 0.05 N m (0.7 % of the motor's 12 A rated torque) at 168 periods per turn (24 slots, 28
  // poles); 3 % sixth-harmonic ripple; encoders 4 bits coarser (motor 10 bits, output 12) and
  // read one joint-loop sample (10 PWM periods) late; a winding at 90 C with copper's 0.393 %/K.
  const auto compliant = [](P& p, S&) {
    p.imperfections.shaft_stiffness_Nm_per_rad = 1e4;
    p.imperfections.shaft_damping_Nms_per_rad = 5.0;
  };
  const auto backlash = [](P& p, S&) {
    p.imperfections.shaft_stiffness_Nm_per_rad = 1e5;  // stiff teeth, so that the gap dominates
    p.imperfections.shaft_damping_Nms_per_rad = 10.0;
    p.imperfections.backlash_rad = 0.002;
  };
  const auto cogging = [](P& p, S&) {
    p.imperfections.cogging_torque_Nm = 0.05;
    p.imperfections.cogging_periods_per_rev = 168;
  };
  const auto ripple = [](P& p, S&) { p.imperfections.torque_ripple_fraction = 0.03; };
  const auto quantised = [](P& p, S&) {
    p.sensors.motor_encoder_bits = 10;
    p.sensors.output_encoder_bits = 12;
  };
  const auto coarse_encoders = [](MotorDriverConfig& c) {
    c.motor_encoder_bits = 10;
    c.output_encoder_bits = 12;
  };
  const auto delayed = [](P& p, S&) { p.sensors.encoder_delay_periods = 10; };
  const auto hot = [](P& p, S& s) {
    p.imperfections.resistance_tempco_per_K = 0.00393;
    p.imperfections.resistance_reference_C = 25.0;
    s.winding_C = 90.0;
  };
  return {{"nominal", true, scale(1, 1, 1)},
          {"inertia_plus30", true, scale(1.3, 1, 1)},
          {"friction_plus50", true, scale(1, 1.5, 1)},
          {"load_plus30", true, scale(1, 1, 1.3)},
          {"load_minus30", true, scale(1, 1, 0.7)},
          {"shaft_compliance", false, compliant},
          {"backlash", false, backlash},
          {"cogging", false, cogging},
          {"torque_ripple", false, ripple},
          {"encoder_quantisation", false, quantised, coarse_encoders},
          {"encoder_delay", false, delayed},
          {"hot_winding", false, hot},
          {"all_effects", false, [=](P& p, S& s) {
             backlash(p, s);  // backlash on the compliant shaft's stiffness
             p.imperfections.shaft_stiffness_Nm_per_rad = 1e4;
             p.imperfections.shaft_damping_Nms_per_rad = 5.0;
             cogging(p, s);
             ripple(p, s);
             quantised(p, s);
             delayed(p, s);
             hot(p, s);
             scale(1.3, 1.5, 1.3)(p, s);
           },
           coarse_encoders}};
}

// kPidSamePoles: the fair PID's other reading ("the same closed-loop bandwidth as U-K"): the
// U-K's boundary-layer PD plus a slow integral, with the same model feedforward, not searched.
enum class Controller { kUk, kPidOld, kPidFair, kPidSamePoles };
inline constexpr int kControllers = 4;

inline const char* controller_name(Controller c) {
  constexpr const char* names[kControllers] = {"uk", "pid_old", "pid_fair", "pid_same_poles"};
  return names[static_cast<int>(c)];
}

struct PidGains {
  double kp_Nm_per_rad, ki_Nm_per_rad_s, kd_Nms_per_rad, derivative_filter_s;
};

// The U-K law inside its boundary layer is the PD tau_fb = -J_nom (kappa' k e + (k + kappa') e')
// with kappa' = kappa + rho^2 / eps (error poles at -k and -kappa'): the PID gains of the same
// closed-loop poles, the fair PID's starting point.
inline PidGains uk_equivalent_pd(const MotorDriverConfig& c) {
  const double kappa = c.uk_kappa_per_s + c.uk_rho_rad_s2 * c.uk_rho_rad_s2 / c.uk_epsilon;
  const double k = c.uk_constraint_rate_per_s;
  return {c.nominal_inertia_kgm2 * kappa * k, 0.0, c.nominal_inertia_kgm2 * (k + kappa), 0.0};
}

// ki = 5 kp /s: the integral's zero at 5 rad/s, well below the error poles (40 and 149 rad/s).
inline PidGains same_poles_pid(const MotorDriverConfig& c) {
  PidGains g = uk_equivalent_pd(c);
  g.ki_Nm_per_rad_s = 5.0 * g.kp_Nm_per_rad;
  g.derivative_filter_s = 0.0005;
  return g;
}

inline MotorDriverConfig with_pid(MotorDriverConfig c, const PidGains& g) {
  c.pid_kp_Nm_per_rad = static_cast<float>(g.kp_Nm_per_rad);
  c.pid_ki_Nm_per_rad_s = static_cast<float>(g.ki_Nm_per_rad_s);
  c.pid_kd_Nms_per_rad = static_cast<float>(g.kd_Nms_per_rad);
  c.pid_derivative_filter_s = static_cast<float>(g.derivative_filter_s);
  return c;
}

// The fair PID's feedforward: the U-K's nominal model (inertia x reference acceleration +
// viscous + Coulomb + gravity), evaluated on the reference rather than on the measurement (the
// usual computed-torque feedforward). It needs the firmware's smoothed reference, which the
// driver does not expose: a second ReferenceGenerator of the same configuration, given the same
// commands and stepped once per command (one joint-loop step per command period), reproduces it.
class ModelFeedforward {
 public:
  explicit ModelFeedforward(const MotorDriverConfig& c)
      : config_(c),
        reference_(c.reference_bandwidth_Hz, c.velocity_max_rad_s, c.acceleration_max_rad_s2,
                   c.joint_period_s()) {
    reference_.reset(0.0f);
  }

  // The command with its torque feedforward for the joint step that follows it.
  JointReference command(const JointReference& target) {
    reference_.set_target(target);
    reference_.step();
    const double q = reference_.position_rad(), v = reference_.velocity_rad_s();
    const MotorDriverConfig& c = config_;
    const double tau = c.nominal_inertia_kgm2 * reference_.acceleration_rad_s2() +
                       c.nominal_viscous_Nms_per_rad * v +
                       c.nominal_coulomb_Nm * std::tanh(v / c.nominal_coulomb_smoothing_rad_s) +
                       c.nominal_gravity_torque_Nm * std::sin(q);
    return {target.position_rad, target.velocity_rad_s,
            static_cast<float>(tau) + target.torque_ff_Nm};
  }

 private:
  MotorDriverConfig config_;
  motor_driver::ReferenceGenerator reference_;
};

}  // namespace plantar::test::joint_tracking
