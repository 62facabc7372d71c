// plantard's threaded parts together, without CAN hardware (docs/sanitizers.md runs this under
// ThreadSanitizer): the daemon replays a candump log in its own thread (its epoll-free replay
// loop, the command gate, DDS writers and readers, Cyclone DDS's receive and event threads)
// while a RobotClient (host/cli) in the test thread reads joint states and health and sends
// joint commands over loopback DDS, in a DDS domain of its own. Expected, from the log: every
// frame replayed, one JointState per completed cycle (both drives' feedback), both nodes
// alive, every valid command accepted. The MPCs the same way: a trunk state and a swinging
// right foot from the test thread become walking plans and the right foot's impact plans.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "plantar/can/candump_log.hpp"
#include "plantar/can/e2e.hpp"
#include "plantar/can/messages.hpp"
#include "plantar/cli/robot_client.hpp"
#include "plantar/plantard/config.hpp"
#include "plantar/plantard/daemon.hpp"
#include "plantar/plantard/log.hpp"
#include "plantar_types.h"

namespace {

namespace can = plantar::can;
namespace pd = plantar::plantard;
namespace fs = std::filesystem;

constexpr int kCycles = 600;  // feedback cycles, 2 ms apart: 1.2 s of log
constexpr std::int64_t kCycleNs = 2000000;
constexpr std::int64_t kStartNs = 1700000000LL * 1000000000LL;

const char* const kConfig = R"(
[daemon]
dds_config = "dds.xml"
[[bus]]
name = "leg"
interface = "can0"
[[node]]
bus = "leg"
id = 1
type = "motor_driver"
joint = "hip"
[[node]]
bus = "leg"
id = 2
type = "motor_driver"
joint = "knee"
)";

template <typename Message>
std::string line(const Message& m, std::uint8_t node, std::int64_t t_ns) {
  can::LogRecord r;
  if (!can::encode(m, r.frame.frame, node).ok()) throw std::runtime_error("encode");
  r.frame.timestamp_ns = t_ns;
  r.interface_name = "can0";
  return can::format_log_line(r) + "\n";
}

// Heartbeats every 100 ms and both drives' feedback every cycle; returns the number of frames.
int write_log(const fs::path& path) {
  std::ofstream out(path);
  int frames = 0;
  for (int k = 0; k < kCycles; ++k) {
    const std::int64_t t = kStartNs + k * kCycleNs;
    for (std::uint8_t node = 1; node <= 2; ++node) {
      if (k % 50 == 0) {
        can::Heartbeat hb{};
        hb.alive_counter = static_cast<std::uint8_t>((k / 50) % can::kAliveCounterModulo);
        hb.node_state = can::NodeState::kOperational;
        hb.node_type = can::NodeType::kMotorDriver;
        out << line(hb, node, t + node * 1000);
        ++frames;
      }
      can::MotorFeedback fb{};
      fb.alive_counter = static_cast<std::uint8_t>(k % 16);
      fb.state = can::State::kOperationEnabled;
      fb.position_rad = 0.1f * node;
      out << line(fb, node, t + 10000 + node * 1000);
      ++frames;
    }
  }
  return frames;
}

// The loopback configuration in a DDS domain of this test's own (DDS_DOMAIN_DEFAULT is the
// configuration's domain id): nothing else on this machine sees its topics.
void use_private_domain(const fs::path& dir) {
  std::ifstream in(PLANTAR_DDS_LOOPBACK);
  std::stringstream xml;
  xml << in.rdbuf();
  std::string text = xml.str();
  const std::string any = "Id=\"any\"";
  const std::size_t at = text.find(any);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, any.size(), "Id=\"" + std::to_string(150 + ::getpid() % 80) + "\"");
  const fs::path config = dir / "cyclonedds.xml";
  std::ofstream(config) << text;
  setenv("CYCLONEDDS_URI", ("file://" + config.string()).c_str(), 1);
}

