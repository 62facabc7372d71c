// What tests/vcan/vcan_faults.cpp and vcan_soak.cpp share: the robot's configuration
// (config/plantard.toml made ready for a run by simnode::config_for_run: two boards per bus, the
// demo's robot - User-Mode Linux has one slow CPU, tests/vcan/README.md), the daemon enabling
// the drives, its CAN log under `log_dir`, written to `path`. Without IMU boards when asked
// (the fault test is about the motor drivers' links).
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "plantar/simnode/robot_harness.hpp"

namespace plantar::vcan {

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `config_text` without its [[node]] tables of type imu_board.
inline std::string without_imu_boards(const std::string& config_text) {
  const std::string marker = "[[node]]";
  std::size_t at = config_text.find(marker);
  std::string out = config_text.substr(0, at);
  while (at != std::string::npos) {
    const std::size_t next = config_text.find(marker, at + marker.size());
    const std::string table =
        config_text.substr(at, next == std::string::npos ? std::string::npos : next - at);
    if (table.find("type = \"imu_board\"") == std::string::npos) out += table;
    at = next;
  }
  return out;
}

inline void write_sim_robot_config(const std::filesystem::path& source,
                                   const std::filesystem::path& log_dir,
                                   const std::filesystem::path& path, bool imu_boards) {
  std::string cfg = plantar::simnode::config_for_run(read_text(source / "config/plantard.toml"),
                                                     source, log_dir, 2);
  cfg = plantar::simnode::replace_once(cfg, "enable_on_start = false", "enable_on_start = true");
  std::ofstream(path) << (imu_boards ? cfg : without_imu_boards(cfg));
}

}  // namespace plantar::vcan
