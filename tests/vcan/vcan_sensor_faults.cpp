// Sensor faults injected into the simulated robot on vcan, through the real daemon (issue 12),
// inside the vcan kernel: config/plantard.toml cut to one board per bus - motor driver 1 (left
// leg), motor driver 7 (right leg), the left foot's IMU board 33 - one process per board, the
// faults scheduled on each board's simulated clock (seconds since the process started: the boards
// are paced to real time and never run ahead of it, simnode/sensor_faults.hpp):
//   node 1:  motor encoder disconnected from 12 s for 4 s  (plantar-sim-motor --fault-encoder-at)
//   node 7:  bus voltage 40 V from 18 s, 30 V from 21 s, 48 V from 22.5 s      (--fault-vbus)
//   node 33: IMU 11 absent and IMU 4 stuck from 12 s for 3 s   (plantar-sim-imu --fault-imu)
// An independent raw-socket sniffer on every bus records what the buses carried. The expected
// behaviour, checked (tests/faults/test_faults_in_process.cpp has the same faults in process,
// with exact simulated times; docs/reliability.md the table):
//  1. encoder failure: the drive latches the encoder fault (5) and opens the bridge - its next
//     feedback says fault, its next MotorStatus (<= 10 ms) the code; the daemon reports both on
//     rt/plantar/health at its next tick (1 ms); node 7 and the IMU board keep running; a
//     fault reset while the encoder is gone is refused (the drive stays in fault, on the bus and
//     on the health topic), none is taken before the encoder is back; after it, a fault reset and
//     an enable make the drive operational again;
//  2. bus-voltage sag on node 7: 40 V (above the 36 V undervoltage threshold) is no fault - the
//     drive stays operational, MotorStatus shows 40 V; 30 V latches undervoltage (4) within the
//     MotorStatus period that carries the sag, reported on the health topic; with 48 V back a
//     fault reset and an enable make it operational; node 1 and the IMU board untouched;
//  3. IMU failure: the board flags the absent IMU at once (status absent in ImuQuatC) and the
//     stuck one after 5 identical samples (status stale in ImuQuatA); ImuBoardStatus drops the
//     absent chip from its present mask and reports imu-missing (2); the daemon publishes no
//     Imu_ sample of either while the board flags it, the other 11 IMUs go on being published,
//     and the foot's estimate (rt/plantar/left_foot/contact) is invalid with reason "imu
//     missing" (carrying the last forces, aged) from the first flagged frame, at the
//     estimator's rate; recovery: the stuck IMU as soon as its data moves, the absent one after
//     its reprobe (<= 100 ms) and gyro calibration (256 samples), then valid estimates again;
//  4. the daemon refused nothing and lost nothing (frames_lost 0), and its candump log holds
//     every frame the sniffer saw while it ran.
// How times are measured, in User-Mode Linux (one CPU shared by the boards, the daemon, the DDS
// client and the sniffer; on a loaded machine it stalls whole processes for hundreds of ms):
//  - on the boards' side in board time, counted in their own periodic frames on the bus
//    (MotorFeedback every 1 ms, each ImuQuat group every 2 ms of the board's simulated clock):
//    exact, whatever the stalls did to the wall clock;
//  - on the daemon's side in its ticks, which the bus shows (each tick commands every enabled
//    drive): a change is on the health topic at most two ticks after the frame that said it;
//    the wall time is reported with the daemon's longest pause;
//  - a scheduled fault shows on the bus no earlier than its board time after the board's clock
//    origin (announced on stderr), and no more than kBoardLagMs later (a board behind catches up);
//  - the other nodes keep running: every feedback enabled, no fault on the health topic; the
//    daemon declaring one lost counts as a stall, not a failure, only when the node's frames or
//    the daemon's ticks paused for the loss timeout (300 ms, less vcan_faults' 60 ms stall
//    allowance) just before - printed with the count.
// The drives run with a 5 s command timeout: a stall of the whole system must not trip it and
// hide the fault under test. Figures go to OUT_JSON.
//
//   vcan_sensor_faults BUILD_DIR SOURCE_DIR OUT_JSON
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "fault_harness.hpp"
#include "plantar/can/candump_log.hpp"
#include "plantar/can/messages.hpp"
#include "plantar/cli/robot_client.hpp"
#include "plantar/dds/dds.hpp"
#include "plantar/imu_board/config_defaults.hpp"
#include "plantar/plantard/config.hpp"
#include "plantar/simnode/robot_harness.hpp"
#include "sim_robot_config.hpp"

