// Experiment joint-tracking (seed 003 §5.4, issue 5): the U-K robust joint controller against
// the PID baseline on the simulated M107-class joint, nominal and with model errors, plus the
// current loop's step response. Writes out/joint-tracking/{summary.json,table.txt,*.csv,*.png};
// exits 1 unless issue 5's bars hold (bar_met).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "experiment_args.hpp"
#include "joint_closed_loop.hpp"
#include "plantar/motor_driver/current_loop.hpp"
#include "plantar/motor_driver/measurements.hpp"

namespace {

using plantar::motor_driver::JointController;
using plantar::motor_driver::JointReference;
using plantar::motor_driver::NodeControl;
using plantar::test::ClosedLoop;
namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kStep_rad = 30 * kDeg;
constexpr double kSineAmplitude_rad = 20 * kDeg;
constexpr double kSineFrequency_Hz = 0.5;
constexpr double kStepDuration_s = 3.0;
constexpr double kSineDuration_s = 5.0;
constexpr double kSampleEvery_s = 0.001;
// Issue 5's bars.
constexpr double kBarUkSineRmse_deg = 0.05;
constexpr double kBarCurrentBandwidth_Hz = 1000.0;
constexpr double kBarCurrentOvershoot_pct = 5.0;

struct PlantCase {
  std::string name;
  double inertia_scale = 1;   // link inertia
  double friction_scale = 1;  // viscous and Coulomb
  double load_scale = 1;      // link mass: inertia and gravity torque
};

struct Trace {
  std::vector<double> t_s, q_rad, ref_rad;
};

struct StepMetrics {
  double rise_s, overshoot_pct, settling_s, sse_deg, rise_10_90_s;
};

struct SineMetrics {
  double max_deg, rmse_deg;
};

plantar::sim::PmsmJointParams plant_for(const PlantCase& c) {
  auto p = ClosedLoop::default_plant();
  p.load.inertia_kgm2 *= c.inertia_scale * c.load_scale;
  p.load.viscous_Nms_per_rad *= c.friction_scale;
  p.load.coulomb_Nm *= c.friction_scale;
  p.load.gravity_torque_Nm *= c.load_scale;
  return p;
}

// Runs one reference on one plant with one controller; samples the plant's true angle.
Trace run(const PlantCase& plant_case, JointController controller, double duration_s,
          const std::function<JointReference(double)>& reference,
          const std::function<double(double)>& ideal) {
  ClosedLoop loop(plantar::motor_driver::kDefaultConfig, plant_for(plant_case));
  loop.driver.select_controller(controller);
  loop.run(0.001);
  if (loop.driver.control(NodeControl::kEnable) !=
      plantar::motor_driver::ControlResult::kAccepted) {
    throw std::runtime_error("the drive refused to enable");
  }
  Trace trace;
  const double t0 = loop.board.time_s();
  double next_sample = 0;
  loop.run(
      duration_s, [&](double t) { return reference(t - t0); },
      [&](double t) {
        if (t - t0 >= next_sample) {
          trace.t_s.push_back(t - t0);
          trace.q_rad.push_back(loop.board.plant().output_angle_rad());
          trace.ref_rad.push_back(ideal(t - t0));
          next_sample += kSampleEvery_s;
        }
      });
  if (loop.driver.status().latched_faults != 0u) {
    throw std::runtime_error(
        "a fault latched during the run: " +
        std::string(plantar::motor_driver::fault_name(loop.driver.status().first_fault)));
  }
  return trace;
}

// Rise time from the step command to 90 % of the step (the seed does not define it; the 10-90 %
// time is reported too, as rise_10_90_s), overshoot over the target, settling into +-2 % of the
// step, steady-state error as the mean |e| over the last 0.5 s.
StepMetrics step_metrics(const Trace& tr) {
  const double target = kStep_rad;
  double t10 = -1, t90 = -1, peak = 0, settle = 0, sse_sum = 0;
  int sse_n = 0;
  for (std::size_t k = 0; k < tr.t_s.size(); ++k) {
    const double q = tr.q_rad[k];
    if (t10 < 0 && q >= 0.1 * target) t10 = tr.t_s[k];
    if (t90 < 0 && q >= 0.9 * target) t90 = tr.t_s[k];
    peak = std::max(peak, q);
    if (std::abs(q - target) > 0.02 * target) settle = tr.t_s[k];
    if (tr.t_s[k] >= tr.t_s.back() - 0.5) {
      sse_sum += std::abs(q - target);
      ++sse_n;
    }
  }
  return {t90, std::max(0.0, (peak - target) / target * 100.0), settle,
          sse_sum / std::max(1, sse_n) / kDeg, t90 - t10};
}

// Errors against the ideal sine after the first period (the start-up transient).
SineMetrics sine_metrics(const Trace& tr) {
  double max_e = 0, sum2 = 0;
  int n = 0;
  for (std::size_t k = 0; k < tr.t_s.size(); ++k) {
    if (tr.t_s[k] < 1.0 / kSineFrequency_Hz) continue;
    const double e = tr.q_rad[k] - tr.ref_rad[k];
    max_e = std::max(max_e, std::abs(e));
    sum2 += e * e;
    ++n;
  }
  return {max_e / kDeg, std::sqrt(sum2 / std::max(1, n)) / kDeg};
}

void write_csv(const fs::path& path, const Trace& uk, const Trace& pid) {
  std::ofstream f(path);
  f << "t_s,ref_deg,uk_deg,pid_deg\n";
  for (std::size_t k = 0; k < std::min(uk.t_s.size(), pid.t_s.size()); ++k) {
    f << uk.t_s[k] << ',' << uk.ref_rad[k] / kDeg << ',' << uk.q_rad[k] / kDeg << ','
      << pid.q_rad[k] / kDeg << '\n';
  }
}

// The firmware's current loop (with its measurement path) on the plant with the rotor locked.
class LockedRotorCurrentLoop {
 public:
  explicit LockedRotorCurrentLoop(const plantar::motor_driver::MotorDriverConfig& config)
      : board_(ClosedLoop::default_plant(), {}), measure_(config), loop_(config) {
    board_.plant().set_rotor_locked(true);
    board_.set_update_handler([](void* self) { static_cast<LockedRotorCurrentLoop*>(self)->isr(); },
                              this);
  }
  void set_iq_ref(double iq_A) { iq_ref_ = static_cast<float>(iq_A); }
  void run_periods(long n) { board_.run_periods(n); }
  double time_s() const { return board_.time_s(); }
  double iq_A() { return board_.plant().state().i_q_A; }

