// Experiment faults (issue 5, "faults injected in the sim"): the motor-driver firmware closed
// around the simulated joint, enabled and holding or moving; five fault conditions, each in its
// own run (models in tests/support/fault_scenarios.hpp). For each: when the condition started
// (injection), when the driver detected it (first period whose latched faults hold the expected
// code) and when the safe state was reached: the bridge open in the plant (the ISR's PwmCommand
// with bridge_enabled == false, loaded by the PWM shadow registers at the next period start), or
// for the command timeout with its damped-stop reaction, the damped stop in effect (the bridge
// stays on in the fault state); the time until the joint is at rest is reported beside it.
// Bars: detection -> safe within 2 current-loop periods; the timeout's safe state within
// timeout + 1 ms of the last command. Writes out/faults/{summary.json,table.txt,<name>.csv,
// faults.png}; exits 1 unless every fault was detected and reached its safe state within its bar
// (`bar_met`).
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "experiment_args.hpp"
#include "fault_scenarios.hpp"

namespace {

using plantar::motor_driver::DriveState;
using plantar::motor_driver::fault_bit;
using plantar::motor_driver::fault_name;
using plantar::test::FaultCase;
using plantar::test::FaultRig;
using plantar::test::FaultSample;
namespace fs = std::filesystem;

constexpr double kRestSpeed_rad_s = 0.01;  // "velocity -> 0" for the damped stop
constexpr double kPostDetect_s = 0.005;    // recorded after detection (bridge cases)

struct CasePlan {
  FaultCase fault_case;
  double settle_s;      // pre-fault motion after enabling
  double max_detect_s;  // give up after this long without detection
  double post_s;        // recorded after detection
};

struct Result {
  bool detected = false;
  double inject_s = 0, detect_s = 0, command_s = 0, safe_s = 0;
  double last_command_s = 0, rest_s = -1, threshold_s = -1, detect_iq_A = 0, detect_qdot = 0;
  std::vector<FaultSample> samples;
};

Result run_case(const CasePlan& plan, FaultRig& rig) {
  Result r;
  const auto bit = fault_bit(plantar::test::expected_fault(plan.fault_case));
  const double T = rig.period_s();
  const double ov = rig.config().bus_overvoltage_V;
  rig.start(plan.settle_s);
  // Keep the last 20 ms before the injection in the record.
  const auto pre = static_cast<long>(std::lround(0.02 / T));
  for (long k = 0; k < pre; ++k) {
    rig.step();
    r.samples.push_back(rig.last());
  }
  rig.inject();
  r.inject_s = rig.inject_time_s();
  bool commanded_safe = false;
  double stop_at = r.inject_s + plan.max_detect_s;
  while (rig.last().t_s + T < stop_at) {
    rig.step();
    const FaultSample& s = rig.last();
    r.samples.push_back(s);
    if (r.threshold_s < 0 && plan.fault_case == FaultCase::kBusOvervoltage && s.bus_V > ov) {
      r.threshold_s = s.t_s;
    }
    if (!r.detected && (s.latched & bit) != 0u) {
      r.detected = true;
      r.detect_s = s.t_s;
      r.last_command_s = rig.last_command_time_s();
      r.detect_iq_A = s.iq_A;
      r.detect_qdot = s.qdot_rad_s;
      stop_at = s.t_s + plan.post_s;
    }
    if (r.detected && !commanded_safe) {
      const bool safe = plan.fault_case == FaultCase::kCanSilence
                            ? s.state == DriveState::kFault && s.bridge_command
                            : !s.bridge_command;
      if (safe) {
        commanded_safe = true;
        r.command_s = s.t_s;
        r.safe_s = s.t_s + T;  // the shadow registers load the command at the next period
      }
    }
    if (commanded_safe && r.rest_s < 0 && std::abs(s.qdot_rad_s) < kRestSpeed_rad_s) {
      r.rest_s = s.t_s;
    }
  }
  if (r.detected && !commanded_safe) {
    r.safe_s = -1;
  }
  return r;
}

void write_csv(const fs::path& path, const Result& r) {
  std::ofstream f(path);
  f << "t_ms,q_deg,qdot_rad_s,iq_A,ia_meas_A,bus_V,winding_C,bridge_cmd,latched,state\n";
  const double near_s = 0.005;
  long k = 0;
  for (const FaultSample& s : r.samples) {
    const bool near_event = std::abs(s.t_s - r.inject_s) < near_s ||
                            (r.detected && std::abs(s.t_s - r.detect_s) < near_s);
    if (near_event || k++ % 10 == 0) {
      f << (s.t_s - r.inject_s) * 1e3 << ',' << s.q_rad * 180.0 / FaultRig::kPi << ','
        << s.qdot_rad_s << ',' << s.iq_A << ',' << s.ia_meas_A << ',' << s.bus_V << ','
        << s.winding_C << ',' << (s.bridge_command ? 1 : 0) << ',' << s.latched << ','
        << static_cast<int>(s.state) << '\n';
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const plantar::test::ExperimentArgs args = plantar::test::parse_experiment_args(argc, argv);
  fs::create_directories(args.out_dir);
  const auto& cfg = plantar::motor_driver::kDefaultConfig;
  const double T = cfg.pwm_period_s();
  const double bar_s = 2 * T;
  const std::vector<CasePlan> plans = {
      {FaultCase::kPhaseShort, 0.05, 0.01, kPostDetect_s},
      {FaultCase::kEncoderDisconnect, 0.05, 0.01, kPostDetect_s},
      {FaultCase::kBusOvervoltage, 0.1, 0.3, 0.002},  // see fault_scenarios.hpp
      {FaultCase::kBlockedRotor, 0.02, 3.0, kPostDetect_s},
      {FaultCase::kCanSilence, 0.3, 2 * cfg.command_timeout_s, 0.3},
  };

  nlohmann::json summary;
  summary["pwm_period_us"] = T * 1e6;
  summary["bar_detect_to_safe_us"] = bar_s * 1e6;
  summary["bar_timeout_us"] = (cfg.command_timeout_s + 0.001) * 1e6;
  std::ofstream table(args.out_dir / "table.txt");
  const auto print = [&](const std::string& line) {
    std::cout << line << '\n';
    table << line << '\n';
  };
  print("Faults injected in the simulated joint (M107-class, PWM " +
        std::to_string(static_cast<int>(cfg.pwm_frequency_Hz)) +
        " Hz; bar: detect->safe <= 2 periods = " + std::to_string(std::lround(bar_s * 1e6)) +
        " us, timeout within timeout + 1 ms)");
  print(
      "fault               code  latched               detected  inject->detect[us]  "
      "detect->safe[us]  safe state       bar");
  bool all_detected = true;
  bool bar_met = true;
  for (const CasePlan& plan : plans) {
    const char* name = plantar::test::fault_case_name(plan.fault_case);
    FaultRig rig(plan.fault_case);
    const Result r = run_case(plan, rig);
    const auto fault = plantar::test::expected_fault(plan.fault_case);
    const bool timeout = plan.fault_case == FaultCase::kCanSilence;
    const double inject_to_detect_us = (r.detect_s - r.inject_s) * 1e6;
    const double detect_to_safe_us = r.safe_s < 0 ? -1 : (r.safe_s - r.detect_s) * 1e6;
    bool pass = r.detected && r.safe_s >= 0;
    nlohmann::json j = {{"detected", r.detected},
                        {"fault_code", static_cast<int>(fault)},
                        {"fault_name", fault_name(fault)},
                        {"first_fault", fault_name(rig.driver().status().first_fault)},
                        {"latched_bits", rig.driver().status().latched_faults},
                        {"safe_state", timeout ? "damped_stop" : "bridge_disabled"},
                        {"inject_s", r.inject_s}};
    if (r.detected) {
      j["inject_to_detect_us"] = inject_to_detect_us;
      j["detect_to_safe_us"] = detect_to_safe_us;
      j["detect_to_command_us"] = (r.command_s - r.detect_s) * 1e6;
    } else {
      j["inject_to_detect_us"] = nullptr;
      j["detect_to_safe_us"] = nullptr;
    }
    switch (plan.fault_case) {
      case FaultCase::kPhaseShort: {
        // First sample with the short current above 1.25 x the phase limit.
        const double trip_A = 1.25 * cfg.phase_current_limit_A;
        const double per_period_A = rig.short_rise_A_per_s() * T;
        j["short_rise_A_per_ms"] = rig.short_rise_A_per_s() * 1e-3;
        j["overcurrent_trip_A"] = trip_A;
        j["expected_inject_to_detect_us"] = (std::floor(trip_A / per_period_A) + 1) * T * 1e6;
        break;
      }
      case FaultCase::kEncoderDisconnect:
        j["expected_inject_to_detect_us"] = 0.0;  // the same period's sample
        break;
      case FaultCase::kBusOvervoltage: {
        const auto& bus = rig.bus();
        j["bus_model"] = {{"capacitance_F", bus.capacitance_F},
                          {"supply_V", bus.supply_V},
                          {"supply_resistance_ohm", bus.supply_resistance_ohm},
                          {"back_drive_torque_Nm", FaultRig::kBackDriveTorque_Nm},
                          {"back_drive_ramp_s", FaultRig::kBackDriveRamp_s},
                          {"joint_speed_rad_s", -FaultRig::kLoweringSpeed_rad_s}};
        j["overvoltage_V"] = cfg.bus_overvoltage_V;
        j["threshold_to_detect_us"] = r.threshold_s < 0
                                          ? nlohmann::json(nullptr)
                                          : nlohmann::json((r.detect_s - r.threshold_s) * 1e6);
        break;
      }
      case FaultCase::kBlockedRotor: {
        // The I2t filter's shortest trip: the full phase limit from the injection on.
        const double i2 = cfg.phase_current_limit_A * cfg.phase_current_limit_A;
        const double ic2 = cfg.i2t_current_A * cfg.i2t_current_A;
        j["i2t_time_constant_s"] = cfg.i2t_time_constant_s;
        j["i2t_current_A"] = cfg.i2t_current_A;
        j["min_trip_at_limit_s"] = cfg.i2t_time_constant_s * std::log(i2 / (i2 - ic2));
        // The current the lock drew (plant, |i_dq| just before detection).
        const double locked_A = std::abs(r.detect_iq_A);
        j["locked_current_A"] = locked_A;
        if (locked_A > cfg.i2t_current_A) {  // trip time at that current held from t = 0
          j["trip_at_locked_current_s"] =
              cfg.i2t_time_constant_s * std::log(locked_A * locked_A / (locked_A * locked_A - ic2));
        }
        break;
      }
      case FaultCase::kCanSilence: {
        const double last_to_detect_s = r.detect_s - r.last_command_s;
        const double last_to_safe_s = r.safe_s - r.last_command_s;
        j["command_timeout_s"] = cfg.command_timeout_s;
        j["last_command_to_detect_us"] = last_to_detect_s * 1e6;
        j["last_command_to_safe_us"] = last_to_safe_s * 1e6;
        j["rest_after_detect_ms"] =
            r.rest_s < 0 ? nlohmann::json(nullptr) : nlohmann::json((r.rest_s - r.detect_s) * 1e3);
        j["rest_speed_rad_s"] = kRestSpeed_rad_s;
        j["speed_at_detect_rad_s"] = r.detect_qdot;
        j["rest_position_rad"] = rig.last().q_rad;
        pass = pass && last_to_safe_s <= cfg.command_timeout_s + 0.001 && r.rest_s >= 0;
        break;
      }
    }
    if (!timeout) {
      pass = pass && detect_to_safe_us <= bar_s * 1e6 + 1e-6;
    }
    j["within_bar"] = pass;
    summary["faults"][name] = j;
    all_detected = all_detected && r.detected;
    bar_met = bar_met && pass;
    char line[256];
    std::snprintf(line, sizeof line, "%-19s %4d  %-21s %-8s  %18.1f  %16.1f  %-15s  %s", name,
                  static_cast<int>(fault), fault_name(fault), r.detected ? "yes" : "NO",
                  r.detected ? inject_to_detect_us : -1.0, r.detected ? detect_to_safe_us : -1.0,
                  timeout ? "damped stop" : "bridge disabled", pass ? "ok" : "FAIL");
    print(line);
    write_csv(args.out_dir / (std::string(name) + ".csv"), r);
  }
  const auto& can = summary["faults"]["can_silence"];
  if (can.contains("last_command_to_safe_us")) {
    char line[200];
    std::snprintf(
        line, sizeof line,
        "can_silence: last command -> detect %.1f us, -> damped stop %.1f us (timeout "
        "%.0f ms), at rest (|qdot| < %.2f rad/s) %.1f ms after detection",
        can["last_command_to_detect_us"].get<double>(),
        can["last_command_to_safe_us"].get<double>(), cfg.command_timeout_s * 1e3, kRestSpeed_rad_s,
        can["rest_after_detect_ms"].is_null() ? -1.0 : can["rest_after_detect_ms"].get<double>());
    print(line);
  }
  summary["all_detected"] = all_detected;
  summary["bar_met"] = bar_met;
  print(std::string("bar (every fault detected, each within its bar): ") +
        (bar_met ? "met" : "NOT met"));
  std::ofstream(args.out_dir / "summary.json") << summary.dump(2) << '\n';
  plantar::test::plot(args, "plot_faults.py");
  return bar_met ? 0 : 1;
}
