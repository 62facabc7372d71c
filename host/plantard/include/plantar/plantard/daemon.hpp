// plantard: owns the CAN buses, supervises the nodes, turns their frames into DDS topics and
// DDS commands into CAN frames, records every frame, and can replay a recorded log instead of
// the buses (then it sends nothing). A replay reproduces what comes from CAN bit for bit (joint
// states, IMUs, foot contacts: the estimators run on the frames' times); the sole estimates
// answer DDS stance references, which are not in the log, and so do the walking and impact
// plans (they answer body states and stance references). Topics (host/dds/README.md):
//   rt/plantar/joint_states        sensor_msgs JointState_     each completed leg-bus cycle
//   rt/plantar/<foot>_foot/imu_<k> sensor_msgs Imu_            at most daemon.imu_publish_hz
//   rt/plantar/<foot>_foot/contact plantar FootContact         [softfoot] rate_hz per foot
//   rt/plantar/<foot>_foot/<pad>/wrench  geometry_msgs WrenchStamped_  with each FootContact
//   rt/plantar/<foot>_foot/sole    plantar SoleDeformation     per stance reference, [sole] rate_hz
//   rt/plantar/<foot>_foot/stance_reference (in) plantar StanceReference
//   rt/plantar/body_state     (in) plantar BodyState
//   rt/plantar/walking_plan        plantar WalkingPlan         per BodyState, [walking_mpc] rate_hz
//   rt/plantar/<foot>_foot/impact_plan  plantar ImpactPlan     in swing, [impact_mpc] rate_hz
//   rt/plantar/health              plantar NodeHealth          on change and at 1 Hz
//   rt/plantar/command_rejections  plantar CommandRejection    each rejected command
//   rt/plantar/joint_command  (in) plantar JointCommand
//   rt/plantar/node_request   (in) plantar NodeRequest
// One thread: an epoll loop over the buses with a tick at daemon.tick_hz for commands out,
// DDS input and supervision.
#pragma once

#include <csignal>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "plantar/plantard/config.hpp"
#include "plantar/plantard/log.hpp"

namespace plantar::plantard {

struct DaemonOptions {
  std::optional<std::filesystem::path> replay_log;  // instead of the buses
  double replay_speed = 1.0;                        // 0: as fast as possible
  double duration_s = 0;                            // 0: until SIGTERM / SIGINT
  std::optional<std::filesystem::path> summary_json;
  bool record = true;
  int realtime_priority = 0;  // > 0: SCHED_FIFO at this priority and mlockall
  // != 0: the nice value (-20..19) of the 1 kHz loop's thread, at normal (CFS) scheduling. Where
  // the simulated robot shares one CPU with the daemon (User-Mode Linux), the demo's -10 gives the
  // loop the CPU first on most frames without starving the boards, as SCHED_FIFO and -20 do
  // (tests/vcan/README.md, "The floor").
  int nice = 0;
  // Lock-step co-simulation (DESIGN.md §9.2): the daemon's clock is the simulator's SimClock
  // frames, never the wall; each tick answers SimTickDone on every bus. CAN log stamps are the
  // simulated time too, so two runs with the same seed log the same bytes.
  bool lockstep = false;
  // [locomotion]: the walking stack's estimate and references every 10 ms as CSV (the demo's
  // estimator errors and plots; a buffered file written from the loop).
  std::optional<std::filesystem::path> locomotion_log;
};

struct DaemonSummary {
  int nodes_configured = 0;
  int nodes_operational = 0;  // alive, and motor drivers in operation enabled
  std::uint64_t frames_rx = 0;
  std::uint64_t frames_tx = 0;
  std::uint64_t frames_lost = 0;        // kernel receive drops + frames the daemon failed to send
  std::uint64_t frames_recorded = 0;    // in the CAN log's files
  std::uint64_t frames_unrecorded = 0;  // received or sent but not in the log (a full disk)
  double latency_us_median = 0;         // CAN frame in (kernel time) -> DDS sample written
  double latency_us_p99 = 0;
  double duration_s = 0;
  double cpu_share = 0;  // (user + system) / wall
  std::uint64_t joint_states = 0, imu_samples = 0, health_samples = 0;
  std::uint64_t foot_contacts = 0;   // FootContact samples (SoftFoot estimates)
  std::uint64_t sole_estimates = 0;  // SoleDeformation samples
  std::uint64_t walking_plans = 0;   // WalkingPlan samples ([walking_mpc])
  std::uint64_t impact_plans = 0;    // ImpactPlan samples, both feet ([impact_mpc])
  std::uint64_t commands_accepted = 0, commands_rejected = 0;
  int node_losses = 0;
  int node_reboots = 0;  // restarts seen while alive (supervisor.hpp)
  // Received E2E-protected frames refused (never used): CRC wrong, duplicate, out of sequence.
  std::uint64_t e2e_crc_errors = 0, e2e_repeated = 0, e2e_wrong_sequence = 0;
  // [locomotion]: stack steps, steps longer than a tick, phase at the end and why it went safe,
  // impedance fields the DBC's ranges saturated.
  std::uint64_t locomotion_steps = 0, locomotion_deadline_misses = 0;
  std::uint64_t locomotion_targets_clamped = 0, locomotion_fields_clamped = 0;
  std::uint64_t trunk_imu_frames = 0, trunk_imu_refused = 0;
  double locomotion_step_us_max = 0;
  std::string locomotion_phase, locomotion_safe_reason;
  std::uint64_t ticks = 0;
  std::uint64_t ticks_skipped = 0;  // ticks that came too late and were dropped (overruns)
  std::uint64_t loop_wakes = 0;     // returns from the loop's wait: ticks due and frame bursts
  // Pauses of the live loop: the longest wall time between two ticks run, and how many were
  // kLongTickGapMs or more (each is logged as tick_gap): a stalled process or machine.
  double longest_tick_gap_ms = 0;
  std::uint64_t long_tick_gaps = 0;
  // The C library's heap in use (mallinfo2: allocated, not free) a minute after the start and at
  // the end [kB], -1 before: a leak grows it, an allocator keeping freed pages grows RSS only.
  long heap_kb_1min = -1, heap_kb_end = -1;
};

// A pause of the live loop worth a log line: the DDS command topic's deadline (host/dds/README.md).
inline constexpr double kLongTickGapMs = 50;

class Daemon {
 public:
  Daemon(const PlantardConfig& config, const DaemonOptions& options, Logger& log);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Runs until `stop` becomes non-zero, the duration passes or the replay ends.
  DaemonSummary run(const volatile std::sig_atomic_t& stop);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

void write_summary(const DaemonSummary& s, const std::filesystem::path& path);

}  // namespace plantar::plantard
