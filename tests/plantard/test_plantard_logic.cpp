// plantard's pure parts: strict configuration loading, the command gate and node supervision.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>

#include "plantar/can/candump_log.hpp"
#include "plantar/can/e2e.hpp"
#include "plantar/can/messages.hpp"
#include "plantar/plantard/command_gate.hpp"
#include "plantar/plantard/config.hpp"
#include "plantar/plantard/enable_policy.hpp"
#include "plantar/plantard/latency_histogram.hpp"
#include "plantar/plantard/recorder.hpp"
#include "plantar/plantard/supervisor.hpp"

namespace {

namespace pd = plantar::plantard;
namespace can = plantar::can;

const char* kConfig = R"(
[daemon]
dds_config = "dds.xml"
max_command_rate_hz = 100
max_position_step_rad = 0.2
command_timeout_s = 0.05
[[bus]]
name = "leg"
interface = "can0"
sim_interface = "vcan0"
[[node]]
bus = "leg"
id = 3
type = "motor_driver"
joint = "knee"
position_min_rad = 0.0
position_max_rad = 2.0
)";

pd::PlantardConfig config() {
  return pd::parse_config(kConfig, "/etc/plantar/plantard.toml");
}

std::string error_of(const std::string& text) {
  try {
    pd::parse_config(text, "x.toml");
  } catch (const pd::ConfigError& e) {
    return e.what();
  }
  return "";
}

// A heartbeat as node `node` sends it: its alive counter one on from its last heartbeat, or
// `counter` where given (the supervisor's E2E check refuses a repeated one).
can::Frame heartbeat(std::uint8_t node, std::uint32_t uptime_s = 0, int counter = -1) {
  static std::map<std::uint8_t, can::E2eCounter> counters;
  can::Heartbeat hb{};
  hb.alive_counter = static_cast<std::uint8_t>(counter >= 0 ? counter : counters[node].next());
  hb.uptime_s = uptime_s;
  hb.node_state = can::NodeState::kOperational;
  hb.node_type = can::NodeType::kMotorDriver;
  hb.fw_major = 1;
  can::Frame f{};
  EXPECT_TRUE(can::encode(hb, f, node).ok());
  return f;
}

can::Frame feedback(std::uint8_t node, std::uint8_t counter, float position_rad) {
  can::MotorFeedback fb{};
  fb.alive_counter = counter;
  fb.position_rad = position_rad;
  fb.state = can::State::kOperationEnabled;
  can::Frame f{};
  EXPECT_TRUE(can::encode(fb, f, node).ok());
  return f;
}

}  // namespace

TEST(PlantardConfig, ParsesAndResolvesPaths) {
  const pd::PlantardConfig c = config();
  EXPECT_EQ(c.daemon.dds_config, "/etc/plantar/dds.xml");
  ASSERT_EQ(c.buses.size(), 1u);
  EXPECT_EQ(c.buses[0].interface, "can0");
  EXPECT_EQ(pd::parse_config(kConfig, "a.toml", true).buses[0].interface, "vcan0");
  ASSERT_EQ(c.nodes.size(), 1u);
  EXPECT_EQ(c.nodes[0].joint, "knee");
  EXPECT_DOUBLE_EQ(c.nodes[0].limits.position_max_rad, 2.0);
}

TEST(PlantardConfig, RefusesAClassicOnlyBoardOnAnFdBus) {
  const std::string f405 = std::string(kConfig) + "board = \"stm32f405\"\n";
  EXPECT_NE(error_of(f405).find("node[0].board: \"stm32f405\" is classic-CAN only and cannot join "
                                "the FD bus 'leg'"),
            std::string::npos)
      << error_of(f405);
  std::string classic_bus = f405;
  classic_bus.replace(classic_bus.find("sim_interface = \"vcan0\"\n"), 24,
                      "sim_interface = \"vcan0\"\nfd = false\n");
  EXPECT_EQ(error_of(classic_bus), "") << "a classic bus takes it";
  EXPECT_EQ(error_of(std::string(kConfig) + "board = \"stm32g474\"\n"), "");
  EXPECT_NE(error_of(std::string(kConfig) + "board = \"lm3s\"\n").find("node[0].board: must be"),
            std::string::npos);
}

TEST(PlantardConfig, BadInputNamesTheKey) {
  const std::string base = kConfig;
  EXPECT_NE(error_of(base + "\n[extra]\n").find("extra: unknown key"), std::string::npos);
  EXPECT_NE(
      error_of("[daemon]\ndds_config=\"x\"\ntick_hz = 5\n[[bus]]\nname=\"a\"\ninterface=\"c\"\n")
          .find("daemon.tick_hz: is 5, must be in [10, 4000]"),
      std::string::npos);
  EXPECT_NE(error_of("[daemon]\ndds_config=\"x\"\n").find("no [[bus]] declared"),
            std::string::npos);
  std::string wrong_bus = base;
  wrong_bus.replace(wrong_bus.find("bus = \"leg\""), 11, "bus = \"arm\"");
  EXPECT_NE(error_of(wrong_bus).find("node[0].bus: 'arm' is not a declared [[bus]]"),
            std::string::npos);
  std::string typo = base;
  typo.replace(typo.find("position_min_rad"), 16, "position_mni_rad");
  EXPECT_NE(error_of(typo).find("node[0].position_mni_rad: unknown key"), std::string::npos);
  EXPECT_NE(error_of(base + "[[node]]\nbus=\"leg\"\nid=3\ntype=\"imu_board\"\nfoot=\"left\"\n")
                .find("already used on bus leg"),
            std::string::npos);
  EXPECT_NE(error_of("[daemon\n").find("x.toml:1"), std::string::npos);
}

