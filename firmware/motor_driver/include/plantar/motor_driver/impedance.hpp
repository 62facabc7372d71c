// The impedance command (DESIGN.md §9.3, the legged-robot convention): per joint
//   tau = kp (q_ref - q) + kd (dq_ref - dq) + tau_ff
// evaluated on the drive at the joint-loop rate (2 kHz), then into the current loop through K_t
// and the gear. This header holds the law, its fixed limits and the two ramps that keep the
// torque continuous: a crossfade at every mode switch (ModeBlend) and a slew limit on the gains
// while in impedance mode (GainSlew). Pure functions and plain state: firmware subset.
#pragma once

#include <cstdint>

namespace plantar::motor_driver {

struct ImpedanceReference {
  float position_rad;
  float velocity_rad_s;
  float torque_ff_Nm;
  float kp_Nm_per_rad;
  float kd_Nms_per_rad;
};

// Gain limits (the DBC's JointCommandGroup ranges; can_node.cpp checks they agree).
//  kp <= 2000 N m/rad: with the 360-450 N m torque limit the spring saturates 0.18-0.23 rad from
//    q_ref; on the motor-side inertia alone (J_m N^2 = 0.194 kg m^2) omega_n = sqrt(kp/J) =
//    101 rad/s, a factor 60 under the 2 kHz loop's Nyquist rate (6283 rad/s): the sampled loop
//    keeps its continuous-time margins. Stiffer gets no better than the position mode's U-K.
//  kd <= 100 N m s/rad: kd T / J = 100 * 0.5e-3 / 0.194 = 0.26, far from the sampled PD's
//    stability edge (~2 without delay, ~1 with one period of delay); and kd multiplies the
//    velocity estimate's noise: at 100, each 0.01 rad/s of it is 1 N m, the current sensing's
//    own torque noise (sigma 0.05 A * 22.7 N m/A = 1.1 N m).
inline constexpr float kImpedanceKpMax_Nm_per_rad = 2000.0f;
inline constexpr float kImpedanceKdMax_Nms_per_rad = 100.0f;

// Mode switches crossfade the outgoing mode's torque into the incoming one's over this many
// joint-loop periods (40 at 2 kHz = 20 ms): a 40 N m mismatch between the two laws (a stance
// torque against a position hold) moves the torque by 1 N m per period, the current sensing's
// noise level; 20 ms is 2 % of seed 003's 1 s step, so the new mode has full authority early in
// its phase. A step of D N m between the laws thus becomes D / 40 per period (plus what each law
// itself changes per period).
inline constexpr std::int32_t kModeBlendPeriods = 40;

// While in impedance mode the gains move towards the commanded ones by at most full scale per
// kModeBlendPeriods (50 N m/rad and 2.5 N m s/rad per period): a gain jump times the tracking
// error would otherwise be a torque step.
inline constexpr float kKpSlewPerPeriod = kImpedanceKpMax_Nm_per_rad / kModeBlendPeriods;
inline constexpr float kKdSlewPerPeriod = kImpedanceKdMax_Nms_per_rad / kModeBlendPeriods;

inline float impedance_torque_Nm(const ImpedanceReference& r, float position_rad,
                                 float velocity_rad_s) {
  return r.kp_Nm_per_rad * (r.position_rad - position_rad) +
         r.kd_Nms_per_rad * (r.velocity_rad_s - velocity_rad_s) + r.torque_ff_Nm;
}

// The gains in effect: they follow the commanded ones at the slew limits.
class GainSlew {
 public:
  // Starts at the given gains (entering impedance mode: the ModeBlend makes that continuous).
  void reset(float kp_Nm_per_rad, float kd_Nms_per_rad);
  void step(float kp_target, float kd_target);
  float kp_Nm_per_rad() const { return kp_; }
  float kd_Nms_per_rad() const { return kd_; }

 private:
  float kp_{0};
  float kd_{0};
};

// Crossfade weight of the incoming mode: it rises by 1/N per period to 1. A switch back while a
// crossfade runs starts from 1 - the present weight (two modes: the mix stays where it was).
class ModeBlend {
 public:
  void start() { done_ = active() ? kModeBlendPeriods - done_ : 0; }
  void finish() { done_ = kModeBlendPeriods; }
  bool active() const { return done_ < kModeBlendPeriods; }
  // Advances one period and returns the incoming mode's weight for it.
  float step();

 private:
  std::int32_t done_{kModeBlendPeriods};  // periods of the crossfade done
};

}  // namespace plantar::motor_driver