namespace {

namespace fs = std::filesystem;
namespace can = plantar::can;
using plantar::cli::RobotClient;
using plantar::vcan::base_of;
using plantar::vcan::ms;
using plantar::vcan::node_of;
using plantar::vcan::Sniffed;
const auto& wall_ns = plantar::vcan::wall_ns;

void check(bool ok, const std::string& what) {
  plantar::vcan::fault_check("vcan_sensor_faults", ok, what);
}
std::string num(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.1f", v);
  return s;
}

// Not what is under test here: long enough that a User-Mode Linux stall of the whole system
// (up to ~1 s seen on a loaded machine) does not trip it and hide the sensor fault.
constexpr double kCommandTimeoutS = 5.0;
constexpr double kLostAfterMs = 3 * can::Heartbeat::kInfo.cycle_time_ms;
constexpr double kStallMs = 60;  // vcan_faults' allowance for a User-Mode Linux stall
// A board computes a 10 ms slice at its start: its simulated clock leads the wall clock since
// its start by at most that.
constexpr double kSliceMs = 10;
// A board behind its schedule catches up (it is paced on an absolute grid); after a User-Mode
// Linux stall it can be behind by a few hundred ms. This bound only ties what the bus shows to
// the scheduled fault: the times asserted are counted in the board's own frames (board_ms).
constexpr double kBoardLagMs = 1000;
constexpr double kStatusMs = can::MotorStatus::kInfo.cycle_time_ms;
constexpr double kImuFrameMs = can::ImuQuatA::kInfo.cycle_time_ms;
constexpr double kUndervoltageV = 36.0;  // config/motor_driver.toml bus_undervoltage_V

// The schedule (board seconds).
constexpr double kEncoderAtS = 12, kEncoderForS = 4;
constexpr double kSag40AtS = 18, kSag30AtS = 21, kNominalAtS = 22.5;
constexpr double kImuAtS = 12, kImuForS = 3;
constexpr int kAbsentImu = 11, kStuckImu = 4;
constexpr int kMotorA = 1, kMotorB = 7, kImuBoard = 33;
constexpr int kEncoderFault = 5, kUndervoltageFault = 4;
constexpr int kImuMissingFault = static_cast<int>(can::ImuBoardStatusFaultCode::kImuMissing);

// The rates User-Mode Linux can carry next to the boards (as vcan_daemon): each IMU on DDS at
// 10 Hz, the foot's estimate at 25 Hz.
constexpr double kImuPublishHz = 10, kContactHz = 25;
// A DDS sample's stamp is its frame's kernel time as the daemon read it; the sniffer's may
// differ below the microsecond. Frames of one IMU are 2 ms apart.
constexpr std::int64_t kSameFrameNs = 10000;

bool is_state(const Sniffed& s, int node, can::State state) {
  can::MotorFeedback fb{};
  return node_of(s.frame.frame) == node && can::decode(s.frame.frame, fb).ok() && fb.state == state;
}
bool is_feedback(const Sniffed& s, int node) {
  can::MotorFeedback fb{};
  return node_of(s.frame.frame) == node && can::decode(s.frame.frame, fb).ok();
}
std::optional<can::MotorStatus> status_of(const Sniffed& s, int node) {
  can::MotorStatus st{};
  if (node_of(s.frame.frame) != node || !can::decode(s.frame.frame, st).ok()) return std::nullopt;
  return st;
}
bool is_control(const Sniffed& s, int node, can::Command command) {
  can::NodeControl c{};
  return node_of(s.frame.frame) == node && can::decode(s.frame.frame, c).ok() &&
         c.command == command;
}

// The first sniffed frame at or after from_ns that `match` accepts; 0 if none.
std::int64_t first(const std::vector<Sniffed>& all, std::int64_t from_ns,
                   const std::function<bool(const Sniffed&)>& match) {
  for (const Sniffed& s : all)
    if (s.frame.timestamp_ns >= from_ns && match(s)) return s.frame.timestamp_ns;
  return 0;
}

// The statuses of the 13 IMUs in one ImuQuatA/B/C frame of board `node`: -1 for the IMUs the
// frame does not carry; false if it is not such a frame.
bool imu_statuses(const Sniffed& s, int node, std::array<int, 13>& out) {
  const can::Frame& f = s.frame.frame;
  if (node_of(f) != node) return false;
  out.fill(-1);
  const auto read = [&](auto m, int first_imu, int count) {
    if (!can::decode(f, m).ok()) return false;
    for (int j = 0; j < count; ++j)
      out[first_imu + j] = static_cast<int>(can::get_signal(m, 2 + 5 * j + 4));
    return true;
  };
  if (base_of(f) == can::ImuQuatA::kInfo.base_id) return read(can::ImuQuatA{}, 0, 5);
  if (base_of(f) == can::ImuQuatB::kInfo.base_id) return read(can::ImuQuatB{}, 5, 5);
  if (base_of(f) == can::ImuQuatC::kInfo.base_id) return read(can::ImuQuatC{}, 10, 3);
  return false;
}

// One IMU's fault on the bus: its first non-ok status after from_ns, which one, and its first ok
// status after that.
struct ImuOutage {
  std::int64_t flagged_ns = 0, back_ns = 0;
  int status = 0;
};
ImuOutage imu_outage(const std::vector<Sniffed>& all, std::int64_t from_ns, int imu) {
  ImuOutage o;
  std::array<int, 13> st{};
  for (const Sniffed& s : all) {
    if (s.frame.timestamp_ns < from_ns || !imu_statuses(s, kImuBoard, st) || st[imu] < 0) continue;
    const bool ok = st[imu] == static_cast<int>(can::ImuStatus::kOk);
    if (!ok && o.flagged_ns == 0) {
      o.flagged_ns = s.frame.timestamp_ns;
      o.status = st[imu];
    }
    if (ok && o.flagged_ns != 0) {
      o.back_ns = s.frame.timestamp_ns;
      break;
    }
  }
  return o;
}

// The first health report of `node` at or after from_ns that `match` accepts; 0 if none.
std::int64_t first_health(const std::vector<plantar::cli::NodeView>& reports, int node,
                          std::int64_t from_ns,
                          const std::function<bool(const plantar::cli::NodeView&)>& match) {
  for (const auto& h : reports)
    if (h.node_id == node && h.stamp_ns >= from_ns && match(h)) return h.stamp_ns;
  return 0;
}
// The daemon's ticks as the buses saw them: each tick sends every enabled drive its command (a
// JointCommandGroup per FD bus); frames within 0.5 ms of each other are one tick. Where they
// pause, the daemon did not run.
std::vector<std::int64_t> daemon_ticks(const std::vector<Sniffed>& all) {
  std::vector<std::int64_t> ticks;
  for (const Sniffed& s : all) {
    const std::uint32_t b = base_of(s.frame.frame);
    if (b != can::JointCommandGroup::kInfo.base_id && b != can::MotorCommand::kInfo.base_id)
      continue;
    if (ticks.empty() || s.frame.timestamp_ns - ticks.back() > 500000)
      ticks.push_back(s.frame.timestamp_ns);
  }
  return ticks;
}
long count_between(const std::vector<std::int64_t>& sorted, std::int64_t from, std::int64_t to) {
  long n = 0;
  for (const std::int64_t t : sorted) n += t > from && t < to;
  return n;
}
// The longest pause of the sorted stamps within [from, to] (its edges count as stamps).
double longest_pause_ms(const std::vector<std::int64_t>& sorted, std::int64_t from,
                        std::int64_t to) {
  std::int64_t last = from, longest = 0;
  for (const std::int64_t t : sorted) {
    if (t < from || t > to) continue;
    longest = std::max(longest, t - last);
    last = t;
  }
  return ms(std::max(longest, to - last));
}

// Board time from one of a board's frames to another, counted in its periodic frames (stamps
// sorted): a board sends them on its own simulated clock - MotorFeedback every 1 ms, each
// ImuQuat group every 2 ms - so their count is its time, whatever User-Mode Linux did to the wall
// clock. Negative when `to` is before `from`.
double board_ms(const std::vector<std::int64_t>& periodic, double period_ms, std::int64_t from,
                std::int64_t to) {
  const bool back = to < from;
  if (back) std::swap(from, to);
  long n = 0;
  for (const std::int64_t t : periodic) n += t > from && t <= to;
  return (back ? -1.0 : 1.0) * static_cast<double>(n) * period_ms + 0.0;  // + 0.0: no -0
}
// The stamp of the periodic frame `board_ms` of board time after `from` (the last if none).
std::int64_t stamp_after(const std::vector<std::int64_t>& periodic, double period_ms,
                         std::int64_t from, double board_ms) {
  long n = static_cast<long>(board_ms / period_ms);
  for (const std::int64_t t : periodic)
    if (t > from && --n <= 0) return t;
  return periodic.empty() ? from : periodic.back();
}
std::vector<std::int64_t> feedback_of(const std::vector<Sniffed>& all, int id) {
  std::vector<std::int64_t> t;
  for (const Sniffed& s : all)
    if (node_of(s.frame.frame) == id && base_of(s.frame.frame) == can::MotorFeedback::kInfo.base_id)
      t.push_back(s.frame.timestamp_ns);
  return t;
}
std::vector<std::int64_t> quat_frames_of(const std::vector<Sniffed>& all, std::uint32_t base) {
  std::vector<std::int64_t> t;
  for (const Sniffed& s : all)
    if (node_of(s.frame.frame) == kImuBoard && base_of(s.frame.frame) == base)
      t.push_back(s.frame.timestamp_ns);
  return t;
}

// The frames node `id` sent, by time.
std::vector<std::int64_t> frames_of(const std::vector<Sniffed>& all, int id) {
  std::vector<std::int64_t> t;
  for (const Sniffed& s : all) {
    const bool imu_board = id == kImuBoard && node_of(s.frame.frame) == id &&
                           base_of(s.frame.frame) != can::NodeControl::kInfo.base_id;
    if (imu_board || plantar::vcan::from_motor_driver(s.frame.frame, id))
      t.push_back(s.frame.timestamp_ns);
  }
  return t;
}

// Whether `node` (not the one under a fault) kept running over [from, to]: on the bus every
// feedback of a motor driver says operation enabled; on the health topic no fault code and,
// while alive, the drive enabled. The daemon declaring it lost is no fault of the node when a
// User-Mode Linux stall explains it: the node's frames or the daemon's ticks paused for the
// loss timeout (less the stall allowance) within the second before the report.
struct KeptRunning {
  bool ok = true;
  long losses = 0;  // loss reports, each explained by a stall
};
KeptRunning kept_running(const std::vector<Sniffed>& all,
                         const std::vector<plantar::cli::NodeView>& health,
                         const std::vector<std::int64_t>& ticks, int node, std::int64_t from,
                         std::int64_t to) {
  KeptRunning r;
  for (const Sniffed& s : all) {
    if (s.frame.timestamp_ns >= from && s.frame.timestamp_ns <= to && is_feedback(s, node))
      r.ok = r.ok && is_state(s, node, can::State::kOperationEnabled);
  }
  const std::vector<std::int64_t> heard = frames_of(all, node);
  for (const auto& h : health) {
    if (h.node_id != node || h.stamp_ns < from || h.stamp_ns > to) continue;
    // The IMU board reports its chip outage as imu-missing (section 3 checks when): running.
    const bool no_fault = h.fault_code == 0 ||
                          (node == kImuBoard && static_cast<int>(h.fault_code) == kImuMissingFault);
    r.ok = r.ok && no_fault && (!h.alive || node == kImuBoard || h.drive_state == 4);
    if (h.alive) continue;
    ++r.losses;
    const std::int64_t before = h.stamp_ns - 1000000000LL;
    const bool stall = longest_pause_ms(heard, before, h.stamp_ns) >= kLostAfterMs - kStallMs ||
                       longest_pause_ms(ticks, before, h.stamp_ns) >= kLostAfterMs - kStallMs;
    r.ok = r.ok && stall;
  }
  return r;
}
// The daemon reports on the health topic what a frame said (at frame_ns) at its next tick: within
// two of its ticks, however late User-Mode Linux lets it run them - it reads a frame in the loop
// iteration it arrives during (one more when its socket is backlogged: a tick that sent its
// commands after the frame arrived), and publishes a change at the next tick. The
// wall time from the first fault feedback (fault_ns) and the daemon's longest pause are printed.
long check_reported(const std::string& what, const std::vector<std::int64_t>& ticks,
                    std::int64_t fault_ns, std::int64_t frame_ns, std::int64_t health_ns) {
  const long n = count_between(ticks, frame_ns, health_ns);
  check(frame_ns > 0 && health_ns >= frame_ns && n <= 2,
        "the daemon reports " + what + " " + std::to_string(n) +
            " of its ticks after the frame that said it: " + num(ms(health_ns - fault_ns)) +
            " ms after the first fault feedback (paused " +
            num(longest_pause_ms(ticks, fault_ns, health_ns)) + " ms)");
  return n;
}

// A drive's recovery: the fault reset that took (the last on the bus before its first feedback
// out of the fault, at left_fault_ns), and its first operational report after.
std::pair<std::int64_t, std::int64_t> recovery(const std::vector<Sniffed>& all,
                                               const std::vector<plantar::cli::NodeView>& health,
                                               int node, std::int64_t left_fault_ns) {
  std::int64_t reset_ns = 0;
  for (const Sniffed& s : all) {
    if (s.frame.timestamp_ns > left_fault_ns) break;
    if (is_control(s, node, can::Command::kFaultReset)) reset_ns = s.frame.timestamp_ns;
  }
  return {reset_ns,
          first_health(health, node, left_fault_ns, [](const auto& h) { return h.operational(); })};
}

std::string kept_running_text(const KeptRunning& r) {
  return std::to_string(r.losses) + " loss reports, each after a User-Mode Linux stall";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: vcan_sensor_faults BUILD_DIR SOURCE_DIR OUT_JSON\n");
    return 2;
  }
  const fs::path build = fs::absolute(argv[1]), source = fs::absolute(argv[2]),
                 out_json = fs::absolute(argv[3]);
  std::string tmp_template =
      (fs::temp_directory_path() / "plantar_vcan_sensor_faults_XXXXXX").string();
  if (mkdtemp(tmp_template.data()) == nullptr) return 2;
  const fs::path tmp = tmp_template;
  const auto& replace = plantar::simnode::replace_once;
  std::string text = plantar::vcan::read_text(source / "config/plantard.toml");
  text = replace(text, "enable_on_start = false", "enable_on_start = true");
  text = replace(text, "imu_publish_hz = 100", "imu_publish_hz = 10");
  text = replace(text, "\nrate_hz = 100", "\nrate_hz = 25");
  std::ofstream(tmp / "plantard.toml")
      << plantar::simnode::config_for_run(text, source, tmp / "log", 1);
  const auto config = plantar::plantard::load_config(tmp / "plantard.toml", true);
  plantar::dds::use_config_unless_set((source / "config/cyclonedds-loopback.xml").string());
  std::map<int, std::string> bus_of, interface_of;
  std::vector<std::string> interfaces;
  for (const auto& n : config.nodes) {
    bus_of[n.id] = n.bus;
    interface_of[n.id] = config.bus(n.bus)->interface;
    interfaces.push_back(interface_of[n.id]);
  }
  if (config.nodes.size() != 3 || !bus_of.count(kMotorA) || !bus_of.count(kMotorB) ||
      !bus_of.count(kImuBoard) || config.daemon.imu_publish_hz != kImuPublishHz) {
    std::fprintf(stderr, "vcan_sensor_faults: expected nodes 1, 7, 33 in the configuration\n");
    return 2;
  }

