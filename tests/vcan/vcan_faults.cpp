// Faults injected into the simulated robot on vcan, through the real daemon (issue 12), inside the
// vcan kernel: config/plantard.toml cut to two boards per leg bus, one plantar-sim-motor process
// per board, each with its own faults (plantar-sim-motor --fault-*):
//   node 1: 1 % frame loss        node 2: 20 % frame loss
//   node 7: 5 % corruption of its E2E frames + 5 % duplication
//   node 8: 5 % of its frames 5 ms late
// An independent raw-socket sniffer on every leg bus records what the bus carried. Checks, with
// the expected behaviour of each fault (tests/faults/test_faults_in_process.cpp has the same
// faults in process, with exact simulated times):
//  1. lossy, corrupting, duplicating, reordering links are no fault: all four drives stay
//     operational and no node is declared lost for 8 s;
//  2. node 1 bus-off for 1.5 s (SIGUSR1): reported lost within 3 heartbeat periods (300 ms) of
//     its last frame on the bus; back on the bus it is heard again at its next heartbeat and
//     reports the command timeout it took while deaf (its safe state); an operator's fault
//     reset makes it operational (the daemon enables it: a new alive episode);
//  3. node 7 reboots (SIGUSR2): not declared lost, switch-on-disabled on the bus, then enabled
//     again by the daemon (the reboot is a new alive episode: daemon.enable_on_start);
//  4. the daemon is killed (SIGKILL): every drive reaches its safe state (command-timeout fault,
//     damped stop) one command timeout after the last command on the bus;
//  5. the daemon restarted: every node heard, and after an operator's fault reset every drive is
//     operational again (the restarted daemon's first control frame is heard: a finding fixed in
//     the motor driver's E2E receivers);
//  6. the restarted daemon refused exactly the corrupted frames the bus carried (E2E CRC), and
//     the duplicated ones as repeats; the kernel dropped nothing (frames_lost 0);
//  7. the daemon's candump logs hold every frame the sniffer saw while a daemon ran (the killed
//     one up to 200 ms before the kill: it flushes every 100 ms).
// The drives run with a 1 s command timeout: User-Mode Linux stalls a loaded machine for longer
// than the 100 ms default (tests/vcan/README.md); bounds carry a 60 ms allowance for a stall.
// Figures go to the JSON file given as the third argument.
//
//   vcan_faults BUILD_DIR SOURCE_DIR OUT_JSON
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fault_harness.hpp"
#include "plantar/can/candump_log.hpp"
#include "plantar/can/e2e.hpp"
#include "plantar/can/message_lookup.hpp"
#include "plantar/can/messages.hpp"
#include "plantar/can/socketcan.hpp"
#include "plantar/cli/robot_client.hpp"
#include "plantar/dds/dds.hpp"
#include "plantar/plantard/config.hpp"
#include "plantar/simnode/robot_harness.hpp"
#include "sim_robot_config.hpp"

