// Soak (issue 12): the demo's simulated robot without its feet (plantar-sim-robot, two motor
// drivers per leg bus, as ./plantar demo) and plantard for a bounded time at nominal rates,
// inside the vcan kernel, a DDS client commanding every joint at 50 Hz (a slow sine around the
// stand posture, as the demo). Writes OUT/summary.json:
//   frames_lost        the daemon's summary (kernel receive drops + frames it failed to send)
//   frames_unrecorded  the daemon's summary: frames not in its CAN log (a write that failed)
//   rss_kb_start/_end  the daemon's VmRSS after the warm-up and at the end; rss_growth_kb
//   deadline_misses    DDS offered-deadline-missed count of the client's joint_command writer
//                      after the warm-up (the topic's 50 ms deadline, host/dds/README.md); the
//                      daemon's ticks / ticks_skipped (1 kHz ticks it dropped after an overrun)
//                      beside it. Both are reported, not asserted: they measure how a process
//                      is scheduled (User-Mode Linux: a sleep of 1 ms takes 1.35 ms, stalls of
//                      more than 50 ms on a loaded machine), and a test must not time itself.
//   client_write_gaps_over_deadline / client_longest_write_gap_ms: the client's own pauses
//                      between two commands (a gap of 50 ms or more is a miss it caused);
//                      daemon_long_tick_gaps / daemon_longest_tick_gap_ms: the daemon's pauses
//                      between two ticks run (its summary; each of 50 ms or more is logged)
//   duration_s         the soak's measured window (after the warm-up)
//   nodes_operational  the daemon's summary at the end; node_losses, drive faults seen
// and exits non-zero unless no frame was lost or unrecorded, no node lost, no drive faulted (the
// drives' deadline: a command within their command timeout, 1 s here as in every User-Mode Linux
// run), every node operational at the end and the RSS flat (growth <= 1 MiB + 1 %: allocator noise;
// a leak of one allocation per frame would grow it by megabytes).
//
//   heap_kb_1min/_end  the daemon's heap in use (its summary: mallinfo2) a minute after its start
//                      and at the end; heap_growth_kb: a leak grows it, allocator caching not
//
//   vcan_soak BUILD_DIR SOURCE_DIR OUT_DIR SECONDS [WARMUP_S [motors|robot [NICE]]]
// (SECONDS <= 7200) motors (default): the motor drivers only; robot: the demo's whole robot, the
// feet's IMU boards and estimators included. NICE (-20..19, default 0): the nice value of
// plantard's loop (plantard --nice, as the demo's -10) and of this client's command thread, which
// stands for the process that commands the robot; the boards stay at 0.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "plantar/cli/robot_client.hpp"
#include "plantar/dds/dds.hpp"
#include "plantar/plantard/config.hpp"
#include "plantar/simnode/robot_harness.hpp"
#include "sim_robot_config.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr double kDeadlineMs = 50;  // joint_command's DDS deadline (host/dds/README.md)

// A "Field: N kB" line of a /proc file [kB], -1 if absent.
long proc_kb(const std::string& path, const std::string& field) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::atol(line.c_str() + field.size() + 1);
  }
  return -1;
}

long status_kb(pid_t pid, const std::string& field) {
  return proc_kb("/proc/" + std::to_string(pid) + "/status", field);
}

long rss_kb(pid_t pid) {
  return status_kb(pid, "VmRSS");
}

// The kernel's memory beside the daemon's RSS: every frame is recorded, and the log's pages go
// to the page cache of a small User-Mode Linux (384 MB; measured to stay below ~120 MB).
long meminfo_kb(const std::string& field) {
  return proc_kb("/proc/meminfo", field);
}

double json_number(const std::string& text, const std::string& key) {
  const auto at = text.find("\"" + key + "\": ");
  return at == std::string::npos ? -1 : std::atof(text.c_str() + at + key.size() + 4);
}

double stand_rad(const plantar::plantard::NodeConfig& n) {
  return std::clamp(0.0, n.limits.position_min_rad + 0.25, n.limits.position_max_rad - 0.25);
}

