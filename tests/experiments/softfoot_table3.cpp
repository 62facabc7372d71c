// Experiment softfoot-table3 (seed 001 §V, Table III, Fig. 6-7; issue 7): the SoftFoot pressed
// with W = 12 N onto three point obstacles - heel and metacarpus on fixed posts, a sliding post
// under fascia phalanx 1..6 at heights 7, 11, 15, 19 mm - simulated by the quasi-static model,
// seen through the 13 simulated IMUs (noise, mounting errors, bias, Madgwick, Q15), estimated by
// the posture-to-force estimator. 8 trials per position (each height twice, independent noise).
// Writes out/softfoot-table3/{summary.json, table.txt, trials.csv, postures.json, *.png}; exits 1
// unless the bar holds (bar_met) with no invalid estimate.
//
// The paper gives the obstacle support heights, not their heights relative to the fixed obstacles
// (whose supports it does not give). We put the fixed posts' tops at kFixedTop_m = 13 mm, so the
// sliding post stands -6, -2, +2, +6 mm relative to them; the unloaded fascia pads hang 7 mm
// below the heel-metacarpus line (config/softfoot.toml), so the obstacle lifts the phalanx 1-13 mm.
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "experiment_args.hpp"
#include "plantar/sim/softfoot_imu.hpp"
#include "plantar/sim/softfoot_simulator.hpp"
#include "plantar/softfoot/estimator.hpp"
#include "softfoot_effects.hpp"
#include "softfoot_trials.hpp"

namespace {

using namespace plantar::test::softfoot_table3;

using namespace plantar;
namespace fs = std::filesystem;
using softfoot::kFasciaPhalanges;

// A body outline for the posture plot: the design points of a chain, placed by the poses.
nlohmann::json polyline(const softfoot::Poses& poses,
                        const std::vector<std::pair<int, softfoot::Vec2>>& pts,
                        const softfoot::Vec2& shift) {
  nlohmann::json line = nlohmann::json::array();
  for (const auto& [body, p] : pts) {
    const softfoot::Vec2 w = softfoot::world_point(poses[body], p) + shift;
    line.push_back({w.x() * 1e3, w.y() * 1e3});
  }
  return line;
}

// The foot drawn as in Fig. 6: arch, heel and metacarpus, the fascia through its rolling
// centres, the toe; every pad with its force.
nlohmann::json posture_json(const softfoot::SoftFootModel& m, const softfoot::Poses& poses,
                            const softfoot::Vec2& shift) {
  using softfoot::kHeel;
  using softfoot::kMetacarpus;
  std::vector<std::pair<int, softfoot::Vec2>> fascia, toe;
  fascia.emplace_back(kHeel, m.pairs[0].centre_a_m);
  for (int i = 0; i <= softfoot::kClosingPair; ++i) {
    fascia.emplace_back(m.pairs[i].body_b, m.pairs[i].centre_b_m);
    if (i < softfoot::kClosingPair) {
      fascia.emplace_back(m.pairs[i + 1].body_a, m.pairs[i + 1].centre_a_m);
    }
  }
  toe.emplace_back(kMetacarpus, m.pairs[softfoot::kFirstToePair].centre_a_m);
  for (int i = softfoot::kFirstToePair; i < softfoot::kPairCount; ++i) {
    toe.emplace_back(m.pairs[i].body_b, m.pairs[i].centre_b_m);
    if (i + 1 < softfoot::kPairCount) {
      toe.emplace_back(m.pairs[i + 1].body_a, m.pairs[i + 1].centre_a_m);
    }
  }
  toe.emplace_back(softfoot::kToe2, m.pads[softfoot::kToeTipPad].centre_m);
  const auto& pins = m.pins;
  nlohmann::json j;
  j["arch"] = polyline(poses,
                       {{softfoot::kHeelArc, pins[0].point_m},
                        {softfoot::kHeelArc, pins[1].point_m},
                        {softfoot::kFrontArch, pins[2].point_m}},
                       shift);
  j["heel"] = polyline(
      poses, {{kHeel, m.pads[softfoot::kHeelPad].centre_m}, {kHeel, pins[0].point_m}}, shift);
  j["metacarpus"] = polyline(poses,
                             {{kMetacarpus, pins[2].point_m},
                              {kMetacarpus, m.pads[softfoot::kMetacarpusPad].centre_m},
                              {kMetacarpus, m.pairs[softfoot::kFirstToePair].centre_a_m}},
                             shift);
  j["fascia"] = polyline(poses, fascia, shift);
  j["toe"] = polyline(poses, toe, shift);
  nlohmann::json phalanges = nlohmann::json::array();  // rolling centres and pad of each f_i
  for (int i = 0; i < kFasciaPhalanges; ++i) {
    const int body = softfoot::kFascia1 + i;
    phalanges.push_back(polyline(poses,
                                 {{body, m.pairs[i].centre_b_m},
                                  {body, m.pads[softfoot::kFirstFasciaPad + i].centre_m},
                                  {body, m.pairs[i + 1].centre_a_m}},
                                 shift));
  }
  j["phalanges"] = phalanges;
  nlohmann::json pads = nlohmann::json::array();
  for (const auto& pad : m.pads) {
    const softfoot::Vec2 c = softfoot::world_point(poses[pad.body], pad.centre_m) + shift;
    pads.push_back({{"x_mm", c.x() * 1e3}, {"y_mm", c.y() * 1e3}, {"r_mm", pad.radius_m * 1e3}});
  }
  j["pads"] = pads;
  return j;
}

nlohmann::json matrix_json(const double (&m)[4][6]) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& row : m) {
    j.push_back(std::vector<double>(std::begin(row), std::end(row)));
  }
  return j;
}