// Found reviewing the loader for its fuzz target: whole-number keys took any number and
// truncated it (id = 1.5 configured node 1, tick_hz = 999.9 ran at 999 Hz).
TEST(PlantardConfig, WholeNumberKeysRefuseFractions) {
  const std::string base = kConfig;
  std::string id = base;
  id.replace(id.find("id = 3"), 6, "id = 3.5");
  EXPECT_NE(error_of(id).find("node[0].id: must be an integer"), std::string::npos) << error_of(id);
  for (const char* key :
       {"tick_hz = 999.9", "heartbeat_timeout_periods = 3.0", "log_rotate_mb = 1e2"}) {
    std::string text = base;
    text.replace(text.find("[daemon]\n") + 9, 0, std::string(key) + "\n");
    const std::string name = std::string(key).substr(0, std::string(key).find(' '));
    EXPECT_NE(error_of(text).find("daemon." + name + ": must be an integer"), std::string::npos)
        << key << ": " << error_of(text);
  }
  std::string whole = base;
  whole.replace(whole.find("[daemon]\n") + 9, 0, "tick_hz = 500\n");
  EXPECT_EQ(pd::parse_config(whole, "x.toml").daemon.tick_hz, 500);
}

const char* kMpcSections = R"(
[walking_mpc]
gait = "gait.toml"
rate_hz = 40
[impact_mpc]
rate_hz = 10
stiffness_N_per_m = 20000
damping_Ns_per_m = 400.0
effective_mass_kg = 4.0
max_penetration_m = 0.01
desired_force_N = 80
)";

TEST(PlantardConfig, ParsesTheMpcSections) {
  const pd::PlantardConfig c =
      pd::parse_config(std::string(kConfig) + kMpcSections, "/etc/plantar/plantard.toml");
  ASSERT_TRUE(c.walking_mpc);
  EXPECT_EQ(c.walking_mpc->gait, "/etc/plantar/gait.toml");
  EXPECT_DOUBLE_EQ(c.walking_mpc->rate_hz, 40);
  ASSERT_TRUE(c.impact_mpc);
  EXPECT_DOUBLE_EQ(c.impact_mpc->rate_hz, 10);
  EXPECT_DOUBLE_EQ(c.impact_mpc->material.stiffness_N_per_m, 20000);
  EXPECT_DOUBLE_EQ(c.impact_mpc->material.effective_mass_kg, 4.0);
  EXPECT_DOUBLE_EQ(c.impact_mpc->max_penetration_m, 0.01);
  EXPECT_DOUBLE_EQ(c.impact_mpc->mpc.desired_force_N, 80);
  EXPECT_EQ(c.impact_mpc->mpc.horizon_steps, 20);  // seed 002's default
  // enabled = false: configured, off.
  std::string off = std::string(kConfig) + kMpcSections;
  off.replace(off.find("[walking_mpc]\n") + 14, 0, "enabled = false\n");
  off.replace(off.find("[impact_mpc]\n") + 13, 0, "enabled = false\n");
  const pd::PlantardConfig o = pd::parse_config(off, "x.toml");
  EXPECT_FALSE(o.walking_mpc);
  EXPECT_FALSE(o.impact_mpc);
}

TEST(PlantardConfig, BadMpcInputNamesTheKey) {
  const std::string base = std::string(kConfig) + kMpcSections;
  struct Case {
    const char* from;  // replaced in the good text ...
    const char* to;    // ... by this
    const char* error;
  };
  const Case cases[] = {
      {"rate_hz = 40", "rate_hz = 0", "x.toml: walking_mpc.rate_hz: is 0"},
      {"rate_hz = 40", "rate_hz = 40\nhorizon_s = 3", "walking_mpc.horizon_s: unknown key"},
      {"rate_hz = 40", "rate_hz = 40\nknots = 0", "walking_mpc.knots: is 0, must be in [1, 200]"},
      {"gait = \"gait.toml\"\n", "", "walking_mpc.gait: missing"},
      {"gait = ", "enabled = \"yes\"\ngait = ", "walking_mpc.enabled: has the wrong type"},
      {"stiffness_N_per_m = 20000\n", "", "impact_mpc.stiffness_N_per_m: missing"},
      {"damping_Ns_per_m = 400.0", "damping_Ns_per_m = -1",
       "impact_mpc.damping_Ns_per_m: is -1, must be in [0"},
      {"effective_mass_kg = 4.0", "effective_mass_kg = \"heavy\"",
       "impact_mpc.effective_mass_kg: must be a number"},
      {"desired_force_N = 80", "desired_force_N = 500",
       "impact_mpc.desired_force_N: must be <= max_force_N"},
      {"[impact_mpc]\n", "[impact_mpc]\nhorizon_steps = 2.5\n",
       "impact_mpc.horizon_steps: must be an integer"},
      {"[impact_mpc]\n", "[impact_mpc]\nz_max = 1\n", "impact_mpc.z_max: unknown key"},
  };
  for (const Case& c : cases) {
    std::string text = base;
    const std::size_t at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    text.replace(at, std::string(c.from).size(), c.to);
    EXPECT_NE(error_of(text).find(c.error), std::string::npos) << c.to << ": " << error_of(text);
  }
}

