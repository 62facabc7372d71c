#include "plantar/sim/pmsm_joint_params.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "plantar/sim/toml_reader.hpp"

namespace plantar::sim {
namespace {

// Optional key: its value if present (finite, else ConfigError), the default otherwise.
double optional_number(const toml::table& root, const TableReader& r, std::string_view key,
                       double fallback) {
  return root.at_path(key) ? r.any_finite(key) : fallback;
}

void check_range(double value, double lo, double hi, const char* key, const std::string& where) {
  if (!(value >= lo && value <= hi)) {
    throw ConfigError(where + ": key '" + key + "' = " + std::to_string(value) + " must be in [" +
                      std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}

void read_imperfections(const toml::table& root, const TableReader& r, const std::string& path,
                        JointImperfections& m) {
  m.shaft_stiffness_Nm_per_rad = optional_number(root, r, "gear.shaft_stiffness_Nm_per_rad", 0);
  m.shaft_damping_Nms_per_rad = optional_number(root, r, "gear.shaft_damping_Nms_per_rad", 0);
  m.backlash_rad = optional_number(root, r, "gear.backlash_rad", 0);
  m.cogging_torque_Nm = optional_number(root, r, "motor.cogging_torque_Nm", 0);
  const double periods = optional_number(root, r, "motor.cogging_periods_per_rev", 0);
  const double delay = optional_number(root, r, "sensors.encoder_delay_periods", 0);
  for (const auto& [value, key] : {std::pair{periods, "motor.cogging_periods_per_rev"},
                                   std::pair{delay, "sensors.encoder_delay_periods"}}) {
    if (value != std::floor(value) || value < 0 || value > 1000) {
      r.fail(key, "must be a whole number 0..1000");
    }
  }
  m.cogging_periods_per_rev = static_cast<int>(periods);
  m.torque_ripple_fraction = optional_number(root, r, "motor.torque_ripple_fraction", 0);
  m.resistance_tempco_per_K = optional_number(root, r, "motor.resistance_tempco_per_K", 0);
  m.resistance_reference_C = optional_number(root, r, "motor.resistance_reference_C", 25);
  validate_imperfections(m, path);
}

}  // namespace

void validate_imperfections(const JointImperfections& m, const std::string& where) {
  if (m.shaft_stiffness_Nm_per_rad != 0) {
    check_range(m.shaft_stiffness_Nm_per_rad, 1e2, 1e7, "gear.shaft_stiffness_Nm_per_rad", where);
  }
  check_range(m.shaft_damping_Nms_per_rad, 0, 1e3, "gear.shaft_damping_Nms_per_rad", where);
  check_range(m.backlash_rad, 0, 0.05, "gear.backlash_rad", where);
  if (m.backlash_rad > 0 && !m.compliant()) {
    throw ConfigError(where +
                      ": key 'gear.backlash_rad' needs a compliant shaft "
                      "(gear.shaft_stiffness_Nm_per_rad > 0): the dead band sits in its spring");
  }
  check_range(m.cogging_torque_Nm, 0, 1, "motor.cogging_torque_Nm", where);
  if (m.cogging_torque_Nm > 0) {
    check_range(m.cogging_periods_per_rev, 1, 1000, "motor.cogging_periods_per_rev", where);
  }
  check_range(m.torque_ripple_fraction, 0, 0.5, "motor.torque_ripple_fraction", where);
  check_range(m.resistance_tempco_per_K, 0, 0.01, "motor.resistance_tempco_per_K", where);
  check_range(m.resistance_reference_C, -50, 200, "motor.resistance_reference_C", where);
}

void validate_encoder_delay(const SensorParams& sensors, const std::string& where) {
  check_range(sensors.encoder_delay_periods, 0, 100, "sensors.encoder_delay_periods", where);
}

PmsmJointParams load_pmsm_joint_params(const std::string& path) {
  const toml::table root = parse_config_file(path);
  const TableReader r(root, path);
  PmsmJointParams p;
  p.motor.pole_pairs = r.positive_integer("motor.pole_pairs");
  p.motor.phase_resistance_ohm = r.positive("motor.phase_resistance_ohm");
  p.motor.inductance_d_H = r.positive("motor.inductance_d_H");
  p.motor.inductance_q_H = r.positive("motor.inductance_q_H");
  p.motor.flux_linkage_Wb = r.positive("motor.flux_linkage_Wb");
  p.motor.rotor_inertia_kgm2 = r.positive("motor.rotor_inertia_kgm2");
  p.gear_ratio = r.positive("gear.ratio");
  p.load.inertia_kgm2 = r.non_negative("load.inertia_kgm2");
  p.load.gravity_torque_Nm = r.any_finite("load.gravity_torque_Nm");
  p.load.viscous_Nms_per_rad = r.non_negative("load.viscous_Nms_per_rad");
  p.load.coulomb_Nm = r.non_negative("load.coulomb_Nm");
  p.load.coulomb_smoothing_rad_s = r.positive("load.coulomb_smoothing_rad_s");
  p.inverter.bus_voltage_V = r.positive("inverter.bus_voltage_V");
  p.inverter.pwm_frequency_Hz = r.positive("inverter.pwm_frequency_Hz");
  p.inverter.dead_time_s = r.non_negative("inverter.dead_time_s");
  p.thermal.thermal_resistance_K_per_W = r.positive("thermal.thermal_resistance_K_per_W");
  p.thermal.thermal_time_constant_s = r.positive("thermal.thermal_time_constant_s");
  p.thermal.ambient_C = r.any_finite("thermal.ambient_C");
  p.thermal.fault_C = r.any_finite("thermal.fault_C");
  p.sensors.current_adc_bits = r.positive_integer("sensors.current_adc_bits");
  p.sensors.current_adc_range_A = r.positive("sensors.current_adc_range_A");
  p.sensors.current_noise_sigma_A = r.non_negative("sensors.current_noise_sigma_A");
  p.sensors.motor_encoder_bits = r.positive_integer("sensors.motor_encoder_bits");
  p.sensors.output_encoder_bits = r.positive_integer("sensors.output_encoder_bits");
  p.sensors.bus_adc_bits = r.positive_integer("sensors.bus_adc_bits");
  p.sensors.bus_adc_full_scale_V = r.positive("sensors.bus_adc_full_scale_V");
  p.sensors.temperature_adc_bits = r.positive_integer("sensors.temperature_adc_bits");
  p.sensors.temperature_adc_min_C = r.any_finite("sensors.temperature_adc_min_C");
  p.sensors.temperature_adc_max_C = r.any_finite("sensors.temperature_adc_max_C");
  if (!(p.sensors.temperature_adc_max_C > p.sensors.temperature_adc_min_C)) {
    throw ConfigError(path + ": sensors.temperature_adc_max_C must exceed temperature_adc_min_C");
  }
  p.phase_current_limit_A = r.positive("limits.phase_current_A");
  const std::string method = r.text("solver.method");
  if (method == "cvode-bdf") {
    p.solver.method = IntegrationMethod::kCvodeBdf;
  } else if (method == "arkode-erk") {
    p.solver.method = IntegrationMethod::kArkodeErk;
  } else {
    throw ConfigError(path +
                      ": key 'solver.method' must be \"cvode-bdf\" or \"arkode-erk\", not \"" +
                      method + "\"");
  }
  const double fixed_steps = r.non_negative("solver.erk_fixed_steps_per_advance");
  if (fixed_steps != std::floor(fixed_steps) || fixed_steps > 1000) {
    throw ConfigError(path +
                      ": key 'solver.erk_fixed_steps_per_advance' must be an integer 0..1000");
  }
  p.solver.erk_fixed_steps_per_advance = static_cast<int>(fixed_steps);
  p.solver.relative_tolerance = r.positive("solver.relative_tolerance");
  p.solver.absolute_tolerance_current_A = r.positive("solver.absolute_tolerance_current_A");
  p.solver.absolute_tolerance_angle_rad = r.positive("solver.absolute_tolerance_angle_rad");
  p.solver.absolute_tolerance_speed_rad_s = r.positive("solver.absolute_tolerance_speed_rad_s");
  read_imperfections(root, r, path, p.imperfections);
  p.sensors.encoder_delay_periods =
      static_cast<int>(optional_number(root, r, "sensors.encoder_delay_periods", 0));
  validate_encoder_delay(p.sensors, path);
  return p;
}

std::string default_joint_config_path() {
  return PLANTAR_CONFIG_DIR "/joint_m107.toml";
}

}  // namespace plantar::sim
