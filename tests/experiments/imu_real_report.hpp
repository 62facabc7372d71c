// The real-data section of experiment imu-accuracy (issue 27): where the data is, every mode at
// its defaults per trial and mean, the bars, and sweeps for orientation (imu_real_data.hpp loads
// and scores).
#pragma once

#include <cstdio>
#include <ostream>

#include <nlohmann/json.hpp>

#include "imu_real_data.hpp"

namespace plantar::test::imu_real {

// Where the data is: --real-data DIR, else $PLANTAR_IMU_REAL_DATA, else ../shared/data/imu_real
// beside the repository root. --require-real-data makes its absence a failure (the default
// reports it absent and skips the real-data bars, so CI without ../shared still passes).
struct Options {
  std::filesystem::path dir;
  bool required = false;
};

// Takes the real-data options out of argv (the rest goes to parse_experiment_args).
inline Options take_options(int& argc, char** argv, const std::filesystem::path& repo_root) {
  Options o;
  const char* env = std::getenv("PLANTAR_IMU_REAL_DATA");
  o.dir = env != nullptr && *env != '\0'
              ? std::filesystem::path(env)
              : (repo_root / ".." / "shared" / "data" / "imu_real").lexically_normal();
  int kept = 1;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--real-data" && k + 1 < argc) {
      o.dir = argv[++k];
    } else if (a == "--require-real-data") {
      o.required = true;
    } else {
      argv[kept++] = argv[k];
    }
  }
  argc = kept;
  return o;
}

// Bars (issue 27, item 4), against plain Madgwick at beta 0.1.
inline constexpr double kTrialMarginBar_deg = 0.2;  // robust - madgwick, every trial
inline constexpr double kMeanRatioBar = 0.5;        // robust mean / madgwick mean

struct Outcome {
  nlohmann::json json;
  bool bars_pass = true;  // false only when the data is there and a bar fails, or it is required
  bool error = false;     // the data is there but cannot be read
};

struct ModeScores {
  std::vector<Score> trials;
  double mean_rmse_deg() const {
    double s = 0;
    for (const Score& t : trials) {
      s += t.rmse_deg;
    }
    return trials.empty() ? NAN : s / static_cast<double>(trials.size());
  }
};

template <typename Run>
ModeScores score_all(const std::vector<Trial>& trials, Run run) {
  ModeScores m;
  for (const Trial& t : trials) {
    m.trials.push_back(run(t));
  }
  return m;
}

inline nlohmann::json mode_json(const std::vector<Trial>& trials, const ModeScores& m) {
  nlohmann::json j;
  for (std::size_t i = 0; i < trials.size(); ++i) {
    j["by_trial"][trials[i].name] = {{"incl_rmse_deg", m.trials[i].rmse_deg},
                                     {"incl_max_deg", m.trials[i].max_deg},
                                     {"samples_scored", m.trials[i].scored}};
  }
  j["mean_incl_rmse_deg"] = m.mean_rmse_deg();
  return j;
}

// Issue 27's two bars for `candidate` against Madgwick; clears `pass` when one fails.
inline nlohmann::json bars(const ModeScores& madgwick, const ModeScores& candidate, bool& pass) {
  double worst_margin = -INFINITY;
  for (std::size_t i = 0; i < candidate.trials.size(); ++i) {
    worst_margin =
        std::fmax(worst_margin, candidate.trials[i].rmse_deg - madgwick.trials[i].rmse_deg);
  }
  const double ratio = candidate.mean_rmse_deg() / madgwick.mean_rmse_deg();
  const bool margin_ok = worst_margin <= kTrialMarginBar_deg;  // false for NaN
  const bool ratio_ok = ratio <= kMeanRatioBar;
  pass = pass && margin_ok && ratio_ok;
  return {
      {"worst_trial_margin_deg", worst_margin}, {"worst_trial_margin_bar_deg", kTrialMarginBar_deg},
      {"worst_trial_margin_pass", margin_ok},   {"mean_ratio_to_madgwick", ratio},
      {"mean_ratio_bar", kMeanRatioBar},        {"mean_ratio_pass", ratio_ok}};
}