void print_tables(const Figures& f, std::ostream& out) {
  char line[256];
  out << "Table III (seed 001): confusion matrix, % of 8 trials per actual position\n"
      << "(this run; the paper's in brackets)\n\n                    Estimated position\n"
      << "Actual     Pos. 1     Pos. 2     Pos. 3     Pos. 4     Pos. 5     Pos. 6\n";
  for (int a = 0; a < 6; ++a) {
    std::snprintf(line, sizeof line, "Pos. %d ", a + 1);
    out << line;
    for (int e = 0; e < 6; ++e) {
      std::snprintf(line, sizeof line, " %5.1f(%4.1f)", f.confusion[a][e], kPaperConfusion[a][e]);
      out << line;
    }
    out << '\n';
  }
  std::snprintf(line, sizeof line,
                "\nminimum diagonal %.1f %% (paper 0.0 %%), mean |e_T| %.2f %%\n\n", f.min_diag,
                f.mean_abs_eT);
  out << line;
  out << "Fig. 7: relative errors (eq. 13-14), %, mean of the 2 trials per cell\n"
      << "height  error   pos 1   pos 2   pos 3   pos 4   pos 5   pos 6\n";
  const char* names[] = {"e_p", "e_m", "e_h", "e_T"};
  for (int h = 0; h < 4; ++h) {
    const double* rows[] = {f.e_p[h], f.e_m[h], f.e_h[h], f.e_T[h]};
    for (int k = 0; k < 4; ++k) {
      std::snprintf(line, sizeof line, "%3.0f mm  %-5s", kHeights_mm[h], names[k]);
      out << line;
      for (int p = 0; p < 6; ++p) {
        std::snprintf(line, sizeof line, " %7.2f", rows[k][p]);
        out << line;
      }
      out << '\n';
    }
  }
}

void write_csv(const fs::path& path, const std::vector<Trial>& trials) {
  std::ofstream f(path);
  f << "position,height_mm,repetition,valid,status,identified,true_phalanx_N,true_metacarpus_N,"
       "true_heel_N,est_phalanx_N,est_metacarpus_N,est_heel_N,e_p,e_m,e_h,e_T,est_load_N,"
       "true_tendon_N,est_tendon_N,rcond,three_contacts\n";
  for (const Trial& t : trials) {
    f << t.position << ',' << t.height_mm << ',' << t.repetition << ',' << t.valid << ','
      << t.status << ',' << t.identified << ',' << t.truth.phalanx << ',' << t.truth.metacarpus
      << ',' << t.truth.heel << ',' << t.estimate.phalanx << ',' << t.estimate.metacarpus << ','
      << t.estimate.heel << ',' << t.e_p << ',' << t.e_m << ',' << t.e_h << ',' << t.e_T << ','
      << t.load_N << ',' << t.tendon_true_N << ',' << t.tendon_N << ',' << t.rcond << ','
      << t.three_contacts << '\n';
  }
}

}  // namespace