  plantar::vcan::Sniffer sniffer(interfaces, "vcan_sensor_faults", 10);  // read at the end only
  const std::int64_t daemon_start_ns = wall_ns();
  const pid_t daemon = plantar::simnode::spawn(
      {(build / "host/plantard/plantard").string(), "--config", (tmp / "plantard.toml").string(),
       "--sim", "--summary", (tmp / "summary.json").string()},
      (tmp / "plantard.log").string());
  RobotClient client;
  std::vector<plantar::cli::NodeView> health;
  client.on_health = [&](const plantar::cli::NodeView& h) { health.push_back(h); };
  std::map<int, std::vector<std::int64_t>> imu_stamps;  // by IMU: every Imu_ sample's stamp
  client.on_imu = [&](const std::string&, int k, const plantar::cli::ImuView& v) {
    imu_stamps[k].push_back(v.stamp_ns);
  };
  client.watch_imus("left");
  client.watch_foot("left");
  check(client.wait([&] { return client.nodes().size() == 3; }, 20),
        "the daemon reports the 3 configured nodes");

  // The boards, each in its own process with its faults (`spawned`: when, before its clock's 0).
  const std::string motor = (build / "sim/nodes/plantar-sim-motor").string();
  std::map<int, std::vector<std::string>> args = {
      {kMotorA, {motor, "--fault-encoder-at", num(kEncoderAtS) + ":" + num(kEncoderForS)}},
      {kMotorB,
       {motor, "--fault-vbus",
        num(kSag40AtS) + ":40," + num(kSag30AtS) + ":30," + num(kNominalAtS) + ":48"}},
      {kImuBoard,
       {(build / "sim/nodes/plantar-sim-imu").string(), "--load", "0:0,3:0,4:12,600:12",
        "--fault-imu",
        "33:" + std::to_string(kAbsentImu) + ":absent@" + num(kImuAtS) + ":" + num(kImuForS) +
            ",33:" + std::to_string(kStuckImu) + ":stuck@" + num(kImuAtS) + ":" + num(kImuForS)}}};
  std::map<int, pid_t> sims;
  std::map<int, std::int64_t> spawned;
  const auto log_of = [&](int id) { return tmp / ("sim_" + std::to_string(id) + ".log"); };
  for (auto& [id, a] : args) {
    a.insert(a.end(), {"--bus", interface_of[id], "--node", std::to_string(id)});
    if (id != kImuBoard) {
      a.insert(a.end(), {"--flash-dir", (tmp / "flash").string(), "--factory-image",
                         "--command-timeout", std::to_string(kCommandTimeoutS)});
    }
    spawned[id] = wall_ns();
    sims[id] = plantar::simnode::spawn(a, log_of(id).string());
  }
  // The wall time of each board's simulated 0 (its announcement on stderr; until then, when it
  // was started: an earlier bound).
  std::map<int, std::int64_t> origins;
  const auto origin = [&](int id) {
    if (!origins.count(id)) {
      const std::string text = plantar::vcan::read_text(log_of(id));
      const auto at = text.find(plantar::simnode::kClockStartMarker);
      if (at == std::string::npos) return spawned[id];
      origins[id] =
          std::atoll(text.c_str() + at + std::strlen(plantar::simnode::kClockStartMarker));
    }
    return origins[id];
  };
  const auto view = [&](int id) { return client.nodes().at({bus_of[id], id}); };
  const auto operator_until = [&](int id, int command, const std::function<bool()>& done) {
    return plantar::vcan::operator_until(client, bus_of[id], id, command, done);
  };
  const auto wait_until_board_time = [&](int id, double t_s) {
    const std::int64_t until = origin(id) + static_cast<std::int64_t>(t_s * 1e9);
    client.wait([&] { return wall_ns() >= until; }, 60);
  };
  const auto contact_valid = [&] {
    const auto* c = client.latest_contact("left");
    return c != nullptr && c->valid;
  };
  const bool booted =
      client.wait([&] { return client.operational() == 3 && contact_valid(); }, kEncoderAtS - 1.5);
  const std::int64_t booted_ns = wall_ns();
  check(booted, "boot: " + std::to_string(client.operational()) +
                    " of 3 operational, the left foot's estimate valid, before the faults");
  if (!booted) {
    std::system(("tail -20 " + (tmp / "plantard.log").string()).c_str());
    kill(daemon, SIGKILL);
    for (auto& [id, pid] : sims) kill(pid, SIGKILL);
    while (wait(nullptr) > 0) {
    }
    return 1;
  }