// Runs every mode at its defaults on every trial, the bars, and (for orientation only, never
// used to choose a default) Madgwick's beta and the robust mode's tau swept.
inline Outcome evaluate(const Options& o, float beta, const QuasiInertialSettings<float>& robust,
                        std::ostream& table) {
  Outcome out;
  out.json["path"] = o.dir.string();
  std::vector<Trial> trials;
  for (const auto& file : trial_files(o.dir)) {
    Trial t;
    std::string error;
    if (!load_trial(file, t, error)) {
      out.json["present"] = true;
      out.json["error"] = error;
      table << "\nReal recordings: " << error << "\n";
      out.error = true;
      out.bars_pass = false;
      return out;
    }
    trials.push_back(std::move(t));
  }
  out.json["present"] = !trials.empty();
  if (trials.empty()) {
    table << "\nReal recordings: ABSENT (no *.csv in " << o.dir.string()
          << "); real-data bars not evaluated" << (o.required ? ", but required: FAIL" : "")
          << ". Set --real-data DIR or PLANTAR_IMU_REAL_DATA.\n";
    out.json["bars"] = "not evaluated: data absent";
    out.bars_pass = !o.required;
    return out;
  }
  const ModeScores madgwick =
      score_all(trials, [&](const Trial& t) { return score_madgwick(t, beta); });
  const ModeScores quasi =
      score_all(trials, [&](const Trial& t) { return score_quasi_inertial(t, robust); });
  const ModeScores fixed =
      score_all(trials, [&](const Trial& t) { return score_madgwick_fixed(t, beta); });
  const ModeScores quasi_q30 =
      score_all(trials, [&](const Trial& t) { return score_quasi_inertial_q30(t, robust); });
  out.json["modes"]["madgwick"] = mode_json(trials, madgwick);
  out.json["modes"]["robust"] = mode_json(trials, quasi);
  out.json["modes"]["madgwick_fixed"] = mode_json(trials, fixed);
  out.json["modes"]["robust_q30"] = mode_json(trials, quasi_q30);
  table << "\nReal recordings (" << o.dir.string() << "), inclination RMSE (deg), defaults\n";
  table << "trial                madgwick    robust  madgwick_fixed  robust_q30\n";
  for (std::size_t i = 0; i < trials.size(); ++i) {
    char row[160];
    std::snprintf(row, sizeof row, "%-20s %9.3f %9.3f %15.3f %11.3f\n", trials[i].name.c_str(),
                  madgwick.trials[i].rmse_deg, quasi.trials[i].rmse_deg, fixed.trials[i].rmse_deg,
                  quasi_q30.trials[i].rmse_deg);
    table << row;
  }
  char row[240];
  std::snprintf(row, sizeof row, "%-20s %9.3f %9.3f %15.3f %11.3f\n", "mean",
                madgwick.mean_rmse_deg(), quasi.mean_rmse_deg(), fixed.mean_rmse_deg(),
                quasi_q30.mean_rmse_deg());
  table << row;
  // The bars hold for the robust mode in both arithmetics (float boards, FPU-less boards).
  out.json["bars"]["robust"] = bars(madgwick, quasi, out.bars_pass);
  out.json["bars"]["robust_q30"] = bars(madgwick, quasi_q30, out.bars_pass);
  out.json["bars"]["pass"] = out.bars_pass;
  const nlohmann::json& b = out.json["bars"];
  std::snprintf(row, sizeof row,
                "bars vs madgwick (beta %.2f): robust - madgwick on every trial <= %.1f deg: "
                "worst %+.3f (q30 %+.3f); mean ratio <= %.1f: %.3f (q30 %.3f): %s\n",
                static_cast<double>(beta), kTrialMarginBar_deg,
                b["robust"]["worst_trial_margin_deg"].get<double>(),
                b["robust_q30"]["worst_trial_margin_deg"].get<double>(), kMeanRatioBar,
                b["robust"]["mean_ratio_to_madgwick"].get<double>(),
                b["robust_q30"]["mean_ratio_to_madgwick"].get<double>(),
                out.bars_pass ? "pass" : "FAIL");
  table << row;
  // Orientation only: how the baseline and the method depend on their one main parameter.
  table << "sweeps (orientation only, not used for any default): mean RMSE\n";
  for (float b : {0.005f, 0.01f, 0.02f, 0.033f, 0.05f, 0.1f, 0.2f, 0.4f}) {
    const ModeScores m = score_all(trials, [&](const Trial& t) { return score_madgwick(t, b); });
    out.json["sweeps"]["madgwick_beta"][std::to_string(b)] = mode_json(trials, m);
    table << "  madgwick beta " << b << ": " << m.mean_rmse_deg() << "\n";
  }
  for (float tau : {1.0f, 2.0f, 3.0f, 5.0f, 10.0f}) {
    QuasiInertialSettings<float> s = robust;
    s.accel_time_constant_s = tau;
    const ModeScores m =
        score_all(trials, [&](const Trial& t) { return score_quasi_inertial(t, s); });
    out.json["sweeps"]["robust_tau_s"][std::to_string(tau)] = mode_json(trials, m);
    table << "  robust tau " << tau << " s: " << m.mean_rmse_deg() << "\n";
  }
  QuasiInertialSettings<float> no_motion_bias = robust;
  no_motion_bias.motion_bias_time_constant_s = 0.0f;
  const ModeScores nb =
      score_all(trials, [&](const Trial& t) { return score_quasi_inertial(t, no_motion_bias); });
  out.json["sweeps"]["robust_without_motion_bias"] = mode_json(trials, nb);
  table << "  robust without the in-motion bias update: " << nb.mean_rmse_deg() << "\n";
  return out;
}

}  // namespace plantar::test::imu_real
