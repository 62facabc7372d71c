#include "plantar/sim/mpu9250_model.hpp"
#include "plantar/sim/toml_reader.hpp"

namespace plantar::sim {

ImuSensorParams load_imu_sensor_params(const std::string& path) {
  const toml::table root = parse_config_file(path);
  const TableReader r(root, path);
  ImuSensorParams p;
  p.accel_noise_density_ug_per_rtHz = r.non_negative("noise.accel_density_ug_per_rtHz");
  p.gyro_noise_density_dps_per_rtHz = r.non_negative("noise.gyro_density_dps_per_rtHz");
  p.gyro_bias_max_dps = r.non_negative("bias.gyro_max_dps");
  p.mounting_error_max_deg = r.non_negative("mounting.error_max_deg");
  p.temperature_degC = r.any_finite("chip.temperature_degC");
  p.gravity_mps2 = r.positive("chip.gravity_mps2");
  const int who = r.positive_integer("chip.wrong_who_am_i");
  if (who > 0xFE || who == 0x71) {
    throw ConfigError(path + ": key 'chip.wrong_who_am_i' must be 1..0xFE and not 0x71");
  }
  p.wrong_who_am_i = static_cast<std::uint8_t>(who);
  return p;
}

std::string default_imu_config_path() {
  return PLANTAR_CONFIG_DIR "/imu_mpu9250.toml";
}

}  // namespace plantar::sim
