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

inline const char* const kHeader =
    "t_s,gx_rad_s,gy_rad_s,gz_rad_s,ax_m_s2,ay_m_s2,az_m_s2,qw,qx,qy,qz";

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

// A float filter (update_imu / initialise_from_accel / quaternion) on the trial.
template <typename Filter>
Score score_float_filter(const Trial& trial, Filter& f) {
  f.initialise_from_accel(to_float(trial.samples[0].accel_mps2));
  return score(
      trial, [&](const Sample& s) { f.update_imu(to_float(s.gyro_rad_s), to_float(s.accel_mps2)); },
      [&] { return f.quaternion().template cast<double>(); });
}

inline Score score_madgwick(const Trial& trial, float beta) {
  Madgwickf f;
  f.configure({beta, static_cast<float>(trial.rate_Hz)});
  return score_float_filter(trial, f);
}

// `settings`' sample rate is replaced by the trial's.
inline Score score_quasi_inertial(const Trial& trial, QuasiInertialSettings<float> settings) {
  settings.sample_rate_Hz = static_cast<float>(trial.rate_Hz);
  QuasiInertialFilterf f;
  if (!f.configure(settings)) {
    return {};
  }
  return score_float_filter(trial, f);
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

// An integer filter (update(int[3], int[3]) / reset_to / quaternion) on the trial.
template <typename Filter>
Score score_integer_filter(const Trial& trial, Filter& f) {
  Quaternionf start;
  madgwick_detail::orientation_from_accel(to_float(trial.samples[0].accel_mps2), start);
  f.reset_to(start);
  return score(
      trial,
      [&](const Sample& s) {
        update_integers(s, [&](const auto& g, const auto& a) { f.update(g, a); });
      },
      [&] { return f.quaternion().template cast<double>(); });
}

inline Score score_madgwick_fixed(const Trial& trial, float beta) {
  MadgwickFixed f;
  f.configure({beta, static_cast<float>(trial.rate_Hz), static_cast<float>(kGyroUnit)});
  return score_integer_filter(trial, f);
}

// The robust mode as an FPU-less board runs it (Q30, quasi_inertial_fixed.hpp).
inline Score score_quasi_inertial_q30(const Trial& trial, QuasiInertialSettings<float> settings) {
  settings.sample_rate_Hz = static_cast<float>(trial.rate_Hz);
  QuasiInertialFixed f;
  if (!f.configure({settings, static_cast<float>(kGyroUnit), static_cast<float>(kAccelUnit)})) {
    return {};
  }
  return score_integer_filter(trial, f);
}

}  // namespace plantar::test::imu_real