 private:
  void isr() {
    plantar::hw::MotorSensorSample sample{};
    board_.read(sample);
    sample.motor_encoder_valid = board_.motor_encoder().read(sample.motor_encoder_counts);
    sample.output_encoder_valid = board_.output_encoder().read(sample.output_encoder_counts);
    if (!measure_.initialised()) {
      measure_.initialise(sample);
    }
    const auto m = measure_.process(sample);
    const auto out = loop_.step({{m.current_A[0], m.current_A[1], m.current_A[2]},
                                 m.bus_V,
                                 m.electrical_angle_rad,
                                 m.electrical_speed_rad_s,
                                 0.0f,
                                 iq_ref_});
    board_.apply({{out.duty[0], out.duty[1], out.duty[2]}, true});
  }

  plantar::hw::sim::SimMotorBoard board_;
  plantar::motor_driver::MeasurementProcessor measure_;
  plantar::motor_driver::CurrentLoop loop_;
  float iq_ref_ = 0.0f;
};

// Closed-loop gain |i_q / i_q,ref| at f_Hz from a 1 A sine, by projection over whole cycles.
double current_loop_gain(double f_Hz) {
  LockedRotorCurrentLoop loop(plantar::motor_driver::kDefaultConfig);
  const double w = 2 * kPi * f_Hz;
  const double amplitude_A = 2.0;
  const int settle_cycles = 5, measure_cycles = 10;
  double s = 0, c = 0;
  const double t0 = loop.time_s();
  const double t_end = t0 + (settle_cycles + measure_cycles) / f_Hz;
  while (loop.time_s() < t_end) {
    const double t = loop.time_s() - t0;
    loop.set_iq_ref(amplitude_A * std::sin(w * t));
    loop.run_periods(1);
    const double tm = loop.time_s() - t0;
    if (tm > settle_cycles / f_Hz) {
      s += loop.iq_A() * std::sin(w * tm);
      c += loop.iq_A() * std::cos(w * tm);
    }
  }
  const double n =
      (measure_cycles / f_Hz) / (1.0 / plantar::motor_driver::kDefaultConfig.pwm_frequency_Hz);
  return 2.0 * std::hypot(s, c) / n / amplitude_A;
}

// A 0 -> 5 A q-axis step (overshoot) and a frequency sweep (the -3 dB bandwidth).
nlohmann::json current_loop_response(const fs::path& out_dir) {
  LockedRotorCurrentLoop loop(plantar::motor_driver::kDefaultConfig);
  loop.run_periods(20);
  const double step_A = 5.0;
  loop.set_iq_ref(step_A);
  const double t0 = loop.time_s();
  std::ofstream csv(out_dir / "current_step.csv");
  csv << "t_s,iq_ref_A,iq_A\n";
  double peak = 0;
  for (int k = 0; k < 200; ++k) {  // 10 ms
    loop.run_periods(1);
    csv << loop.time_s() - t0 << ',' << step_A << ',' << loop.iq_A() << '\n';
    peak = std::max(peak, loop.iq_A());
  }
  double bandwidth = 0;
  nlohmann::json sweep = nlohmann::json::array();
  for (double f = 100; f <= 4000; f *= 1.05) {
    const double g = current_loop_gain(f);
    sweep.push_back({{"f_Hz", f}, {"gain", g}});
    if (bandwidth == 0 && g < 1.0 / std::sqrt(2.0)) {
      bandwidth = f;
      break;
    }
  }
  return {{"bandwidth_hz", bandwidth},
          {"overshoot_pct", std::max(0.0, (peak - step_A) / step_A * 100.0)},
          {"step_A", step_A},
          {"sweep", sweep}};
}

}  // namespace