  // 1. Encoder failure on node 1: a fault reset 1 s into it (refused), then after it.
  check(client.wait([&] { return view(kMotorA).fault_code == kEncoderFault; }, kEncoderAtS + 5),
        "node 1 reports the encoder fault (5) on the health topic");
  client.wait([] { return false; }, 1.0);
  const std::int64_t early_reset_ns = wall_ns();
  client.request(bus_of[kMotorA], kMotorA, 4);
  client.wait([] { return false; }, 0.6);
  check(view(kMotorA).drive_state == 7 && view(kMotorA).fault_code == kEncoderFault,
        "a fault reset with the encoder gone is refused: node 1 still in fault (drive state " +
            std::to_string(view(kMotorA).drive_state) + ")");
  wait_until_board_time(kMotorA, kEncoderAtS + kEncoderForS);
  check(operator_until(kMotorA, 4, [&] { return view(kMotorA).drive_state != 7; }),
        "with the encoder back a fault reset takes");
  check(operator_until(kMotorA, 1, [&] { return view(kMotorA).operational(); }),
        "node 1 operational again after the fault reset and an enable");

  // 2. Bus-voltage sag on node 7.
  check(client.wait([&] { return view(kMotorB).fault_code == kUndervoltageFault; },
                    kSag30AtS + 5 - ms(wall_ns() - origin(kMotorB)) / 1000),
        "node 7 at 30 V reports undervoltage (4) on the health topic");
  wait_until_board_time(kMotorB, kNominalAtS);
  check(operator_until(kMotorB, 4, [&] { return view(kMotorB).drive_state != 7; }),
        "with 48 V back a fault reset takes");
  check(operator_until(kMotorB, 1, [&] { return view(kMotorB).operational(); }),
        "node 7 operational again after the fault reset and an enable");

  // 3. The IMUs: by now long back (the analysis below is on what was recorded).
  wait_until_board_time(kImuBoard, kImuAtS + kImuForS + 1.0);
  client.wait([] { return false; }, 0.5);
  const std::int64_t term_ns = wall_ns();
  check(plantar::vcan::stop_run(daemon, sims, client, sniffer), "the daemon stopped cleanly");
  check(sniffer.kernel_drops() == 0,
        "the sniffer dropped " + std::to_string(sniffer.kernel_drops()) + " frames");
  // By time (the sniffer reads the buses in turn).
  std::vector<Sniffed> all = sniffer.frames();
  std::stable_sort(all.begin(), all.end(), [](const Sniffed& a, const Sniffed& b) {
    return a.frame.timestamp_ns < b.frame.timestamp_ns;
  });
  const std::vector<std::int64_t> ticks = daemon_ticks(all);

