// plantard: the host daemon on the robot's NUC (daemon.hpp).
//
//   plantard --config config/plantard.toml [--sim] [--duration S] [--summary out/x.json]
//   [--no-record]
//            [--replay LOG [--replay-speed X]] [--log-level debug|info|warning|error]
//            [--realtime PRIO] [--nice N] [--lockstep] [--locomotion-log CSV] [--check-config]
//
// --lockstep (with --sim only): the simulator owns time (plantar-sim-twin --lockstep): plantard
// ticks on each SimClock frame at the simulated time and answers SimTickDone (daemon.hpp).
//
// Exit codes: 0 clean stop (SIGTERM/SIGINT, --duration, end of replay); 1 a runtime failure
// (a bus that cannot be opened, DDS); 2 bad usage or configuration (nothing opened).
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "plantar/clock/tsc_clock.hpp"
#include "plantar/dds/dds.hpp"
#include "plantar/plantard/config.hpp"
#include "plantar/plantard/daemon.hpp"
#include "plantar/plantard/log.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

const char* kUsage =
    "usage: plantard --config FILE [--sim] [--duration S] [--summary FILE] [--no-record]\n"
    "                [--replay LOG [--replay-speed X]] [--log-level debug|info|warning|error]\n"
    "                [--realtime PRIO] [--nice N] [--lockstep] [--locomotion-log CSV]\n"
    "                [--check-config]\n";

[[noreturn]] void usage(const std::string& error) {
  std::cerr << "plantard: " << error << "\n" << kUsage;
  std::exit(2);
}

// A finite number, >= 0 unless `signed_ok`.
double number(const std::string& option, const std::string& value, bool signed_ok = false) {
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  const bool ok = end != value.c_str() && *end == '\0' && std::isfinite(v) && (signed_ok || v >= 0);
  if (!ok) usage(option + ": not a number" + (signed_ok ? "" : " >= 0") + ": '" + value + "'");
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path;
  plantar::plantard::DaemonOptions options;
  plantar::plantard::Logger log;
  bool check_only = false;
  bool sim = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--config")
      config_path = value();
    else if (a == "--duration")
      options.duration_s = number(a, value());
    else if (a == "--summary")
      options.summary_json = value();
    else if (a == "--no-record")
      options.record = false;
    else if (a == "--replay")
      options.replay_log = value();
    else if (a == "--replay-speed")
      options.replay_speed = number(a, value());
    else if (a == "--realtime")
      options.realtime_priority = static_cast<int>(number(a, value()));
    else if (a == "--nice") {
      const double n = number(a, value(), true);
      if (n != std::floor(n) || n < -20 || n > 19) usage("--nice must be a whole number -20..19");
      options.nice = static_cast<int>(n);
    } else if (a == "--check-config")
      check_only = true;
    else if (a == "--sim")
      sim = true;
    else if (a == "--lockstep")
      options.lockstep = true;
    else if (a == "--locomotion-log")
      options.locomotion_log = value();
    else if (a == "--log-level") {
      try {
        log.set_level(plantar::plantard::parse_level(value()));
      } catch (const std::invalid_argument& e) {
        usage(e.what());
      }
    } else
      usage("unknown option " + a);
  }
  if (config_path.empty()) usage("--config is required");
  if (options.lockstep && !sim) usage("--lockstep needs --sim: a real robot does not wait for its host");
  if (options.lockstep && options.replay_log) usage("--lockstep and --replay exclude each other");
  plantar::plantard::PlantardConfig config;
  try {
    config = plantar::plantard::load_config(config_path, sim);
    if (!std::filesystem::exists(config.daemon.dds_config)) {
      throw plantar::plantard::ConfigError(config_path + ": daemon.dds_config: " +
                                           config.daemon.dds_config.string() + " does not exist");
    }
  } catch (const plantar::plantard::ConfigError& e) {
    std::cerr << "plantard: " << e.what() << "\n";
    return 2;
  }
  if (check_only) {
    std::cout << config_path << ": ok (" << config.buses.size() << " buses, " << config.nodes.size()
              << " nodes)\n";
    return 0;
  }
  const std::string uri = plantar::dds::use_config_unless_set(config.daemon.dds_config.string());
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  try {
    log.info(
        "start",
        {{"config", config_path}, {"dds", uri}, {"mode", options.replay_log ? "replay" : "live"}});
    const plantar::clock::ProcessClockInfo clock = plantar::clock::process_clock_info();
    log.info("clock", {{"source", clock.tsc ? "tsc" : "kernel"},
                       {"kernel_read_ns", std::to_string(static_cast<long>(clock.kernel_read_ns))},
                       {"reason", clock.reason}});
    plantar::plantard::Daemon daemon(config, options, log);
    const plantar::plantard::DaemonSummary s = daemon.run(g_stop);
    log.info("stop", {{"frames_rx", std::to_string(s.frames_rx)},
                      {"frames_tx", std::to_string(s.frames_tx)},
                      {"frames_lost", std::to_string(s.frames_lost)},
                      {"frames_unrecorded", std::to_string(s.frames_unrecorded)},
                      {"latency_us_median", std::to_string(s.latency_us_median)},
                      {"nodes_operational", std::to_string(s.nodes_operational)}});
    return 0;
  } catch (const std::exception& e) {
    log.error("fatal", {{"error", e.what()}});
    return 1;
  }
}