namespace {

namespace fs = std::filesystem;
namespace can = plantar::can;
using plantar::cli::RobotClient;
using plantar::vcan::base_of;
using plantar::vcan::json_number;
using plantar::vcan::ms;
using plantar::vcan::node_of;
using plantar::vcan::Sniffed;
using plantar::vcan::Sniffer;
const auto& realtime_ns = plantar::vcan::wall_ns;
const auto& from_node = plantar::vcan::from_motor_driver;

void check(bool ok, const std::string& what) {
  plantar::vcan::fault_check("vcan_faults", ok, what);
}

constexpr double kCommandTimeoutS = 1.0;
// User-Mode Linux on a loaded machine stalls; the boards, paced to real time, then catch up (a
// stall compresses their simulated time as much as it delays it): bounds allow it both ways.
constexpr double kStallMs = 60;
constexpr double kLostAfterMs = 3 * can::Heartbeat::kInfo.cycle_time_ms;

bool is_command(const can::Frame& f) {  // what the daemon sends the drives every tick
  return base_of(f) == can::JointCommandGroup::kInfo.base_id ||
         base_of(f) == can::MotorCommand::kInfo.base_id;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: vcan_faults BUILD_DIR SOURCE_DIR OUT_JSON\n");
    return 2;
  }
  const fs::path build = fs::absolute(argv[1]), source = fs::absolute(argv[2]),
                 out_json = fs::absolute(argv[3]);
  std::string tmp_template = (fs::temp_directory_path() / "plantar_vcan_faults_XXXXXX").string();
  if (mkdtemp(tmp_template.data()) == nullptr) return 2;
  const fs::path tmp = tmp_template;
  plantar::vcan::write_sim_robot_config(source, tmp / "log", tmp / "plantard.toml", false);
  const auto config = plantar::plantard::load_config(tmp / "plantard.toml", true);
  plantar::dds::use_config_unless_set((source / "config/cyclonedds-loopback.xml").string());
  const int nodes = static_cast<int>(config.nodes.size());
  std::map<int, std::string> bus_of, interface_of;
  std::vector<std::string> interfaces;
  for (const auto& n : config.nodes) {
    bus_of[n.id] = n.bus;
    interface_of[n.id] = config.bus(n.bus)->interface;
    if (std::find(interfaces.begin(), interfaces.end(), interface_of[n.id]) == interfaces.end())
      interfaces.push_back(interface_of[n.id]);
  }
  const std::map<int, std::vector<std::string>> faults = {
      {1, {"--fault-loss", "0.01", "--fault-bus-off-ms", "1500"}},
      {2, {"--fault-loss", "0.2"}},
      {7, {"--fault-corrupt", "0.05", "--fault-dup", "0.05"}},
      {8, {"--fault-delay", "0.05", "--fault-delay-ms", "5"}}};
  if (nodes != 4 || !bus_of.count(1) || !bus_of.count(2) || !bus_of.count(7) || !bus_of.count(8)) {
    std::fprintf(stderr, "vcan_faults: expected nodes 1, 2, 7, 8 in the configuration\n");
    return 2;
  }

  Sniffer sniffer(interfaces, "vcan_faults");
  const auto start_daemon = [&](const std::string& summary) {
    return plantar::simnode::spawn(
        {(build / "host/plantard/plantard").string(), "--config", (tmp / "plantard.toml").string(),
         "--sim", "--summary", (tmp / summary).string()},
        (tmp / "plantard.log").string());
  };
  const std::int64_t daemon1_start_ns = realtime_ns();
  pid_t daemon = start_daemon("summary1.json");
  RobotClient client;
  check(client.wait([&] { return static_cast<int>(client.nodes().size()) == nodes; }, 20),
        "the daemon reports the 4 configured nodes");
  std::map<int, pid_t> sims;
  for (const auto& [id, extra] : faults) {
    std::vector<std::string> args{(build / "sim/nodes/plantar-sim-motor").string(),
                                  "--bus",
                                  interface_of[id],
                                  "--node",
                                  std::to_string(id),
                                  "--flash-dir",
                                  (tmp / "flash").string(),
                                  "--factory-image",
                                  "--command-timeout",
                                  std::to_string(kCommandTimeoutS),
                                  "--fault-seed",
                                  std::to_string(100 + id)};
    args.insert(args.end(), extra.begin(), extra.end());
    sims[id] =
        plantar::simnode::spawn(args, (tmp / ("sim_" + std::to_string(id) + ".log")).string());
  }
  const auto view = [&](int id) { return client.nodes().at({bus_of[id], id}); };
  const auto operator_until = [&](int id, int command, const std::function<bool()>& done) {
    return plantar::vcan::operator_until(client, bus_of[id], id, command, done);
  };
  const bool booted = client.wait([&] { return client.operational() == nodes; }, 40);
  check(booted, "boot: " + std::to_string(client.operational()) + " of 4 operational");
  if (!booted) {
    std::system(("tail -20 " + (tmp / "plantard.log").string()).c_str());
    kill(daemon, SIGKILL);
    for (auto& [id, pid] : sims) kill(pid, SIGKILL);
    while (wait(nullptr) > 0) {
    }
    return 1;
  }