int wait_exit(pid_t pid, double seconds) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (Clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid) return status;
    usleep(20000);
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5 || argc > 8 ||
      (argc >= 7 && std::string(argv[6]) != "motors" && std::string(argv[6]) != "robot")) {
    std::fprintf(stderr,
                 "usage: vcan_soak BUILD_DIR SOURCE_DIR OUT_DIR SECONDS [WARMUP_S [motors|robot "
                 "[NICE]]]\n");
    return 2;
  }
  const bool whole_robot = argc >= 7 && std::string(argv[6]) == "robot";
  const std::string nice_arg = argc == 8 ? argv[7] : "0";
  char* nice_end = nullptr;
  const long nice = std::strtol(nice_arg.c_str(), &nice_end, 10);
  if (nice_arg.empty() || *nice_end != '\0' || nice < -20 || nice > 19) {
    std::fprintf(stderr, "vcan_soak: NICE must be a whole number -20..19, not '%s'\n",
                 nice_arg.c_str());
    return 2;
  }
  const fs::path build = fs::absolute(argv[1]), source = fs::absolute(argv[2]),
                 out = fs::absolute(argv[3]);
  const double seconds = std::atof(argv[4]);
  const double warmup_s = argc >= 6 ? std::atof(argv[5]) : 10.0;
  if (!(seconds >= 5 && seconds <= 7200) || !(warmup_s >= 1 && warmup_s <= 120)) {
    std::fprintf(stderr, "vcan_soak: SECONDS must be 5..7200, WARMUP_S 1..120\n");
    return 2;
  }
  fs::create_directories(out);
  fs::remove_all(out / "flash");
  fs::remove_all(out / "can");
  plantar::vcan::write_sim_robot_config(source, out / "can", out / "plantard.toml", whole_robot);
  const auto config = plantar::plantard::load_config(out / "plantard.toml", true);
  plantar::dds::use_config_unless_set((source / "config/cyclonedds-loopback.xml").string());
  const int n = static_cast<int>(config.nodes.size());

  const pid_t daemon = plantar::simnode::spawn(
      {(build / "host/plantard/plantard").string(), "--config", (out / "plantard.toml").string(),
       "--sim", "--summary", (out / "daemon_summary.json").string(), "--nice",
       std::to_string(nice)},
      (out / "plantard.log").string());
  plantar::cli::RobotClient client;
  if (!client.wait([&] { return static_cast<int>(client.nodes().size()) == n; }, 30)) {
    std::fprintf(stderr, "vcan_soak: the daemon did not come up\n");
    kill(daemon, SIGKILL);
    return 1;
  }
  const pid_t robot =
      plantar::simnode::spawn({(build / "sim/nodes/plantar-sim-robot").string(), "--config",
                               (out / "plantard.toml").string(), "--flash-dir",
                               (out / "flash").string(), "--command-timeout", "1.0"},
                              (out / "sim.log").string());
  // This thread writes the commands. Set after the robot is spawned, which would inherit it.
  if (nice != 0 && setpriority(PRIO_PROCESS, 0, static_cast<int>(nice)) != 0) {
    std::fprintf(stderr, "vcan_soak: setpriority(%ld): %s\n", nice, std::strerror(errno));
    kill(daemon, SIGKILL);
    kill(robot, SIGKILL);
    return 1;
  }
  const bool booted = client.wait([&] { return client.operational() == n; }, 40);
  std::printf("vcan_soak: %d of %d nodes operational\n", client.operational(), n);

  client.set_joint_state_history(1);  // hours of samples: only the latest is needed
  int health_losses = 0, drive_faults = 0;
  client.on_health = [&](const plantar::cli::NodeView& h) {
    health_losses += !h.alive;
    drive_faults += h.fault_code != 0;
  };
  std::vector<const plantar::plantard::NodeConfig*> joints;  // the motor drivers
  std::vector<std::string> names;
  for (const auto& j : config.nodes) {
    if (j.kind != plantar::plantard::NodeKind::kMotorDriver) continue;
    joints.push_back(&j);
    names.push_back(j.joint);
  }
  const auto t0 = Clock::now();
  auto next_send = t0, next_print = t0 + std::chrono::seconds(60);
  // The client's own pauses, after the warm-up: a write gap of the deadline or more is a miss
  // the client caused by not running, whatever DDS did.
  auto last_write = t0;
  double longest_write_gap_ms = 0;
  int write_gaps_over_deadline = 0;
  const auto note_write_gap = [&](Clock::time_point now) {
    const double gap_ms = std::chrono::duration<double, std::milli>(now - last_write).count();
    last_write = now;
    if (now - t0 < std::chrono::duration<double>(warmup_s)) return;
    longest_write_gap_ms = std::max(longest_write_gap_ms, gap_ms);
    if (gap_ms < kDeadlineMs) return;
    ++write_gaps_over_deadline;
    std::printf("vcan_soak: t=%.3f s: the client wrote no command for %.1f ms\n",
                std::chrono::duration<double>(now - t0).count(), gap_ms);
  };
  long rss_start = -1;
  std::uint32_t deadline_at_warm = 0;
  double measured_s = 0;
  const auto end = t0 + std::chrono::duration<double>(warmup_s + seconds);
  while (booted && Clock::now() < end) {
    client.pump();
    const auto now = Clock::now();
    const double t = std::chrono::duration<double>(now - t0).count();
    if (now >= next_send) {
      std::vector<double> targets;
      for (const auto* j : joints)
        targets.push_back(stand_rad(*j) + 0.2 * std::sin(2 * M_PI * 0.25 * t));
      client.command(names, targets);
      note_write_gap(now);
      next_send += std::chrono::milliseconds(20);
      if (next_send < now) next_send = now;  // a stall: no burst
    }
    if (rss_start < 0 && t >= warmup_s) {
      rss_start = rss_kb(daemon);
      dds_offered_deadline_missed_status_t at_warm{};
      dds_get_offered_deadline_missed_status(client.command_writer(), &at_warm);
      deadline_at_warm = at_warm.total_count;
      std::printf("vcan_soak: warm: daemon VmRSS %ld kB\n", rss_start);
    }
    if (now >= next_print) {
      std::printf(
          "vcan_soak: t=%6.0f s  operational %d/%d  daemon VmRSS %ld kB (anon %ld, file %ld)  "
          "kernel: MemAvailable %ld kB, Cached %ld kB\n",
          t, client.operational(), n, rss_kb(daemon), status_kb(daemon, "RssAnon"),
          status_kb(daemon, "RssFile"), meminfo_kb("MemAvailable"), meminfo_kb("Cached"));
      std::fflush(stdout);
      next_print += std::chrono::seconds(60);
    }
    usleep(5000);
  }
  measured_s = std::chrono::duration<double>(Clock::now() - t0).count() - warmup_s;
  const long rss_end = rss_kb(daemon);
  dds_offered_deadline_missed_status_t deadline{};
  dds_get_offered_deadline_missed_status(client.command_writer(), &deadline);
  const std::uint32_t deadline_misses = deadline.total_count - deadline_at_warm;
  const int operational_at_end = client.operational();
  kill(daemon, SIGTERM);
  const int daemon_status = wait_exit(daemon, 30);
  kill(robot, SIGTERM);
  wait_exit(robot, 30);

  const std::string d = plantar::vcan::read_text(out / "daemon_summary.json");
  const long frames_lost = static_cast<long>(json_number(d, "frames_lost"));
  const long frames_unrecorded = static_cast<long>(json_number(d, "frames_unrecorded"));
  const long nodes_operational = static_cast<long>(json_number(d, "nodes_operational"));
  const long node_losses = static_cast<long>(json_number(d, "node_losses"));
  const long growth = rss_end - rss_start;
  const long heap_1min = static_cast<long>(json_number(d, "heap_kb_1min"));
  const long heap_end = static_cast<long>(json_number(d, "heap_kb_end"));
  std::ostringstream s;
  s << "{\n  \"frames_lost\": " << frames_lost
    << ",\n  \"frames_unrecorded\": " << frames_unrecorded << ",\n  \"rss_kb_start\": " << rss_start
    << ",\n  \"rss_kb_end\": " << rss_end << ",\n  \"rss_growth_kb\": " << growth
    << ",\n  \"heap_kb_1min\": " << heap_1min << ",\n  \"heap_kb_end\": " << heap_end
    << ",\n  \"heap_growth_kb\": " << (heap_1min >= 0 ? heap_end - heap_1min : 0)
    << ",\n  \"robot\": \"" << (whole_robot ? "robot" : "motors") << "\""
    << ",\n  \"nice\": " << nice << ",\n  \"deadline_misses\": " << deadline_misses
    << ",\n  \"deadline_misses_source\": \"DDS offered_deadline_missed, joint_command writer, 50 "
       "ms\""
    << ",\n  \"client_write_gaps_over_deadline\": " << write_gaps_over_deadline
    << ",\n  \"client_longest_write_gap_ms\": " << longest_write_gap_ms
    << ",\n  \"daemon_long_tick_gaps\": " << static_cast<long>(json_number(d, "long_tick_gaps"))
    << ",\n  \"daemon_longest_tick_gap_ms\": " << json_number(d, "longest_tick_gap_ms")
    << ",\n  \"daemon_ticks\": " << static_cast<long>(json_number(d, "ticks"))
    << ",\n  \"daemon_ticks_skipped\": " << static_cast<long>(json_number(d, "ticks_skipped"))
    << ",\n  \"duration_s\": " << measured_s << ",\n  \"warmup_s\": " << warmup_s
    << ",\n  \"nodes_operational\": " << nodes_operational << ",\n  \"nodes\": " << n
    << ",\n  \"node_losses\": " << node_losses << ",\n  \"health_reports_lost\": " << health_losses
    << ",\n  \"drive_faults\": " << drive_faults
    << ",\n  \"frames_rx\": " << static_cast<long>(json_number(d, "frames_rx"))
    << ",\n  \"frames_recorded\": " << static_cast<long>(json_number(d, "frames_recorded"))
    << ",\n  \"latency_us_median\": " << json_number(d, "latency_us_median")
    << ",\n  \"latency_us_p99\": " << json_number(d, "latency_us_p99")
    << ",\n  \"cpu_share\": " << json_number(d, "cpu_share") << "\n}\n";
  std::ofstream(out / "summary.json") << s.str();
  std::printf("vcan_soak: summary %s\n%s", (out / "summary.json").c_str(), s.str().c_str());
  // The heap a minute in (< 0: a run shorter than that) may grow by 256 kB + 1 %: samples in
  // flight in Cyclone DDS; one allocation kept per frame would grow it by ~80 kB/s.
  const bool heap_flat = heap_1min < 0 || heap_end - heap_1min <= 256 + heap_1min / 100;
  const bool flat = rss_start > 0 && growth <= 1024 + rss_start / 100 && heap_flat;
  const bool ok = booted && WIFEXITED(daemon_status) && WEXITSTATUS(daemon_status) == 0 &&
                  frames_lost == 0 && frames_unrecorded == 0 && node_losses == 0 &&
                  health_losses == 0 && drive_faults == 0 && operational_at_end == n &&
                  nodes_operational == n && flat;
  std::printf(
      "vcan_soak: %s (frames lost %ld, nodes lost %ld, drive faults %d, deadline misses "
      "%u, operational %ld/%d, RSS %+ld kB, heap %+ld kB)\n",
      ok ? "PASS" : "FAIL", frames_lost, node_losses, drive_faults, deadline_misses,
      nodes_operational, n, growth, heap_1min >= 0 ? heap_end - heap_1min : 0);
  return ok ? 0 : 1;
}
