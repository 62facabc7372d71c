// Experiment imu-accuracy (issue 6; seed 001 §IV: a Madgwick filter per IMU gives each SoftFoot
// link's posture): the IMU board's firmware on 13 simulated MPU-9250s with the noise, bias and
// mounting model of DESIGN.md §6, through the real SPI driver, calibration and filters.
//
//  1. Inclination RMSE (angle between estimated and true gravity in the sensor frame, degrees) of
//     each filter mode at each beta, per motion scenario and pooled, over the 13 IMUs from
//     t >= kEvaluateFrom_s, counting only samples whose status is ok (the share of others is
//     reported). Scenarios: sway (foot links), rotation, shake (3-5 Hz vibration), impacts (20 ms
//     pulses), swing (gait-like 0.3 s accelerations and decelerations), and a moving start
//     (no rest at power-up: the start-up calibration times out and the gyro bias, up to ±5 °/s,
//     stays in).
//  2. The Madgwick mode against DESIGN.md §5: every update of the sway scenario is recomputed by
//     the line-by-line double transcription (tests/support/madgwick_reference.hpp) from the
//     filter's previous state and the exact inputs it received; max |q - q_ref| <= 1e-6 is the bar.
//  3. The cost of Q30 fixed point: madgwick_fixed against madgwick on the same data.
//  4. Real recordings (issue 27; imu_real_report.hpp): every mode at its defaults on each trial of
//     ../shared/data/imu_real (or --real-data DIR, or $PLANTAR_IMU_REAL_DATA), per trial and
//     mean, with the bars: robust never worse than Madgwick (beta 0.1) by more than 0.2° on any
//     trial, and its mean at most half of Madgwick's. The data lives outside the repository:
//     when it is absent the section says so (summary real_data.present = false) and its bars are
//     not evaluated, unless --require-real-data is given, which makes absence a failure.
// Writes out/imu-accuracy/{summary.json, table.txt, rmse.csv, trace.csv, *.png}; exits non-zero
// when a figure cannot be computed, the §5 equivalence misses its bar, the real data cannot be
// read, or a real-data bar fails.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "experiment_args.hpp"
#include "imu_board_rig.hpp"
#include "imu_real_report.hpp"
#include "madgwick_reference.hpp"

