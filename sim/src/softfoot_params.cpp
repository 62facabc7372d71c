#include "plantar/sim/softfoot_params.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "plantar/common/softfoot_model_build.hpp"
#include "plantar/sim/toml_reader.hpp"

namespace plantar::sim {
namespace {

using softfoot::Vec2;
constexpr double kMm = 1e-3;
constexpr double kPi = 3.14159265358979323846;

}  // namespace

SoftFootParams load_softfoot_params(const std::string& path) {
  const toml::table root = parse_config_file(path);
  const TableReader r(root, path);
  SoftFootParams p;
  p.model = softfoot::build_softfoot_model(r);
  p.zero_load_tendon_tension_N = r.non_negative("tendon.zero_load_tension_N");
  p.contact.stiffness_N_per_m = r.positive("contact.pad_stiffness_N_per_m");
  p.contact.onset_m = r.positive("contact.onset_mm") * kMm;

  SoftFootImuParams& imu = p.imu;
  imu.sample_rate_Hz = r.positive("imu.sample_rate_Hz");
  imu.noise_bandwidth_Hz = r.positive("imu.noise_bandwidth_Hz");
  imu.accel_noise_ug_per_sqrtHz = r.non_negative("imu.accel_noise_ug_per_sqrtHz");
  imu.accel_lsb_per_g = r.positive("imu.accel_lsb_per_g");
  imu.gyro_noise_deg_s_per_sqrtHz = r.non_negative("imu.gyro_noise_deg_s_per_sqrtHz");
  imu.gyro_lsb_per_deg_s = r.positive("imu.gyro_lsb_per_deg_s");
  imu.gyro_bias_max_deg_s = r.non_negative("imu.gyro_bias_max_deg_s");
  imu.mounting_error_max_deg = r.non_negative("imu.mounting_error_max_deg");
  imu.gyro_bias_calibration_s = r.non_negative("imu.gyro_bias_calibration_s");
  imu.madgwick_beta = r.non_negative("imu.madgwick_beta");
  imu.settle_time_s = r.positive("imu.settle_time_s");
  imu.gravity_m_s2 = r.positive("imu.gravity_m_s2");
  if (imu.noise_bandwidth_Hz > 0.5 * imu.sample_rate_Hz) {
    r.fail("imu.noise_bandwidth_Hz", "must not exceed half the sample rate");
  }

  p.solver.load_steps = r.positive_integer("solver.load_steps");
  p.solver.max_newton_iterations = r.positive_integer("solver.max_newton_iterations");
  p.solver.force_tolerance_N = r.positive("solver.force_tolerance_N");
  p.solver.length_scale_m = r.positive("solver.length_scale_m");
  return p;
}

std::string default_softfoot_config_path() {
  return PLANTAR_CONFIG_DIR "/softfoot.toml";
}

softfoot::SoftFootModel mirrored(const softfoot::SoftFootModel& model) {
  const auto flip = [](const Vec2& v) { return Vec2{-v.x(), v.y()}; };
  softfoot::SoftFootModel m = model;
  for (auto& pin : m.pins) {
    pin.point_m = flip(pin.point_m);
  }
  for (auto& pair : m.pairs) {
    pair.centre_a_m = flip(pair.centre_a_m);
    pair.centre_b_m = flip(pair.centre_b_m);
    pair.design_direction_rad = kPi - pair.design_direction_rad;
  }
  for (auto& pad : m.pads) {
    pad.centre_m = flip(pad.centre_m);
  }
  for (auto& rp : m.tendon_route) {
    rp.point_m = flip(rp.point_m);
  }
  m.load_point_m = flip(m.load_point_m);
  for (auto& imu : m.imus) {
    imu.mounting_angle_rad = -imu.mounting_angle_rad;
  }
  return m;
}

}  // namespace plantar::sim