  // 1. Steady state under the link faults.
  std::map<int, int> lost_reports;
  std::map<int, std::int64_t> lost_stamp, alive_stamp, state_stamp;
  std::map<int, int> last_drive_state;
  client.on_health = [&](const plantar::cli::NodeView& h) {
    if (!h.alive) {
      ++lost_reports[h.node_id];
      if (!lost_stamp.count(h.node_id)) lost_stamp[h.node_id] = h.stamp_ns;
    }
    if (h.alive && lost_stamp.count(h.node_id) && !alive_stamp.count(h.node_id))
      alive_stamp[h.node_id] = h.stamp_ns;
    if (h.alive && h.drive_state != 4 && !state_stamp.count(h.node_id))
      state_stamp[h.node_id] = h.stamp_ns;
  };
  int min_operational = nodes;
  client.wait(
      [&] {
        min_operational = std::min(min_operational, client.operational());
        return false;
      },
      8.0);
  check(min_operational == nodes && lost_reports.empty() && state_stamp.empty(),
        "8 s under 1 %/20 % loss, corruption, duplication, delay: 4 operational throughout, " +
            std::to_string(lost_reports.size()) + " nodes reported lost");
  lost_reports.clear();
  state_stamp.clear();

  // 2. Node 1 bus-off for 1.5 s.
  const std::int64_t bus_off_ns = realtime_ns();
  kill(sims[1], SIGUSR1);
  check(client.wait([&] { return alive_stamp.count(1) > 0; }, 6),
        "node 1 bus-off: reported lost, then heard again");
  check(client.wait([&] { return view(1).fault_code == 9; }, 3),
        "node 1 reports the command timeout it took while deaf (fault 9)");
  const std::int64_t reset1_ns = realtime_ns();
  check(operator_until(1, 4, [&] { return view(1).operational(); }),
        "node 1 operational again after a fault reset");
  const double bus_off_recovered_ms = ms(realtime_ns() - reset1_ns);
  std::int64_t last_before_gap = 0, first_after_gap = 0;
  for (const Sniffed& s : sniffer.frames()) {
    if (!from_node(s.frame.frame, 1) || s.frame.timestamp_ns < bus_off_ns - 1000000000) continue;
    if (s.frame.timestamp_ns <= lost_stamp[1]) last_before_gap = s.frame.timestamp_ns;
    if (s.frame.timestamp_ns > lost_stamp[1] && first_after_gap == 0)
      first_after_gap = s.frame.timestamp_ns;
  }
  const double bus_off_detect_ms = ms(lost_stamp[1] - last_before_gap);
  const double bus_off_heard_ms = ms(alive_stamp[1] - first_after_gap);
  check(last_before_gap > 0 && bus_off_detect_ms >= kLostAfterMs - 1 &&
            bus_off_detect_ms <= kLostAfterMs + 1 + kStallMs,
        "node 1 lost " + std::to_string(bus_off_detect_ms) +
            " ms after its last frame (3 heartbeats: 300 ms)");
  check(first_after_gap > 0 && bus_off_heard_ms >= 0 && bus_off_heard_ms <= 100 + kStallMs,
        "heard " + std::to_string(bus_off_heard_ms) + " ms after its first frame back");
  const double gap_ms = ms(first_after_gap - last_before_gap);
  check(gap_ms >= 1500 - kStallMs && gap_ms <= 1500 + 100 + kStallMs,
        "silent on the bus for " + std::to_string(gap_ms) + " ms (1500 ms bus-off)");

