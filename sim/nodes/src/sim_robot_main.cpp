// plantar-sim-robot: the simulated robot of a plantard configuration (config/plantard.toml with
// each bus's sim_interface): one plantar-sim-motor process per bus for that bus's motor drivers
// (processes are expensive in User-Mode Linux; see plantar-sim-motor), with their flash under
// DIR, and one plantar-sim-imu process per bus for its IMU boards, their feet under the load
// profile --load (plantar-sim-imu's default if absent; --truth: its equilibria as JSON).
// Runs until SIGTERM/SIGINT or --duration, then stops the nodes. A node process that dies is
// reported (not restarted: that is what tests of node loss need).
//
//   plantar-sim-robot --config FILE --flash-dir DIR [--duration S] [--command-timeout S]
//                     [--load t:W,...] [--truth FILE]
#include <sys/wait.h>
#include <unistd.h>
#include <csignal>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "plantar/plantard/config.hpp"
#include "plantar/simnode/robot_harness.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

struct Child {
  pid_t pid;
  std::string what;
};

}  // namespace

int main(int argc, char** argv) {
  std::string config_path, flash_dir, command_timeout, load, truth;
  double duration_s = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--config")
      config_path = argv[i + 1];
    else if (a == "--flash-dir")
      flash_dir = argv[i + 1];
    else if (a == "--duration")
      duration_s = std::atof(argv[i + 1]);
    else if (a == "--command-timeout")
      command_timeout = argv[i + 1];  // checked by plantar-sim-motor
    else if (a == "--load")
      load = argv[i + 1];  // checked by plantar-sim-imu
    else if (a == "--truth")
      truth = argv[i + 1];
    else {
      std::cerr << "plantar-sim-robot: unknown option " << a << "\n";
      return 2;
    }
  }
  if (config_path.empty() || flash_dir.empty()) {
    std::cerr << "usage: plantar-sim-robot --config FILE --flash-dir DIR [--duration S]\n"
                 "                         [--command-timeout S] [--load t:W,...] [--truth FILE]\n";
    return 2;
  }
  plantar::plantard::PlantardConfig config;
  try {
    config = plantar::plantard::load_config(config_path, true);
  } catch (const plantar::plantard::ConfigError& e) {
    std::cerr << "plantar-sim-robot: " << e.what() << "\n";
    return 2;
  }
  const auto here = std::filesystem::canonical("/proc/self/exe").parent_path();
  std::map<std::string, std::vector<const plantar::plantard::NodeConfig*>> per_bus;
  std::map<std::string, std::string> imu_boards;  // bus -> "33,34"
  for (const auto& n : config.nodes) {
    if (n.kind == plantar::plantard::NodeKind::kImuBoard) {
      std::string& ids = imu_boards[n.bus];
      ids += (ids.empty() ? "" : ",") + std::to_string(n.id);
      continue;
    }
    per_bus[n.bus].push_back(&n);
  }
  std::vector<Child> children;
  for (const auto& [bus, ids] : imu_boards) {
    std::vector<std::string> args{(here / "plantar-sim-imu").string(), "--bus",
                                  config.bus(bus)->interface, "--node", ids};
    if (!load.empty()) args.insert(args.end(), {"--load", load});
    if (!truth.empty()) args.insert(args.end(), {"--truth", truth});
    children.push_back({plantar::simnode::spawn(args), bus + " IMU boards " + ids});
  }
  for (const auto& [bus, nodes] : per_bus) {
    std::string ids, joints;
    for (const auto* n : nodes) {
      ids += (ids.empty() ? "" : ",") + std::to_string(n->id);
      joints += (joints.empty() ? "" : ", ") + n->joint;
    }
    std::vector<std::string> args{(here / "plantar-sim-motor").string(),
                                  "--bus",
                                  config.bus(bus)->interface,
                                  "--node",
                                  ids,
                                  "--flash-dir",
                                  flash_dir,
                                  "--factory-image"};
    if (!command_timeout.empty()) args.insert(args.end(), {"--command-timeout", command_timeout});
    children.push_back(
        {plantar::simnode::spawn(args), bus + " nodes " + ids + " (" + joints + ")"});
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  std::fprintf(stderr, "plantar-sim-robot: %zu nodes started\n", children.size());
  const auto start = std::chrono::steady_clock::now();
  while (!g_stop) {
    if (duration_s > 0 &&
        std::chrono::steady_clock::now() - start > std::chrono::duration<double>(duration_s))
      break;
    int status = 0;
    const pid_t gone = waitpid(-1, &status, WNOHANG);
    for (Child& c : children) {
      if (gone > 0 && c.pid == gone) {
        std::fprintf(stderr, "plantar-sim-robot: %s exited (status %d)\n", c.what.c_str(), status);
        c.pid = -1;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (const Child& c : children) {
    if (c.pid > 0) kill(c.pid, SIGTERM);
  }
  for (const Child& c : children) {
    if (c.pid > 0) waitpid(c.pid, nullptr, 0);
  }
  return 0;
}