  // ---- 1. encoder failure, on the bus against the health topic --------------------------
  // Board times are counted in the board's own periodic frames (board_ms): exact whatever
  // User-Mode Linux did to the wall clock; the daemon's reaction is counted in its ticks.
  const std::vector<std::int64_t> fb1 = feedback_of(all, kMotorA), fb7 = feedback_of(all, kMotorB);
  const std::int64_t enc_fault_ns = first(
      all, booted_ns, [](const Sniffed& s) { return is_state(s, kMotorA, can::State::kFault); });
  const double enc_late_ms = ms(enc_fault_ns - origin(kMotorA)) - kEncoderAtS * 1000;
  check(origins.count(kMotorA) && enc_fault_ns > 0 && enc_late_ms >= -kSliceMs &&
            enc_late_ms <= kBoardLagMs,
        "node 1 in fault on the bus " + num(enc_late_ms) + " ms (wall) after its clock said " +
            num(kEncoderAtS) + " s, when the encoder went");
  const std::int64_t enc_code_ns = first(all, enc_fault_ns, [](const Sniffed& s) {
    const auto st = status_of(s, kMotorA);
    return st && static_cast<int>(st->fault_code) == kEncoderFault;
  });
  const double enc_code_board_ms = board_ms(fb1, 1, enc_fault_ns, enc_code_ns);
  check(enc_code_ns > 0 && enc_code_board_ms <= kStatusMs + 1,
        "its MotorStatus carries code 5 " + num(enc_code_board_ms) +
            " ms (board time) after the first fault feedback (<= a MotorStatus period)");
  const std::int64_t enc_h_state_ns =
      first_health(health, kMotorA, booted_ns, [](const auto& h) { return h.drive_state == 7; });
  const std::int64_t enc_h_code_ns = first_health(
      health, kMotorA, booted_ns, [](const auto& h) { return h.fault_code == kEncoderFault; });
  const double enc_h_code_ms = ms(enc_h_code_ns - enc_fault_ns);
  const long enc_state_ticks =
      check_reported("the fault state", ticks, enc_fault_ns, enc_fault_ns, enc_h_state_ns);
  const long enc_code_ticks =
      check_reported("fault code 5", ticks, enc_fault_ns, enc_code_ns, enc_h_code_ns);
  // The early reset reached the drive with the encoder gone, and changed nothing; the drive
  // left its fault only after the encoder was back.
  const std::int64_t early_frame_ns = first(all, early_reset_ns, [](const Sniffed& s) {
    return is_control(s, kMotorA, can::Command::kFaultReset);
  });
  const double early_board_ms = board_ms(fb1, 1, enc_fault_ns, early_frame_ns);
  check(early_frame_ns > 0 && early_board_ms < kEncoderForS * 1000 - 1,
        "the early fault reset reached the drive " + num(early_board_ms) +
            " ms (board time) into the 4 s without encoder");
  const std::int64_t left_fault_ns = first(all, early_frame_ns, [](const Sniffed& s) {
    return is_feedback(s, kMotorA) && !is_state(s, kMotorA, can::State::kFault);
  });
  const double enc_fault_board_ms = board_ms(fb1, 1, enc_fault_ns, left_fault_ns);
  check(left_fault_ns > 0 && enc_fault_board_ms >= kEncoderForS * 1000 - 1,
        "node 1 left the fault state " + num(enc_fault_board_ms) +
            " ms (board time) after entering it: only with the encoder back (after 4000)");
  const auto [reset_taken_ns, enc_operational_ns] = recovery(all, health, kMotorA, left_fault_ns);
  const double enc_recovered_ms = ms(enc_operational_ns - reset_taken_ns);
  check(reset_taken_ns > early_frame_ns && enc_operational_ns > 0,
        "node 1 operational " + num(enc_recovered_ms) +
            " ms after the fault reset that took (reset, then the operator's enable)");
  // The other drive and the IMU board through a drive's fault; returns their loss reports.
  const auto others_ran = [&](int other, std::int64_t from, std::int64_t to,
                              const std::string& during) {
    const KeptRunning motor = kept_running(all, health, ticks, other, from, to);
    const KeptRunning imu = kept_running(all, health, ticks, kImuBoard, from, to);
    check(motor.ok && imu.ok, "node " + std::to_string(other) +
                                  " operational and the IMU board running throughout " + during +
                                  " (" + kept_running_text(motor) + "; IMU board " +
                                  kept_running_text(imu) + ")");
    return motor.losses + imu.losses;
  };
  const long enc_other_losses =
      others_ran(kMotorB, booted_ns, enc_operational_ns, "node 1's encoder failure");