  // 3. Node 7 reboots: a reset faster than the loss timeout. The bus is the record (a transient
  // state on the health topic, KEEP_LAST 1, may be replaced before this client takes it): its
  // first switch-on-disabled feedback after the reset, then - plantard counting the reboot from
  // the Heartbeat's uptime and enabling the drive as at its start (daemon.enable_on_start: a new
  // alive episode) - its first operation-enabled feedback, with no operator's request.
  lost_reports.clear();
  const std::int64_t reboot_ns = realtime_ns();
  kill(sims[7], SIGUSR2);
  std::int64_t first_disabled_ns = 0, reenabled_ns = 0;
  const auto reboot_on_bus = [&] {
    first_disabled_ns = reenabled_ns = 0;
    for (const Sniffed& s : sniffer.frames()) {
      can::MotorFeedback fb{};
      if (s.frame.timestamp_ns < reboot_ns || node_of(s.frame.frame) != 7 ||
          !can::decode(s.frame.frame, fb).ok())
        continue;
      if (first_disabled_ns == 0 && fb.state == can::State::kSwitchOnDisabled)
        first_disabled_ns = s.frame.timestamp_ns;
      if (first_disabled_ns != 0 && fb.state == can::State::kOperationEnabled) {
        reenabled_ns = s.frame.timestamp_ns;
        return true;
      }
    }
    return false;
  };
  bool reenabled = false;
  for (int k = 0; k < 12 && !reenabled; ++k) {
    client.wait([] { return false; }, 0.25);
    reenabled = reboot_on_bus();
  }
  check(reenabled, "node 7 rebooted: switch-on-disabled on the bus, then enabled by the daemon");
  const double reboot_reenabled_ms = ms(reenabled_ns - first_disabled_ns);
  // The reset's first Heartbeat comes at most a heartbeat period after its first feedback; the
  // daemon's enable goes out at its next tick and takes effect in the board's next slice.
  check(reboot_reenabled_ms >= 0 && reboot_reenabled_ms <= 100 + 2 * 10 + kStallMs,
        "enabled again " + std::to_string(reboot_reenabled_ms) +
            " ms after its first switch-on-disabled feedback on the bus");
  client.wait([&] { return view(7).operational(); }, 1);
  check(view(7).operational() && lost_reports.count(7) == 0,
        "node 7 operational on the health topic, never declared lost");
  std::istringstream daemon_log(plantar::vcan::read_text(tmp / "plantard.log"));
  bool reboot_logged = false;
  for (std::string line; std::getline(daemon_log, line);) {
    reboot_logged = reboot_logged || (line.find("event=node ") != std::string::npos &&
                                      line.find(" node=7 ") != std::string::npos &&
                                      line.find(" reboots=1 ") != std::string::npos);
  }
  check(reboot_logged, "plantard counted the reboot (its node log line: reboots=1)");

  // 4. The daemon killed.
  client.on_health = nullptr;
  client.wait([] { return false; }, 1.0);
  const std::int64_t kill_ns = realtime_ns();
  kill(daemon, SIGKILL);
  waitpid(daemon, nullptr, 0);
  client.wait([] { return false; }, kCommandTimeoutS + 0.5);
  std::map<std::string, std::int64_t> last_command;  // by interface
  std::map<int, std::int64_t> first_fault;
  std::map<int, int> fault_code_after;
  for (const Sniffed& s : sniffer.frames()) {
    const can::Frame& f = s.frame.frame;
    if (is_command(f) && s.frame.timestamp_ns <= kill_ns + 50000000)
      last_command[s.interface_name] = s.frame.timestamp_ns;
    if (s.frame.timestamp_ns < kill_ns) continue;
    can::MotorFeedback fb{};
    if (can::decode(f, fb).ok() && fb.state == can::State::kFault && !first_fault.count(node_of(f)))
      first_fault[node_of(f)] = s.frame.timestamp_ns;
    can::MotorStatus st{};
    if (can::decode(f, st).ok() && first_fault.count(node_of(f)))
      fault_code_after[node_of(f)] = static_cast<int>(st.fault_code);
  }
  double crash_safe_ms_max = 0;
  for (const auto& [id, bus] : bus_of) {
    const double safe_ms = ms(first_fault[id] - last_command[interface_of[id]]);
    crash_safe_ms_max = std::max(crash_safe_ms_max, safe_ms);
    check(first_fault.count(id) && safe_ms >= kCommandTimeoutS * 1000 - kStallMs &&
              safe_ms <= kCommandTimeoutS * 1000 + 10 + kStallMs && fault_code_after[id] == 9,
          "daemon killed: node " + std::to_string(id) + " in its safe state (fault " +
              std::to_string(fault_code_after[id]) + ") " + std::to_string(safe_ms) +
              " ms after the last command (timeout 1000 ms)");
  }

