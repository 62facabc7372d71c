// Faults injected into the simulated robot in process (issue 12; tests/faults/sim_robot_rig.hpp:
// motor-driver boards behind FaultInjectingCan on a SimCanBus, the host running plantard's
// NodeSupervisor, Recorder and command policy at 1 kHz). Each test states the expected behaviour
// - safe state, detection time, recovery - and asserts it; times are simulated (deterministic),
// bounded by the protocol: heartbeat 100 ms and node lost after 3 silent periods (300 ms), the
// host tick 1 ms, MotorFeedback 1 ms, MotorStatus 10 ms, the drives' command timeout 100 ms.
// Every motor-driver test also checks that the host's candump log holds every frame the bus
// carried (the bus's tap) while the host ran. The measured times go to the JSON file
// PLANTAR_FAULTS_JSON (docs/reliability.md quotes them).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "imu_board_rig.hpp"
#include "plantar/imu_board/imu_board_node.hpp"
#include "sim_robot_rig.hpp"

namespace {

using namespace plantar::test;
namespace can = plantar::can;
using plantar::hw::sim::CanFaultSpec;

constexpr long kHeartbeatMs = can::Heartbeat::kInfo.cycle_time_ms;
constexpr long kLostAfterMs = 3 * kHeartbeatMs;  // config default heartbeat_timeout_periods
constexpr long kStatusMs = can::MotorStatus::kInfo.cycle_time_ms;
const long kCommandTimeoutMs = std::lround(md::kDefaultConfig.command_timeout_s * 1000.0);

// One line of the JSON report per fault.
std::vector<std::string>& records() {
  static std::vector<std::string> r;
  return r;
}
void record(const std::string& fault, const std::string& figures) {
  records().push_back("  {\"fault\": \"" + fault + "\", " + figures + "}");
  std::printf("fault %s: %s\n", fault.c_str(), figures.c_str());
}
std::string kv(const std::string& k, double v) {
  std::ostringstream o;
  o << "\"" << k << "\": " << v;
  return o.str();
}

class JsonReport : public ::testing::Environment {
 public:
  void TearDown() override {
    std::ofstream out(PLANTAR_FAULTS_JSON);
    out << "[\n";
    for (std::size_t i = 0; i < records().size(); ++i)
      out << records()[i] << (i + 1 < records().size() ? ",\n" : "\n");
    out << "]\n";
  }
};
const auto* const kReport = ::testing::AddGlobalTestEnvironment(new JsonReport);

std::filesystem::path dir_for(const std::string& name) {
  return std::filesystem::path(PLANTAR_FAULTS_DIR) / name;
}

// The host's log holds every frame the bus carried while the host ran, and nothing else.
void expect_log_holds_every_frame(SimRobot& robot) {
  const auto key = [](std::uint32_t id, std::uint8_t length, const std::uint8_t* data) {
    return std::make_tuple(id, length, std::string(reinterpret_cast<const char*>(data), length));
  };
  const std::vector<TapRecord> tap = robot.tap();
  std::size_t compared = 0;
  for (const SimRobot::HostLog& log : robot.logs()) {
    std::map<std::tuple<std::uint32_t, std::uint8_t, std::string>, long> count;
    for (const TapRecord& t : tap) {
      if (t.t_us > log.from_us && t.t_us <= log.to_us)
        ++count[key(t.frame.id, t.frame.length, t.frame.data)];
    }
    std::size_t on_bus = 0;
    for (const auto& [k, n] : count) on_bus += static_cast<std::size_t>(n);
    for (const can::LogRecord& r : log.records) {
      --count[key(r.frame.frame.id, r.frame.frame.length, r.frame.frame.data.data())];
    }
    long missing = 0, extra = 0;
    for (const auto& [k, n] : count) (n > 0 ? missing : extra) += std::labs(n);
    EXPECT_EQ(missing, 0) << "frames the bus carried that are not in the log";
    EXPECT_EQ(extra, 0) << "frames in the log the bus did not carry";
    EXPECT_EQ(log.records.size(), on_bus);
    compared += on_bus;
  }
  EXPECT_GT(compared, 1000u);
}

// Boots both boards, enables them (the host's policy) and moves each to its target.
void boot_and_move(SimRobot& robot) {
  robot.host().target_rad = {{1, 0.2}, {2, -0.1}};
  ASSERT_GT(robot.run_until(
                [&] { return robot.host().operational(1) && robot.host().operational(2); }, 1000),
            0)
      << "the robot did not become operational";
  robot.run_ms(500);
  ASSERT_NEAR(robot.board(0).angle_rad(), 0.2, 0.01);
  ASSERT_NEAR(robot.board(1).angle_rad(), -0.1, 0.01);
}

bool drive_in(SimBoard& b, md::DriveState state) {
  return b.app.driver().status().state == state;
}

// Frame loss on both boards' links, both directions: a lossy bus is no fault. No node is
// declared lost, no drive trips (a command gap of 100 ms at 1 kHz needs 100 losses in a row),
// the joints hold their targets; the host uses only in-sequence feedback.
void lossy_bus(double p, const std::string& name) {
  SimRobot robot({{.loss = p, .seed = 21}, {.loss = p, .seed = 22}}, dir_for(name));
  boot_and_move(robot);
  long used = 0;
  robot.host().on_used = [&](const plantar::plantard::NodeStatus&, const can::Frame& f) {
    if ((f.id & ~can::kNodeIdMask) == can::MotorFeedback::kInfo.base_id) ++used;
  };
  constexpr long kRunMs = 5000;
  for (long k = 0; k < kRunMs; ++k) {
    robot.step_1ms();
    ASSERT_TRUE(robot.host().node(1).alive && robot.host().node(2).alive) << "at " << k << " ms";
    ASSERT_TRUE(drive_in(robot.board(0), md::DriveState::kOperationEnabled));
    ASSERT_TRUE(drive_in(robot.board(1), md::DriveState::kOperationEnabled));
  }
  EXPECT_NEAR(robot.board(0).angle_rad(), 0.2, 0.01);
  EXPECT_NEAR(robot.board(1).angle_rad(), -0.1, 0.01);
  const auto& tx = robot.board(0).can.tx_counters();
  // Used feedback: at least the frames that arrived with the one before them (1 - p)^2, less
  // 5 % for the binomial spread and the re-synchronisations.
  const double expected_used = 2.0 * kRunMs * (1 - p) * (1 - p);
  EXPECT_GT(static_cast<double>(used), 0.95 * expected_used);
  record(name, kv("loss_probability", p) + ", " + kv("frames_lost_node1_tx", double(tx.lost)) +
                   ", " + kv("frames_node1_tx", double(tx.frames)) + ", " +
                   kv("feedback_used", double(used)) + ", " +
                   kv("node_losses", robot.host().node(1).losses + robot.host().node(2).losses) +
                   ", " + kv("drive_faults", 0) + ", " +
                   kv("e2e_wrong_sequence", double(robot.host().node(1).e2e_wrong_sequence)));
  expect_log_holds_every_frame(robot);
}

}  // namespace