TEST(DaemonThreads, ReplayWithADdsClientInAnotherThread) {
  const fs::path dir =
      fs::path(PLANTAR_TEST_DIR) / ("daemon_threads_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  use_private_domain(dir);
  const int frames = write_log(dir / "replay.log");
  const pd::PlantardConfig config = pd::parse_config(kConfig, dir / "plantard.toml");
  pd::DaemonOptions options;
  options.replay_log = dir / "replay.log";
  options.replay_speed = 1.0;
  options.record = false;
  pd::Logger log;  // to stderr

  plantar::cli::RobotClient client;  // discovered before the daemon starts publishing
  // A client keeping only the newest 3 joint states (a soak's: its history must not grow).
  plantar::cli::RobotClient lean;
  lean.set_joint_state_history(3);
  // No daemon yet: a node request has no reader, and says so (plantar-cli exited 0 here).
  EXPECT_FALSE(client.request("leg", 1, 4, 0.2));
  pd::DaemonSummary summary;
  static volatile std::sig_atomic_t never = 0;  // the replay ends by itself
  std::thread daemon_thread([&] {
    pd::Daemon daemon(config, options, log);
    summary = daemon.run(never);
  });
  // Commands at 100 Hz while the replay runs: inside the limits, small steps from the latched
  // feedback position (hip 0.1 rad, knee 0.2 rad).
  int sent = 0;
  int acknowledged = -1;  // a fault reset to node 1 once the daemon runs: its reader acknowledges
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(1100);
  while (std::chrono::steady_clock::now() < end) {
    client.pump();
    lean.pump();
    if (client.position("hip") == client.position("hip")) {  // feedback seen: holding latched
      if (acknowledged < 0) acknowledged = client.request("leg", 1, 4, 0.5) ? 1 : 0;
      client.command({"hip", "knee"}, {0.1 + 0.001 * (sent % 10), 0.2});
      ++sent;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  daemon_thread.join();
  client.pump();
  lean.pump();

  EXPECT_EQ(summary.frames_rx, static_cast<std::uint64_t>(frames));
  EXPECT_EQ(summary.joint_states, static_cast<std::uint64_t>(kCycles));
  EXPECT_EQ(summary.nodes_operational, 2);
  EXPECT_GT(client.joint_states().size(), 0u);
  EXPECT_LE(client.joint_states().size(), summary.joint_states);
  EXPECT_NEAR(client.position("knee"), 0.2, 1e-4);
  // The lean client: the same newest samples, no more than it keeps; position() unaffected.
  ASSERT_EQ(lean.joint_states().size(), 3u);
  EXPECT_EQ(lean.joint_states().back().stamp_ns, client.joint_states().back().stamp_ns);
  EXPECT_LT(lean.joint_states().front().stamp_ns, lean.joint_states().back().stamp_ns);
  EXPECT_NEAR(lean.position("knee"), 0.2, 1e-4);
  EXPECT_GT(sent, 0);
  EXPECT_EQ(acknowledged, 1);
  EXPECT_GT(summary.commands_accepted, 0u);
  EXPECT_EQ(summary.commands_rejected, 0u);
  fs::remove_all(dir);
}

// [walking_mpc] and [impact_mpc] over DDS: the test thread publishes a trunk state in the
// "stance" frame and the right foot in the air; the daemon answers with walking plans that
// load the left foot only and with the right foot's touchdown plans (none for the left foot,
// which stands). Checked against the trackers' documented behaviour (test_mpc_trackers.cpp has
// the numbers against the libraries): statuses, stamps, sizes, the seeds' constraints.
TEST(DaemonThreads, MpcPlansAnswerTheDdsInputsDuringAReplay) {
  const fs::path dir = fs::path(PLANTAR_TEST_DIR) / ("daemon_mpc_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  use_private_domain(dir);
  write_log(dir / "replay.log");
  std::ofstream(dir / "plantard.toml")
      << kConfig << "[walking_mpc]\ngait = \"" << PLANTAR_CONFIG_DIR << "/gait.toml\"\n"
      << "rate_hz = 50\nknots = 10\n"
      << "[impact_mpc]\nrate_hz = 20\nstiffness_N_per_m = 20000\ndamping_Ns_per_m = 400\n"
      << "effective_mass_kg = 4\nmax_penetration_m = 0.01\n";
  const pd::PlantardConfig config = pd::load_config(dir / "plantard.toml");
  pd::DaemonOptions options;
  options.replay_log = dir / "replay.log";
  options.record = false;
  pd::Logger log;

  plantar::dds::Participant dp;
  plantar::dds::Writer<plantar_msg_BodyState> body(
      dp, &plantar_msg_BodyState_desc, "rt/plantar/body_state", plantar::dds::QosProfile::kStream);
  plantar::dds::Writer<plantar_msg_StanceReference> right(dp, &plantar_msg_StanceReference_desc,
                                                          "rt/plantar/right_foot/stance_reference",
                                                          plantar::dds::QosProfile::kStream);
  plantar::dds::Reader<plantar_msg_WalkingPlan> walking(dp, &plantar_msg_WalkingPlan_desc,
                                                        "rt/plantar/walking_plan",
                                                        plantar::dds::QosProfile::kStream);
  plantar::dds::Reader<plantar_msg_ImpactPlan> right_impact(dp, &plantar_msg_ImpactPlan_desc,
                                                            "rt/plantar/right_foot/impact_plan",
                                                            plantar::dds::QosProfile::kStream);
  plantar::dds::Reader<plantar_msg_ImpactPlan> left_impact(dp, &plantar_msg_ImpactPlan_desc,
                                                           "rt/plantar/left_foot/impact_plan",
                                                           plantar::dds::QosProfile::kStream);

  pd::DaemonSummary summary;
  static volatile std::sig_atomic_t never = 0;
  std::thread daemon_thread([&] {
    pd::Daemon daemon(config, options, log);
    summary = daemon.run(never);
  });
  int walking_plans = 0, right_plans = 0, left_plans = 0;
  const auto check_walking = [&](const plantar_msg_WalkingPlan& m, const dds_sample_info_t&) {
    ++walking_plans;
    EXPECT_EQ(m.status, 0) << m.status_text;
    EXPECT_STREQ(m.header.frame_id, "stance");
    EXPECT_EQ(m.header.stamp.sec, 42);  // the BodyState's, to the nanosecond
    EXPECT_EQ(m.header.stamp.nanosec, 123456789u);
    EXPECT_TRUE(m.left_stance);
    EXPECT_FALSE(m.right_stance);
    EXPECT_EQ(m.right_force_N.z, 0.0);
    EXPECT_GT(m.left_force_N.z, 0.0);
    EXPECT_TRUE(std::isfinite(m.left_force_N.x) && std::isfinite(m.left_ankle_moment_Nm));
    EXPECT_EQ(m.com_trajectory_m._length, 10u);
    EXPECT_DOUBLE_EQ(m.knot_dt_s, 0.1);
  };
  const auto check_impact = [&](const plantar_msg_ImpactPlan& m, const dds_sample_info_t&) {
    ++right_plans;
    ASSERT_EQ(m.status, 0) << m.status_text;
    ASSERT_EQ(m.z_m._length, 21u);
    ASSERT_EQ(m.force_N._length, 20u);
    EXPECT_GT(m.pre_impact_velocity_mps, 0.0);
    EXPECT_NEAR(m.zdot_mps._buffer[20], 0.0, 1e-9);
    for (std::uint32_t i = 0; i < m.z_m._length; ++i) {
      EXPECT_GE(m.z_m._buffer[i], -1e-9);
      EXPECT_LE(m.z_m._buffer[i], 0.01 + 1e-9);
    }
    for (std::uint32_t i = 0; i < m.force_N._length; ++i) EXPECT_GE(m.force_N._buffer[i], -1e-9);
  };
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(1100);
  while (std::chrono::steady_clock::now() < end) {
    plantar_msg_BodyState b{};
    b.header.stamp.sec = 42;
    b.header.stamp.nanosec = 123456789;
    b.header.frame_id = const_cast<char*>("stance");
    b.com_position_m = {0.01, 0.02, 0.89};
    b.orientation.w = 1;
    body.write(b);
    plantar_msg_StanceReference r{};
    r.header.frame_id = const_cast<char*>("world");
    r.in_stance = false;
    right.write(r);
    walking.take(check_walking);
    right_impact.take(check_impact);
    left_impact.take(
        [&](const plantar_msg_ImpactPlan&, const dds_sample_info_t&) { ++left_plans; });
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  daemon_thread.join();
  walking.take(check_walking);
  right_impact.take(check_impact);
  // 1.2 s of log: at most 50 Hz walking plans and 20 Hz impact plans (+1 for the first).
  EXPECT_GT(walking_plans, 0);
  EXPECT_LE(static_cast<std::uint64_t>(walking_plans), summary.walking_plans);
  EXPECT_LE(summary.walking_plans, 61u);
  EXPECT_GT(right_plans, 0);
  EXPECT_LE(static_cast<std::uint64_t>(right_plans), summary.impact_plans);
  EXPECT_LE(summary.impact_plans, 25u);
  EXPECT_EQ(left_plans, 0);
  fs::remove_all(dir);
}

}  // namespace
