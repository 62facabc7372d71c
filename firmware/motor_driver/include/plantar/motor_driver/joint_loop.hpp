// The 2 kHz joint loop, in one of two modes:
//  - position: a reference smoother on the commanded position/velocity, then the U-K robust
//    controller (DESIGN.md §5, single joint) or the PID baseline, selectable at run time;
//  - impedance: tau = kp (q_ref - q) + kd (dq_ref - dq) + tau_ff (impedance.hpp).
// Either produces the output torque and the q-axis current that makes it. A mode switch
// crossfades the two laws' torques over kModeBlendPeriods (both run meanwhile), so switching
// position -> impedance -> position never steps the torque.
#pragma once

#include <cstdint>

#include "plantar/common/joint_control.hpp"
#include "plantar/motor_driver/config.hpp"
#include "plantar/motor_driver/impedance.hpp"

namespace plantar::motor_driver {

struct JointReference {
  float position_rad;
  float velocity_rad_s;
  float torque_ff_Nm;
};

// Turns the commanded (position, velocity) into a reference the joint can follow: within the
// velocity and acceleration limits it tracks the command (error decaying at rate w), and a
// step becomes a time-optimal-like move: the velocity demand is v_cmd + sign(e) min(w |e|,
// sqrt(2 a_max |e|)), so it brakes at a_max without overshoot and ends on a linear approach.
class ReferenceGenerator {
 public:
  ReferenceGenerator(float bandwidth_Hz, float velocity_max_rad_s, float acceleration_max_rad_s2,
                     float dt_s);
  void reset(float position_rad, float velocity_rad_s = 0.0f);
  void set_target(const JointReference& target);
  void step();
  float position_rad() const { return position_rad_; }
  float velocity_rad_s() const { return velocity_rad_s_; }
  float acceleration_rad_s2() const { return acceleration_rad_s2_; }

 private:
  float w_;
  float v_max_;
  float a_max_;
  float dt_;
  JointReference target_{0.0f, 0.0f, 0.0f};
  float position_rad_{0};
  float velocity_rad_s_{0};
  float acceleration_rad_s2_{0};
};

enum class JointMode : std::uint8_t { kPosition = 0, kImpedance = 1 };

struct JointLoopOutput {
  float torque_Nm;
  float iq_ref_A;
  float tracking_error_rad;
  bool torque_limited;
  bool valid;
};

class JointLoop {
 public:
  explicit JointLoop(const MotorDriverConfig& config);

  // Position mode, holding position_rad, no crossfade.
  void reset(float position_rad);
  // Position mode (a switch from impedance starts the crossfade).
  void set_target(const JointReference& target);
  // Impedance mode (a switch from position starts the crossfade). Limits are the caller's.
  void set_impedance(const ImpedanceReference& reference);
  // current_limit_A: the present limit (after derating); the torque is clamped to it.
  JointLoopOutput step(float position_rad, float velocity_rad_s, float current_limit_A);
  void select(JointController controller);
  JointController controller() const { return controller_; }
  JointMode mode() const { return mode_; }
  bool blending() const { return blend_.active(); }
  const ReferenceGenerator& reference() const { return reference_; }
  const GainSlew& gains() const { return gains_; }

 private:
  float nominal_bias_Nm(float position_rad, float velocity_rad_s) const;
  // The position mode's torque (U-K or PID, plus its feed-forward); false if invalid.
  bool position_torque(float position_rad, float velocity_rad_s, float& torque_Nm);
  float impedance_torque(float position_rad, float velocity_rad_s);
  // The crossfade's torque (advances it one period); false if the position law is invalid.
  bool blended_torque(float position_rad, float velocity_rad_s, float& torque_Nm);

  const MotorDriverConfig* config_;
  JointController controller_;
  ReferenceGenerator reference_;
  float torque_ff_Nm_{0};
  JointMode mode_{JointMode::kPosition};
  ModeBlend blend_;
  bool steady_position_{true};  // position mode, no crossfade: the fast path of step()
  ImpedanceReference impedance_{0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
  GainSlew gains_;
  UkJointController<float> uk_;
  Pid<float> pid_;
};

}  // namespace plantar::motor_driver
