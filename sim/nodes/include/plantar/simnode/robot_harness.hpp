// What the programs that run the simulated robot share (plantar-sim-robot, plantar-demo,
// tests/vcan/vcan_daemon): starting node and daemon processes, and cutting a robot
// configuration down to fewer boards (User-Mode Linux has one slow CPU: tests/vcan/README.md).
#pragma once

#include <sys/types.h>
#include <time.h>

#include <filesystem>
#include <string>
#include <vector>

namespace plantar::simnode {

// fork + execv(args[0], args); stdout and stderr appended to `log` (empty: inherited).
// Returns the child's pid; a child that cannot exec exits with 127.
pid_t spawn(const std::vector<std::string>& args, const std::string& log = "");

// The configuration text with only the first `per_bus` [[node]] tables of each bus
// (per_bus <= 0: unchanged). Tables keep their order and text.
std::string keep_nodes_per_bus(const std::string& config_text, int per_bus);

// `text` with the first occurrence of `from` replaced by `to`; throws std::runtime_error
// naming `from` when it does not occur (a template that changed must not pass silently).
std::string replace_once(std::string text, const std::string& from, const std::string& to);

// Advances `t` (CLOCK_MONOTONIC) by step_ns and sleeps until then: a board's real-time pacing,
// on an absolute grid so that slow slices do not accumulate drift.
void sleep_until_next(timespec& t, long step_ns);

// The pacing grid's origin (CLOCK_MONOTONIC) for a board's simulated time 0, announced on stderr
// as "<program>: " kClockStartMarker "<CLOCK_REALTIME ns>": the wall time of the boards' clock
// origin, for tests that relate scheduled faults to what the bus carried.
inline constexpr const char* kClockStartMarker = "simulated time 0 at realtime ns ";
timespec start_simulated_clock(const char* program);

// The repository's config/plantard.toml text made ready for a run: the files it names relative
// to itself (DDS configuration, SoftFoot model, sole) resolved in source/config, the CAN logs under
// log_dir, cut to per_bus boards per bus (keep_nodes_per_bus).
std::string config_for_run(const std::string& config_text, const std::filesystem::path& source,
                           const std::filesystem::path& log_dir, int per_bus);

}  // namespace plantar::simnode