TEST(FaultsInProcess, FrameLossOnePercent) {
  lossy_bus(0.01, "can_loss_1pct");
}

TEST(FaultsInProcess, FrameLossTwentyPercent) {
  lossy_bus(0.20, "can_loss_20pct");
}

// Corruption past the CAN CRC of 5 % of the E2E-protected frames, both directions: every
// corrupted frame is caught by the E2E CRC-8 and counted - by the host for the feedback and the
// heartbeats, by the drive for the commands - and none is used; the drives stay enabled, and no
// corrupted heartbeat passes for a reboot.
TEST(FaultsInProcess, CorruptionIsCaughtByE2eAndCounted) {
  SimRobot robot({{.corrupt = 0.05, .seed = 31}, {.corrupt = 0.05, .seed = 32}},
                 dir_for("can_corruption"));
  boot_and_move(robot);
  robot.run_ms(3000);
  EXPECT_TRUE(drive_in(robot.board(0), md::DriveState::kOperationEnabled));
  EXPECT_TRUE(drive_in(robot.board(1), md::DriveState::kOperationEnabled));
  std::uint64_t tx_corrupted = 0, rx_corrupted = 0, host_caught = 0, node_caught = 0;
  for (std::size_t k = 0; k < 2; ++k) {
    tx_corrupted += robot.board(k).can.tx_counters().corrupted;
    rx_corrupted += robot.board(k).can.rx_counters().corrupted;
    host_caught += robot.host().node(static_cast<int>(k) + 1).e2e_crc_errors;
    // The CRC failures: a run of corrupted commands also makes the next good one out of
    // sequence (a counter jump > 3), an E2E error of its own.
    node_caught += robot.board(k).node.counters().e2e_crc_errors;
    EXPECT_GE(robot.board(k).node.counters().e2e_errors,
              robot.board(k).node.counters().e2e_crc_errors);
    EXPECT_EQ(robot.host().node(static_cast<int>(k) + 1).reboots, 0u);
  }
  EXPECT_GT(tx_corrupted, 100u);
  EXPECT_EQ(host_caught, tx_corrupted)
      << "every corrupted feedback, status or heartbeat caught by the host";
  EXPECT_GT(rx_corrupted, 100u);
  EXPECT_EQ(node_caught, rx_corrupted) << "every corrupted command caught by its drive";
  record("can_corruption", kv("corrupt_probability", 0.05) + ", " +
                               kv("node_frames_corrupted", double(tx_corrupted)) + ", " +
                               kv("caught_by_host", double(host_caught)) + ", " +
                               kv("commands_corrupted_at_nodes", double(rx_corrupted)) + ", " +
                               kv("caught_by_nodes", double(node_caught)) + ", " + kv("used", 0));
  expect_log_holds_every_frame(robot);
}

