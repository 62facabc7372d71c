// The SoftFoot model (softfoot_model.hpp) from its design numbers, as config/softfoot.toml holds
// them: the one construction that the simulator's loader (sim/softfoot_params) and the host's
// (host/softfoot/model_config) share. Generic over the configuration reader so that this header
// needs no TOML library: a Reader has
//   double positive(key), non_negative(key);           // dotted keys, "arch.heel_pin_mm"
//   numbers<N>(key) -> std::array<double, N>;           // exactly N finite numbers
//   texts(key, n)   -> a container of n strings;
//   [[noreturn]] fail(key, what);
// and reports every bad or missing key itself. Host-side only (the readers allocate).
#pragma once

#include "plantar/common/softfoot_model.hpp"

namespace plantar::softfoot {
namespace model_build {

inline constexpr double kMm = 1e-3;
inline constexpr double kDeg = 3.14159265358979323846 / 180.0;

template <class Reader, class Key>
Vec2 point_mm(const Reader& r, const Key& key) {
  const auto v = r.template numbers<2>(key);
  return {v[0] * kMm, v[1] * kMm};
}

template <class Reader, class Key, class Name>
int body_by_name(const Reader& r, const Key& key, const Name& name) {
  for (int b = 0; b < kBodyCount; ++b) {
    if (name == kBodyNames[b]) return b;
  }
  r.fail(key, "names an unknown body '" + name + "' (h p a m f1..f6 t1 t2)");
}

inline RollingPair make_pair(int a, int b, const Vec2& centre_a, double radius_m,
                             double stiffness) {
  RollingPair pair;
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
template <class Reader>
Vec2 build_fascia(const Reader& r, const ChainLayout& layout, const Vec2& heel_centre,
                  SoftFootModel& m, int& route) {
  const double radius = r.positive("fascia.rolling_radius_mm") * kMm;
  const double length = r.positive("fascia.phalanx_length_mm") * kMm;
  const double k = r.positive("fascia.ligament_stiffness_Nm_per_rad");
  const double pad_radius = r.positive("fascia.pad_radius_mm") * kMm;
  const double pad_drop = r.non_negative("fascia.pad_drop_mm") * kMm;
  const Vec2 eyelet{0.0, -layout.eyelet_offset_m};
  Vec2 centre = heel_centre;
  int body = kHeel;
  for (int i = 0; i < kFasciaPhalanges; ++i) {
    const int phalanx = kFascia1 + i;
    m.pairs[i] = make_pair(body, phalanx, centre, radius, k);
    const Vec2 left = m.pairs[i].centre_b_m;
    const Vec2 right = left + Vec2{length, 0.0};
    m.tendon_route[route++] = {phalanx, left + eyelet};
    m.tendon_route[route++] = {phalanx, right + eyelet};
    m.pads[kFirstFasciaPad + i] = {
        phalanx, Vec2{0.5 * (left.x() + right.x()), layout.line_y_m - pad_drop}, pad_radius};
    centre = right;
    body = phalanx;
  }
  m.pairs[kClosingPair] = make_pair(body, kMetacarpus, centre, radius, k);
  return m.pairs[kClosingPair].centre_b_m;
}

template <class Reader>
void build_toe(const Reader& r, const ChainLayout& layout, const Vec2& toe_centre, SoftFootModel& m,
               int& route) {
  const double radius = r.positive("toe.rolling_radius_mm") * kMm;
  const double length = r.positive("toe.phalanx_length_mm") * kMm;
  const double k = r.positive("toe.ligament_stiffness_Nm_per_rad");
  const Vec2 eyelet{0.0, -layout.eyelet_offset_m};
  m.tendon_route[route++] = {kMetacarpus, toe_centre + eyelet};
  Vec2 centre = toe_centre;
  int body = kMetacarpus;
  for (int i = 0; i < kToePhalanges; ++i) {
    const int phalanx = kToe1 + i;
    m.pairs[kFirstToePair + i] = make_pair(body, phalanx, centre, radius, k);
    const Vec2 left = m.pairs[kFirstToePair + i].centre_b_m;
    m.tendon_route[route++] = {phalanx, left + eyelet};  // t2's is the tendon's anchor
    if (i + 1 < kToePhalanges) {
      const Vec2 right = left + Vec2{length, 0.0};
      m.tendon_route[route++] = {phalanx, right + eyelet};
      centre = right;
    } else {
      const double tip = r.positive("toe.tip_pad_offset_mm") * kMm;
      m.pads[kToeTipPad] = {
          phalanx,
          Vec2{left.x() + tip, layout.line_y_m - r.non_negative("toe.tip_pad_drop_mm") * kMm},
          r.positive("toe.tip_pad_radius_mm") * kMm};
    }
    body = phalanx;
  }
}

}  // namespace model_build

// The model of config/softfoot.toml's [arch] [load] [heel] [fascia] [metacarpus] [toe] [tendon]
// [imus]. The tendon's rest length is provisional (taut by tendon.zero_load_tension_N at the
// design posture); the simulator refines it, the estimator does not use it.
template <class Reader>
SoftFootModel build_softfoot_model(const Reader& r) {
  using namespace model_build;
  SoftFootModel m;
  const Vec2 heel_pin = point_mm(r, "arch.heel_pin_mm");
  const Vec2 ankle = point_mm(r, "arch.ankle_pin_mm");
  const Vec2 met_pin = point_mm(r, "arch.metacarpus_pin_mm");
  m.pins[0] = {kHeel, kHeelArc, heel_pin, r.non_negative("arch.heel_pin_stiffness_Nm_per_rad")};
  m.pins[1] = {kHeelArc, kFrontArch, ankle, r.non_negative("arch.ankle_pin_stiffness_Nm_per_rad")};
  m.pins[2] = {kFrontArch, kMetacarpus, met_pin,
               r.non_negative("arch.metacarpus_pin_stiffness_Nm_per_rad")};
  m.load_body = kHeelArc;
  m.load_point_m = ankle;
  m.leg_ankle_stiffness_Nm_per_rad = r.non_negative("load.leg_ankle_stiffness_Nm_per_rad");

  const Vec2 heel_centre = point_mm(r, "heel.fascia_centre_mm");
  const ChainLayout layout{heel_centre.y(), r.positive("tendon.eyelet_offset_mm") * kMm};
  m.pads[kHeelPad] = {kHeel, point_mm(r, "heel.pad_centre_mm"),
                      r.positive("heel.pad_radius_mm") * kMm};
  int route = 0;
  m.tendon_route[route++] = {kHeel, heel_centre + Vec2{0.0, -layout.eyelet_offset_m}};
  const Vec2 met_centre = build_fascia(r, layout, heel_centre, m, route);
  m.tendon_route[route++] = {kMetacarpus, met_centre + Vec2{0.0, -layout.eyelet_offset_m}};
  m.pads[kMetacarpusPad] = {kMetacarpus,
                            Vec2{met_centre.x() + r.positive("metacarpus.pad_offset_mm") * kMm,
                                 layout.line_y_m - r.non_negative("metacarpus.pad_drop_mm") * kMm},
                            r.positive("metacarpus.pad_radius_mm") * kMm};
  const Vec2 toe_centre =
      met_centre + Vec2{r.positive("metacarpus.toe_centre_offset_mm") * kMm, 0.0};
  build_toe(r, layout, toe_centre, m, route);
  if (route != kRoutePointCount)
    r.fail("tendon", "route has the wrong number of points (internal error)");

  m.tendon_stiffness_N_per_m = r.positive("tendon.stiffness_N_per_m");
  m.tendon_slack_blend_m = r.positive("tendon.slack_blend_mm") * kMm;
  m.tendon_rest_length_m = tendon_geometry(m, Poses{}).length_m -
                           tendon_stretch_for_m(m, r.non_negative("tendon.zero_load_tension_N"));

  const auto bodies = r.texts("imus.bodies", kImuCount);
  const auto mounting = r.template numbers<kImuCount>("imus.mounting_deg");
  for (int i = 0; i < kImuCount; ++i) {
    m.imus[i] = {body_by_name(r, "imus.bodies", bodies[i]), mounting[i] * kDeg};
  }
  return m;
}

}  // namespace plantar::softfoot