// load_config reads the gait file [walking_mpc] names: a bad one is an error naming both.
TEST(PlantardConfig, TheShippedConfigurationLoadsWithBothMpcs) {
  const pd::PlantardConfig c = pd::load_config(PLANTAR_CONFIG_DIR "/plantard.toml");
  ASSERT_TRUE(c.walking_mpc);
  ASSERT_TRUE(c.walking_mpc->loaded);
  EXPECT_EQ(c.walking_mpc->loaded->mpc.knots, 10);  // [walking_mpc] knots over gait.toml's 20
  ASSERT_TRUE(c.impact_mpc);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("plantard_mpc_config_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "gait.toml")
        << "[robot]\ninertia_diag_kgm2 = [3.9, 3.5, 0.75]\nmass_kg = -1\n";
    std::ofstream(dir / "plantard.toml") << kConfig << kMpcSections;
  }
  try {
    pd::load_config(dir / "plantard.toml");
    ADD_FAILURE() << "no error";
  } catch (const pd::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("plantard.toml: walking_mpc.gait: "), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("robot.mass_kg' must be > 0"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(CommandGate, AcceptsInsideLimitsRejectsOutsideAndKeepsTheTarget) {
  const pd::PlantardConfig c = config();
  pd::CommandGate gate(c);
  EXPECT_TRUE(gate.apply({{"knee"}, {0.1}, {}, {}}, 0).empty());
  EXPECT_DOUBLE_EQ(gate.target("knee")->position_rad, 0.1);
  struct Case {
    pd::JointCommandView command;
    std::int64_t at_ns;
    const char* reason;
  };
  const Case cases[] = {
      {{{"knee"}, {2.5}, {}, {}}, 100000000, "outside [0, 2]"},
      {{{"knee"}, {std::nan("")}, {}, {}}, 200000000, "not finite"},
      {{{"knee"}, {0.15}, {}, {}}, 1000000, "rate limit"},      // 1 ms after: > 100 Hz
      {{{"knee"}, {0.5}, {}, {}}, 300000000, "position step"},  // 0.4 rad > 0.2
      {{{"hip"}, {0.1}, {}, {}}, 400000000, "unknown joint"},
      {{{"knee"}, {0.1}, {0.0, 1.0}, {}}, 500000000, "lengths differ"},
  };
  for (const Case& k : cases) {
    const auto r = gate.apply(k.command, k.at_ns);
    ASSERT_EQ(r.size(), 1u) << k.reason;
    EXPECT_NE(r[0].reason.find(k.reason), std::string::npos) << r[0].reason;
    EXPECT_DOUBLE_EQ(gate.target("knee")->position_rad, 0.1) << k.reason;
  }
  EXPECT_TRUE(gate.apply({{"knee"}, {0.25}, {}, {}}, 600000000).empty());
  EXPECT_DOUBLE_EQ(gate.target("knee")->position_rad, 0.25);
}

TEST(CommandGate, ExpiredCommandsHoldTheMeasuredPosition) {
  const pd::PlantardConfig c = config();
  pd::CommandGate gate(c);
  gate.hold("knee", 0.7);  // before any command: hold where it is
  EXPECT_TRUE(gate.target("knee")->holding_latched);
  EXPECT_DOUBLE_EQ(gate.target("knee")->position_rad, 0.7);
  EXPECT_TRUE(gate.apply({{"knee"}, {0.8}, {}, {}}, 0).empty());
  gate.expire(40000000);
  EXPECT_TRUE(gate.target("knee")->commanded);
  gate.expire(60000000);  // 50 ms without a command
  EXPECT_FALSE(gate.target("knee")->commanded);
  gate.hold("knee", 0.78);
  EXPECT_DOUBLE_EQ(gate.target("knee")->position_rad, 0.78);
}

// Fuzzing finding (tests/fuzz/fuzz_command_gate.cpp): hold() latched a NaN or infinite position
// as the target, which the daemon would then send to the drive.
TEST(CommandGate, HoldIgnoresANonFinitePosition) {
  const pd::PlantardConfig c = config();
  pd::CommandGate gate(c);
  for (const double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    gate.hold("knee", bad);
    EXPECT_FALSE(gate.target("knee")->holding_latched) << bad;
  }
  gate.hold("knee", 0.7);
  gate.hold("knee", std::nan(""));  // a latched hold stays as it was
  EXPECT_TRUE(gate.target("knee")->holding_latched);
  EXPECT_DOUBLE_EQ(gate.target("knee")->position_rad, 0.7);
  // The step check still applies from the finite hold.
  EXPECT_EQ(gate.apply({{"knee"}, {1.5}, {}, {}}, 0).size(), 1u);
}

TEST(NodeSupervisor, AliveOnHeartbeatLostAfterThreePeriodsRejoins) {
  const pd::PlantardConfig c = config();
  pd::NodeSupervisor s(c);
  EXPECT_FALSE(s.nodes()[0].alive);
  EXPECT_EQ(s.nodes()[0].alarm, "not seen yet");
  ASSERT_NE(s.on_frame(0, heartbeat(3), 1000000000), nullptr);
  EXPECT_TRUE(s.nodes()[0].alive);
  EXPECT_EQ(s.nodes()[0].firmware_version, "1.0.0");
  EXPECT_EQ(s.nodes()[0].alarm, "");
  EXPECT_EQ(s.on_frame(0, heartbeat(4), 1000000000), nullptr);  // not configured
  EXPECT_EQ(s.poll(1000000000 + 300000000), 0);                 // exactly 3 periods: still alive
  EXPECT_EQ(s.poll(1000000000 + 300000001), 1);
  EXPECT_FALSE(s.nodes()[0].alive);
  EXPECT_NE(s.nodes()[0].alarm.find("lost"), std::string::npos);
  s.on_frame(0, heartbeat(3), 2000000000);
  EXPECT_TRUE(s.nodes()[0].alive);
  EXPECT_EQ(s.nodes()[0].losses, 1u);
  EXPECT_EQ(s.nodes()[0].alarm, "");
}

// Fault-injection findings (issue 12, tests/faults): the supervisor used every MotorFeedback that
// decoded, so a frame that arrived late (behind newer ones) rolled the joint state back, a
// duplicate was taken twice and a corrupted frame was dropped without a count; and only
// heartbeats kept a node alive, so at 20 % frame loss three lost heartbeats in a row (0.8 % of
// heartbeats) declared a node lost whose feedback kept coming, and the daemon stopped its
// commands. Each is a regression test here.
TEST(NodeSupervisor, LateDuplicateAndCorruptedFeedbackIsCountedNeverUsed) {
  const pd::PlantardConfig c = config();
  pd::NodeSupervisor s(c);
  s.on_frame(0, heartbeat(3), 1000000);
  pd::NodeStatus& n = s.nodes()[0];
  const auto take = [&](const can::Frame& f) {
    s.on_frame(0, f, 2000000);
    return n.frame_used;
  };
  EXPECT_TRUE(take(feedback(3, 5, 0.5f)));
  EXPECT_TRUE(take(feedback(3, 6, 0.6f)));
  EXPECT_FALSE(take(feedback(3, 6, 0.6f)));  // duplicate
  EXPECT_EQ(n.e2e_repeated, 1u);
  EXPECT_TRUE(take(feedback(3, 8, 0.8f)));   // one lost in between: usable
  EXPECT_FALSE(take(feedback(3, 7, 0.7f)));  // the lost one, late: out of sequence
  EXPECT_EQ(n.e2e_wrong_sequence, 1u);
  EXPECT_NEAR(n.position_rad, 0.8, 1e-4) << "a late frame rolled the position back";
  can::Frame corrupted = feedback(3, 9, 0.9f);
  corrupted.data[4] ^= 0x10;
  EXPECT_FALSE(take(corrupted));
  EXPECT_EQ(n.e2e_crc_errors, 1u);
  EXPECT_NEAR(n.position_rad, 0.8, 1e-4);
}

TEST(NodeSupervisor, ANodeHeardThroughItsFeedbackIsNotLostWithItsHeartbeats) {
  const pd::PlantardConfig c = config();
  pd::NodeSupervisor s(c);
  s.on_frame(0, heartbeat(3), 0);
  // Heartbeats lost for 1 s; the feedback (1 kHz, here every 10 ms) gets through.
  for (int k = 1; k <= 100; ++k) {
    const std::int64_t t = k * 10000000LL;
    s.on_frame(0, feedback(3, static_cast<std::uint8_t>(k % 16), 0.1f), t);
    EXPECT_EQ(s.poll(t), 0) << t;
  }
  EXPECT_TRUE(s.nodes()[0].alive);
  // Silent: lost 3 heartbeat periods after the last frame, not before.
  EXPECT_EQ(s.poll(1000000000 + 300000000), 0);
  EXPECT_EQ(s.poll(1000000000 + 300000001), 1);
  // A node that is not alive becomes alive by its heartbeat only.
  s.on_frame(0, feedback(3, 5, 0.1f), 1400000000);
  s.on_frame(0, feedback(3, 6, 0.1f), 1401000000);
  EXPECT_FALSE(s.nodes()[0].alive);
}

// Issue 12 (vcan.sensor_faults): an IMU board's ImuBoardStatus reached no one; a missing chip
// showed only as its Imu_ topic going silent. Now its fault code and the chips missing from the
// present mask are on the node's health, raised and cleared with the board's own status.
can::Frame imu_board_status(std::uint16_t present_mask, can::ImuBoardStatusFaultCode code,
                            std::uint16_t spi_errors = 0) {
  static can::E2eCounter counter;  // E2E-protected since issue 12: consecutive counters
  can::ImuBoardStatus st{};
  st.alive_counter = counter.next();
  st.supply_voltage_V = 5.0f;
  st.imu_present_mask = present_mask;
  st.fault_code = code;
  st.spi_error_count = spi_errors;
  can::Frame f{};
  EXPECT_TRUE(can::encode(st, f, 33).ok());
  return f;
}

TEST(NodeSupervisor, AnImuBoardsStatusRaisesAndClearsItsFaultAndNamesTheMissingChips) {
  pd::PlantardConfig c = config();
  pd::NodeConfig board;
  board.bus = "leg";
  board.id = 33;
  board.kind = pd::NodeKind::kImuBoard;
  board.foot = "left";
  c.nodes.push_back(board);
  pd::NodeSupervisor s(c);
  pd::NodeStatus& n = s.nodes()[1];
  using Code = can::ImuBoardStatusFaultCode;
  // Before any heartbeat the liveness alarm stays: the status does not hide "not seen yet".
  s.on_frame(0, imu_board_status(0x1FFF & ~(1u << 11), Code::kImuMissing), 1000);
  EXPECT_EQ(n.fault_code, 2u);
  EXPECT_EQ(n.alarm, "not seen yet");
  s.on_frame(0, heartbeat(33), 2000);
  EXPECT_EQ(n.alarm, "");
  n.changed = false;
  s.on_frame(0, imu_board_status(0x1FFF & ~(1u << 11) & ~(1u << 3), Code::kImuMissing), 3000);
  EXPECT_EQ(n.fault_code, 2u);
  EXPECT_EQ(n.alarm, "imu board: imu_missing, not answering: IMU 3,11");
  EXPECT_TRUE(n.changed);
  s.on_frame(0, imu_board_status(0x1FFF, Code::kSpiError, 7), 4000);
  EXPECT_EQ(n.fault_code, 1u);
  EXPECT_EQ(n.alarm, "imu board: spi_error, 7 SPI errors");
  n.changed = false;
  // A code the DBC does not name (a newer board's) is shown by its number.
  s.on_frame(0, imu_board_status(0x1FFF, static_cast<Code>(7)), 4500);
  EXPECT_EQ(n.fault_code, 7u);
  EXPECT_EQ(n.alarm, "imu board: fault 7");
  s.on_frame(0, imu_board_status(0x1FFF, Code::kNone), 5000);
  EXPECT_EQ(n.fault_code, 0u);
  EXPECT_EQ(n.alarm, "");
  EXPECT_TRUE(n.changed);
  // A lost board keeps its liveness alarm whatever a late status frame says.
  EXPECT_EQ(s.poll(5000 + s.timeout_ns() + 1), 1);
  s.on_frame(0, imu_board_status(0x0FFF, Code::kImuMissing), 5000 + s.timeout_ns() + 2);
  EXPECT_EQ(n.alarm.rfind("lost", 0), 0u);
}

// Issue 12, the open point of the fault report: MotorStatus and ImuBoardStatus had no E2E
// protection, so a bit flipped past the CAN CRC would show a wrong fault code on the health
// topic. They now carry a CRC and an alive counter, and the supervisor checks every protected
// message a node sends, as the DBC says (its E2E flag and its transmitter).
can::Frame motor_status(std::uint8_t node, std::uint8_t counter, can::FaultCode code) {
  can::MotorStatus st{};
  st.alive_counter = counter;
  st.fault_code = code;
  st.bus_voltage_V = 48.0f;
  can::Frame f{};
  EXPECT_TRUE(can::encode(st, f, node).ok());
  return f;
}

TEST(NodeSupervisor, TheProtectedMessagesAreThoseTheNodesSendWithAnE2eFlag) {
  for (const auto& m : {can::MotorFeedback::kInfo, can::MotorStatus::kInfo, can::Heartbeat::kInfo,
                        can::ImuQuatA::kInfo, can::ImuQuatB::kInfo, can::ImuQuatC::kInfo,
                        can::ImuRaw::kInfo, can::ImuBoardStatus::kInfo}) {
    EXPECT_TRUE(pd::e2e_protected(m.base_id)) << m.name;
  }
  // Sent by the host (another host tool may send them too), or not protected.
  for (const auto& m :
       {can::NodeControl::kInfo, can::JointCommandGroup::kInfo, can::MotorCommand::kInfo,
        can::TimeSync::kInfo, can::ParamResponse::kInfo, can::BootResponse::kInfo}) {
    EXPECT_FALSE(pd::e2e_protected(m.base_id)) << m.name;
  }
}

TEST(NodeSupervisor, ACorruptedOrRepeatedMotorStatusShowsNoWrongFaultCode) {
  const pd::PlantardConfig c = config();
  pd::NodeSupervisor s(c);
  s.on_frame(0, heartbeat(3), 1000000);
  pd::NodeStatus& n = s.nodes()[0];
  s.on_frame(0, motor_status(3, 4, can::FaultCode::kUndervoltage), 2000000);
  ASSERT_TRUE(n.frame_used);
  EXPECT_EQ(n.fault_code, 4u);
  // Code 4 with bit 12 flipped reads 5 (encoder fault): the CRC refuses it.
  can::Frame flipped = motor_status(3, 5, can::FaultCode::kUndervoltage);
  flipped.data[1] ^= 0x10U;
  can::MotorStatus read_as{};
  flipped.data[0] = can::e2e_crc(static_cast<std::uint16_t>(flipped.id), flipped.data.data(), 8);
  ASSERT_TRUE(can::decode(flipped, read_as).ok());
  ASSERT_EQ(read_as.fault_code, can::FaultCode::kEncoderFault);  // what it would have shown
  flipped.data[0] = motor_status(3, 5, can::FaultCode::kUndervoltage).data[0];  // CRC as sent
  s.on_frame(0, flipped, 2010000);
  EXPECT_FALSE(n.frame_used);
  EXPECT_EQ(n.e2e_crc_errors, 1u);
  EXPECT_EQ(n.fault_code, 4u);
  // A copy of the last one is refused; the next one in sequence is taken.
  s.on_frame(0, motor_status(3, 4, can::FaultCode::kNone), 2020000);
  EXPECT_FALSE(n.frame_used);
  EXPECT_EQ(n.e2e_repeated, 1u);
  EXPECT_EQ(n.fault_code, 4u);
  s.on_frame(0, motor_status(3, 5, can::FaultCode::kNone), 2030000);
  EXPECT_TRUE(n.frame_used);
  EXPECT_EQ(n.fault_code, 0u);
}

// Fault-injection finding (issue 12, vcan.faults at 20 % frame loss): plantard sent a drive's
// enable once per alive episode; lost on the bus (a 1-in-5 chance there), the drive stayed
// disabled for good. Now it is repeated every heartbeat period until the drive leaves
// switch-on-disabled, at most 10 times, and still only in one alive episode.
TEST(EnableRetry, RepeatsALostEnableUntilItTakesOncePerEpisode) {
  pd::EnableRetry r;
  const auto disabled = static_cast<std::uint8_t>(can::State::kSwitchOnDisabled);
  const auto enabled = static_cast<std::uint8_t>(can::State::kOperationEnabled);
  const auto fault = static_cast<std::uint8_t>(can::State::kFault);
  EXPECT_FALSE(r.due(1, false, disabled, 0));  // not alive
  EXPECT_FALSE(r.due(1, true, fault, 0));      // in fault: the operator resets it first
  EXPECT_TRUE(r.due(1, true, disabled, 0));
  EXPECT_FALSE(r.due(1, true, disabled, 50000000));  // lost? not before a heartbeat period
  EXPECT_TRUE(r.due(1, true, disabled, 100000000));
  EXPECT_TRUE(r.sent(1));
  EXPECT_FALSE(r.due(1, true, enabled, 150000000));  // it took
  EXPECT_FALSE(r.due(1, true, disabled, 500000000)) << "re-enabled behind the operator's back";
  // A new alive episode (lost, rejoined): enabled again.
  EXPECT_FALSE(r.sent(2));
  EXPECT_TRUE(r.due(2, true, disabled, 600000000));
  // Never more than kMaxTries per episode.
  pd::EnableRetry deaf;
  int sent = 0;
  for (int k = 0; k < 100; ++k) sent += deaf.due(1, true, disabled, k * 100000000LL);
  EXPECT_EQ(sent, pd::EnableRetry::kMaxTries);
}

// Fault-injection finding (issue 12, vcan.faults' reboot): a drive that reset faster than the
// loss timeout (300 ms) stayed in the alive episode it had, so daemon.enable_on_start left it
// disabled, while one that took longer was lost, rejoined and enabled again. A reboot is now an
// episode of its own, seen in the Heartbeat's uptime going back; the same uptime again, or on,
// is not one.
TEST(NodeSupervisor, AHeartbeatWhoseUptimeWentBackIsARebootAndANewEpisode) {
  const pd::PlantardConfig c = config();
  pd::NodeSupervisor s(c);
  pd::NodeStatus& n = s.nodes()[0];
  s.on_frame(0, heartbeat(3, 15), 1000000000);
  EXPECT_EQ(pd::episode(n), 1u);
  s.on_frame(0, heartbeat(3, 15), 1100000000);
  s.on_frame(0, heartbeat(3, 16), 1200000000);
  EXPECT_EQ(n.reboots, 0u);
  n.changed = false;
  s.on_frame(0, heartbeat(3, 0), 1250000000);  // reset 50 ms ago: never lost
  EXPECT_TRUE(n.alive);
  EXPECT_EQ(n.losses, 0u);
  EXPECT_EQ(n.reboots, 1u);
  EXPECT_TRUE(n.changed);
  EXPECT_EQ(pd::episode(n), 2u);
  // Lost, then back with a fresh uptime: one new episode (the loss), not two.
  EXPECT_EQ(s.poll(1250000000 + s.timeout_ns() + 1), 1);
  s.on_frame(0, heartbeat(3, 0), 3000000000);
  EXPECT_EQ(n.reboots, 1u);
  EXPECT_EQ(pd::episode(n), 3u);
  // The enable policy follows: the drive restarted switch-on-disabled is enabled once more.
  pd::EnableRetry r;
  const auto disabled = static_cast<std::uint8_t>(can::State::kSwitchOnDisabled);
  const auto enabled = static_cast<std::uint8_t>(can::State::kOperationEnabled);
  EXPECT_TRUE(r.due(pd::episode(n), true, disabled, 3000000000));
  EXPECT_FALSE(r.due(pd::episode(n), true, enabled, 3100000000));  // it took
  s.on_frame(0, heartbeat(3, 1), 4000000000);
  EXPECT_FALSE(r.due(pd::episode(n), true, disabled, 4000000000)) << "an operator's disable";
  s.on_frame(0, heartbeat(3, 0), 4100000000);
  EXPECT_TRUE(r.due(pd::episode(n), true, disabled, 4100000000)) << "rebooted: enabled again";
}

// Review finding (issue 12): Heartbeat had no E2E protection, and since a reboot (the uptime
// going back) starts a new alive episode, one corrupted heartbeat could fake a reboot and, with
// daemon.enable_on_start, re-enable a drive an operator had disabled. Its CRC and alive counter
// now guard it; a heartbeat that starts a new counter sequence (a restarted node) still counts.
TEST(NodeSupervisor, ACorruptedOrRepeatedHeartbeatIsRefusedAndFakesNoReboot) {
  const pd::PlantardConfig c = config();
  pd::NodeSupervisor s(c);
  pd::NodeStatus& n = s.nodes()[0];
  s.on_frame(0, heartbeat(3, 100, 4), 1000000000);
  ASSERT_TRUE(n.alive);
  // Uptime bit 6 (signal start bit 17 + 6 = byte 2, bit 7): 100 s would read as 36 s.
  can::Frame corrupted = heartbeat(3, 100, 5);
  corrupted.data[2] ^= 0x80;
  can::Frame recrc = corrupted;
  recrc.data[0] =
      can::e2e_crc(static_cast<std::uint16_t>(recrc.id), recrc.data.data(), recrc.length);
  can::Heartbeat would_read{};
  ASSERT_TRUE(can::decode(recrc, would_read).ok());
  ASSERT_EQ(would_read.uptime_s, 36u) << "the flip must be one that fakes a reboot";
  EXPECT_EQ(s.on_frame(0, corrupted, 1100000000), &n);
  EXPECT_FALSE(n.frame_used);
  EXPECT_EQ(n.e2e_crc_errors, 1u);
  EXPECT_EQ(n.reboots, 0u);
  EXPECT_EQ(n.uptime_s, 100u);
  // The first heartbeat again (counter 4): a duplicate, refused.
  s.on_frame(0, heartbeat(3, 100, 4), 1200000000);
  EXPECT_FALSE(n.frame_used);
  EXPECT_EQ(n.e2e_repeated, 1u);
  // Restarted: counter and uptime start over (0 after 4 is a jump of 12), taken at once.
  s.on_frame(0, heartbeat(3, 0, 0), 1300000000);
  EXPECT_TRUE(n.frame_used);
  EXPECT_EQ(n.reboots, 1u);
  EXPECT_EQ(n.e2e_wrong_sequence, 0u) << "a new heartbeat sequence is no fault";
  EXPECT_EQ(pd::episode(n), 2u);
  // Up 5 s, then restarted again: its new counter happens to be the last one's (a 1-in-16
  // chance at each restart), but not its uptime: a new sequence too, not a duplicate.
  s.on_frame(0, heartbeat(3, 5, 1), 1400000000);
  s.on_frame(0, heartbeat(3, 5, 2), 1500000000);
  s.on_frame(0, heartbeat(3, 0, 2), 1550000000);
  EXPECT_TRUE(n.frame_used);
  EXPECT_EQ(n.reboots, 2u);
  EXPECT_EQ(n.e2e_repeated, 1u);
}

// vcan.faults after finding 11: a node silent for 1.5 s (bus-off) was heard again only at its
// second heartbeat: its counter had gone on 16 times meanwhile, back to the last value, and the
// first was refused as a repeat. A loss is the E2E timeout: what follows is a new sequence.
TEST(NodeSupervisor, ALostNodesFirstHeartbeatStartsANewSequenceWhateverItsCounter) {
  const pd::PlantardConfig c = config();
  pd::NodeSupervisor s(c);
  pd::NodeStatus& n = s.nodes()[0];
  s.on_frame(0, heartbeat(3, 10, 5), 1000000000);
  s.on_frame(0, feedback(3, 7, 0.1f), 1000500000);
  ASSERT_EQ(s.poll(1000500000 + s.timeout_ns() + 1), 1);
  s.on_frame(0, heartbeat(3, 12, 5), 2600000000);
  EXPECT_TRUE(n.frame_used);
  EXPECT_TRUE(n.alive);
  EXPECT_EQ(n.e2e_repeated, 0u);
  s.on_frame(0, feedback(3, 7, 0.2f), 2600500000);
  EXPECT_TRUE(n.frame_used) << "the feedback's sequence starts over as well";
  EXPECT_NEAR(n.position_rad, 0.2, 1e-4);
}

// Soak finding (issue 12): the daemon kept every latency sample, up to ~30 MB an hour of growth.
// The histogram's size is fixed, and its percentiles are the exact ones (nth_element on the
// samples) to the bin.
// ---- the CAN log (Recorder) ----------------------------------------------------------------
// Review finding (issue 12, a soak's log directory): files were rotated on an estimate of 48
// bytes a line, so a 64 MiB setting gave 110 MB files; and a failed write or flush (a full
// disk) was ignored: the frames counted as recorded while the file lacked them, and a failed
// rotation threw out of the control loop.
namespace {

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("plantard_recorder_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

can::TimedFrame log_frame(int k) {
  can::TimedFrame f{};
  f.frame.id = 0x101;
  f.frame.length = 8;
  f.frame.data[0] = static_cast<std::uint8_t>(k);
  f.timestamp_ns = 1700000000LL * 1000000000LL + k * 1000000LL;
  return f;
}

std::size_t lines_in(const std::filesystem::path& file) {
  const can::LogReadResult r = can::read_log_file(file.string());
  EXPECT_TRUE(r.errors.empty()) << file;
  return r.records.size();
}

}  // namespace

TEST(Recorder, RotatesAtTheConfiguredSizeAndKeepsEveryFrame) {
  const auto dir = fresh_dir("rotate");
  constexpr std::uint64_t kRotate = 4096;
  pd::Recorder r(dir, kRotate, "t");
  for (int k = 0; k < 1000; ++k) r.record(log_frame(k), "can0");
  EXPECT_TRUE(r.flush());
  EXPECT_EQ(r.frames(), 1000u);
  EXPECT_EQ(r.frames_unrecorded(), 0u);
  const std::size_t line_bytes = can::format_log_line({log_frame(0), "can0"}).size() + 1;
  ASSERT_GT(r.files().size(), 10u);  // 1000 x ~40 bytes in 4 kB files
  std::size_t lines = 0;
  for (std::size_t i = 0; i < r.files().size(); ++i) {
    const auto bytes = std::filesystem::file_size(r.files()[i]);
    if (i + 1 < r.files().size()) {  // each full file: past the size by less than a line
      EXPECT_GE(bytes, kRotate) << r.files()[i];
      EXPECT_LT(bytes, kRotate + line_bytes) << r.files()[i];
    }
    lines += lines_in(r.files()[i]);
  }
  EXPECT_EQ(lines, 1000u);
  std::filesystem::remove_all(dir);
}

TEST(Recorder, AFullDiskIsCountedAndSaidAndRecordingResumes) {
  const auto dir = fresh_dir("full");
  std::filesystem::create_symlink("/dev/full", dir / "t-0.log");  // every write: ENOSPC
  pd::Recorder r(dir, 1 << 20, "t");
  for (int k = 0; k < 100; ++k) r.record(log_frame(k), "can0");
  EXPECT_FALSE(r.flush());
  EXPECT_TRUE(r.failing());
  EXPECT_NE(r.error().find("No space left"), std::string::npos) << r.error();
  EXPECT_EQ(r.frames(), 0u);
  EXPECT_EQ(r.frames_unrecorded(), 100u);
  // Still full: reopened, failing again, nothing counted twice, no new file piled up.
  for (int k = 100; k < 150; ++k) r.record(log_frame(k), "can0");
  EXPECT_FALSE(r.flush());
  EXPECT_EQ(r.frames_unrecorded(), 150u);
  EXPECT_EQ(r.files().size(), 1u);
  // Space again (the link replaced by a file): the next frames are recorded, appended.
  std::filesystem::remove(dir / "t-0.log");
  EXPECT_FALSE(r.flush());  // reopened, but no frame has reached the file yet
  for (int k = 150; k < 180; ++k) r.record(log_frame(k), "can0");
  EXPECT_TRUE(r.flush());
  EXPECT_FALSE(r.failing());
  EXPECT_EQ(r.frames(), 30u);
  EXPECT_EQ(r.frames_unrecorded(), 150u);
  EXPECT_EQ(lines_in(dir / "t-0.log"), 30u);
  std::filesystem::remove_all(dir);
}

TEST(Recorder, AnUnwritableFirstFileIsRefusedAtStartLaterOnesAreRetried) {
  const auto dir = fresh_dir("open");
  std::filesystem::create_symlink(dir / "missing" / "x.log", dir / "t-0.log");
  EXPECT_THROW(pd::Recorder(dir, 1 << 20, "t"), std::runtime_error);
  std::filesystem::remove(dir / "t-0.log");
  // Rotation into a file that cannot be opened: counted, retried, no exception.
  std::filesystem::create_symlink(dir / "missing" / "x.log", dir / "t-1.log");
  pd::Recorder r(dir, 1, "t");     // rotate after every frame
  r.record(log_frame(0), "can0");  // to t-0; then t-1 fails to open
  EXPECT_TRUE(r.failing());
  r.record(log_frame(1), "can0");
  EXPECT_EQ(r.frames(), 1u);
  EXPECT_EQ(r.frames_unrecorded(), 1u);
  std::filesystem::create_directories(dir / "missing");  // the link now leads somewhere
  EXPECT_FALSE(r.flush());         // t-0 reopened (appended to); no frame has reached a file since
  r.record(log_frame(2), "can0");  // into t-0, then the rotation to t-1 works
  r.record(log_frame(3), "can0");  // into t-1
  EXPECT_TRUE(r.flush());
  EXPECT_FALSE(r.failing());
  EXPECT_EQ(r.frames(), 3u);
  EXPECT_EQ(r.frames_unrecorded(), 1u);
  EXPECT_EQ(lines_in(dir / "t-0.log"), 2u);
  EXPECT_EQ(lines_in(dir / "missing" / "x.log"), 1u);
  std::filesystem::remove_all(dir);
}

TEST(LatencyHistogram, FixedSizePercentilesExactToTheBin) {
  static_assert(sizeof(pd::LatencyHistogram) < 200 * 1024);
  pd::LatencyHistogram h;
  EXPECT_EQ(h.percentile(0.5), 0.0);
  std::vector<double> samples;
  std::uint64_t x = 12345;
  for (int k = 0; k < 200000; ++k) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    const double u = static_cast<double>(x >> 11) * 0x1.0p-53;
    samples.push_back(k % 100 == 0 ? 20000 + 500000 * u : 300 + 2000 * u * u);  // a heavy tail
    h.add(samples.back());
  }
  h.add(-5);  // not a latency
  h.add(std::nan(""));
  EXPECT_EQ(h.count(), samples.size());
  for (const double p : {0.0, 0.5, 0.9, 0.99, 0.999, 1.0}) {
    std::vector<double> v = samples;
    const auto k = static_cast<std::size_t>(std::floor(p * static_cast<double>(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    const double bin_us = v[k] < 10000 ? 1.0 : 100.0;
    EXPECT_LE(h.percentile(p), v[k]) << p;
    EXPECT_GT(h.percentile(p), v[k] - bin_us) << p;
  }
}