namespace {

// The position the host took from each used MotorFeedback of node `id`.
struct FeedbackWatch {
  FeedbackWatch(SimRobot& robot, int id) {
    robot.host().on_used = [this, id](const plantar::plantard::NodeStatus& n, const can::Frame& f) {
      if (n.config->id != id || (f.id & ~can::kNodeIdMask) != can::MotorFeedback::kInfo.base_id)
        return;
      can::MotorFeedback fb{};
      if (can::decode(f, fb).ok()) positions.push_back(fb.position_rad);
    };
  }
  // The largest step back between used samples.
  double largest_rollback_rad() const {
    double top = -1e9, worst = 0;
    for (const double p : positions) {
      top = std::max(top, p);
      worst = std::max(worst, top - p);
    }
    return worst;
  }
  std::vector<double> positions;
};

// Drives node 1 up a ramp of 0.5 rad/s for `ms` (a stale frame then holds an older, smaller
// position than the newest).
void ramp(SimRobot& robot, long ms) {
  const double start = robot.host().target_rad[1];
  for (long k = 1; k <= ms; ++k) {
    robot.host().target_rad[1] = start + 0.5e-3 * static_cast<double>(k);
    robot.step_1ms();
  }
}

// The drives' protected frames (feedback, heartbeats) the bus carried twice in a row.
long count_adjacent_duplicates(const std::vector<TapRecord>& tap) {
  long dups = 0;
  for (std::size_t i = 1; i < tap.size(); ++i) {
    const auto& a = tap[i - 1].frame;
    const auto& b = tap[i].frame;
    const std::uint32_t base = b.id & ~can::kNodeIdMask;
    // The drive's E2E-protected frames (MotorStatus since issue 12's last finding).
    const bool from_drive = base == can::MotorFeedback::kInfo.base_id ||
                            base == can::MotorStatus::kInfo.base_id ||
                            base == can::Heartbeat::kInfo.base_id;
    if (from_drive && a.id == b.id && std::equal(a.data, a.data + a.length, b.data)) {
      ++dups;
    }
  }
  return dups;
}

// The operator's recovery once the condition is gone: a fault reset, 5 ms later an enable (the
// target: where the joint is). Returns the ms from the reset until the host sees the drive
// operational, or -1.
long reset_and_enable(SimRobot& robot, int id) {
  const auto now_ns = [&] { return static_cast<std::int64_t>(robot.now_us()) * 1000; };
  robot.host().target_rad[id] = robot.board(static_cast<std::size_t>(id - 1)).angle_rad();
  robot.host().control(id, can::Command::kFaultReset, now_ns());
  robot.run_ms(5);
  robot.host().control(id, can::Command::kEnable, now_ns());
  const long ms = robot.run_until([&] { return robot.host().operational(id); }, 500);
  return ms < 0 ? -1 : ms + 5;
}

}  // namespace

