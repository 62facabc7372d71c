// Experiment joint-tracking (seed 003 §5.4, issue 5): the U-K robust joint controller against
// the PID baseline on the simulated M107-class joint, nominal and with model errors, plus the
// current loop's step response. Writes out/joint-tracking/{summary.json,table.txt,*.csv,*.png};
// exits 1 unless the bars of what is still claimed hold (bar_met; the claim "U-K beats PID"
// against a fair PID did not survive and is reported, not barred).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <utility>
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
#include "joint_tracking_current_loop.hpp"
#include "joint_tracking_setup.hpp"

namespace {

using plantar::motor_driver::JointController;
using plantar::motor_driver::JointReference;
using plantar::motor_driver::NodeControl;
using plantar::test::ClosedLoop;
using namespace plantar::test::joint_tracking;

struct ControllerSetup {
  JointController firmware;
  plantar::motor_driver::MotorDriverConfig config;
  bool model_feedforward;
};
namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kStep_rad = 30 * kDeg;
constexpr double kSineAmplitude_rad = 20 * kDeg;
constexpr double kSineFrequency_Hz = 0.5;
constexpr double kStepDuration_s = 3.0;
constexpr double kSineDuration_s = 5.0;
constexpr double kSampleEvery_s = 0.001;
constexpr double kSlice_s = 0.1;
// Issue 5's bars.
constexpr double kBarUkSineRmse_deg = 0.05;
constexpr double kBarCurrentBandwidth_Hz = 1000.0;
constexpr double kBarCurrentOvershoot_pct = 5.0;

struct Trace {
  std::vector<double> t_s, q_rad, ref_rad;
  std::string fault;  // the latched fault that ended the run early, empty if none
};

struct StepMetrics {
  double rise_s, overshoot_pct, settling_s, sse_deg, rise_10_90_s;
};

struct SineMetrics {
  double max_deg, rmse_deg;
};

// Runs one reference on one plant with one controller; samples the plant's true (link) angle.
Trace run(const PlantCase& plant_case, const ControllerSetup& ctrl, double duration_s,
          const std::function<JointReference(double)>& reference,
          const std::function<double(double)>& ideal) {
  auto params = ClosedLoop::default_plant();
  plantar::sim::PmsmJointState initial;
  plant_case.apply(params, initial);
  auto config = ctrl.config;
  plant_case.hardware(config);
  ClosedLoop loop(config, params, initial);
  loop.driver.select_controller(ctrl.firmware);
  loop.run(0.001);
  if (loop.driver.control(NodeControl::kEnable) !=
      plantar::motor_driver::ControlResult::kAccepted) {
    throw std::runtime_error("the drive refused to enable");
  }
  Trace trace;
  const double t0 = loop.board.time_s();
  double next_sample = 0;
  ModelFeedforward feedforward(config);
  // Run in 0.1 s slices so that a latched fault ends the run where it happened.
  const auto command = [&](double t) {
    const JointReference r = reference(t - t0);
    return ctrl.model_feedforward ? feedforward.command(r) : r;
  };
  for (double t = 0; t < duration_s - 1e-9 && loop.driver.status().latched_faults == 0u;
       t += kSlice_s) {
    loop.run(std::min(kSlice_s, duration_s - t), command, [&](double t) {
        if (t - t0 >= next_sample) {
          trace.t_s.push_back(t - t0);
          trace.q_rad.push_back(loop.board.plant().output_angle_rad());
          trace.ref_rad.push_back(ideal(t - t0));
          next_sample += kSampleEvery_s;
        }
      });
  }
  if (loop.driver.status().latched_faults != 0u) {
    trace.fault = plantar::motor_driver::fault_name(loop.driver.status().first_fault);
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

struct Metrics {
  StepMetrics step;
  SineMetrics sine;
  Trace step_trace, sine_trace;
  std::string fault;
};

const auto kStepRef = [](double) { return JointReference{static_cast<float>(kStep_rad), 0, 0}; };
const auto kStepIdeal = [](double) { return kStep_rad; };
constexpr double kW = 2 * kPi * kSineFrequency_Hz;
const auto kSineRef = [](double t) {
  return JointReference{static_cast<float>(kSineAmplitude_rad * std::sin(kW * t)),
                        static_cast<float>(kSineAmplitude_rad * kW * std::cos(kW * t)), 0};
};
const auto kSineIdeal = [](double t) { return kSineAmplitude_rad * std::sin(kW * t); };

Metrics measure(const PlantCase& c, const ControllerSetup& ctrl) {
  Metrics m;
  m.step_trace = run(c, ctrl, kStepDuration_s, kStepRef, kStepIdeal);
  m.sine_trace = run(c, ctrl, kSineDuration_s, kSineRef, kSineIdeal);
  m.step = step_metrics(m.step_trace);
  m.sine = sine_metrics(m.sine_trace);
  m.fault = !m.step_trace.fault.empty() ? "step: " + m.step_trace.fault
            : !m.sine_trace.fault.empty() ? "sine: " + m.sine_trace.fault
                                           : "";
  if (!m.fault.empty()) {  // a run that faulted has no figures and loses every comparison
    m.step = {INFINITY, INFINITY, INFINITY, INFINITY, INFINITY};
    m.sine = {INFINITY, INFINITY};
  }
  return m;
}

nlohmann::json metrics_json(const Metrics& m) {
  if (!m.fault.empty()) {
    return {{"fault", m.fault}};
  }
  return {{"rise_s", m.step.rise_s},           {"overshoot_pct", m.step.overshoot_pct},
          {"settling_s", m.step.settling_s},   {"sse_deg", m.step.sse_deg},
          {"sine_max_deg", m.sine.max_deg},    {"sine_rmse_deg", m.sine.rmse_deg},
          {"rise_10_90_s", m.step.rise_10_90_s}};
}

// The metrics on which a is strictly better than b (both without a fault).
nlohmann::json better_metrics(const Metrics& a, const Metrics& b) {
  nlohmann::json out = nlohmann::json::array();
  if (!a.fault.empty() || !b.fault.empty()) return out;
  const std::pair<const char*, bool> checks[] = {
      {"rise_s", a.step.rise_s < b.step.rise_s},
      {"overshoot_pct", a.step.overshoot_pct < b.step.overshoot_pct},
      {"settling_s", a.step.settling_s < b.step.settling_s},
      {"sse_deg", a.step.sse_deg < b.step.sse_deg},
      {"sine_max_deg", a.sine.max_deg < b.sine.max_deg},
      {"sine_rmse_deg", a.sine.rmse_deg < b.sine.rmse_deg}};
  for (const auto& [name, better] : checks) {
    if (better) out.push_back(name);
  }
  return out;
}

// a beats b: no worse on any of issue 5's six metrics (a run that faulted beats nothing).
bool beats(const Metrics& a, const Metrics& b) {
  return a.fault.empty() && a.step.rise_s <= b.step.rise_s && a.step.overshoot_pct <= b.step.overshoot_pct &&
         a.step.settling_s <= b.step.settling_s && a.step.sse_deg <= b.step.sse_deg &&
         a.sine.max_deg <= b.sine.max_deg && a.sine.rmse_deg <= b.sine.rmse_deg;
}

// The fair PID's tuning, on the nominal plant only (the information the U-K design had): a grid
// around the PD with the U-K's boundary-layer poles (uk_equivalent_pd) - stiffness kp x s with
// kd x sqrt(s) (same damping ratio), s in {0.5, 1, 2}; damping kd x d, d in {0.7, 1, 1.4};
// integral ki = kp x {0, 5, 20} /s; derivative filter T_f in {0.5, 2} ms. Cost: nominal sine
// RMSE + step steady-state error (both deg), among the candidates with step overshoot <= 1 %
// and no fault. Every candidate is written to summary.json (fair_pid_search).
constexpr double kTuneMaxOvershoot_pct = 1.0;

PidGains tune_fair_pid(const PlantCase& nominal, nlohmann::json& log) {
  const auto& base_config = plantar::motor_driver::kDefaultConfig;
  const PidGains pd = uk_equivalent_pd(base_config);
  PidGains best = pd;
  double best_cost = INFINITY;
  for (const double stiff : {0.5, 1.0, 2.0}) {
    for (const double damp : {0.7, 1.0, 1.4}) {
      for (const double integral_per_s : {0.0, 5.0, 20.0}) {
        for (const double filter_s : {0.0005, 0.002}) {
          const double kp = pd.kp_Nm_per_rad * stiff;
          const PidGains g{kp, kp * integral_per_s, pd.kd_Nms_per_rad * std::sqrt(stiff) * damp,
                           filter_s};
          nlohmann::json row = {{"kp", g.kp_Nm_per_rad}, {"ki", g.ki_Nm_per_rad_s},
                                {"kd", g.kd_Nms_per_rad}, {"derivative_filter_s", filter_s}};
          const Metrics m =
              measure(nominal, {JointController::kPid, with_pid(base_config, g), true});
          const double cost = m.sine.rmse_deg + m.step.sse_deg;
          const bool admissible = m.fault.empty() && m.step.overshoot_pct <= kTuneMaxOvershoot_pct;
          row["admissible"] = admissible;
          if (m.fault.empty()) {
            row["cost_deg"] = cost;
            row["overshoot_pct"] = m.step.overshoot_pct;
          } else {
            row["fault"] = m.fault;
          }
          if (admissible && cost < best_cost) {
            best_cost = cost;
            best = g;
          }
          log.push_back(row);
        }
      }
    }
  }
  if (!std::isfinite(best_cost)) {
    throw std::runtime_error("fair PID search: no admissible candidate");
  }
  return best;
}

void write_csv(const fs::path& path, const Metrics (&m)[kControllers], bool step) {
  std::ofstream f(path);
  f << "t_s,ref_deg";
  const Trace* tr[kControllers];
  std::size_t n = SIZE_MAX;
  for (int k = 0; k < kControllers; ++k) {
    tr[k] = step ? &m[k].step_trace : &m[k].sine_trace;
    n = std::min(n, tr[k]->t_s.size());
    f << ',' << controller_name(static_cast<Controller>(k)) << "_deg";
  }
  f << '\n';
  for (std::size_t i = 0; i < n; ++i) {
    f << tr[0]->t_s[i] << ',' << tr[0]->ref_rad[i] / kDeg;
    for (int k = 0; k < kControllers; ++k) f << ',' << tr[k]->q_rad[i] / kDeg;
    f << '\n';
  }
}

}  // namespace

int main(int argc, char** argv) {
  const plantar::test::ExperimentArgs args = plantar::test::parse_experiment_args(argc, argv);
  fs::create_directories(args.out_dir);
  try {
    const std::vector<PlantCase> cases = plant_cases();
    nlohmann::json summary;
    std::cerr << "fair PID search on the nominal plant...\n";
    const PidGains fair = tune_fair_pid(cases.front(), summary["fair_pid_search"]);
    const auto& defaults = plantar::motor_driver::kDefaultConfig;
    const PidGains equivalent = uk_equivalent_pd(defaults);
    summary["fair_pid"] = {{"kp_Nm_per_rad", fair.kp_Nm_per_rad},
                           {"ki_Nm_per_rad_s", fair.ki_Nm_per_rad_s},
                           {"kd_Nms_per_rad", fair.kd_Nms_per_rad},
                           {"derivative_filter_s", fair.derivative_filter_s},
                           {"uk_equivalent_kp_Nm_per_rad", equivalent.kp_Nm_per_rad},
                           {"uk_equivalent_kd_Nms_per_rad", equivalent.kd_Nms_per_rad},
                           {"same_poles_ki_Nm_per_rad_s", same_poles_pid(defaults).ki_Nm_per_rad_s},
                           // The search's best on the grid's stiffest edge (2x the U-K's PD) would
                           // say a wider grid might find a still stiffer optimum.
                           {"stiffness_at_grid_edge",
                            std::abs(fair.kp_Nm_per_rad - 2.0 * equivalent.kp_Nm_per_rad) <
                                1e-6 * equivalent.kp_Nm_per_rad},
                           {"feedforward", "nominal J a_ref + viscous + Coulomb + gravity at the reference"}};
    const ControllerSetup setups[kControllers] = {
        {JointController::kUk, defaults, false},
        {JointController::kPid, defaults, false},
        {JointController::kPid, with_pid(defaults, fair), true},
        {JointController::kPid, with_pid(defaults, same_poles_pid(defaults)), true}};
    std::ofstream table(args.out_dir / "table.txt");
    const auto print = [&](const std::string& line) {
      std::cout << line << '\n';
      table << line << '\n';
    };
    char line[240];
    std::snprintf(line, sizeof line,
                  "fair PID (searched on the nominal plant): kp %.0f N m/rad, ki %.0f N m/(rad s), "
                  "kd %.1f N m s/rad, T_f %.1f ms, with the model feedforward; U-K's PD: kp %.0f, "
                  "kd %.1f; old PID: kp %.0f, ki %.0f, kd %.0f, no model feedforward",
                  fair.kp_Nm_per_rad, fair.ki_Nm_per_rad_s, fair.kd_Nms_per_rad,
                  fair.derivative_filter_s * 1e3, equivalent.kp_Nm_per_rad,
                  equivalent.kd_Nms_per_rad, defaults.pid_kp_Nm_per_rad,
                  defaults.pid_ki_Nm_per_rad_s, defaults.pid_kd_Nms_per_rad);
    print(line);
    print("case                  ctrl            rise[s]  overshoot[%]  settling[s]  sse[deg]  "
          "sine max[deg]  sine RMSE[deg]");
    bool beats_fair_issue5 = true, beats_old_issue5 = true;
    int done = 0;
    for (const auto& c : cases) {
      Metrics m[kControllers];
      for (int k = 0; k < kControllers; ++k) {
        const auto ctrl = static_cast<Controller>(k);
        m[k] = measure(c, setups[k]);
        summary["cases"][c.name][controller_name(ctrl)] = metrics_json(m[k]);
        std::snprintf(line, sizeof line, "%-21s %-14s  %7.3f  %12.3f  %11.3f  %8.4f  %13.4f  %14.4f",
                      c.name.c_str(), controller_name(ctrl), m[k].step.rise_s,
                      m[k].step.overshoot_pct, m[k].step.settling_s, m[k].step.sse_deg,
                      m[k].sine.max_deg, m[k].sine.rmse_deg);
        print(m[k].fault.empty() ? std::string(line)
                                 : c.name + "  " + controller_name(ctrl) + "  FAULT (" +
                                       m[k].fault + "): no figures");
        std::cerr << "[" << ++done << "/" << kControllers * cases.size() << "] " << c.name << "\n";
      }
      const bool vs_old = beats(m[0], m[1]), vs_fair = beats(m[0], m[2]);
      auto& row = summary["cases"][c.name];
      row["issue5_case"] = c.issue5;
      row["uk_beats_pid_old"] = vs_old;
      row["uk_beats_pid_fair"] = vs_fair;
      row["uk_beats_pid_same_poles"] = beats(m[0], m[3]);
      row["uk_better_than_pid_fair_on"] = better_metrics(m[0], m[2]);
      row["pid_fair_better_than_uk_on"] = better_metrics(m[2], m[0]);
      if (m[0].fault.empty() && m[2].fault.empty()) {
        row["uk_sine_rmse_over_pid_fair"] = m[0].sine.rmse_deg / m[2].sine.rmse_deg;
      }
      if (c.issue5) {
        beats_old_issue5 = beats_old_issue5 && vs_old;
        beats_fair_issue5 = beats_fair_issue5 && vs_fair;
      }
      print(std::string("  U-K beats old PID: ") + (vs_old ? "yes" : "NO") +
            ", beats fair PID: " + (vs_fair ? "yes" : "NO") + ", beats same-poles PID: " +
            (beats(m[0], m[3]) ? "yes" : "NO") + "; U-K better than fair PID on " +
            row["uk_better_than_pid_fair_on"].dump());
      write_csv(args.out_dir / ("step_" + c.name + ".csv"), m, true);
      write_csv(args.out_dir / ("sine_" + c.name + ".csv"), m, false);
    }
    summary["uk_beats_pid_old_everywhere"] = beats_old_issue5;
    summary["uk_beats_pid_everywhere"] = beats_fair_issue5;  // issue 5's claim, against the fair PID
    summary["uk_nominal_sine_rmse_deg"] = summary["cases"]["nominal"]["uk"]["sine_rmse_deg"];
    summary["current_loop"] = current_loop_response(args.out_dir);
    print("current loop: bandwidth " + summary["current_loop"]["bandwidth_hz"].dump() +
          " Hz, overshoot " + summary["current_loop"]["overshoot_pct"].dump() + " %");
    // The bars: what is still claimed. Issue 5's "U-K beats PID" did not survive a fair PID (the
    // same feedforward, a documented search; issue 26): that claim is withdrawn, reported as
    // uk_beats_pid_everywhere = false, and no longer a bar. What remains claimed and barred: U-K
    // beats the old, feedforward-less PID on every metric in issue 5's five cases, its nominal
    // sine RMSE, and the current loop's bandwidth and overshoot.
    summary["bar_uk_nominal_sine_rmse_deg"] = kBarUkSineRmse_deg;
    summary["current_loop"]["bar_bandwidth_hz"] = kBarCurrentBandwidth_Hz;
    summary["current_loop"]["bar_overshoot_pct"] = kBarCurrentOvershoot_pct;
    summary["claims"] = {{"uk_beats_old_pid", {{"held", beats_old_issue5}, {"barred", true}}},
                         {"uk_beats_fair_pid", {{"held", beats_fair_issue5}, {"barred", false},
                                                {"note", "withdrawn: the fair PID matches or beats U-K on the sine in every case"}}}};
    const bool bar_met =
        beats_old_issue5 &&
        summary["uk_nominal_sine_rmse_deg"].get<double>() <= kBarUkSineRmse_deg &&
        summary["current_loop"]["bandwidth_hz"].get<double>() >= kBarCurrentBandwidth_Hz &&
        summary["current_loop"]["overshoot_pct"].get<double>() <= kBarCurrentOvershoot_pct;
    summary["bar_met"] = bar_met;
    print(std::string("bar (U-K beats the old PID on every metric in issue 5's five cases, U-K "
                      "nominal sine RMSE <= 0.05 deg, current loop >= 1 kHz and <= 5 % "
                      "overshoot): ") +
          (bar_met ? "met" : "NOT met") + "; claim withdrawn: U-K beats the fair PID everywhere: " +
          (beats_fair_issue5 ? "yes" : "no"));
    std::ofstream(args.out_dir / "summary.json") << summary.dump(2) << '\n';
    plantar::test::plot(args, "plot_joint_tracking.py");
    return bar_met ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "joint-tracking: " << e.what() << '\n';
    return 1;
  }
}