  // ---- 2. bus-voltage sag ----------------------------------------------------------------
  const auto volts_between = [](double lo, double hi) {
    return [lo, hi](const Sniffed& s) {
      const auto st = status_of(s, kMotorB);
      return st && st->bus_voltage_V >= lo && st->bus_voltage_V <= hi;
    };
  };
  const std::int64_t v40_ns = first(all, booted_ns, volts_between(39.5, 40.5));
  const std::int64_t v30_ns = first(all, booted_ns, volts_between(29.5, 30.5));
  std::int64_t v40_last_ns = 0;
  for (const Sniffed& s : all)
    if (s.frame.timestamp_ns < v30_ns && volts_between(39.5, 40.5)(s))
      v40_last_ns = s.frame.timestamp_ns;
  const double sag40_board_ms = board_ms(fb7, 1, v40_ns, v30_ns);
  check(
      v40_ns > 0 && v30_ns > v40_ns &&
          std::abs(sag40_board_ms - (kSag30AtS - kSag40AtS) * 1000) <= kStatusMs,
      "node 7's MotorStatus shows 40 V for " + num(sag40_board_ms) + " ms (board time), then 30 V");
  const KeptRunning at_40 = kept_running(all, health, ticks, kMotorB, v40_ns, v40_last_ns);
  check(at_40.ok,
        "at 40 V (threshold 36 V) node 7 stays operational, on the bus and on the "
        "health topic (" +
            kept_running_text(at_40) + ")");
  const std::int64_t uv_fault_ns =
      first(all, v40_ns, [](const Sniffed& s) { return is_state(s, kMotorB, can::State::kFault); });
  // The drive samples the bus every PWM period, MotorStatus reports it every 10 ms: the latch
  // comes at most a status period before the first MotorStatus showing 30 V, or with it.
  const double uv_latch_board_ms = board_ms(fb7, 1, v30_ns, uv_fault_ns);
  check(uv_fault_ns > 0 && uv_latch_board_ms >= -kStatusMs - 1 && uv_latch_board_ms <= 1,
        "node 7 in fault " + num(uv_latch_board_ms) +
            " ms (board time) from its first MotorStatus at 30 V");
  const std::int64_t uv_code_ns = first(all, uv_fault_ns, [](const Sniffed& s) {
    const auto st = status_of(s, kMotorB);
    return st && static_cast<int>(st->fault_code) == kUndervoltageFault &&
           st->bus_voltage_V < kUndervoltageV;
  });
  const double uv_code_board_ms = board_ms(fb7, 1, uv_fault_ns, uv_code_ns);
  check(uv_code_ns > 0 && uv_code_board_ms <= kStatusMs + 1,
        "its MotorStatus carries code 4 (below 36 V) " + num(uv_code_board_ms) +
            " ms (board time) after the first fault feedback");
  const std::int64_t uv_h_ns = first_health(
      health, kMotorB, v40_ns, [](const auto& h) { return h.fault_code == kUndervoltageFault; });
  const long uv_ticks = check_reported("undervoltage (4)", ticks, uv_fault_ns, uv_code_ns, uv_h_ns);
  const double uv_h_ms = ms(uv_h_ns - uv_fault_ns);
  const std::int64_t uv_left_ns = first(all, uv_fault_ns, [](const Sniffed& s) {
    return is_feedback(s, kMotorB) && !is_state(s, kMotorB, can::State::kFault);
  });
  const auto [uv_reset_ns, uv_operational_ns] = recovery(all, health, kMotorB, uv_left_ns);
  const double uv_recovered_ms = ms(uv_operational_ns - uv_reset_ns);
  check(uv_reset_ns > uv_fault_ns && uv_operational_ns > 0 &&
            board_ms(fb7, 1, v30_ns, uv_left_ns) >= (kNominalAtS - kSag30AtS) * 1000 - kStatusMs,
        "node 7 operational " + num(uv_recovered_ms) +
            " ms after the fault reset that took (reset, then the operator's enable), with 48 V "
            "back");
  const long sag_other_losses =
      others_ran(kMotorA, enc_operational_ns, uv_operational_ns, "node 7's sag");

  // ---- 3. the IMUs -----------------------------------------------------------------------
  const std::vector<std::int64_t> qa = quat_frames_of(all, can::ImuQuatA::kInfo.base_id),
                                  qc = quat_frames_of(all, can::ImuQuatC::kInfo.base_id);
  const ImuOutage absent = imu_outage(all, booted_ns, kAbsentImu);  // in ImuQuatC
  const ImuOutage stuck = imu_outage(all, booted_ns, kStuckImu);    // in ImuQuatA
  const double absent_late_ms = ms(absent.flagged_ns - origin(kImuBoard)) - kImuAtS * 1000;
  check(origins.count(kImuBoard) && absent.flagged_ns > 0 && absent_late_ms >= -kSliceMs &&
            absent_late_ms <= kBoardLagMs &&
            absent.status == static_cast<int>(can::ImuStatus::kAbsent),
        "IMU 11 flagged absent (status " + std::to_string(absent.status) + ") on the bus " +
            num(absent_late_ms) + " ms (wall) after its board's clock said " + num(kImuAtS) +
            " s, when the chip went");
  const auto& ib = plantar::imu_board::kDefaultConfig;
  const double stuck_after_ms = (ib.stuck_samples - 1) * 1.0;  // identical samples at 1 kHz
  const double stuck_board_ms = board_ms(qa, kImuFrameMs, absent.flagged_ns, stuck.flagged_ns);
  check(stuck.flagged_ns > 0 && stuck.status == static_cast<int>(can::ImuStatus::kStale) &&
            std::abs(stuck_board_ms - stuck_after_ms) <= 2 * kImuFrameMs,
        "IMU 4 flagged stuck (status " + std::to_string(stuck.status) + ") " + num(stuck_board_ms) +
            " ms (board time) after IMU 11 absent: after " + std::to_string(ib.stuck_samples) +
            " identical samples");
  const double absent_out_ms = board_ms(qc, kImuFrameMs, absent.flagged_ns, absent.back_ns);
  const double stuck_out_ms = board_ms(qa, kImuFrameMs, stuck.flagged_ns, stuck.back_ns);
  const double absent_back_ms = absent_out_ms - kImuForS * 1000;
  const double stuck_back_ms = stuck_out_ms + stuck_after_ms - kImuForS * 1000;
  const double reprobe_and_calibration_ms = ib.reprobe_period_ms + (1 << ib.window_log2);
  check(absent.back_ns > 0 && absent_back_ms >= -kImuFrameMs &&
            absent_back_ms <= reprobe_and_calibration_ms + 2 * kImuFrameMs,
        "IMU 11 ok again " + num(absent_back_ms) +
            " ms (board time) after the chip answers again (reprobe <= 100 ms + 256 samples of "
            "gyro calibration)");
  check(stuck.back_ns > 0 && stuck_back_ms >= -2 * kImuFrameMs && stuck_back_ms <= 2 * kImuFrameMs,
        "IMU 4 ok again " + num(stuck_back_ms) + " ms (board time) after its data moves again");
  // The others: ok in every frame on the bus over the outage and a second either side.
  bool others_ok = true;
  std::array<int, 13> st{};
  for (const Sniffed& s : all) {
    const std::int64_t t = s.frame.timestamp_ns;
    if (t < absent.flagged_ns - 1000000000LL || t > absent.back_ns + 1000000000LL ||
        !imu_statuses(s, kImuBoard, st))
      continue;
    for (int k = 0; k < 13; ++k)
      if (k != kAbsentImu && k != kStuckImu && st[k] >= 0 &&
          st[k] != static_cast<int>(can::ImuStatus::kOk))
        others_ok = false;
  }
  check(others_ok, "the 11 other IMUs ok on the bus throughout");
  // ImuBoardStatus: the absent chip out of the present mask, fault imu-missing; the stuck chip
  // still answers. Over the chip's 3 s less 20 ms at the start and 0.5 s at the end (board
  // time).
  const std::int64_t status_from = stamp_after(qc, kImuFrameMs, absent.flagged_ns, 20);
  const std::int64_t status_to =
      stamp_after(qc, kImuFrameMs, absent.flagged_ns, kImuForS * 1000 - 500);
  long status_frames = 0, status_wrong = 0;
  std::uint16_t mask_before = 0, mask_after = 0;
  for (const Sniffed& s : all) {
    can::ImuBoardStatus bs{};
    if (node_of(s.frame.frame) != kImuBoard || !can::decode(s.frame.frame, bs).ok()) continue;
    const std::int64_t t = s.frame.timestamp_ns;
    if (t < absent.flagged_ns) mask_before = bs.imu_present_mask;
    if (t > absent.back_ns && mask_after == 0) mask_after = bs.imu_present_mask;
    if (t < status_from || t > status_to) continue;
    ++status_frames;
    const bool ok = (bs.imu_present_mask & (1u << kAbsentImu)) == 0 &&
                    (bs.imu_present_mask & (1u << kStuckImu)) != 0 &&
                    bs.fault_code == can::ImuBoardStatusFaultCode::kImuMissing;
    status_wrong += !ok;
  }
  check(status_frames >= 200 && status_wrong == 0 && mask_before == 0x1FFF && mask_after == 0x1FFF,
        "ImuBoardStatus: " + std::to_string(status_frames) +
            " frames without IMU 11 in the present mask and with fault imu-missing, " +
            std::to_string(status_wrong) + " otherwise; mask " + std::to_string(mask_before) +
            " before, " + std::to_string(mask_after) + " after");
  // The daemon forwards the board's status to its health: fault imu-missing naming the chip
  // from the first status that says so, cleared with the first that does not, each at most two
  // daemon ticks after the frame (as the motor faults above).
  const auto board_status_is = [](can::ImuBoardStatusFaultCode code) {
    return [code](const Sniffed& s) {
      can::ImuBoardStatus bs{};
      return node_of(s.frame.frame) == kImuBoard && can::decode(s.frame.frame, bs).ok() &&
             bs.fault_code == code;
    };
  };
  const std::int64_t missing_frame_ns =
      first(all, absent.flagged_ns, board_status_is(can::ImuBoardStatusFaultCode::kImuMissing));
  const std::int64_t cleared_frame_ns =
      first(all, missing_frame_ns, board_status_is(can::ImuBoardStatusFaultCode::kNone));
  const std::string missing_alarm = "imu board: imu_missing, not answering: IMU 11";
  const std::int64_t missing_h_ns = first_health(
      health, kImuBoard, missing_frame_ns,
      [&](const auto& h) { return h.fault_code == kImuMissingFault && h.alarm == missing_alarm; });
  const std::int64_t cleared_h_ns =
      first_health(health, kImuBoard, cleared_frame_ns,
                   [](const auto& h) { return h.alive && h.fault_code == 0 && h.alarm.empty(); });
  const long missing_ticks = check_reported("imu-missing (2) with '" + missing_alarm + "'", ticks,
                                            missing_frame_ns, missing_frame_ns, missing_h_ns);
  const long cleared_ticks = check_reported("the board's fault cleared", ticks, cleared_frame_ns,
                                            cleared_frame_ns, cleared_h_ns);
  // In between, every report of the board says the same; before and after, none reports a
  // fault (kept_running above lets imu-missing through for the board: this bounds it in time).
  long board_reports = 0, board_reports_wrong = 0, faults_outside = 0;
  for (const auto& h : health) {
    if (h.node_id != kImuBoard || h.stamp_ns < booted_ns) continue;
    if (h.stamp_ns < missing_frame_ns || h.stamp_ns >= cleared_h_ns) {
      faults_outside += h.fault_code != 0;
      continue;
    }
    if (h.stamp_ns < missing_h_ns || h.stamp_ns >= cleared_frame_ns) continue;
    ++board_reports;
    board_reports_wrong += !h.alive || h.fault_code != kImuMissingFault || h.alarm != missing_alarm;
  }
  check(board_reports > 0 && board_reports_wrong == 0 && faults_outside == 0,
        std::to_string(board_reports) +
            " health reports of the board during the outage: all "
            "imu-missing naming IMU 11 (" +
            std::to_string(board_reports_wrong) + " otherwise); " + std::to_string(faults_outside) +
            " reports with a fault outside it");