// 5 % of the frames held back 5 ms (behind five newer feedback frames), both directions: a late
// frame is refused by its alive counter (out of sequence) and never rolls the joint state back;
// the drives stay enabled. (The 4-bit counter's window: a frame 14 or 15 periods late would look
// fresh - at 1 kHz that is a 14 ms delay, beyond any bus's arbitration delay.)
TEST(FaultsInProcess, DelayedFramesNeverRollTheJointStateBack) {
  SimRobot robot({{.delay = 0.05, .delay_us = 5000, .seed = 41},
                  {.delay = 0.05, .delay_us = 5000, .seed = 42}},
                 dir_for("can_delay"));
  boot_and_move(robot);
  FeedbackWatch watch(robot, 1);
  ramp(robot, 1500);
  EXPECT_TRUE(drive_in(robot.board(0), md::DriveState::kOperationEnabled));
  EXPECT_TRUE(drive_in(robot.board(1), md::DriveState::kOperationEnabled));
  const auto delayed = robot.board(0).can.tx_counters().delayed;
  EXPECT_GT(delayed, 40u);
  // 5 ms at 0.5 rad/s is 2.5 mrad: a late frame used would step back by about that.
  EXPECT_LT(watch.largest_rollback_rad(), 0.5e-3);
  EXPECT_GE(robot.host().node(1).e2e_wrong_sequence, delayed / 2);
  EXPECT_GT(robot.board(0).node.counters().e2e_errors, 0u);
  record("can_delay",
         kv("delay_probability", 0.05) + ", " + kv("delay_ms", 5) + ", " +
             kv("feedback_delayed_node1", double(delayed)) + ", " +
             kv("refused_out_of_sequence_node1", double(robot.host().node(1).e2e_wrong_sequence)) +
             ", " + kv("largest_rollback_rad", watch.largest_rollback_rad()));
  expect_log_holds_every_frame(robot);
}

// 5 % of the frames sent twice, both directions: the copy is refused as a repeated counter -
// by the host for every duplicated feedback, status and heartbeat frame - and the drives stay
// enabled.
TEST(FaultsInProcess, DuplicatesAreRefusedAsRepeated) {
  SimRobot robot({{.duplicate = 0.05, .seed = 51}, {.duplicate = 0.05, .seed = 52}},
                 dir_for("can_duplication"));
  boot_and_move(robot);
  robot.run_ms(2000);
  EXPECT_TRUE(drive_in(robot.board(0), md::DriveState::kOperationEnabled));
  EXPECT_TRUE(drive_in(robot.board(1), md::DriveState::kOperationEnabled));
  const long dups = count_adjacent_duplicates(robot.tap());
  EXPECT_GT(dups, 100);
  EXPECT_EQ(
      static_cast<long>(robot.host().node(1).e2e_repeated + robot.host().node(2).e2e_repeated),
      dups);
  EXPECT_GT(robot.board(0).node.counters().e2e_errors, 0u);
  record("can_duplication",
         kv("duplicate_probability", 0.05) + ", " + kv("node_frames_duplicated", double(dups)) +
             ", " +
             kv("refused_as_repeated",
                double(robot.host().node(1).e2e_repeated + robot.host().node(2).e2e_repeated)));
  expect_log_holds_every_frame(robot);
}

// Node 2 bus-off for 1 s. Expected: the drive, deaf, trips its command timeout (damped stop)
// 100 ms after its last command; the host declares it lost 3 heartbeat periods after its last
// frame; node 1 is untouched. Back on the bus it is heard at its next heartbeat (<= 100 ms),
// reports its fault, and an operator's fault reset makes it operational again (the host enables
// it as a new alive episode).
TEST(FaultsInProcess, BusOffNodeTimesOutIsLostAndRecovers) {
  SimRobot robot({{}, {}}, dir_for("bus_off"));
  boot_and_move(robot);
  const std::uint64_t t0 = robot.now_us();
  robot.board(1).can.bus_off_until(t0 + 1000000);
  long safe_ms = -1, lost_ms = -1;
  for (long k = 1; k <= 999; ++k) {
    robot.step_1ms();
    ASSERT_TRUE(robot.host().operational(1));
    if (safe_ms < 0 && drive_in(robot.board(1), md::DriveState::kFault)) safe_ms = k;
    if (lost_ms < 0 && !robot.host().node(2).alive) lost_ms = k;
  }
  EXPECT_EQ(robot.board(1).app.driver().status().first_fault, md::Fault::kCommandTimeout);
  EXPECT_GE(safe_ms, kCommandTimeoutMs - 1);
  EXPECT_LE(safe_ms, kCommandTimeoutMs + 2);
  EXPECT_GE(lost_ms, kLostAfterMs - 1);
  EXPECT_LE(lost_ms, kLostAfterMs + 2);
  const long heard_ms = robot.run_until([&] { return robot.host().node(2).alive; }, 500);
  EXPECT_GT(heard_ms, 0);
  EXPECT_LE(heard_ms, kHeartbeatMs + 1);
  const long fault_seen_ms = robot.run_until(
      [&] {
        return robot.host().node(2).fault_code ==
               static_cast<std::uint32_t>(md::Fault::kCommandTimeout);
      },
      100);
  EXPECT_GE(fault_seen_ms, 0);
  robot.host().target_rad[2] = robot.board(1).angle_rad();
  robot.host().control(2, can::Command::kFaultReset,
                       static_cast<std::int64_t>(robot.now_us()) * 1000);
  const long operational_ms = robot.run_until([&] { return robot.host().operational(2); }, 500);
  EXPECT_GT(operational_ms, 0);
  record("bus_off", kv("bus_off_ms", 1000) + ", " + kv("drive_safe_state_ms", double(safe_ms)) +
                        ", " + kv("detected_lost_ms", double(lost_ms)) + ", " +
                        kv("heard_again_after_recovery_ms", double(heard_ms)) + ", " +
                        kv("operational_after_fault_reset_ms", double(operational_ms)));
  expect_log_holds_every_frame(robot);
}