int main(int argc, char** argv) {
  const plantar::test::ExperimentArgs args = plantar::test::parse_experiment_args(argc, argv);
  fs::create_directories(args.out_dir);
  const std::vector<PlantCase> cases = {{"nominal"},
                                        {"inertia_plus30", 1.3, 1.0, 1.0},
                                        {"friction_plus50", 1.0, 1.5, 1.0},
                                        {"load_plus30", 1.0, 1.0, 1.3},
                                        {"load_minus30", 1.0, 1.0, 0.7}};
  const auto step_ref = [](double) { return JointReference{static_cast<float>(kStep_rad), 0, 0}; };
  const auto step_ideal = [](double) { return kStep_rad; };
  const double w = 2 * kPi * kSineFrequency_Hz;
  const auto sine_ref = [w](double t) {
    return JointReference{static_cast<float>(kSineAmplitude_rad * std::sin(w * t)),
                          static_cast<float>(kSineAmplitude_rad * w * std::cos(w * t)), 0};
  };
  const auto sine_ideal = [w](double t) { return kSineAmplitude_rad * std::sin(w * t); };

  nlohmann::json summary;
  std::ofstream table(args.out_dir / "table.txt");
  const auto print = [&](const std::string& line) {
    std::cout << line << '\n';
    table << line << '\n';
  };
  print("Seed 003 joint table, U-K robust vs PID (simulated M107-class joint, same torque limit)");
  print(
      "case             ctrl  rise[s]  overshoot[%]  settling[s]  sse[deg]  sine max[deg]  sine "
      "RMSE[deg]");
  bool uk_beats_pid = true;
  int done = 0;
  for (const auto& c : cases) {
    nlohmann::json row;
    StepMetrics sm[2];
    SineMetrics nm[2];
    Trace step_traces[2], sine_traces[2];
    for (int k = 0; k < 2; ++k) {
      const JointController ctrl = k == 0 ? JointController::kUk : JointController::kPid;
      step_traces[k] = run(c, ctrl, kStepDuration_s, step_ref, step_ideal);
      sine_traces[k] = run(c, ctrl, kSineDuration_s, sine_ref, sine_ideal);
      sm[k] = step_metrics(step_traces[k]);
      nm[k] = sine_metrics(sine_traces[k]);
      const char* name = k == 0 ? "uk" : "pid";
      summary["cases"][c.name][name] = {{"rise_s", sm[k].rise_s},
                                        {"overshoot_pct", sm[k].overshoot_pct},
                                        {"settling_s", sm[k].settling_s},
                                        {"sse_deg", sm[k].sse_deg},
                                        {"sine_max_deg", nm[k].max_deg},
                                        {"sine_rmse_deg", nm[k].rmse_deg},
                                        {"rise_10_90_s", sm[k].rise_10_90_s}};
      char line[200];
      std::snprintf(line, sizeof line, "%-16s %-4s  %7.3f  %12.3f  %11.3f  %8.4f  %13.4f  %14.4f",
                    c.name.c_str(), name, sm[k].rise_s, sm[k].overshoot_pct, sm[k].settling_s,
                    sm[k].sse_deg, nm[k].max_deg, nm[k].rmse_deg);
      print(line);
      std::cerr << "[" << ++done << "/" << 2 * cases.size() << "] " << c.name << " " << name
                << "\n";
    }
    const bool beats = sm[0].rise_s <= sm[1].rise_s && sm[0].overshoot_pct <= sm[1].overshoot_pct &&
                       sm[0].settling_s <= sm[1].settling_s && sm[0].sse_deg <= sm[1].sse_deg &&
                       nm[0].max_deg <= nm[1].max_deg && nm[0].rmse_deg <= nm[1].rmse_deg;
    summary["cases"][c.name]["uk_beats_pid"] = beats;
    uk_beats_pid = uk_beats_pid && beats;
    write_csv(args.out_dir / ("step_" + c.name + ".csv"), step_traces[0], step_traces[1]);
    write_csv(args.out_dir / ("sine_" + c.name + ".csv"), sine_traces[0], sine_traces[1]);
  }
  summary["uk_beats_pid_everywhere"] = uk_beats_pid;
  summary["uk_nominal_sine_rmse_deg"] = summary["cases"]["nominal"]["uk"]["sine_rmse_deg"];
  summary["current_loop"] = current_loop_response(args.out_dir);
  print("current loop: bandwidth " + summary["current_loop"]["bandwidth_hz"].dump() +
        " Hz, overshoot " + summary["current_loop"]["overshoot_pct"].dump() + " %");
  // Issue 5's bars.
  summary["bar_uk_nominal_sine_rmse_deg"] = kBarUkSineRmse_deg;
  summary["current_loop"]["bar_bandwidth_hz"] = kBarCurrentBandwidth_Hz;
  summary["current_loop"]["bar_overshoot_pct"] = kBarCurrentOvershoot_pct;
  const bool bar_met =
      uk_beats_pid &&
      summary["uk_nominal_sine_rmse_deg"].get<double>() <= kBarUkSineRmse_deg &&
      summary["current_loop"]["bandwidth_hz"].get<double>() >= kBarCurrentBandwidth_Hz &&
      summary["current_loop"]["overshoot_pct"].get<double>() <= kBarCurrentOvershoot_pct;
  summary["bar_met"] = bar_met;
  print(std::string("bar (U-K beats PID on every metric in every case, U-K nominal sine RMSE <= "
                    "0.05 deg, current loop >= 1 kHz and <= 5 % overshoot): ") +
        (bar_met ? "met" : "NOT met"));
  std::ofstream(args.out_dir / "summary.json") << summary.dump(2) << '\n';
  plantar::test::plot(args, "plot_joint_tracking.py");
  return bar_met ? 0 : 1;
}
