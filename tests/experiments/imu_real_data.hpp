// Real IMU recordings with optical reference for experiment imu-accuracy (issue 27): the trials
// of ../shared/data/imu_real (its README: TUM VI, CC BY 4.0, frames, metric), kept outside the
// repository. Loads the CSVs, runs the IMU board's three filters on them exactly as the board
// would (float filters on rad/s and m/s², madgwick_fixed on integers) and scores them with the
// data's own metric: per trial the RMSE of the inclination error over the samples with a finite
// reference, headline the unweighted mean over trials. Each filter starts from the tilt of the
// first accelerometer sample and is updated from the second on, as the data's evaluate.py does;
// the sample rate is the trial's mean rate (the filters run at a fixed rate, as on the board).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "plantar/common/madgwick.hpp"
#include "plantar/common/madgwick_fixed.hpp"
#include "plantar/common/quasi_inertial_filter.hpp"
#include "plantar/common/quasi_inertial_fixed.hpp"

namespace plantar::test::imu_real {

struct Sample {
  double t_s;
  Eigen::Vector3d gyro_rad_s;
  Eigen::Vector3d accel_mps2;
  Quaterniond reference;  // NaN where the data has no valid reference
  bool has_reference;
};

struct Trial {
  std::string name;  // file stem
  std::vector<Sample> samples;
  double rate_Hz = 0;
};

inline const char* const kHeader = "t_s,gx_rad_s,gy_rad_s,gz_rad_s,ax_m_s2,ay_m_s2,az_m_s2,qw,qx,qy,qz";

// The trial in `path`; on bad content `error` names the file, the line and the reason.
inline bool load_trial(const std::filesystem::path& path, Trial& trial, std::string& error) {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line) || line != kHeader) {
    error = path.string() + ": line 1: expected the header '" + kHeader + "'";
    return false;
  }
  trial = {path.stem().string(), {}, 0};
  for (long number = 2; std::getline(in, line); ++number) {
    double v[11];
    std::stringstream cells(line);
    std::string cell;
    int n = 0;
    for (; n < 11 && std::getline(cells, cell, ','); ++n) {
      char* end = nullptr;
      v[n] = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str()) {
        n = -1;
        break;
      }
    }
    const auto where = path.string() + ": line " + std::to_string(number) + ": ";
    if (n != 11 || std::getline(cells, cell, ',')) {
      error = where + "expected 11 numeric columns";
      return false;
    }
    Sample s{v[0], {v[1], v[2], v[3]}, {v[4], v[5], v[6]}, {v[7], v[8], v[9], v[10]}, false};
    if (!std::isfinite(s.t_s) || !s.gyro_rad_s.allFinite() || !s.accel_mps2.allFinite()) {
      error = where + "time, gyro and accelerometer must be finite";
      return false;
    }
    if (!trial.samples.empty() && !(s.t_s > trial.samples.back().t_s)) {
      error = where + "time does not increase";
      return false;
    }
    const Quaterniond& q = s.reference;
    s.has_reference = std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) &&
                      std::isfinite(q.z) && q.norm() > 0.5;
    trial.samples.push_back(s);
  }
  if (trial.samples.size() < 2) {
    error = path.string() + ": fewer than 2 samples";
    return false;
  }
  trial.rate_Hz = static_cast<double>(trial.samples.size() - 1) /
                  (trial.samples.back().t_s - trial.samples.front().t_s);
  return true;
}