int main(int argc, char** argv) {
  const auto args = plantar::test::parse_experiment_args(argc, argv);
  fs::create_directories(args.out_dir);
  try {
    const sim::SoftFootSimulator sim(
        sim::load_softfoot_params(sim::default_softfoot_config_path()));
    const auto& model = sim.params().model;
    const sim::SoftFootEquilibrium unloaded = sim.zero_load();
    sim::SoftFootImuSimulator imus(sim.params(), kImuSeed, kHeading_rad);
    imus.start_up(unloaded.angles());
    std::vector<softfoot::ImuFrame> calibration;
    calibration.reserve(kCalibrationFrames);
    for (int i = 0; i < kCalibrationFrames; ++i) {
      calibration.push_back(imus.measure(unloaded.angles(), i));
    }
    softfoot::SoftFootEstimator estimator(model);
    estimator.calibrate(calibration, unloaded.angles());
    // The same frames without the mounting calibration: what the calibration buys.
    softfoot::SoftFootEstimator uncalibrated(model);
    // The same frames through a model whose every spring is off by up to ±10 % (the simulation
    // obeys the estimator's model exactly; a real foot does not).
    softfoot::SoftFootEstimator mismatched(stiffness_mismatched(model, 0.10));
    mismatched.calibrate(calibration, unloaded.angles());

    std::vector<Trial> trials, uncalibrated_trials, mismatched_trials;
    nlohmann::json postures = nlohmann::json::array();
    double time_s = kCalibrationFrames;
    for (int position = 1; position <= kFasciaPhalanges; ++position) {
      for (const double height_mm : kHeights_mm) {
        const sim::Terrain posts = terrain(model, position, height_mm * 1e-3);
        const sim::SoftFootEquilibrium eq = sim.solve(posts, kLoad_N);
        for (int rep = 0; rep < kRepetitions; ++rep) {
          const softfoot::ImuFrame frame = imus.measure(eq.angles(), time_s += 1.0);
          const softfoot::SoftFootEstimate e = estimator.estimate(frame);
          trials.push_back(score(position, height_mm, rep, eq, e));
          uncalibrated_trials.push_back(
              score(position, height_mm, rep, eq, uncalibrated.estimate(frame)));
          mismatched_trials.push_back(
              score(position, height_mm, rep, eq, mismatched.estimate(frame)));
          // Fig. 6's cases: pos. 2 / 19 mm, pos. 3 / 15 mm, pos. 6 / 7 and 11 mm.
          const bool figure6 = rep == 0 && ((position == 2 && height_mm == 19) ||
                                            (position == 3 && height_mm == 15) ||
                                            (position == 6 && height_mm <= 11));
          if (figure6 && e.has_forces) {
            // The estimate's posture has the heel pin at its design place: move it onto the
            // simulated foot's (angles are absolute, so a shift aligns the two).
            const softfoot::Vec2 shift =
                softfoot::world_point(eq.poses[softfoot::kHeel], model.pins[0].point_m) -
                softfoot::world_point(e.forces.poses[softfoot::kHeel], model.pins[0].point_m);
            nlohmann::json c;
            c["position"] = position;
            c["height_mm"] = height_mm;
            c["estimated"] = posture_json(model, e.forces.poses, shift);
            c["true"] = posture_json(model, eq.poses, softfoot::Vec2::Zero());
            c["true_N"] = pad_forces(eq);
            c["estimated_N"] = e.forces.contact_N;
            nlohmann::json p = nlohmann::json::array();
            for (const sim::Post& post : posts) {
              p.push_back({{"x_mm", post.x_m * 1e3},
                           {"half_width_mm", post.half_width_m * 1e3},
                           {"top_mm", post.top_m * 1e3}});
            }
            c["posts"] = p;
            postures.push_back(c);
          }
        }
      }
    }

    const Figures f = figures(trials);
    const Figures raw = figures(uncalibrated_trials);
    const Figures off = figures(mismatched_trials);
    std::ofstream table(args.out_dir / "table.txt");
    print_tables(f, table);
    print_tables(f, std::cout);
    const bool bar = f.min_diag >= kBarMinDiag_pct && f.mean_abs_eT <= kBarMeanAbsET_pct;
    std::printf(
        "bar (every position >= 95 %%, mean |e_T| <= 5 %%): %s; invalid estimates %d, "
        "trials without exactly heel + phalanx + metacarpus in contact %d\n",
        bar ? "met" : "NOT met", f.invalid, f.not_three_contacts);
    std::printf(
        "without the mounting calibration (same frames): minimum diagonal %.1f %%, mean |e_T| "
        "%.2f %%, invalid %d\n",
        raw.min_diag, raw.mean_abs_eT, raw.invalid);
    std::printf(
        "with every spring of the estimator's model off by up to 10 %%: minimum diagonal %.1f %%, "
        "mean |e_T| %.2f %%, invalid %d\n",
        off.min_diag, off.mean_abs_eT, off.invalid);

    nlohmann::json summary;
    nlohmann::json confusion = nlohmann::json::array(), paper = nlohmann::json::array();
    for (int a = 0; a < 6; ++a) {
      confusion.push_back(
          std::vector<double>(std::begin(f.confusion[a]), std::end(f.confusion[a])));
      paper.push_back(
          std::vector<double>(std::begin(kPaperConfusion[a]), std::end(kPaperConfusion[a])));
    }
    summary["confusion_pct"] = confusion;
    summary["min_diag_pct"] = f.min_diag;
    summary["mean_abs_eT_pct"] = f.mean_abs_eT;
    summary["paper_confusion_pct"] = paper;
    summary["e_p_pct"] = matrix_json(f.e_p);  // [height][position], heights below
    summary["e_m_pct"] = matrix_json(f.e_m);
    summary["e_h_pct"] = matrix_json(f.e_h);
    summary["e_T_pct"] = matrix_json(f.e_T);
    summary["heights_mm"] = kHeights_mm;
    summary["trials"] = trials.size();
    summary["invalid_estimates"] = f.invalid;
    summary["trials_not_three_contacts"] = f.not_three_contacts;
    summary["load_N"] = kLoad_N;
    summary["fixed_post_top_mm"] = kFixedTop_m * 1e3;
    summary["imu_seed"] = kImuSeed;
    summary["bar_min_diag_pct"] = kBarMinDiag_pct;  // issue 7: every position >= 95 %
    summary["bar_mean_abs_eT_pct"] = kBarMeanAbsET_pct;
    summary["bar_met"] = bar && f.invalid == 0;
    summary["uncalibrated_min_diag_pct"] = raw.min_diag;
    summary["uncalibrated_mean_abs_eT_pct"] = raw.mean_abs_eT;
    summary["stiffness_mismatch_10pct_min_diag_pct"] = off.min_diag;
    summary["stiffness_mismatch_10pct_mean_abs_eT_pct"] = off.mean_abs_eT;
    std::ostringstream effects_table;
    summary["effects"] = run_effect_cases(
        sim::load_softfoot_params(sim::default_softfoot_config_path()), unloaded.angles(),
        effects_table);
    std::cout << effects_table.str();
    table << effects_table.str();
    std::ofstream(args.out_dir / "summary.json") << summary.dump(2) << '\n';
    std::ofstream(args.out_dir / "postures.json") << postures.dump(1) << '\n';
    write_csv(args.out_dir / "trials.csv", trials);
    plantar::test::plot(args, "plot_softfoot_table3.py");
    return bar && f.invalid == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "softfoot-table3: " << e.what() << '\n';
    return 1;
  }
}