  // The daemon's Imu_ topics: nothing of a flagged IMU, the others at their rate.
  const auto samples_in = [&](int k, std::int64_t from, std::int64_t to) {
    long n = 0;
    for (const std::int64_t t : imu_stamps[k])
      n += t >= from - kSameFrameNs && t < to - kSameFrameNs;
    return n;
  };
  const auto first_sample_after = [&](int k, std::int64_t from) {
    std::int64_t best = 0;
    for (const std::int64_t t : imu_stamps[k])
      if (t >= from - kSameFrameNs && (best == 0 || t < best)) best = t;
    return best;
  };
  const long absent_published = samples_in(kAbsentImu, absent.flagged_ns, absent.back_ns);
  const long stuck_published = samples_in(kStuckImu, stuck.flagged_ns, stuck.back_ns);
  check(absent_published == 0 && stuck_published == 0,
        "no Imu_ sample of IMU 11 or IMU 4 while the board flags them (" +
            std::to_string(absent_published) + ", " + std::to_string(stuck_published) + ")");
  const std::int64_t absent_again_ns = first_sample_after(kAbsentImu, absent.back_ns);
  const std::int64_t stuck_again_ns = first_sample_after(kStuckImu, stuck.back_ns);
  // (A sample of the first ok frame may be stamped a few microseconds before the sniffer's.) The
  // topic's rate runs on the frames' stamps, as the estimator's below.
  const double absent_again_ms = ms(std::max(absent_again_ns, absent.back_ns) - absent.back_ns);
  const double stuck_again_ms = ms(std::max(stuck_again_ns, stuck.back_ns) - stuck.back_ns);
  const double publish_period_ms = 1000 / kImuPublishHz;
  check(
      absent_again_ns > 0 && stuck_again_ns > 0 &&
          absent_again_ms <=
              publish_period_ms + longest_pause_ms(qc, absent.back_ns, absent_again_ns) &&
          stuck_again_ms <= publish_period_ms + longest_pause_ms(qa, stuck.back_ns, stuck_again_ns),
      "published again " + num(absent_again_ms) + " ms (IMU 11), " + num(stuck_again_ms) +
          " ms (IMU 4) after their first ok frame (10 Hz topics)");
  long fewest_other = 1 << 30;
  for (int k = 0; k < 13; ++k)
    if (k != kAbsentImu && k != kStuckImu)
      fewest_other = std::min(fewest_other, samples_in(k, absent.flagged_ns, absent.back_ns));
  check(fewest_other >= static_cast<long>(0.5 * kImuPublishHz * absent_out_ms / 1000),
        "the 11 other Imu_ topics published throughout: at least " + std::to_string(fewest_other) +
            " samples each in " + num(absent_out_ms) + " ms at " + num(kImuPublishHz) + " Hz");
  // The foot's estimate: invalid, "imu missing", from the first flagged frame until both are
  // back (its stamps are the frames').
  const std::int64_t imu_bad_from = std::min(absent.flagged_ns, stuck.flagged_ns);
  const std::int64_t imu_bad_to = std::max(absent.back_ns, stuck.back_ns);
  std::int64_t contact_invalid_ns = 0, contact_valid_again_ns = 0, last_valid_before_ns = 0;
  long contacts_in = 0, contacts_wrong = 0;
  for (const auto& c : client.foot_contacts()) {
    if (c.stamp_ns < imu_bad_from && c.valid) last_valid_before_ns = c.stamp_ns;
    if (c.stamp_ns >= imu_bad_from && c.stamp_ns < imu_bad_to - kSameFrameNs) {
      ++contacts_in;
      contacts_wrong += c.valid || c.reason != "imu missing" || !(c.age_s > 0);
      if (contact_invalid_ns == 0) contact_invalid_ns = c.stamp_ns;
    }
    if (c.stamp_ns >= imu_bad_to - kSameFrameNs && c.valid && contact_valid_again_ns == 0)
      contact_valid_again_ns = c.stamp_ns;
  }
  // The estimator's rate runs on the frames' stamps (the kernel's): the next estimate is due at
  // most a period after the last, and comes with the first complete frame at or after that -
  // within the period plus the longest gap between the board's frames meanwhile.
  const double contact_period_ms = 1000 / kContactHz;
  const double contact_detect_ms = ms(contact_invalid_ns - imu_bad_from);
  const double contact_back_ms = ms(contact_valid_again_ns - imu_bad_to);
  check(last_valid_before_ns > imu_bad_from - 1000000000LL && contact_invalid_ns > 0 &&
            contact_detect_ms <=
                contact_period_ms + longest_pause_ms(qc, imu_bad_from, contact_invalid_ns),
        "the foot's estimate invalid " + num(contact_detect_ms) +
            " ms after the first flagged frame (estimates at " + num(kContactHz) +
            " Hz; the board's frames paused at most " +
            num(longest_pause_ms(qc, imu_bad_from, contact_invalid_ns)) + " ms meanwhile)");
  check(contacts_in > 0 && contacts_wrong == 0,
        std::to_string(contacts_in) + " estimates while an IMU was flagged: all invalid, reason " +
            "'imu missing', the last forces aged (" + std::to_string(contacts_wrong) +
            " otherwise)");
  check(contact_valid_again_ns > 0 &&
            contact_back_ms <=
                contact_period_ms + longest_pause_ms(qc, imu_bad_to, contact_valid_again_ns),
        "valid again " + num(contact_back_ms) + " ms after both IMUs are ok (frames paused " +
            num(longest_pause_ms(qc, imu_bad_to, contact_valid_again_ns)) + " ms)");

