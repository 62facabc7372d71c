// What tests/vcan/vcan_faults.cpp and vcan_soak.cpp share: the robot's configuration
// (config/plantard.toml) for a run in the vcan kernel - the loopback DDS configuration, the
// daemon enabling the drives, its log under `log_dir`, two boards per leg bus (the demo's robot:
// User-Mode Linux has one slow CPU, tests/vcan/README.md) - written to `path`.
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

inline void write_sim_robot_config(const std::filesystem::path& source,
                                   const std::filesystem::path& log_dir,
                                   const std::filesystem::path& path) {
  using plantar::simnode::replace_once;
  const std::string dds = (source / "config/cyclonedds-loopback.xml").string();
  std::string cfg = read_text(source / "config/plantard.toml");
  cfg = replace_once(cfg, "enable_on_start = false", "enable_on_start = true");
  cfg =
      replace_once(cfg, "dds_config = \"cyclonedds-loopback.xml\"", "dds_config = \"" + dds + "\"");
  cfg = replace_once(cfg, "log_dir = \"out/plantard\"", "log_dir = \"" + log_dir.string() + "\"");
  std::ofstream(path) << plantar::simnode::keep_nodes_per_bus(cfg, 2);
}

}  // namespace plantar::vcan
