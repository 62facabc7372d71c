#include "plantar/sim/pmsm_joint_params.hpp"

#include <cmath>

#include "toml_reader.hpp"

namespace plantar::sim {

PmsmJointParams load_pmsm_joint_params(const std::string& path) {
  const toml::table root = detail::parse_config_file(path);
  const detail::TableReader r(root, path);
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
  return p;
}

std::string default_joint_config_path() {
  return PLANTAR_CONFIG_DIR "/joint_m107.toml";
}

}  // namespace plantar::sim