  // ---- 4. what the daemon refused and recorded --------------------------------------------
  const std::string summary = plantar::vcan::read_text(tmp / "summary.json");
  const long frames_lost = plantar::vcan::json_number(summary, "frames_lost");
  const long refused = plantar::vcan::json_number(summary, "e2e_crc_errors") +
                       plantar::vcan::json_number(summary, "e2e_repeated") +
                       plantar::vcan::json_number(summary, "e2e_wrong_sequence");
  check(frames_lost == 0 && refused == 0, "daemon: frames_lost " + std::to_string(frames_lost) +
                                              ", E2E refusals " + std::to_string(refused));
  std::vector<can::LogRecord> logged;
  for (const auto& e : fs::directory_iterator(tmp / "log")) {
    auto r = can::read_log_file(e.path().string());
    check(r.errors.empty(), "log " + e.path().filename().string() + " reads back (" +
                                std::to_string(r.errors.size()) + " garbled lines)");
    logged.insert(logged.end(), r.records.begin(), r.records.end());
  }
  const auto [compared, missing] =
      plantar::vcan::compare_with_logs(all, {&logged}, [&](std::int64_t t) {
        return t > daemon_start_ns + 2000000000LL && t < term_ns - 200000000LL;
      });
  check(compared > 10000 && missing == 0, std::to_string(compared) +
                                              " frames the sniffer saw while the daemon ran, " +
                                              std::to_string(missing) + " missing from its log");

  std::ofstream(out_json) << "{\"encoder_fault_on_bus_late_wall_ms\": " << enc_late_ms
                          << ", \"encoder_code_on_bus_board_ms\": " << enc_code_board_ms
                          << ", \"encoder_health_state_ticks\": " << enc_state_ticks
                          << ", \"encoder_health_code_ticks\": " << enc_code_ticks
                          << ", \"encoder_health_code_after_fault_ms\": " << enc_h_code_ms
                          << ", \"encoder_early_reset_board_ms\": " << early_board_ms
                          << ", \"encoder_fault_held_board_ms\": " << enc_fault_board_ms
                          << ", \"encoder_operational_after_reset_enable_ms\": " << enc_recovered_ms
                          << ", \"sag_40V_board_ms\": " << sag40_board_ms
                          << ", \"sag_40V_fault\": " << !at_40.ok
                          << ", \"sag_30V_latch_from_status_board_ms\": " << uv_latch_board_ms
                          << ", \"sag_30V_code_on_bus_board_ms\": " << uv_code_board_ms
                          << ", \"sag_30V_health_code_ticks\": " << uv_ticks
                          << ", \"sag_30V_health_code_after_fault_ms\": " << uv_h_ms
                          << ", \"sag_operational_after_reset_enable_ms\": " << uv_recovered_ms
                          << ", \"imu_absent_on_bus_late_wall_ms\": " << absent_late_ms
                          << ", \"imu_stuck_after_absent_board_ms\": " << stuck_board_ms
                          << ", \"imu_absent_back_after_chip_board_ms\": " << absent_back_ms
                          << ", \"imu_stuck_back_after_data_board_ms\": " << stuck_back_ms
                          << ", \"imu_flagged_samples_published\": "
                          << absent_published + stuck_published << ", \"imu_republished_ms_max\": "
                          << std::max(absent_again_ms, stuck_again_ms)
                          << ", \"imu_other_samples_min\": " << fewest_other
                          << ", \"imu_health_missing_ticks\": " << missing_ticks
                          << ", \"imu_health_cleared_ticks\": " << cleared_ticks
                          << ", \"contact_invalid_after_ms\": " << contact_detect_ms
                          << ", \"contact_valid_again_ms\": " << contact_back_ms
                          << ", \"contacts_while_flagged\": " << contacts_in
                          << ", \"other_node_loss_reports_stall\": "
                          << enc_other_losses + sag_other_losses + at_40.losses
                          << ", \"frames_lost\": " << frames_lost
                          << ", \"frames_compared_with_log\": " << compared
                          << ", \"frames_missing_from_log\": " << missing << "}\n";
  std::system(("grep -h 'injected' " + (tmp / "sim_*.log").string() + " || true").c_str());
  if (plantar::vcan::g_fault_failures == 0) fs::remove_all(tmp);
  std::printf("vcan_sensor_faults: %s\n",
              plantar::vcan::g_fault_failures == 0
                  ? "PASS"
                  : ("FAIL (logs kept in " + tmp.string() + ")").c_str());
  return plantar::vcan::g_fault_failures == 0 ? 0 : 1;
}
