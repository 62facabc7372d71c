#include "plantar/sim/softfoot_params.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "plantar/sim/toml_reader.hpp"

namespace plantar::sim {
namespace {

using softfoot::Vec2;
constexpr double kMm = 1e-3;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

Vec2 point_mm(const TableReader& r, std::string_view key) {
  const std::vector<double> v = r.numbers(key, 2);
  return {v[0] * kMm, v[1] * kMm};
}

int body_by_name(const TableReader& r, std::string_view key, const std::string& name) {
  for (int b = 0; b < softfoot::kBodyCount; ++b) {
    if (name == softfoot::kBodyNames[b]) {
      return b;
    }
  }
  r.fail(key, "names an unknown body '" + name + "' (h p a m f1..f6 t1 t2)");
}

softfoot::RollingPair make_pair(int a, int b, const Vec2& centre_a, double radius_m,
                                double stiffness) {
  softfoot::RollingPair pair;
  pair.body_a = a;
  pair.body_b = b;
  pair.centre_a_m = centre_a;
  pair.centre_b_m = centre_a + Vec2{2.0 * radius_m, 0.0};  // straight along x at design
  pair.radius_m = radius_m;
  pair.stiffness_Nm_per_rad = stiffness;
  pair.design_direction_rad = 0.0;
  return pair;
}

struct ChainLayout {
  double line_y_m = 0;  // height of every rolling centre at design
  double eyelet_offset_m = 0;
};

// Fascia pairs h-f1 .. f6-m, pads and eyelets; returns the metacarpus's fascia centre.
Vec2 build_fascia(const TableReader& r, const ChainLayout& layout, const Vec2& heel_centre,
                  softfoot::SoftFootModel& m, int& route) {
  const double radius = r.positive("fascia.rolling_radius_mm") * kMm;
  const double length = r.positive("fascia.phalanx_length_mm") * kMm;
  const double k = r.positive("fascia.ligament_stiffness_Nm_per_rad");
  const double pad_radius = r.positive("fascia.pad_radius_mm") * kMm;
  const double pad_drop = r.non_negative("fascia.pad_drop_mm") * kMm;
  const Vec2 eyelet{0.0, -layout.eyelet_offset_m};
  Vec2 centre = heel_centre;
  int body = softfoot::kHeel;
  for (int i = 0; i < softfoot::kFasciaPhalanges; ++i) {
    const int phalanx = softfoot::kFascia1 + i;
    m.pairs[i] = make_pair(body, phalanx, centre, radius, k);
    const Vec2 left = m.pairs[i].centre_b_m;
    const Vec2 right = left + Vec2{length, 0.0};
    m.tendon_route[route++] = {phalanx, left + eyelet};
    m.tendon_route[route++] = {phalanx, right + eyelet};
    m.pads[softfoot::kFirstFasciaPad + i] = {
        phalanx, Vec2{0.5 * (left.x() + right.x()), layout.line_y_m - pad_drop}, pad_radius};
    centre = right;
    body = phalanx;
  }
  m.pairs[softfoot::kClosingPair] = make_pair(body, softfoot::kMetacarpus, centre, radius, k);
  return m.pairs[softfoot::kClosingPair].centre_b_m;
}

void build_toe(const TableReader& r, const ChainLayout& layout, const Vec2& toe_centre,
               softfoot::SoftFootModel& m, int& route) {
  const double radius = r.positive("toe.rolling_radius_mm") * kMm;
  const double length = r.positive("toe.phalanx_length_mm") * kMm;
  const double k = r.positive("toe.ligament_stiffness_Nm_per_rad");
  const Vec2 eyelet{0.0, -layout.eyelet_offset_m};
  m.tendon_route[route++] = {softfoot::kMetacarpus, toe_centre + eyelet};
  Vec2 centre = toe_centre;
  int body = softfoot::kMetacarpus;
  for (int i = 0; i < softfoot::kToePhalanges; ++i) {
    const int phalanx = softfoot::kToe1 + i;
    m.pairs[softfoot::kFirstToePair + i] = make_pair(body, phalanx, centre, radius, k);
    const Vec2 left = m.pairs[softfoot::kFirstToePair + i].centre_b_m;
    m.tendon_route[route++] = {phalanx, left + eyelet};  // t2's is the tendon's anchor
    if (i + 1 < softfoot::kToePhalanges) {
      const Vec2 right = left + Vec2{length, 0.0};
      m.tendon_route[route++] = {phalanx, right + eyelet};
      centre = right;
    } else {
      const double tip = r.positive("toe.tip_pad_offset_mm") * kMm;
      m.pads[softfoot::kToeTipPad] = {
          phalanx,
          Vec2{left.x() + tip, layout.line_y_m - r.non_negative("toe.tip_pad_drop_mm") * kMm},
          r.positive("toe.tip_pad_radius_mm") * kMm};
    }
    body = phalanx;
  }
}

void build_model(const TableReader& r, SoftFootParams& p) {
  softfoot::SoftFootModel& m = p.model;
  const Vec2 heel_pin = point_mm(r, "arch.heel_pin_mm");
  const Vec2 ankle = point_mm(r, "arch.ankle_pin_mm");
  const Vec2 met_pin = point_mm(r, "arch.metacarpus_pin_mm");
  m.pins[0] = {softfoot::kHeel, softfoot::kHeelArc, heel_pin,
               r.non_negative("arch.heel_pin_stiffness_Nm_per_rad")};
  m.pins[1] = {softfoot::kHeelArc, softfoot::kFrontArch, ankle,
               r.non_negative("arch.ankle_pin_stiffness_Nm_per_rad")};
  m.pins[2] = {softfoot::kFrontArch, softfoot::kMetacarpus, met_pin,
               r.non_negative("arch.metacarpus_pin_stiffness_Nm_per_rad")};
  m.load_body = softfoot::kHeelArc;
  m.load_point_m = ankle;
  m.leg_ankle_stiffness_Nm_per_rad = r.non_negative("load.leg_ankle_stiffness_Nm_per_rad");

  const Vec2 heel_centre = point_mm(r, "heel.fascia_centre_mm");
  const ChainLayout layout{heel_centre.y(), r.positive("tendon.eyelet_offset_mm") * kMm};
  m.pads[softfoot::kHeelPad] = {softfoot::kHeel, point_mm(r, "heel.pad_centre_mm"),
                                r.positive("heel.pad_radius_mm") * kMm};
  int route = 0;
  m.tendon_route[route++] = {softfoot::kHeel, heel_centre + Vec2{0.0, -layout.eyelet_offset_m}};
  const Vec2 met_centre = build_fascia(r, layout, heel_centre, m, route);
  m.tendon_route[route++] = {softfoot::kMetacarpus,
                             met_centre + Vec2{0.0, -layout.eyelet_offset_m}};
  m.pads[softfoot::kMetacarpusPad] = {
      softfoot::kMetacarpus,
      Vec2{met_centre.x() + r.positive("metacarpus.pad_offset_mm") * kMm,
           layout.line_y_m - r.non_negative("metacarpus.pad_drop_mm") * kMm},
      r.positive("metacarpus.pad_radius_mm") * kMm};
  const Vec2 toe_centre =
      met_centre + Vec2{r.positive("metacarpus.toe_centre_offset_mm") * kMm, 0.0};
  build_toe(r, layout, toe_centre, m, route);
  if (route != softfoot::kRoutePointCount) {
    r.fail("tendon", "route has the wrong number of points (internal error)");
  }

  m.tendon_stiffness_N_per_m = r.positive("tendon.stiffness_N_per_m");
  m.tendon_slack_blend_m = r.positive("tendon.slack_blend_mm") * kMm;
  p.zero_load_tendon_tension_N = r.non_negative("tendon.zero_load_tension_N");
  // Provisional (taut by zero_load_tension_N at the design posture); SoftFootSimulator sets the
  // rest length so that the tension is zero_load_tension_N in the zero-load posture itself.
  m.tendon_rest_length_m = softfoot::tendon_geometry(m, softfoot::Poses{}).length_m -
                           softfoot::tendon_stretch_for_m(m, p.zero_load_tendon_tension_N);

  const std::vector<std::string> bodies = r.texts("imus.bodies", softfoot::kImuCount);
  const std::vector<double> mounting = r.numbers("imus.mounting_deg", softfoot::kImuCount);
  for (int i = 0; i < softfoot::kImuCount; ++i) {
    m.imus[i] = {body_by_name(r, "imus.bodies", bodies[i]), mounting[i] * kDeg};
  }
}

}  // namespace

SoftFootParams load_softfoot_params(const std::string& path) {
  const toml::table root = parse_config_file(path);
  const TableReader r(root, path);
  SoftFootParams p;
  build_model(r, p);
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
