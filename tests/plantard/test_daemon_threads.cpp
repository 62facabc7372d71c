// plantard's threaded parts together, without CAN hardware (docs/sanitizers.md runs this under
// ThreadSanitizer): the daemon replays a candump log in its own thread (its epoll-free replay
// loop, the command gate, DDS writers and readers, Cyclone DDS's receive and event threads)
// while a RobotClient (host/cli) in the test thread reads joint states and health and sends
// joint commands over loopback DDS, in a DDS domain of its own. Expected, from the log: every
// frame replayed, one JointState per completed cycle (both drives' feedback), both nodes
// alive, every valid command accepted.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "plantar/can/candump_log.hpp"
#include "plantar/can/messages.hpp"
#include "plantar/cli/robot_client.hpp"
#include "plantar/plantard/config.hpp"
#include "plantar/plantard/daemon.hpp"
#include "plantar/plantard/log.hpp"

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
  pd::DaemonSummary summary;
  static volatile std::sig_atomic_t never = 0;  // the replay ends by itself
  std::thread daemon_thread([&] {
    pd::Daemon daemon(config, options, log);
    summary = daemon.run(never);
  });
  // Commands at 100 Hz while the replay runs: inside the limits, small steps from the latched
  // feedback position (hip 0.1 rad, knee 0.2 rad).
  int sent = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(1100);
  while (std::chrono::steady_clock::now() < end) {
    client.pump();
    if (client.position("hip") == client.position("hip")) {  // feedback seen: holding latched
      client.command({"hip", "knee"}, {0.1 + 0.001 * (sent % 10), 0.2});
      ++sent;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  daemon_thread.join();
  client.pump();

  EXPECT_EQ(summary.frames_rx, static_cast<std::uint64_t>(frames));
  EXPECT_EQ(summary.joint_states, static_cast<std::uint64_t>(kCycles));
  EXPECT_EQ(summary.nodes_operational, 2);
  EXPECT_GT(client.joint_states().size(), 0u);
  EXPECT_LE(client.joint_states().size(), summary.joint_states);
  EXPECT_NEAR(client.position("knee"), 0.2, 1e-4);
  EXPECT_GT(sent, 0);
  EXPECT_GT(summary.commands_accepted, 0u);
  EXPECT_EQ(summary.commands_rejected, 0u);
  fs::remove_all(dir);
}

}  // namespace