// Node 2 reboots (power lost for 50 ms, e.g. a watchdog reset). Expected: too short to be
// declared lost; the host sees the drive switch-on-disabled (bridge off: coasting) in the first
// feedback after the boot; it stays so until an operator enables it (plantard enables a drive
// on its own only once per alive episode, and the node was never lost).
TEST(FaultsInProcess, NodeRebootIsSeenAndNeedsAnEnable) {
  SimRobot robot({{}, {}}, dir_for("node_reboot"));
  boot_and_move(robot);
  robot.power_off(1);
  robot.run_ms(50);
  robot.power_on(1);
  const long seen_ms = robot.run_until(
      [&] {
        return robot.host().node(2).drive_state ==
               static_cast<std::uint8_t>(can::State::kSwitchOnDisabled);
      },
      200);
  EXPECT_GT(seen_ms, 0);
  EXPECT_LE(seen_ms, 2);  // first feedback (1 ms) + the host's tick
  EXPECT_EQ(robot.host().node(2).losses, 0u);
  robot.run_ms(500);
  EXPECT_TRUE(drive_in(robot.board(1), md::DriveState::kSwitchOnDisabled));
  EXPECT_TRUE(robot.host().operational(1));
  robot.host().target_rad[2] = robot.board(1).angle_rad();
  robot.host().control(2, can::Command::kEnable, static_cast<std::int64_t>(robot.now_us()) * 1000);
  const long operational_ms = robot.run_until([&] { return robot.host().operational(2); }, 500);
  EXPECT_GT(operational_ms, 0);
  record("node_reboot", kv("power_off_ms", 50) + ", " +
                            kv("reboot_seen_after_boot_ms", double(seen_ms)) + ", " +
                            kv("declared_lost", 0) + ", " +
                            kv("operational_after_enable_ms", double(operational_ms)));
  expect_log_holds_every_frame(robot);
}

// Node 1's motor encoder stops answering. Expected: encoder fault latched in the same PWM
// period, bridge open; the host sees the fault state in the next feedback and the fault code in
// the next MotorStatus (<= 10 ms); node 2 untouched; a fault reset is refused while the encoder
// is gone, accepted once it is back, and an enable makes the drive operational.
TEST(FaultsInProcess, EncoderFailureOpensTheBridgeAndIsReported) {
  SimRobot robot({{}, {}}, dir_for("encoder_failure"));
  boot_and_move(robot);
  robot.board(0).board.sensors().faults().motor_encoder_disconnected = true;
  const long latched_ms =
      robot.run_until([&] { return drive_in(robot.board(0), md::DriveState::kFault); }, 100);
  EXPECT_EQ(latched_ms, 1);
  EXPECT_EQ(robot.board(0).app.driver().status().first_fault, md::Fault::kEncoderFault);
  EXPECT_FALSE(robot.board(0).app.last_command().bridge_enabled);
  long state_ms = -1, code_ms = -1;
  for (long k = 0; k <= kStatusMs + 1; ++k) {
    if (state_ms < 0 &&
        robot.host().node(1).drive_state == static_cast<std::uint8_t>(can::State::kFault))
      state_ms = k;
    if (code_ms < 0 &&
        robot.host().node(1).fault_code == static_cast<std::uint32_t>(md::Fault::kEncoderFault))
      code_ms = k;
    robot.step_1ms();
  }
  EXPECT_GE(state_ms, 0);
  EXPECT_LE(state_ms, 1);
  EXPECT_GE(code_ms, 0);
  EXPECT_LE(code_ms, kStatusMs + 1);
  EXPECT_TRUE(robot.host().operational(2));
  robot.host().control(1, can::Command::kFaultReset,
                       static_cast<std::int64_t>(robot.now_us()) * 1000);
  robot.run_ms(20);
  EXPECT_TRUE(drive_in(robot.board(0), md::DriveState::kFault)) << "reset with the encoder gone";
  robot.board(0).board.sensors().faults().motor_encoder_disconnected = false;
  robot.run_ms(5);
  const long operational_ms = reset_and_enable(robot, 1);
  EXPECT_GT(operational_ms, 0);
  record("encoder_failure", kv("latched_ms", double(latched_ms)) + ", " +
                                kv("host_sees_fault_state_ms", double(latched_ms + state_ms)) +
                                ", " + kv("host_sees_fault_code_ms", double(latched_ms + code_ms)) +
                                ", " +
                                kv("operational_after_reset_enable_ms", double(operational_ms)));
  expect_log_holds_every_frame(robot);
}