  // 5. Restarted.
  // Where the time to recover goes: the daemon's start until it hears every node, until its
  // request reader matches this client's writer (the killed daemon's stays matched until its
  // lease ends), and the 0.5 s rounds of fault resets.
  const int request_readers_before = client.request_readers();
  const std::int64_t restart_ns = realtime_ns();
  daemon = start_daemon("summary2.json");
  double request_reader_matched_ms = -1;
  const auto heard_since_restart = [&] {
    if (request_reader_matched_ms < 0 && client.request_readers() > request_readers_before)
      request_reader_matched_ms = ms(realtime_ns() - restart_ns);
    int n = 0;
    for (const auto& [key, v] : client.nodes()) n += v.alive && v.stamp_ns > restart_ns;
    return n;
  };
  check(client.wait([&] { return heard_since_restart() == nodes; }, 20),
        "restarted daemon hears all 4 nodes");
  const auto operational_since_restart = [&] {
    int n = 0;
    for (const auto& [key, v] : client.nodes()) n += v.operational() && v.stamp_ns > restart_ns;
    return n;
  };
  // The operator's fault reset to each drive still in fault, again every 0.5 s until it took:
  // the daemon's request reader may match this client's writer after the health did.
  auto next_reset = std::chrono::steady_clock::now();
  int reset_rounds = 0;
  const double restart_heard_ms = ms(realtime_ns() - restart_ns);
  check(client.wait(
            [&] {
              heard_since_restart();  // notes when the request reader matched
              if (std::chrono::steady_clock::now() >= next_reset) {
                // No waiting for acks: the killed daemon's reader stays matched until its lease
                // ends, and would never acknowledge.
                for (const auto& [key, v] : client.nodes())
                  if (v.drive_state == 7) client.request(key.first, key.second, 4, 0);
                ++reset_rounds;
                next_reset += std::chrono::milliseconds(500);
              }
              return operational_since_restart() == nodes;
            },
            10),
        "after the fault reset all 4 operational again");
  const double restart_recovered_ms = ms(realtime_ns() - restart_ns);
  std::printf(
      "vcan_faults: restart: every node heard %.0f ms, request reader matched %.0f ms, %d "
      "reset rounds, all operational %.0f ms\n",
      restart_heard_ms, request_reader_matched_ms, reset_rounds, restart_recovered_ms);
  client.wait([] { return false; }, 3.0);
  const std::int64_t term_ns = realtime_ns();
  check(plantar::vcan::stop_run(daemon, sims, client, sniffer), "restarted daemon stopped cleanly");

  check(sniffer.kernel_drops() == 0,
        "the sniffer dropped " + std::to_string(sniffer.kernel_drops()) + " frames");

  // 6. What the restarted daemon refused, against what the bus carried in its lifetime.
  std::vector<can::LogRecord> run1, run2;
  std::vector<fs::path> logs;
  for (const auto& e : fs::directory_iterator(tmp / "log")) logs.push_back(e.path());
  std::sort(logs.begin(), logs.end());  // plantard-<start time>-<n>.log: run 1 first
  for (const fs::path& p : logs) {
    auto r = can::read_log_file(p.string());
    const bool killed = !r.records.empty() && r.records.front().frame.timestamp_ns < restart_ns;
    // The killed daemon may have been cut in the middle of its last line, nowhere else.
    const bool only_last_cut =
        r.errors.size() == 1 && r.errors.front().line_number == r.records.size() + 1;
    check(r.errors.empty() || (killed && only_last_cut),
          "log " + p.filename().string() + " reads back (" + std::to_string(r.errors.size()) +
              " garbled lines" + (killed ? ", killed daemon" : "") + ")");
    auto& into = killed ? run1 : run2;
    into.insert(into.end(), r.records.begin(), r.records.end());
  }
  const std::string summary2 = plantar::vcan::read_text(tmp / "summary2.json");
  // The frames the restarted daemon received, per bus (it opens them one after the other): from
  // its first to its last received frame (log stamps are the kernel's, as the sniffer's, to the
  // microsecond).
  std::map<std::string, std::pair<std::int64_t, std::int64_t>> run2_window;
  for (const can::LogRecord& r : run2) {
    const can::Frame& f = r.frame.frame;
    if (!bus_of.count(node_of(f)) || !from_node(f, node_of(f))) continue;
    auto& w = run2_window[r.interface_name];
    if (w.first == 0) w.first = r.frame.timestamp_ns;
    w.second = r.frame.timestamp_ns;
  }
  std::int64_t run2_from = 0;
  for (const auto& [i, w] : run2_window) run2_from = std::max(run2_from, w.first);
  const std::vector<Sniffed>& all = sniffer.frames();
  // The protected frames the drives send (the DBC's E2E flag and transmitter): feedback, status
  // and heartbeats.
  const auto node_sends_protected = [](const can::Frame& f) {
    const can::MessageInfo* m = can::find_message(base_of(f));
    return m != nullptr && m->e2e && m->from_node;
  };
  long corrupted = 0, duplicated = 0;
  std::map<std::pair<int, std::uint32_t>, const can::Frame*> previous;  // by node and message
  for (const Sniffed& s : all) {
    const std::int64_t t_us = s.frame.timestamp_ns / 1000 * 1000;
    const auto w = run2_window.find(s.interface_name);
    if (w == run2_window.end() || t_us < w->second.first || t_us > w->second.second) continue;
    const can::Frame& f = s.frame.frame;
    if (!node_sends_protected(f)) continue;
    if (!can::e2e_crc_ok(f)) {
      ++corrupted;
      continue;
    }
    const auto key = std::make_pair(node_of(f), base_of(f));
    const auto prev = previous.find(key);
    if (prev != previous.end() && prev->second->length == f.length &&
        std::equal(f.data.begin(), f.data.begin() + f.length, prev->second->data.begin()))
      ++duplicated;
    previous[key] = &f;
  }
  const long crc_errors = json_number(summary2, "e2e_crc_errors");
  const long repeated = json_number(summary2, "e2e_repeated");
  const long wrong_sequence = json_number(summary2, "e2e_wrong_sequence");
  const long frames_lost = json_number(summary2, "frames_lost");
  check(corrupted > 0 && crc_errors == corrupted,
        "corrupted feedback, status and heartbeat frames on the bus " + std::to_string(corrupted) +
            ", refused by the daemon (CRC) " + std::to_string(crc_errors));
  check(duplicated > 0 && repeated == duplicated,
        "duplicated feedback, status and heartbeat frames on the bus " +
            std::to_string(duplicated) + ", refused as repeats " + std::to_string(repeated));
  check(wrong_sequence > 0,
        "late or after-loss frames refused out of sequence: " + std::to_string(wrong_sequence));
  check(frames_lost == 0, "restarted daemon: frames_lost " + std::to_string(frames_lost));