namespace {

namespace ib = plantar::imu_board;
namespace ps = plantar::sim;
using plantar::test::ImuRig;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kDuration_s = 8.0;
constexpr double kEvaluateFrom_s = 1.5;
constexpr double kRest_s = 0.5;
constexpr std::uint64_t kSeed = 2024;
const std::vector<double> kBetas = {0.02, 0.05, 0.1, 0.2, 0.4};
constexpr double kDefaultBeta = 0.1;
constexpr double kEquivalenceBar = 1e-6;
constexpr std::size_t kTraceImu = 4;

struct Mode {
  ib::FilterMode mode;
  const char* name;
  bool uses_beta;  // robust has no beta: run once, at its defaults (config/imu_board.toml)
  ib::RobustArithmetic arithmetic;
};
// robust_q30: the robust mode as an FPU-less board (the M3) computes it.
const Mode kModes[] = {
    {ib::FilterMode::kMadgwick, "madgwick", true, ib::RobustArithmetic::kFloat},
    {ib::FilterMode::kRobust, "robust", false, ib::RobustArithmetic::kFloat},
    {ib::FilterMode::kMadgwickFixed, "madgwick_fixed", true, ib::RobustArithmetic::kFloat},
    {ib::FilterMode::kRobust, "robust_q30", false, ib::RobustArithmetic::kFixed}};

struct Scenario {
  std::string name;
  std::vector<ps::MotionProfile> profiles;
  float startup_timeout_s;
};

std::vector<Scenario> scenarios() {
  std::vector<Scenario> s;
  s.push_back({"sway", plantar::test::foot_link_profiles(kRest_s), 3.0f});
  std::vector<ps::MotionProfile> rotation, shake, impacts, swing;
  for (int k = 0; k < ib::kImuCount; ++k) {
    rotation.push_back(ps::motions::rotation(kRest_s, 0.5 + 0.1 * k, 0.3, 0.3 + 0.02 * k));
    shake.push_back(ps::motions::shake(kRest_s, 2.0 + 0.2 * k, 3.0 + 0.2 * k));
    // Peaks 5..8.6 m/s² (with gravity below the ±2 g range: no saturation).
    impacts.push_back(ps::motions::impacts(kRest_s, 5.0 + 0.3 * k, 0.8, kDuration_s));
    swing.push_back(ps::motions::swing(kRest_s, 3.0 + 0.25 * k, 1.0 + 0.02 * k, kDuration_s));
  }
  s.push_back({"rotation", rotation, 3.0f});
  s.push_back({"shake", shake, 3.0f});
  s.push_back({"impacts", impacts, 3.0f});
  s.push_back({"swing", swing, 3.0f});
  s.push_back({"moving_start", plantar::test::foot_link_profiles(0.0), 0.3f});
  return s;
}

struct Errors {
  double sum2 = 0;
  long n = 0;
  long invalid = 0;
  void add(double e) {
    sum2 += e * e;
    ++n;
  }
  double rmse_deg() const { return n > 0 ? std::sqrt(sum2 / static_cast<double>(n)) / kDeg : NAN; }
  double invalid_share() const {
    return n + invalid > 0 ? static_cast<double>(invalid) / static_cast<double>(n + invalid) : 0;
  }
};

ib::ImuBoardConfig config_for(ib::FilterMode mode, double beta, const Scenario& s) {
  ib::ImuBoardConfig c = ib::kDefaultConfig;
  c.filter_mode = mode;
  c.beta = static_cast<float>(beta);
  c.startup_timeout_s = s.startup_timeout_s;
  return c;
}

// One run: errors pooled over the 13 IMUs; optionally the trace of one IMU's error.
Errors run(const Scenario& s, const Mode& m, double beta, std::vector<double>* trace) {
  ImuRig rig(s.profiles, config_for(m.mode, beta, s), kSeed, false, m.arithmetic);
  Errors e;
  const auto cycles = static_cast<std::uint64_t>(kDuration_s * 1000.0);
  rig.run(cycles, [&](double t) {
    if (trace != nullptr) {
      const bool ok = rig.acq->reading(kTraceImu).status == ib::ImuStatus::kOk;
      trace->push_back(ok ? rig.inclination_error(kTraceImu) / kDeg : NAN);
    }
    if (t < kEvaluateFrom_s) {
      return;
    }
    for (std::size_t k = 0; k < ib::kImuCount; ++k) {
      if (rig.acq->reading(k).status == ib::ImuStatus::kOk) {
        e.add(rig.inclination_error(k));
      } else {
        ++e.invalid;
      }
    }
  });
  return e;
}

struct Equivalence {
  double max_step_difference = 0;        // one update from the filter's own state
  double max_trajectory_difference = 0;  // a reference run alongside from the same start
  long steps = 0;
};

double max_component_difference(const plantar::Quaternionf& q, const plantar::test::RefState& r) {
  return std::fmax(std::fmax(std::fabs(q.w - r.q0), std::fabs(q.x - r.q1)),
                   std::fmax(std::fabs(q.y - r.q2), std::fabs(q.z - r.q3)));
}

// Every Madgwick update of the sway scenario against DESIGN.md §5 in double.
Equivalence madgwick_equivalence(const Scenario& s) {
  ImuRig rig(s.profiles, config_for(ib::FilterMode::kMadgwick, kDefaultBeta, s), kSeed);
  Equivalence eq;
  std::vector<plantar::test::RefState> trajectory(ib::kImuCount);
  std::vector<bool> started(ib::kImuCount, false);
  const double fs = rig.acq->config().sample_rate_Hz;
  const auto cycles = static_cast<std::uint64_t>(kDuration_s * 1000.0);
  for (std::uint64_t i = 0; i < cycles; ++i) {
    std::vector<plantar::Quaternionf> before(ib::kImuCount);
    std::vector<bool> was_ok(ib::kImuCount);
    for (std::size_t k = 0; k < ib::kImuCount; ++k) {
      before[k] = rig.acq->quaternion(k);
      was_ok[k] = rig.acq->reading(k).status == ib::ImuStatus::kOk;
    }
    rig.step();
    for (std::size_t k = 0; k < ib::kImuCount; ++k) {
      if (!was_ok[k] || rig.acq->reading(k).status != ib::ImuStatus::kOk) {
        continue;  // start-up, or a filter restart: no update from `before`
      }
      const ib::FilterInput in = rig.acq->filter_input(rig.acq->reading(k).raw,
                                                       rig.acq->diagnostics(k).gyro_bias_q8, false);
      const auto step = [&](plantar::test::RefState& r) {
        plantar::test::reference_update_imu(r, in.gyro_rad_s.x(), in.gyro_rad_s.y(),
                                            in.gyro_rad_s.z(), in.accel_mps2.x(), in.accel_mps2.y(),
                                            in.accel_mps2.z(), kDefaultBeta, fs);
      };
      plantar::test::RefState from{before[k].w, before[k].x, before[k].y, before[k].z};
      step(from);
      const plantar::Quaternionf now = rig.acq->quaternion(k);
      eq.max_step_difference =
          std::fmax(eq.max_step_difference, max_component_difference(now, from));
      if (!started[k]) {
        trajectory[k] = {before[k].w, before[k].x, before[k].y, before[k].z};
        started[k] = true;
      }
      step(trajectory[k]);
      eq.max_trajectory_difference =
          std::fmax(eq.max_trajectory_difference, max_component_difference(now, trajectory[k]));
      ++eq.steps;
    }
  }
  return eq;
}

// madgwick_fixed against madgwick on the same sensor data (same seed): quaternions side by side.
double fixed_vs_float(const Scenario& s) {
  ImuRig a(s.profiles, config_for(ib::FilterMode::kMadgwick, kDefaultBeta, s), kSeed);
  ImuRig b(s.profiles, config_for(ib::FilterMode::kMadgwickFixed, kDefaultBeta, s), kSeed);
  double worst = 0;
  const auto cycles = static_cast<std::uint64_t>(kDuration_s * 1000.0);
  for (std::uint64_t i = 0; i < cycles; ++i) {
    a.step();
    b.step();
    for (std::size_t k = 0; k < ib::kImuCount; ++k) {
      if (a.acq->reading(k).status != ib::ImuStatus::kOk) {
        continue;
      }
      const auto p = a.acq->quaternion(k), q = b.acq->quaternion(k);
      const double sign = p.w * q.w + p.x * q.x + p.y * q.y + p.z * q.z < 0 ? -1.0 : 1.0;
      worst = std::fmax(
          worst, std::fmax(std::fmax(std::fabs(p.w - sign * q.w), std::fabs(p.x - sign * q.x)),
                           std::fmax(std::fabs(p.y - sign * q.y), std::fabs(p.z - sign * q.z))));
    }
  }
  return worst;
}

std::string beta_key(double beta) {
  std::ostringstream o;
  o << beta;
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  namespace real = plantar::test::imu_real;
  const real::Options real_options =
      real::take_options(argc, argv, std::filesystem::path(PLANTAR_EXPERIMENTS_DIR) / ".." / "..");
  const plantar::test::ExperimentArgs args = plantar::test::parse_experiment_args(argc, argv);
  std::filesystem::create_directories(args.out_dir);
  const std::vector<Scenario> all = scenarios();
  nlohmann::json summary;
  summary["default_beta"] = kDefaultBeta;
  summary["duration_s"] = kDuration_s;
  summary["evaluate_from_s"] = kEvaluateFrom_s;
  summary["imus"] = ib::kImuCount;
  summary["sample_rate_Hz"] = ib::kDefaultConfig.sample_rate_Hz;
  for (const Scenario& s : all) {
    summary["scenarios"].push_back(s.name);
  }
  std::ofstream csv(args.out_dir / "rmse.csv");
  csv << "mode,beta,scenario,incl_rmse_deg,invalid_share\n";
  std::ostringstream table;
  table << "Inclination RMSE (deg), 13 IMUs, t >= " << kEvaluateFrom_s << " s, status ok\n";
  table << "mode            beta ";
  for (const Scenario& s : all) {
    char h[24];
    std::snprintf(h, sizeof h, "%13s", s.name.c_str());
    table << h;
  }
  table << "       pooled\n";
  bool all_finite = true;
  std::vector<std::vector<double>> traces;
  for (const Mode& m : kModes) {
    nlohmann::json mode_json;
    for (double beta : m.uses_beta ? kBetas : std::vector<double>{kDefaultBeta}) {
      Errors pooled;
      nlohmann::json beta_json;
      char row[64];
      std::snprintf(row, sizeof row, m.uses_beta ? "%-15s %4.2f " : "%-15s    - ", m.name, beta);
      table << row;
      for (const Scenario& s : all) {
        const bool trace_it = beta == kDefaultBeta && s.name == "shake";
        std::vector<double> trace;
        const Errors e = run(s, m, beta, trace_it ? &trace : nullptr);
        if (trace_it) {
          traces.push_back(trace);
        }
        pooled.sum2 += e.sum2;
        pooled.n += e.n;
        pooled.invalid += e.invalid;
        all_finite = all_finite && std::isfinite(e.rmse_deg());
        beta_json[s.name] = {{"incl_rmse_deg", e.rmse_deg()}, {"invalid_share", e.invalid_share()}};
        csv << m.name << "," << beta << "," << s.name << "," << e.rmse_deg() << ","
            << e.invalid_share() << "\n";
        char cell[24];
        std::snprintf(cell, sizeof cell, "%13.3f", e.rmse_deg());
        table << cell;
      }
      beta_json["pooled"] = {{"incl_rmse_deg", pooled.rmse_deg()},
                             {"invalid_share", pooled.invalid_share()}};
      char cell[24];
      std::snprintf(cell, sizeof cell, "%13.3f\n", pooled.rmse_deg());
      table << cell;
      mode_json["by_beta"][beta_key(beta)] = beta_json;
      if (beta == kDefaultBeta) {
        mode_json["incl_rmse_deg"] = pooled.rmse_deg();
        mode_json["by_scenario"] = beta_json;
      }
    }
    summary["modes"][m.name] = mode_json;
  }
  const Equivalence eq = madgwick_equivalence(all[0]);
  const bool equivalent = eq.steps > 0 && eq.max_step_difference <= kEquivalenceBar;
  summary["madgwick_reference_equivalence"] = {
      {"max_quaternion_difference", eq.max_step_difference},
      {"max_trajectory_difference", eq.max_trajectory_difference},
      {"updates_compared", eq.steps},
      {"bar", kEquivalenceBar},
      {"pass", equivalent}};
  const double fixed_diff = fixed_vs_float(all[0]);
  summary["fixed_point_cost"] = {
      {"max_quaternion_difference_vs_float", fixed_diff},
      {"incl_rmse_deg_float", summary["modes"]["madgwick"]["incl_rmse_deg"]},
      {"incl_rmse_deg_fixed", summary["modes"]["madgwick_fixed"]["incl_rmse_deg"]}};
  table << "\nMadgwick mode vs DESIGN.md §5 (double), " << eq.steps
        << " updates: max |q - q_ref| per step " << eq.max_step_difference << " (bar "
        << kEquivalenceBar << ", " << (equivalent ? "pass" : "FAIL") << "); along the whole run "
        << eq.max_trajectory_difference << "\n";
  table << "madgwick_fixed (Q30) vs madgwick (float), sway: max |q difference| " << fixed_diff
        << "\n";
  const real::Outcome real_data = real::evaluate(real_options, static_cast<float>(kDefaultBeta),
                                                 ib::robust_settings(ib::kDefaultConfig), table);
  summary["real_data"] = real_data.json;
  std::ofstream trace_csv(args.out_dir / "trace.csv");
  trace_csv << "t_s";
  for (const Mode& m : kModes) {
    trace_csv << "," << m.name;
  }
  trace_csv << "\n";
  for (std::size_t i = 0; !traces.empty() && i < traces[0].size(); ++i) {
    trace_csv << static_cast<double>(i) * 1e-3;
    for (const auto& tr : traces) {
      trace_csv << "," << tr[i];
    }
    trace_csv << "\n";
  }
  std::ofstream(args.out_dir / "summary.json") << summary.dump(2) << '\n';
  std::ofstream(args.out_dir / "table.txt") << table.str();
  std::cout << table.str();
  csv.close();
  trace_csv.close();
  plantar::test::plot(args, "plot_imu_accuracy.py");
  if (!all_finite) {
    std::cerr << "imu-accuracy: a scenario produced no valid sample\n";
    return 1;
  }
  if (!real_data.bars_pass) {
    std::cerr << "imu-accuracy: real recordings: "
              << (real_data.error ? "unreadable" : "a bar failed or the data is required") << "\n";
    return 1;
  }
  return equivalent ? 0 : 1;
}