// Bus-voltage sag on node 1. A sag to 40 V (above the 36 V undervoltage threshold) is no
// fault: the joint keeps its target. A sag to 30 V latches undervoltage in the same period with
// the bridge open; the host sees the code within a MotorStatus period; with the bus back a
// fault reset and an enable make it operational.
TEST(FaultsInProcess, BusVoltageSagTripsUndervoltageOnlyBelowTheThreshold) {
  SimRobot robot({{}, {}}, dir_for("bus_voltage_sag"));
  boot_and_move(robot);
  robot.board(0).board.set_bus_voltage(40.0);
  robot.run_ms(300);
  EXPECT_TRUE(drive_in(robot.board(0), md::DriveState::kOperationEnabled));
  EXPECT_NEAR(robot.board(0).angle_rad(), 0.2, 0.01);
  robot.board(0).board.set_bus_voltage(30.0);
  const long latched_ms =
      robot.run_until([&] { return drive_in(robot.board(0), md::DriveState::kFault); }, 100);
  EXPECT_EQ(latched_ms, 1);
  EXPECT_EQ(robot.board(0).app.driver().status().first_fault, md::Fault::kUndervoltage);
  EXPECT_FALSE(robot.board(0).app.last_command().bridge_enabled);
  const long code_ms = robot.run_until(
      [&] {
        return robot.host().node(1).fault_code ==
               static_cast<std::uint32_t>(md::Fault::kUndervoltage);
      },
      100);
  EXPECT_GE(code_ms, 0);
  EXPECT_LE(latched_ms + code_ms, kStatusMs + 1);
  EXPECT_TRUE(robot.host().operational(2));
  robot.board(0).board.set_bus_voltage(48.0);
  robot.run_ms(5);
  const long operational_ms = reset_and_enable(robot, 1);
  EXPECT_GT(operational_ms, 0);
  record("bus_voltage_sag", kv("sag_40V_fault", 0) + ", " +
                                kv("sag_30V_latched_ms", double(latched_ms)) + ", " +
                                kv("host_sees_fault_code_ms", double(latched_ms + code_ms)) + ", " +
                                kv("operational_after_reset_enable_ms", double(operational_ms)));
  expect_log_holds_every_frame(robot);
}

// The host (plantard) crashes. Expected: each drive trips its command timeout 100 ms after the
// last command and brakes to rest (damped stop); restarted 1 s later, the host hears every node
// at its next heartbeat (<= 100 ms), and after an operator's fault reset it enables them: all
// operational again.
TEST(FaultsInProcess, HostCrashDrivesStopAndRecoverAfterRestart) {
  SimRobot robot({{}, {}}, dir_for("host_crash"));
  boot_and_move(robot);
  robot.stop_host();
  long safe_ms[2] = {-1, -1};
  for (long k = 1; k <= 1000; ++k) {
    robot.step_1ms();
    for (std::size_t b = 0; b < 2; ++b) {
      if (safe_ms[b] < 0 && drive_in(robot.board(b), md::DriveState::kFault)) safe_ms[b] = k;
    }
  }
  for (std::size_t b = 0; b < 2; ++b) {
    EXPECT_GE(safe_ms[b], kCommandTimeoutMs - 1) << b;
    EXPECT_LE(safe_ms[b], kCommandTimeoutMs + 1) << b;
    EXPECT_EQ(robot.board(b).app.driver().status().first_fault, md::Fault::kCommandTimeout);
    EXPECT_LT(std::fabs(robot.board(b).board.plant().output_velocity_rad_s()), 0.01) << "at rest";
  }
  robot.start_host();
  const long heard_ms = robot.run_until(
      [&] { return robot.host().node(1).alive && robot.host().node(2).alive; }, 500);
  EXPECT_GT(heard_ms, 0);
  EXPECT_LE(heard_ms, kHeartbeatMs + 1);
  robot.run_ms(kStatusMs);
  for (int id = 1; id <= 2; ++id) {
    EXPECT_EQ(robot.host().node(id).fault_code,
              static_cast<std::uint32_t>(md::Fault::kCommandTimeout));
    robot.host().target_rad[id] = robot.board(static_cast<std::size_t>(id - 1)).angle_rad();
    robot.host().control(id, can::Command::kFaultReset,
                         static_cast<std::int64_t>(robot.now_us()) * 1000);
  }
  const long operational_ms = robot.run_until(
      [&] { return robot.host().operational(1) && robot.host().operational(2); }, 500);
  EXPECT_GT(operational_ms, 0);
  record("host_daemon_crash", kv("drive_safe_state_ms", double(std::max(safe_ms[0], safe_ms[1]))) +
                                  ", " + kv("restart_nodes_heard_ms", double(heard_ms)) + ", " +
                                  kv("operational_after_restart_and_reset_ms",
                                     double(heard_ms + kStatusMs + operational_ms)));
  expect_log_holds_every_frame(robot);
}