  // 7. The logs hold every frame the bus carried while a daemon ran.
  const auto [compared, missing] =
      plantar::vcan::compare_with_logs(all, {&run1, &run2}, [&](std::int64_t t) {
        const bool in_run1 = t > daemon1_start_ns + 2000000000LL && t < kill_ns - 200000000LL;
        const bool in_run2 = t >= run2_from + 200000000LL && t <= term_ns - 200000000LL;
        return in_run1 || in_run2;
      });
  check(compared > 10000 && missing == 0,
        std::to_string(compared) + " frames the sniffer saw while a daemon ran, " +
            std::to_string(missing) + " missing from the daemon's logs");

  std::ofstream(out_json) << "{\"bus_off_detect_ms\": " << bus_off_detect_ms
                          << ", \"bus_off_heard_again_ms\": " << bus_off_heard_ms
                          << ", \"bus_off_gap_ms\": " << gap_ms
                          << ", \"bus_off_operational_after_reset_ms\": " << bus_off_recovered_ms
                          << ", \"reboot_reenabled_ms\": " << reboot_reenabled_ms
                          << ", \"daemon_kill_safe_state_ms_max\": " << crash_safe_ms_max
                          << ", \"daemon_restart_all_operational_ms\": " << restart_recovered_ms
                          << ", \"daemon_restart_all_heard_ms\": " << restart_heard_ms
                          << ", \"daemon_restart_request_reader_matched_ms\": "
                          << request_reader_matched_ms
                          << ", \"daemon_restart_reset_rounds\": " << reset_rounds
                          << ", \"corrupted_on_bus\": " << corrupted
                          << ", \"refused_crc\": " << crc_errors
                          << ", \"duplicated_on_bus\": " << duplicated
                          << ", \"refused_repeated\": " << repeated
                          << ", \"refused_out_of_sequence\": " << wrong_sequence
                          << ", \"frames_lost\": " << frames_lost
                          << ", \"frames_compared_with_log\": " << compared
                          << ", \"frames_missing_from_log\": " << missing << "}\n";
  std::system(("grep -h 'faults:' " + (tmp / "sim_*.log").string() + " || true").c_str());
  if (plantar::vcan::g_fault_failures == 0) fs::remove_all(tmp);
  std::printf("vcan_faults: %s\n", plantar::vcan::g_fault_failures == 0
                                       ? "PASS"
                                       : ("FAIL (logs kept in " + tmp.string() + ")").c_str());
  return plantar::vcan::g_fault_failures == 0 ? 0 : 1;
}
