// Parameters of one PMSM joint module (motor, gear, load, inverter, thermal, sensors), loaded
// from config/joint_m107.toml, the one file that holds them.
#pragma once

#include <string>

#include "plantar/sim/config_error.hpp"

namespace plantar::sim {

struct MotorParams {
  int pole_pairs = 0;
  double phase_resistance_ohm = 0;
  double inductance_d_H = 0;
  double inductance_q_H = 0;
  double flux_linkage_Wb = 0;
  double rotor_inertia_kgm2 = 0;
  // K_t = 1.5 p psi_f (amplitude-invariant dq, surface magnets).
  double torque_constant_Nm_per_A() const { return 1.5 * pole_pairs * flux_linkage_Wb; }
};

struct LoadParams {
  double inertia_kgm2 = 0;
  double gravity_torque_Nm = 0;
  double viscous_Nms_per_rad = 0;
  double coulomb_Nm = 0;
  double coulomb_smoothing_rad_s = 0;
};

struct InverterParams {
  double bus_voltage_V = 0;
  double pwm_frequency_Hz = 0;
  double dead_time_s = 0;
};

struct ThermalParams {
  double thermal_resistance_K_per_W = 0;
  double thermal_time_constant_s = 0;
  double ambient_C = 0;
  double fault_C = 0;
  double heat_capacity_J_per_K() const {
    return thermal_time_constant_s / thermal_resistance_K_per_W;
  }
};

struct SensorParams {
  int current_adc_bits = 0;
  double current_adc_range_A = 0;
  double current_noise_sigma_A = 0;
  int motor_encoder_bits = 0;
  int output_encoder_bits = 0;
  int bus_adc_bits = 0;
  double bus_adc_full_scale_V = 0;
  int temperature_adc_bits = 0;
  double temperature_adc_min_C = 0;
  double temperature_adc_max_C = 0;
  // Optional (issue 26): both encoders read the angles of this many PWM periods ago (the joint
  // loop runs every rate_divider periods). Key sensors.encoder_delay_periods, 0..100.
  int encoder_delay_periods = 0;
};

// cvode-bdf: CVODE, variable-order BDF with Newton and a dense direct solver, restarted at
// every input change (the reference). arkode-erk: ARKODE's adaptive explicit Runge-Kutta of
// order 5, a one-step method that needs no restart at the PWM period's input jumps (fast; the
// stiffest mode, the smooth Coulomb law, is well inside its stability region at 50 us steps).
enum class IntegrationMethod { kCvodeBdf, kArkodeErk };

struct SolverParams {
  IntegrationMethod method = IntegrationMethod::kCvodeBdf;
  // arkode-erk only: 0 = adaptive steps (tolerances below); n > 0 = exactly n fixed steps per
  // advance() (per PWM period), no error control: several times cheaper, and accurate while
  // the step stays far inside the dynamics (h / tau_electrical = 0.025 at 20 kHz, n = 1).
  int erk_fixed_steps_per_advance = 0;
  double relative_tolerance = 0;
  double absolute_tolerance_current_A = 0;
  double absolute_tolerance_angle_rad = 0;
  double absolute_tolerance_speed_rad_s = 0;
};

// Effects the controllers' nominal model lacks (issue 26). Every one is off at its default (0),
// which is the ideal joint the rest of the file describes; each is an optional key of the TOML
// file, range-checked by validate_imperfections() (the encoder delay: SensorParams).
struct JointImperfections {
  // Gear output and link joined by a torsional spring-damper (0 = rigid shaft); the damper acts
  // only while the teeth are engaged. The motor encoder then no longer sees the link angle.
  double shaft_stiffness_Nm_per_rad = 0;    // gear.shaft_stiffness_Nm_per_rad, 0 or 1e2..1e7
  double shaft_damping_Nms_per_rad = 0;     // gear.shaft_damping_Nms_per_rad, 0..1e3
  double backlash_rad = 0;                  // gear.backlash_rad, total dead band 0..0.05
  // Motor-side cogging torque A sin(n theta_m) (a conservative, position-only torque).
  double cogging_torque_Nm = 0;             // motor.cogging_torque_Nm, 0..1
  int cogging_periods_per_rev = 0;          // motor.cogging_periods_per_rev, 1..1000 if A > 0
  // Sixth-harmonic flux linkage: torque and q-axis back-EMF scale by (1 + r sin 6 theta_e).
  double torque_ripple_fraction = 0;        // motor.torque_ripple_fraction, 0..0.5
  // R(T) = R_ref (1 + alpha (T_winding - T_ref)) (copper: 0.00393 /K).
  double resistance_tempco_per_K = 0;       // motor.resistance_tempco_per_K, 0..0.01
  double resistance_reference_C = 25;       // motor.resistance_reference_C, -50..200

  bool compliant() const { return shaft_stiffness_Nm_per_rad > 0; }
};

struct PmsmJointParams {
  MotorParams motor;
  double gear_ratio = 0;
  LoadParams load;
  InverterParams inverter;
  ThermalParams thermal;
  SensorParams sensors;
  double phase_current_limit_A = 0;
  SolverParams solver;
  JointImperfections imperfections;

  // Motor inertia reflected to the output plus the link: J_m N^2 + J_load.
  double output_inertia_kgm2() const {
    return motor.rotor_inertia_kgm2 * gear_ratio * gear_ratio + load.inertia_kgm2;
  }
};

// Reads and validates every key (all are required but the imperfections', whose default is 0 =
// off; values must be finite and physical).
PmsmJointParams load_pmsm_joint_params(const std::string& path);

// Throws ConfigError naming the key (and `where`) of the first imperfection out of its range.
void validate_imperfections(const JointImperfections& imperfections, const std::string& where);
void validate_encoder_delay(const SensorParams& sensors, const std::string& where);

// The repository's default file (config/joint_m107.toml), located at build time.
std::string default_joint_config_path();

}  // namespace plantar::sim