// ---- IMU board ----------------------------------------------------------------------------
// The IMU board (firmware ImuBoardNode over 13 simulated MPU-9250s) on its own bus, the host's
// supervisor taking its frames as plantard does: an IMU's orientation is published only while its
// status on the wire is ok.
namespace {

namespace ib = plantar::imu_board;
namespace ps = plantar::sim;

struct ImuBoardOnBus {
  ImuBoardOnBus()
      : config(pd::parse_config(
            "[daemon]\ndds_config = \"dds.xml\"\n[[bus]]\nname = \"feet\"\ninterface = \"can2\"\n"
            "sim_interface = \"vcan2\"\nfd = true\n[[node]]\nbus = \"feet\"\nid = " +
                std::to_string(ib::kDefaultConfig.node_id) +
                "\ntype = \"imu_board\"\nfoot = \"left\"\n",
            "/tmp/plantard.toml")),
        supervisor(config) {
    std::vector<const ps::MotionSource*> sources;
    for (const auto& p : rest_profiles()) {
      motions.push_back(std::make_unique<ps::ProfileMotion>(p));
      sources.push_back(motions.back().get());
    }
    board = std::make_unique<plantar::hw::sim::SimImuBoard>(params, sources, 5);
    node = std::make_unique<ib::ImuBoardNode>(node_end, board->spi(), nullptr, ib::kDefaultConfig);
    node->set_supply_voltage(5.0f);
    if (!node->start(0)) throw std::runtime_error("IMU board did not start");
  }
  // One acquisition cycle (1 ms at the default 1 kHz), then the host's tick.
  void cycle() {
    const std::uint64_t now_us = t_us;
    t_us += node->cycle_period_us();
    board->advance_to(static_cast<double>(now_us) * 1e-6);
    node->on_cycle(now_us);
    for (plantar::hw::CanFrame raw{}; host_end.receive(raw);) host_take(raw);
  }
  void host_take(const plantar::hw::CanFrame& raw) {
    const can::Frame f = plantar::node::to_protocol(raw);
    pd::NodeStatus* s = supervisor.on_frame(0, f, static_cast<std::int64_t>(t_us) * 1000);
    if (s != nullptr && s->frame_used) take_statuses(f);
  }
  void take_statuses(const can::Frame& f) {
    const std::uint32_t base = f.id & ~can::kNodeIdMask;
    if (base == can::ImuQuatA::kInfo.base_id) read<can::ImuQuatA>(f, 0, 5);
    if (base == can::ImuQuatB::kInfo.base_id) read<can::ImuQuatB>(f, 5, 5);
    if (base == can::ImuQuatC::kInfo.base_id) read<can::ImuQuatC>(f, 10, 3);
  }
  template <typename Message>
  void read(const can::Frame& f, std::size_t first, std::size_t count) {
    Message m{};
    if (!can::decode(f, m).ok()) return;
    for (std::size_t j = 0; j < count; ++j) {
      wire_status[first + j] = static_cast<int>(can::get_signal(m, 2 + 5 * j + 4));
    }
  }
  bool published(std::size_t k) const {  // plantard's rule (daemon.cpp on_imu_frame)
    return wire_status[k] == static_cast<int>(can::ImuStatus::kOk);
  }
  long run_until(const std::function<bool()>& done, long max_cycles) {
    for (long k = 1; k <= max_cycles; ++k) {
      cycle();
      if (done()) return k;
    }
    return -1;
  }