// Every *.csv in `dir`, sorted by name.
inline std::vector<std::filesystem::path> trial_files(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".csv") {
      files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// World up in the sensor frame, R(q)^T e_z.
inline Eigen::Vector3d up_in_sensor(const Quaterniond& q) {
  const Quaterniond u = q.normalized();
  return {2 * (u.x * u.z - u.w * u.y), 2 * (u.y * u.z + u.w * u.x),
          1 - 2 * (u.x * u.x + u.y * u.y)};
}

inline double inclination_error_deg(const Quaterniond& estimate, const Quaterniond& reference) {
  const Eigen::Vector3d a = up_in_sensor(estimate).normalized();
  const Eigen::Vector3d b = up_in_sensor(reference).normalized();
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

struct Score {
  double rmse_deg = NAN;
  double max_deg = NAN;
  long scored = 0;
};

// Scores any filter driven by `update(sample)` and read by `estimate()`.
template <typename Update, typename Estimate>
Score score(const Trial& trial, Update update, Estimate estimate) {
  double sum2 = 0, worst = 0;
  long n = 0;
  for (std::size_t i = 0; i < trial.samples.size(); ++i) {
    const Sample& s = trial.samples[i];
    if (i > 0) {
      update(s);
    }
    if (!s.has_reference) {
      continue;
    }
    const double e = inclination_error_deg(estimate(), s.reference);
    sum2 += e * e;
    worst = std::fmax(worst, e);
    ++n;
  }
  return {n > 0 ? std::sqrt(sum2 / static_cast<double>(n)) : NAN, worst, n};
}

inline Eigen::Vector3f to_float(const Eigen::Vector3d& v) {
  return v.cast<float>();
}

inline Score score_madgwick(const Trial& trial, float beta) {
  Madgwickf f;
  f.configure({beta, static_cast<float>(trial.rate_Hz)});
  f.initialise_from_accel(to_float(trial.samples[0].accel_mps2));
  return score(
      trial, [&](const Sample& s) { f.update_imu(to_float(s.gyro_rad_s), to_float(s.accel_mps2)); },
      [&] { return f.quaternion().cast<double>(); });
}

// `settings`' sample rate is replaced by the trial's.
inline Score score_quasi_inertial(const Trial& trial, QuasiInertialSettings<float> settings) {
  settings.sample_rate_Hz = static_cast<float>(trial.rate_Hz);
  QuasiInertialFilterf f;
  if (!f.configure(settings)) {
    return {};
  }
  f.initialise_from_accel(to_float(trial.samples[0].accel_mps2));
  return score(
      trial, [&](const Sample& s) { f.update_imu(to_float(s.gyro_rad_s), to_float(s.accel_mps2)); },
      [&] { return f.quaternion().cast<double>(); });
}

// The integer filters' inputs: gyro in units of 1e-5 rad/s, accelerometer of 1e-4 m/s² (finer
// than the recordings' own resolution: what is scored is the arithmetic, not a re-quantisation).
inline constexpr double kGyroUnit = 1e-5, kAccelUnit = 1e-4;

template <typename Update>
void update_integers(const Sample& s, Update update) {
  std::int32_t g[3], a[3];
  for (int i = 0; i < 3; ++i) {
    g[i] = static_cast<std::int32_t>(std::lround(s.gyro_rad_s[i] / kGyroUnit));
    a[i] = static_cast<std::int32_t>(std::lround(s.accel_mps2[i] / kAccelUnit));
  }
  update(g, a);
}

inline Quaternionf start_from_accel(const Trial& trial) {
  Quaternionf start;
  madgwick_detail::orientation_from_accel(to_float(trial.samples[0].accel_mps2), start);
  return start;
}

inline Score score_madgwick_fixed(const Trial& trial, float beta) {
  MadgwickFixed f;
  f.configure({beta, static_cast<float>(trial.rate_Hz), static_cast<float>(kGyroUnit)});
  f.reset_to(start_from_accel(trial));
  return score(
      trial,
      [&](const Sample& s) {
        update_integers(s, [&](const auto& g, const auto& a) { f.update(g, a); });
      },
      [&] { return f.quaternion().cast<double>(); });
}

// The robust mode as an FPU-less board runs it (Q30, quasi_inertial_fixed.hpp).
inline Score score_quasi_inertial_q30(const Trial& trial, QuasiInertialSettings<float> settings) {
  settings.sample_rate_Hz = static_cast<float>(trial.rate_Hz);
  QuasiInertialFixed f;
  if (!f.configure({settings, static_cast<float>(kGyroUnit), static_cast<float>(kAccelUnit)})) {
    return {};
  }
  f.reset_to(start_from_accel(trial));
  return score(
      trial,
      [&](const Sample& s) {
        update_integers(s, [&](const auto& g, const auto& a) { f.update(g, a); });
      },
      [&] { return f.quaternion().cast<double>(); });
}

}  // namespace plantar::test::imu_real

// ---- The experiment's real-data section ------------------------------------------------------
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
  o.dir = env != nullptr && *env != '\0' ? std::filesystem::path(env)
                                         : repo_root / ".." / "shared" / "data" / "imu_real";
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
  return {{"worst_trial_margin_deg", worst_margin},
          {"worst_trial_margin_bar_deg", kTrialMarginBar_deg},
          {"worst_trial_margin_pass", margin_ok},
          {"mean_ratio_to_madgwick", ratio},
          {"mean_ratio_bar", kMeanRatioBar},
          {"mean_ratio_pass", ratio_ok}};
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
  const ModeScores madgwick = score_all(trials, [&](const Trial& t) {
    return score_madgwick(t, beta);
  });
  const ModeScores quasi = score_all(trials, [&](const Trial& t) {
    return score_quasi_inertial(t, robust);
  });
  const ModeScores fixed = score_all(trials, [&](const Trial& t) {
    return score_madgwick_fixed(t, beta);
  });
  const ModeScores quasi_q30 = score_all(trials, [&](const Trial& t) {
    return score_quasi_inertial_q30(t, robust);
  });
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
  char row[160];
  std::snprintf(row, sizeof row, "%-20s %9.3f %9.3f %15.3f %11.3f\n", "mean",
                madgwick.mean_rmse_deg(), quasi.mean_rmse_deg(), fixed.mean_rmse_deg(),
                quasi_q30.mean_rmse_deg());
  table << row;
  // The bars hold for the robust mode in both arithmetics (float boards, FPU-less boards).
  out.json["bars"]["robust"] = bars(madgwick, quasi, out.bars_pass);
  out.json["bars"]["robust_q30"] = bars(madgwick, quasi_q30, out.bars_pass);
  out.json["bars"]["pass"] = out.bars_pass;
  table << "bars vs madgwick (beta " << beta << "): every trial robust - madgwick <= "
        << kTrialMarginBar_deg << " deg: worst " << out.json["bars"]["robust"]["worst_trial_margin_deg"]
        << " (q30 " << out.json["bars"]["robust_q30"]["worst_trial_margin_deg"]
        << "); mean ratio <= " << kMeanRatioBar << ": "
        << out.json["bars"]["robust"]["mean_ratio_to_madgwick"] << " (q30 "
        << out.json["bars"]["robust_q30"]["mean_ratio_to_madgwick"] << "): "
        << (out.bars_pass ? "pass" : "FAIL") << "\n";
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
    const ModeScores m = score_all(trials, [&](const Trial& t) {
      return score_quasi_inertial(t, s);
    });
    out.json["sweeps"]["robust_tau_s"][std::to_string(tau)] = mode_json(trials, m);
    table << "  robust tau " << tau << " s: " << m.mean_rmse_deg() << "\n";
  }
  QuasiInertialSettings<float> no_motion_bias = robust;
  no_motion_bias.motion_bias_time_constant_s = 0.0f;
  const ModeScores nb = score_all(trials, [&](const Trial& t) {
    return score_quasi_inertial(t, no_motion_bias);
  });
  out.json["sweeps"]["robust_without_motion_bias"] = mode_json(trials, nb);
  table << "  robust without the in-motion bias update: " << nb.mean_rmse_deg() << "\n";
  return out;
}

}  // namespace plantar::test::imu_real
