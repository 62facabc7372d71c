#include "softfoot_effects.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "plantar/sim/softfoot_imu.hpp"
#include "plantar/sim/softfoot_simulator.hpp"
#include "softfoot_trials.hpp"

namespace plantar::test::softfoot_table3 {
namespace {

struct EffectCase {
  std::string name;
  std::string what;
  std::function<void(sim::SoftFootParams&)> truth;  // how the simulated foot differs
  bool known_load = false;                          // eq. 1 as written
  bool calibrate_loaded = false;                    // calibrate on a loaded posture, forced
  std::optional<sim::SoftFootTouchdown> touchdown;  // IMUs in motion: frames after a touchdown
};

// Every design point of the simulated foot moved by an independent uniform +-1 mm per
// coordinate (a rolling pair's two centres together, which keeps its 2R): manufacturing
// tolerances the estimator's nominal model does not know.
void tolerances_1mm(sim::SoftFootParams& p) {
  std::mt19937_64 rng(26);
  std::uniform_real_distribution<double> d(-0.001, 0.001);
  const auto jitter = [&] { return softfoot::Vec2{d(rng), d(rng)}; };
  auto& m = p.model;
  for (auto& pin : m.pins) pin.point_m += jitter();
  for (auto& pair : m.pairs) {
    const softfoot::Vec2 j = jitter();
    pair.centre_a_m += j;
    pair.centre_b_m += j;
  }
  for (auto& pad : m.pads) pad.centre_m += jitter();
  for (auto& route : m.tendon_route) route.point_m += jitter();
  m.load_point_m += jitter();
}

sim::SoftFootTouchdown touchdown(double after_s) {
  sim::SoftFootTouchdown td;
  td.measure_after_s = after_s;
  return td;
}

std::vector<EffectCase> effect_cases() {
  const auto friction = [](double mu) {
    return [mu](sim::SoftFootParams& p) { p.pad_friction_coefficient = mu; };
  };
  const auto joint_friction = [](double torque_Nm) {
    return [torque_Nm](sim::SoftFootParams& p) { p.joint_friction_torque_Nm = torque_Nm; };
  };
  const auto offset = [](double dx_m) {
    return [dx_m](sim::SoftFootParams& p) { p.contact_offset_x_m.fill(dx_m); };
  };
  const auto make = [](std::string name, std::string what,
                       std::function<void(sim::SoftFootParams&)> truth, bool known_load = false,
                       bool calibrate_loaded = false,
                       std::optional<sim::SoftFootTouchdown> td = std::nullopt) {
    return EffectCase{std::move(name), std::move(what), std::move(truth), known_load,
                      calibrate_loaded, td};
  };
  return {
      make("nominal", "the paper's run again (H-1..H-3 hold in the simulation)",
           [](sim::SoftFootParams&) {}),
      make("eq1_known_load", "seed 001 eq. 1 as written: W = 12 N given, least squares",
           [](sim::SoftFootParams&) {}, true),
      make("tolerances_1mm", "every design point of the real foot off by up to +-1 mm",
           tolerances_1mm),
      make("contact_off_centre_toe_1mm", "every pad touches 1 mm toe-wards of its centre (H-3)",
           offset(0.001)),
      make("contact_off_centre_heel_1mm", "every pad touches 1 mm heel-wards of its centre (H-3)",
           offset(-0.001)),
      make("contact_off_centre_toe_3mm", "every pad touches 3 mm toe-wards of its centre (H-3)",
           offset(0.003)),
      make("contact_off_centre_heel_3mm", "every pad touches 3 mm heel-wards of its centre (H-3)",
           offset(-0.003)),
      make("pad_friction_mu_0.3", "pads stick and slip on the posts, mu = 0.3 (H-1)",
           friction(0.3)),
      make("pad_friction_mu_1.0", "pads stick and slip on the posts, mu = 1.0 (H-1)",
           friction(1.0)),
      make("joint_friction_2mNm",
           "2 mN m of dry friction in every pin and Rolamite pair (hysteresis; the ligaments "
           "carry ~10 mN m)",
           joint_friction(0.002)),
      make("joint_friction_10mNm", "10 mN m of dry friction in every pin and Rolamite pair",
           joint_friction(0.01)),
      make("imus_100ms_after_touchdown",
           "frames 100 ms after touchdown from the unloaded posture: 20 ms transition, 2 deg 30 Hz "
           "ringing and a 2 g vertical shock decaying in 30 ms",
           [](sim::SoftFootParams&) {}, false, false, touchdown(0.1)),
      make("imus_30ms_after_touchdown", "as above, 30 ms after touchdown (still ringing)",
           [](sim::SoftFootParams&) {}, false, false, touchdown(0.03)),
      make("calibrated_on_loaded_foot",
           "the mounting calibration taken on a loaded posture (refused; forced here to show why)",
           [](sim::SoftFootParams&) {}, false, true),
  };
}

nlohmann::json run_case(const sim::SoftFootParams& nominal, const softfoot::BodyAngles& reference,
                        const EffectCase& c) {
  sim::SoftFootParams truth = nominal;
  c.truth(truth);
  const sim::SoftFootSimulator sim(truth);
  const auto& model = nominal.model;  // the estimator's, and where the posts are placed
  sim::SoftFootImuSimulator imus(sim.params(), kImuSeed, kHeading_rad);
  const softfoot::BodyAngles unloaded = sim.zero_load().angles();
  imus.start_up(unloaded);
  // The loaded posture a careless calibration would use: phalanx 3 on the 11 mm post.
  const softfoot::BodyAngles at_rest =
      c.calibrate_loaded ? sim.solve(terrain(model, softfoot::kFirstFasciaPad + 2, 0.011), kLoad_N)
                               .angles()
                         : unloaded;
  std::vector<softfoot::ImuFrame> calibration;
  for (int i = 0; i < kCalibrationFrames; ++i) calibration.push_back(imus.measure(at_rest, i));
  nlohmann::json j = {{"what", c.what}};
  // A refused calibration is reported, then forced (tolerance check off) to show what accepting
  // it would have cost: the figures are then the forced calibration's ("forced_calibration").
  softfoot::SoftFootEstimatorSettings strict, forced;
  strict.max_calibration_spread_rad = 0.5 * 3.14159265358979323846 / 180.0;  // a still foot
  forced.max_mounting_offset_rad = 1.0;
  softfoot::SoftFootEstimator checked(model, strict), careless(model, forced);
  softfoot::SoftFootEstimator* estimator = &checked;
  try {
    checked.calibrate(calibration, reference);
    j["calibration"] = "accepted";
  } catch (const softfoot::CalibrationRefused& e) {
    j["calibration"] = std::string("refused: ") + e.what();
    careless.calibrate(calibration, reference);
    estimator = &careless;
  }
  j["forced_calibration"] = estimator == &careless;
  std::vector<Trial> trials;
  double time_s = kCalibrationFrames;
  nlohmann::json unsolved = nlohmann::json::array();  // postures the simulated foot cannot take
  double max_tangential_N = 0;  // the largest pad friction force over the postures
  for (int position = 1; position <= kFasciaPhalanges; ++position) {
    for (const double height_mm : kHeights_mm) {
      sim::SoftFootEquilibrium eq;
      try {
        eq = sim.solve(terrain(model, position, height_mm * 1e-3), kLoad_N);
      } catch (const std::runtime_error& e) {
        unsolved.push_back({{"position", position}, {"height_mm", height_mm}, {"why", e.what()}});
        continue;
      }
      for (const auto& pad : eq.pads) {
        max_tangential_N = std::max(max_tangential_N, std::abs(pad.tangential_force_N));
      }
      for (int rep = 0; rep < kRepetitions; ++rep) {
        time_s += 1.0;
        const softfoot::ImuFrame frame =
            c.touchdown ? imus.measure_touchdown(unloaded, eq.angles(), time_s, *c.touchdown)
                        : imus.measure(eq.angles(), time_s);
        trials.push_back(score(position, height_mm, rep, eq,
                               c.known_load ? estimator->estimate_with_known_load(frame, kLoad_N)
                                            : estimator->estimate(frame)));
      }
    }
  }
  j["unsolved_postures"] = unsolved;
  j["max_pad_friction_N"] = max_tangential_N;
  if (trials.empty()) {
    j["error"] = "the simulated foot took none of the postures";
    return j;
  }
  const Figures f = figures(trials);
  j["min_diag_pct"] = f.min_diag;
  j["mean_abs_eT_pct"] = f.mean_abs_eT;
  j["invalid_estimates"] = f.invalid;
  j["trials_not_three_contacts"] = f.not_three_contacts;
  j["diagonal_pct"] = nlohmann::json::array();
  for (int a = 0; a < 6; ++a) j["diagonal_pct"].push_back(f.confusion[a][a]);
  j["trials"] = trials.size();
  j["issue7_bar_holds"] = f.min_diag >= kBarMinDiag_pct && f.mean_abs_eT <= kBarMeanAbsET_pct &&
                          f.invalid == 0 && unsolved.empty();
  return j;
}

}  // namespace

nlohmann::json run_effect_cases(const sim::SoftFootParams& nominal,
                                const softfoot::BodyAngles& nominal_unloaded, std::ostream& table) {
  nlohmann::json out;
  table << "\nIssue 26: Table III when the simulated foot breaks the estimator's hypotheses\n"
        << "case                          min diag [%]  mean |e_T| [%]  invalid  diagonal 1..6 "
           "[%]                     issue 7 bar\n";
  for (const EffectCase& c : effect_cases()) {
    nlohmann::json j;
    try {
      j = run_case(nominal, nominal_unloaded, c);
    } catch (const std::exception& e) {  // e.g. a forced calibration beyond the tolerance
      j = {{"what", c.what}, {"error", e.what()}};
    }
    char line[320];
    if (j.contains("min_diag_pct")) {
      std::string diag;
      for (const auto& d : j["diagonal_pct"]) {
        char v[16];
        std::snprintf(v, sizeof v, " %5.1f", d.get<double>());
        diag += v;
      }
      std::snprintf(line, sizeof line, "%-29s %12.1f  %14.2f  %7d  %-38s %s", c.name.c_str(),
                    j["min_diag_pct"].get<double>(), j["mean_abs_eT_pct"].get<double>(),
                    j["invalid_estimates"].get<int>(), diag.c_str(),
                    j["issue7_bar_holds"].get<bool>() ? "holds" : "FAILS");
      table << line << '\n';
      if (!j["unsolved_postures"].empty()) {
        table << "    " << j["unsolved_postures"].size()
              << " of 24 postures have no simulated equilibrium (their trials are missing)\n";
      }
    } else {
      table << c.name << ": no figures (" << (j.contains("error") ? j["error"] : j["calibration"])
            << ")\n";
    }
    if (j.contains("calibration") && j["calibration"] != "accepted") {
      table << "    calibration " << j["calibration"].get<std::string>()
            << "\n    (the figures above: with that calibration forced)\n";
    }
    out[c.name] = j;
  }
  return out;
}

}  // namespace plantar::test::softfoot_table3