  pd::PlantardConfig config;
  pd::NodeSupervisor supervisor;
  ps::ImuSensorParams params = ps::load_imu_sensor_params(ps::default_imu_config_path());
  std::vector<std::unique_ptr<ps::ProfileMotion>> motions;
  std::unique_ptr<plantar::hw::sim::SimImuBoard> board;
  plantar::hw::sim::SimCanBus bus{true};
  plantar::hw::sim::SimCanEndpoint& node_end = bus.attach(1024);
  plantar::hw::sim::SimCanEndpoint& host_end = bus.attach(100000);
  std::unique_ptr<ib::ImuBoardNode> node;
  std::uint64_t t_us = 0;
  std::array<int, ib::kImuCount> wire_status{};
};

}  // namespace

// IMU 11 absent (its chip stops answering: MISO idle) and IMU 4 stuck (registers frozen).
// Expected: absent is flagged at once, stuck after stuck_samples identical samples (5 at
// 1 kHz); each reaches the host in the next frame of its group (500 Hz: <= 2 ms more) and is no
// longer published; the 12 others stay ok throughout. Recovery: the absent chip is probed again
// within reprobe_period_ms (100 ms) and published again after its gyro calibration (a still
// window); the stuck one as soon as its data moves again.
TEST(FaultsInProcess, ImuAbsentOrStuckIsFlaggedAndTheOthersStayOk) {
  ImuBoardOnBus rig;
  ASSERT_GT(rig.run_until(
                [&] {
                  for (std::size_t k = 0; k < ib::kImuCount; ++k)
                    if (!rig.published(k)) return false;
                  return true;
                },
                3000),
            0)
      << "the IMUs never all became ok";
  const auto others_ok = [&](std::size_t a, std::size_t b) {
    for (std::size_t k = 0; k < ib::kImuCount; ++k)
      if (k != a && k != b && !rig.published(k)) return false;
    return true;
  };
  const long frame_ms = can::ImuQuatA::kInfo.cycle_time_ms;
  const long stuck_samples = ib::kDefaultConfig.stuck_samples;
  rig.board->imu(11).set_fault(ps::ImuFault::kAbsent);
  rig.board->imu(4).set_fault(ps::ImuFault::kStuck);
  long absent_ms = -1, stuck_ms = -1;
  for (long k = 1; k <= 50; ++k) {
    rig.cycle();
    ASSERT_TRUE(others_ok(11, 4)) << "another IMU affected at " << k << " ms";
    if (absent_ms < 0 && !rig.published(11)) absent_ms = k;
    if (stuck_ms < 0 && !rig.published(4)) stuck_ms = k;
  }
  EXPECT_GE(absent_ms, 1);
  EXPECT_LE(absent_ms, 1 + frame_ms);
  EXPECT_EQ(rig.wire_status[11], static_cast<int>(can::ImuStatus::kAbsent));
  EXPECT_GE(stuck_ms, stuck_samples - 1);
  EXPECT_LE(stuck_ms, stuck_samples + frame_ms);
  EXPECT_EQ(rig.wire_status[4], static_cast<int>(can::ImuStatus::kStale));
  rig.board->imu(11).set_fault(ps::ImuFault::kNone);
  rig.board->imu(4).set_fault(ps::ImuFault::kNone);
  const long stuck_back_ms = rig.run_until([&] { return rig.published(4); }, 3000);
  const long absent_back_ms = rig.run_until([&] { return rig.published(11); }, 5000);
  EXPECT_GT(stuck_back_ms, 0);
  EXPECT_GT(absent_back_ms, 0);
  EXPECT_TRUE(others_ok(99, 99));
  EXPECT_TRUE(rig.supervisor.nodes()[0].alive);
  EXPECT_EQ(rig.supervisor.nodes()[0].e2e_crc_errors + rig.supervisor.nodes()[0].e2e_wrong_sequence,
            0u);
  record("imu_failure", kv("absent_detected_ms", double(absent_ms)) + ", " +
                            kv("stuck_detected_ms", double(stuck_ms)) + ", " +
                            kv("stuck_recovered_ms", double(stuck_back_ms)) + ", " +
                            kv("absent_recovered_ms", double(stuck_back_ms + absent_back_ms)) +
                            ", " + kv("other_imus_affected", 0));
}
