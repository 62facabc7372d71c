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

struct PmsmJointParams {
  MotorParams motor;
  double gear_ratio = 0;
  LoadParams load;
  InverterParams inverter;
  ThermalParams thermal;
  SensorParams sensors;
  double phase_current_limit_A = 0;
  SolverParams solver;

  // Motor inertia reflected to the output plus the link: J_m N^2 + J_load.
  double output_inertia_kgm2() const {
    return motor.rotor_inertia_kgm2 * gear_ratio * gear_ratio + load.inertia_kgm2;
  }
};

// Reads and validates every key (all are required; values must be finite and physical).
PmsmJointParams load_pmsm_joint_params(const std::string& path);

// The repository's default file (config/joint_m107.toml), located at build time.
std::string default_joint_config_path();

}  // namespace plantar::sim
