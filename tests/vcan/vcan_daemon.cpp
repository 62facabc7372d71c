// plantard end to end (issue 11), inside the vcan kernel: the simulated robot of
// config/plantard.toml (plantar-sim-motor processes: one per bus, and the victim of check 5
// alone; plantar-sim-imu for the IMU boards, their feet unloaded for 3 s and then carrying 12 N),
// the daemon, and this program as a DDS client on loopback. Checks:
//  1. boot: every node alive and operational on rt/plantar/health;
//  2. a DDS JointCommand moves a simulated joint to the target (rt/plantar/joint_states);
//  3. a command outside the joint's limits is rejected (rt/plantar/command_rejections, and the
//     node's health alarm) and the joint does not move;
//  4. parameters read and written through the daemon (the CLI's path);
//  4b. the IMU stream becomes contact forces on DDS: each foot's SoftFoot estimate over the 12 N
//     hold against the simulated equilibrium (plantar-sim-imu --truth);
//  5. a killed motor-driver process is reported lost within 3 heartbeat periods, the others
//     stay alive; restarted, it rejoins and is operational again; 5b. reset faster than the
//     loss timeout, it is not lost and is enabled again (daemon.enable_on_start);
//  4c. the walking references (BodyState, stance references) become walking plans, sole
//     deformations and, for a foot in the air, touchdown plans;
//  6. an independent subscriber built from the IDL alone (idl_subscriber.c) reads every topic
//     the daemon publishes (joint states, health, rejections, parameter answers, IMUs, contacts,
//     wrenches, walking and impact plans, soles);
//  7. SIGTERM stops the daemon cleanly (exit 0, summary written);
//  8. replaying the recorded log publishes the same joint states and foot contacts as the live
//     run.
// Figures go to the JSON file given as the third argument.
//
//   vcan_daemon BUILD_DIR SOURCE_DIR OUT_JSON [NODES_PER_BUS]
// NODES_PER_BUS keeps only the first nodes of each bus (a smaller robot: User-Mode Linux has one
// slow CPU, see tests/vcan/README.md).
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "plantar/cli/robot_client.hpp"
#include "plantar/dds/dds.hpp"
#include "plantar/plantard/config.hpp"
#include "plantar/simnode/foot_truth.hpp"
#include "plantar/simnode/robot_harness.hpp"
#include "sim_robot_config.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using plantar::cli::JointStateSample;
using plantar::cli::RobotClient;

int g_failures = 0;
void check(bool ok, const std::string& what) {
  std::printf("vcan_daemon: %s: %s\n", ok ? "ok" : "FAILED", what.c_str());
  if (!ok) ++g_failures;
}

using plantar::simnode::spawn;
const auto& replace = plantar::simnode::replace_once;

// The feet's load (plantar-sim-imu --load): unloaded for the daemon's IMU calibration (0.5 s
// settle + 1 s), then 12 N, seed 001's experiment load.
constexpr char kFootLoad[] = "0:0,3:0,4:12,600:12";

// Waits for 2 s of estimates in the 12 N hold, then compares each foot with the simulation.
// Bounds: the estimator recovers the load to within 1 % in the softfoot-table3 experiment (mean
// |e_T| 0.97 %) from the same kind of IMUs; 3 % on the load and tendon, 0.3 N (2.5 % of W) on
// any pad leave room for the firmware's continuous filtering, never for a wrong model.
void check_feet(RobotClient& client, const fs::path& truth_json, std::size_t feet) {
  plantar::simnode::FootTruth truth;
  try {
    truth = plantar::simnode::read_foot_truth(truth_json.string());
  } catch (const std::exception& e) {
    check(false, std::string("feet: ") + e.what());
    return;
  }
  const std::int64_t enough_ns = truth.start_realtime_ns + 7'000'000'000;  // 4 s + 0.7 + 2
  check(client.wait(
            [&] {
              std::size_t done = 0;
              for (const auto* foot : {"left", "right"}) {
                const auto* c = client.latest_contact(foot);
                done += c != nullptr && c->stamp_ns >= enough_ns;
              }
              return done == feet;
            },
            20),
        "feet: 2 s of contact estimates in the 12 N hold");
  std::vector<plantar::simnode::ContactSample> samples;
  for (const auto& c : client.foot_contacts()) {
    samples.push_back({c.foot, c.stamp_ns, c.valid, c.load_N, c.tendon_N, c.force_N});
  }
  plantar::simnode::compare_holds(truth, samples);
  for (const auto& h : truth.holds) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "feet: %s at %.1f N: %d of %d estimates valid, load %.3f N, tendon %.3f N "
                  "(simulated %.3f), largest pad error %.3f N",
                  h.foot.c_str(), h.load_N, h.valid, h.samples, h.load_est_N, h.tendon_est_N,
                  h.tendon_N, h.max_pad_error_N);
    check(h.samples >= 40 && h.valid == h.samples &&
              std::abs(h.load_est_N - h.load_N) <= 0.03 * h.load_N &&
              std::abs(h.tendon_est_N - h.tendon_N) <= 0.03 * h.tendon_N &&
              h.max_pad_error_N <= 0.3,
          line);
  }
}

// Every live foot contact (before the replay) comes back from the replay, bit for bit: the
// estimator runs on the frames' times, so the log holds all it needs.
void check_replayed_contacts(const std::deque<plantar::cli::FootContactView>& live,
                             const std::deque<plantar::cli::FootContactView>& replayed) {
  std::map<std::pair<std::string, std::int64_t>, const plantar::cli::FootContactView*> by_stamp;
  for (const auto& c : replayed) by_stamp[{c.foot, c.stamp_ns}] = &c;
  std::size_t matched = 0, differing = 0;
  for (const auto& c : live) {
    const auto it = by_stamp.find({c.foot, c.stamp_ns});
    if (it == by_stamp.end()) continue;
    ++matched;
    if (it->second->load_N != c.load_N || it->second->force_N != c.force_N ||
        it->second->valid != c.valid) {
      ++differing;
    }
  }
  const double pct =
      live.empty() ? 0 : 100.0 * static_cast<double>(matched) / static_cast<double>(live.size());
  check(live.size() >= 20 && pct >= 99.0 && differing == 0,
        "replay: " + std::to_string(matched) + " of " + std::to_string(live.size()) +
            " live foot contacts re-published (" + std::to_string(pct) + " %), " +
            std::to_string(differing) + " differ");
}

// What the daemon published for the walking references of step 4c.
struct WalkingAnswers {
  std::uint64_t double_support_plans = 0, single_support_plans = 0;
  std::uint64_t left_soles = 0, right_soles = 0, left_impact_plans = 0, right_impact_plans = 0;
};

WalkingAnswers walk_and_plan(RobotClient& client) {
  client.watch_plans();
  client.watch_sole("left");
  client.watch_sole("right");
  constexpr double kHalfWeight_N = 0.5 * 39.0 * 9.81;  // config/sole.toml [walk] body mass
  const auto publish = [&](bool right_swings) {
    const double half[3] = {0.0, 0.0, kHalfWeight_N}, all[3] = {0.0, 0.0, 2 * kHalfWeight_N};
    const double none[3] = {0.0, 0.0, 0.0};
    client.stance_reference("left", true, right_swings ? all : half, 0.0, 0.095, 0.0, 0.095);
    client.stance_reference("right", !right_swings, right_swings ? none : half, 0.0, -0.095, 0.0,
                            -0.095);
    const double com[3] = {0.0, right_swings ? 0.15 : 0.0, 0.9};
    const double quat[4] = {1.0, 0.0, 0.0, 0.0}, zero[3] = {0.0, 0.0, 0.0};
    client.body_state(com, quat, zero, zero);
  };
  std::map<std::string, std::int64_t> last_sole;
  WalkingAnswers a;
  const auto phase = [&](bool right_swings, std::uint64_t& plans) {
    const std::uint64_t plans_before = client.walking_plan().count;
    Clock::time_point last_sent{};
    client.wait(
        [&] {
          if (Clock::now() - last_sent >= std::chrono::milliseconds(50)) {
            publish(right_swings);
            last_sent = Clock::now();
          }
          for (const auto& [foot, sole] : client.soles()) {
            if (sole.stamp_ns == last_sole[foot]) continue;
            last_sole[foot] = sole.stamp_ns;
            ++(foot == "left" ? a.left_soles : a.right_soles);
          }
          return false;
        },
        1.0);
    plans = client.walking_plan().count - plans_before;
  };
  phase(false, a.double_support_plans);
  phase(true, a.single_support_plans);
  const auto& impacts = client.impact_plans();
  if (impacts.count("left")) a.left_impact_plans = impacts.at("left").count;
  if (impacts.count("right")) a.right_impact_plans = impacts.at("right").count;
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 && argc != 5) {
    std::fprintf(stderr, "usage: vcan_daemon BUILD_DIR SOURCE_DIR OUT_JSON [NODES_PER_BUS]\n");
    return 2;
  }
  const fs::path build = fs::absolute(argv[1]), source = fs::absolute(argv[2]),
                 out_json = fs::absolute(argv[3]);
  // A fresh directory each run (inside User-Mode Linux the pid repeats from boot to boot).
  std::string tmp_template = (fs::temp_directory_path() / "plantar_vcan_daemon_XXXXXX").string();
  if (mkdtemp(tmp_template.data()) == nullptr) {
    std::perror("vcan_daemon: mkdtemp");
    return 2;
  }
  const fs::path tmp = tmp_template;
  // The robot's configuration, with the daemon enabling the drives and logging under tmp.
  std::ifstream in(source / "config/plantard.toml");
  std::stringstream text;
  text << in.rdbuf();
  // The IDL-only subscriber reads all 50 topics: at the robot's rates (IMUs 100 Hz, feet 100 Hz)
  // that is ~4 600 samples/s, two system calls each, which one User-Mode Linux CPU cannot carry
  // next to the boards. Lower rates here; what is checked does not depend on them.
  std::string text_for_uml =
      replace(text.str(), "enable_on_start = false", "enable_on_start = true");
  text_for_uml = replace(text_for_uml, "imu_publish_hz = 100", "imu_publish_hz = 10");
  text_for_uml = replace(text_for_uml, "\nrate_hz = 100", "\nrate_hz = 25");
  // One IMU board (the left foot's) with the motor boards: its 1 500 frames/s are what one UML
  // CPU has left (./plantar demo runs both feet, without the IDL subscriber and the victim).
  text_for_uml =
      replace(text_for_uml,
              "[[node]]\nbus = \"feet\"\nid = 34\ntype = \"imu_board\"\nfoot = \"right\"\n", "");
  const std::string cfg = plantar::simnode::config_for_run(text_for_uml, source, tmp / "log",
                                                           argc == 5 ? std::atoi(argv[4]) : 0);
  std::ofstream(tmp / "plantard.toml") << cfg;
  const auto config = plantar::plantard::load_config(tmp / "plantard.toml", true);
  using plantar::plantard::NodeKind;
  const plantar::plantard::NodeConfig* last_motor = nullptr;
  std::vector<const plantar::plantard::NodeConfig*> imu_boards;
  for (const auto& n : config.nodes) {
    if (n.kind == NodeKind::kMotorDriver) last_motor = &n;
    if (n.kind == NodeKind::kImuBoard) imu_boards.push_back(&n);
  }
  const plantar::plantard::NodeConfig& victim = *last_motor;
  const std::string joint = config.nodes.front().joint;  // commanded; its limits hold 0.3 rad
  plantar::dds::use_config_unless_set((source / "config/cyclonedds-loopback.xml").string());

  const std::string sim = (build / "sim/nodes/plantar-sim-motor").string();
  const pid_t daemon = spawn(
      {(build / "host/plantard/plantard").string(), "--config", (tmp / "plantard.toml").string(),
       "--sim", "--summary", (tmp / "summary.json").string()},
      (tmp / "plantard.log").string());
  // The boards power up once the daemon is up (it reports every configured node, "not seen
  // yet"): a daemon starting among running boards would steal their CPU in User-Mode Linux
  // at the moment the drives wait for their first commands.
  RobotClient client;
  const int nodes = static_cast<int>(config.nodes.size());
  check(client.wait([&] { return static_cast<int>(client.nodes().size()) == nodes; }, 20),
        "the daemon reports all " + std::to_string(nodes) + " configured nodes");
  // 6. The independent subscriber (tests/vcan/idl_subscriber.c) listens from the start.
  const fs::path idl_json = tmp / "idl_subscriber.json";
  const pid_t idl_subscriber =
      spawn({(build / "tests/vcan/idl_subscriber").string(), idl_json.string()},
            (tmp / "idl_subscriber.log").string());
  // One process per bus for the other boards (processes are expensive in User-Mode Linux), and
  // one for the victim alone, so that killing it takes exactly one board off the bus.
  std::map<int, pid_t> motors;  // by the first node id of the process
  const auto start_motors = [&](const std::string& bus, const std::vector<int>& ids) {
    std::string list;
    for (const int id : ids) list += (list.empty() ? "" : ",") + std::to_string(id);
    motors[ids.front()] =
        spawn({sim, "--bus", config.bus(bus)->interface, "--node", list, "--flash-dir",
               (tmp / "flash").string(), "--factory-image", "--command-timeout", "1.0"},
              (tmp / "sim.log").string());
  };
  std::map<std::string, std::vector<int>> others;
  for (const auto& n : config.nodes) {
    if (n.kind == NodeKind::kMotorDriver && n.id != victim.id) others[n.bus].push_back(n.id);
  }
  for (const auto& [bus, ids] : others) start_motors(bus, ids);
  start_motors(victim.bus, {victim.id});
  // The IMU boards, in one process; their feet hang unloaded while the daemon calibrates.
  std::string imu_ids;
  for (const auto* n : imu_boards) {
    imu_ids += (imu_ids.empty() ? "" : ",") + std::to_string(n->id);
    client.watch_foot(n->foot);
  }
  const fs::path truth_json = tmp / "feet_truth.json";
  const pid_t imus = imu_boards.empty()
                         ? -1
                         : spawn({(build / "sim/nodes/plantar-sim-imu").string(), "--bus",
                                  config.bus(imu_boards.front()->bus)->interface, "--node", imu_ids,
                                  "--load", kFootLoad, "--truth", truth_json.string()},
                                 (tmp / "sim_imu.log").string());
  const auto operational = [&] { return client.operational(); };
  const auto t0 = Clock::now();
  const bool booted = client.wait([&] { return operational() == nodes; }, 30);
  check(booted, "boot: " + std::to_string(operational()) + " of " + std::to_string(nodes) +
                    " nodes operational");
  const double boot_s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (g_failures != 0) {
    // Nothing below means anything without a booted robot: show why and stop.
    std::system(("tail -20 " + (tmp / "plantard.log").string()).c_str());
    kill(daemon, SIGTERM);
    for (auto& [id, pid] : motors) kill(pid, SIGTERM);
    if (imus > 0) kill(imus, SIGTERM);
    while (wait(nullptr) > 0) {
    }
    std::printf("vcan_daemon: FAIL (logs kept in %s)\n", tmp.c_str());
    return 1;
  }

  // 2. A joint command moves the joint.
  const auto move = [&](double target, double seconds) {
    Clock::time_point last_sent{};
    return client.wait(
        [&] {
          if (Clock::now() - last_sent >= std::chrono::milliseconds(20)) {  // a 50 Hz planner
            client.command({joint}, {target});
            last_sent = Clock::now();
          }
          return std::fabs(client.position(joint) - target) < 0.01;
        },
        seconds);
  };
  const bool moved = move(0.3, 10);
  check(moved, joint + " commanded to 0.3 rad, at " + std::to_string(client.position(joint)));

  // 3. Outside the limits (3 rad is beyond every joint's): rejected, reported, the joint stays.
  client.rejections().clear();
  client.command({joint}, {3.0});
  const bool reported = client.wait([&] { return !client.rejections().empty(); }, 3);
  check(reported && client.rejections().front().find("outside") != std::string::npos,
        "out-of-limit command rejected: " +
            (reported ? client.rejections().front() : std::string("nothing")));
  check(client.wait(
            [&] {
              const auto key = std::make_pair(config.nodes.front().bus,
                                              static_cast<int>(config.nodes.front().id));
              return client.nodes().count(key) &&
                     client.nodes().at(key).alarm.find("command rejected") == 0;
            },
            3),
        joint + "'s health alarm reports the rejection");
  client.wait([] { return false; }, 0.5);
  check(std::fabs(client.position(joint) - 0.3) < 0.02, joint + " stayed at 0.3 rad");

  // 4. Parameters through the daemon (plantar-cli param): the boards run with a 1 s command
  // timeout (parameter 0x2204, f32), a write while the drive is enabled is refused as busy, and
  // a node that does not exist gets no CAN request at all.
  const auto& first = config.nodes.front();
  const auto timeout_param = client.param(first.bus, first.id, 0x2204, 0, false, 0, 0, 3.0);
  float timeout_s = 0;
  if (timeout_param) std::memcpy(&timeout_s, &timeout_param->value_raw, sizeof timeout_s);
  check(
      timeout_param && timeout_param->result == 0 && timeout_param->value_type == 2 &&
          timeout_s == 1.0f,
      "param get 0x2204 (command_timeout_s): " +
          (timeout_param ? timeout_param->reason + " " + std::to_string(timeout_s) : "no answer"));
  std::uint32_t half_second = 0;
  const float half = 0.5f;
  std::memcpy(&half_second, &half, sizeof half_second);
  const auto busy = client.param(first.bus, first.id, 0x2204, 0, true, 2, half_second, 3.0);
  check(busy && busy->result == 5,
        "param set while enabled: " + (busy ? busy->reason : std::string("no answer")));
  const auto nobody = client.param(first.bus, 63, 0x2204, 0, false, 0, 0, 3.0);
  check(nobody && nobody->result == 255,
        "param get on node 63: " + (nobody ? nobody->reason : std::string("no answer")));

  // 4b. The feet: every estimate over the 12 N hold valid and close to the simulated equilibrium.
  if (!imu_boards.empty()) check_feet(client, truth_json, imu_boards.size());

  // 4c. The walking stack's references: a trunk at rest at 20 Hz (BodyState) and both feet's
  // stance references, 1 s in double support, then 1 s with the right foot in the air. The
  // daemon answers with walking plans, each stance foot's sole deformation, and touchdown plans
  // for the foot in the air (the demo's scenario, shorter).
  const WalkingAnswers walking = walk_and_plan(client);
  check(walking.double_support_plans > 0 && walking.single_support_plans > 0 &&
            walking.left_soles > 0 && walking.right_soles > 0 && walking.right_impact_plans > 0 &&
            walking.left_impact_plans == 0,
        "walking references answered: " + std::to_string(walking.double_support_plans) + " + " +
            std::to_string(walking.single_support_plans) + " walking plans (double, single " +
            "support), sole estimates " + std::to_string(walking.left_soles) + " left, " +
            std::to_string(walking.right_soles) + " right, impact plans " +
            std::to_string(walking.right_impact_plans) + " right, " +
            std::to_string(walking.left_impact_plans) + " left (in stance)");

  // 5. Kill the last motor driver: lost within 3 heartbeat periods, the others stay.
  // The daemon's report time (the health sample's stamp) against the kill, both realtime: what
  // the daemon decided, without the DDS transit and this client's polling (User-Mode Linux adds
  // tens of ms of those on a loaded machine).
  std::int64_t lost_stamp_ns = 0;
  client.on_health = [&](const plantar::cli::NodeView& h) {
    if (h.node_id == victim.id && !h.alive && lost_stamp_ns == 0) lost_stamp_ns = h.stamp_ns;
  };
  const std::int64_t killed_realtime_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                              std::chrono::system_clock::now().time_since_epoch())
                                              .count();
  kill(motors[victim.id], SIGKILL);
  waitpid(motors[victim.id], nullptr, 0);
  check(client.wait([&] { return lost_stamp_ns != 0; }, 3),
        "node " + std::to_string(victim.id) + " (" + victim.joint + ") killed, reported lost");
  const double detect_ms = static_cast<double>(lost_stamp_ns - killed_realtime_ns) / 1e6;
  // Lost 3 heartbeat periods after the last heartbeat, so at most 300 ms after the kill, plus
  // the daemon's tick (1 ms) and a 20 ms allowance for a User-Mode Linux stall.
  check(detect_ms > 0 && detect_ms <= 3 * 100 + 20,
        "lost after " + std::to_string(detect_ms) + " ms (3 heartbeats: 300 ms)");
  client.wait([] { return false; }, 1.0);
  check(operational() == nodes - 1, std::to_string(operational()) + " nodes still operational");
  start_motors(victim.bus, {victim.id});
  check(client.wait([&] { return operational() == nodes; }, 15),
        "restarted, it rejoined and is operational");

  // 5b. A reset faster than the loss timeout (the board's SIGUSR2: power off and on): not lost,
  // seen in its Heartbeat's uptime going back, and enabled again as at its first start
  // (daemon.enable_on_start, supervisor.hpp's episodes) - with no request from this client.
  // Once its uptime is past 0 s, so that the restart shows in it. Its switch-on-disabled state
  // lasts ~10 ms, which the health topic (KEEP_LAST 1) may replace before this client takes it:
  // that the reset happened is the daemon's count (node_reboots, checked at step 7).
  client.wait([] { return false; }, 1.5);
  bool lost_in_reboot = false;
  client.on_health = [&](const plantar::cli::NodeView& h) {
    if (h.node_id == victim.id && h.bus == victim.bus) lost_in_reboot = lost_in_reboot || !h.alive;
  };
  kill(motors[victim.id], SIGUSR2);
  client.wait([] { return false; }, 1.0);
  check(client.wait([&] { return operational() == nodes; }, 5) && !lost_in_reboot,
        "node " + std::to_string(victim.id) + " reset (SIGUSR2): operational again, " +
            (lost_in_reboot ? "but it was declared lost" : "never declared lost"));
  client.on_health = nullptr;

  // 6. What the IDL-only subscriber read: every topic the daemon published here. One more
  // rejection first, now that discovery has certainly matched it (a slow UML may not have when
  // the first one went out).
  client.command({joint}, {3.0});
  client.wait([] { return false; }, 1.0);
  kill(idl_subscriber, SIGTERM);
  int idl_status = 0;
  waitpid(idl_subscriber, &idl_status, 0);
  std::ifstream idl_in(idl_json);
  std::stringstream idl_text;
  idl_text << idl_in.rdbuf();
  const std::string idl = idl_text.str();
  const auto samples_of = [&](const std::string& topic) {
    const auto at = idl.find("\"" + topic + "\": {\"samples\": ");
    return at == std::string::npos ? -1L : std::atol(idl.c_str() + at + topic.size() + 16);
  };
  std::vector<std::string> topics = {
      "rt/plantar/joint_states",       "rt/plantar/health",
      "rt/plantar/command_rejections", "rt/plantar/param_response",
      "rt/plantar/walking_plan",       "rt/plantar/left_foot/sole",
      "rt/plantar/right_foot/sole",    "rt/plantar/right_foot/impact_plan"};
  for (const auto* n : imu_boards) {
    const std::string foot = "rt/plantar/" + n->foot + "_foot/";
    topics.push_back(foot + "contact");
    for (int k = 0; k < 13; ++k)
      topics.push_back(foot + (k < 10 ? "imu_0" : "imu_") + std::to_string(k));
    for (const char* pad : {"heel", "phalanx_3", "metacarpus", "toe_tip"}) {
      topics.push_back(foot + pad + "/wrench");
    }
  }
  std::string silent;
  for (const std::string& t : topics) {
    if (samples_of(t) <= 0) silent += " " + t;
  }
  const int joints = static_cast<int>(nodes - imu_boards.size());
  check(WIFEXITED(idl_status) && WEXITSTATUS(idl_status) == 0 && silent.empty() &&
            idl.find("\"joints\": " + std::to_string(joints)) != std::string::npos,
        "IDL-only subscriber read all " + std::to_string(topics.size()) +
            " topics checked (joint_states " +
            std::to_string(samples_of("rt/plantar/joint_states")) + " with " +
            std::to_string(joints) + " joints)" + (silent.empty() ? "" : "; nothing on" + silent));

  // 7. SIGTERM.
  kill(daemon, SIGTERM);
  int status = 0;
  waitpid(daemon, &status, 0);
  check(WIFEXITED(status) && WEXITSTATUS(status) == 0, "daemon stopped on SIGTERM with exit 0");
  check(fs::exists(tmp / "summary.json"), "summary written");
  const std::string summary_json = plantar::vcan::read_text(tmp / "summary.json");
  check(summary_json.find("\"node_reboots\": 1,") != std::string::npos,
        "the daemon counted the reset of step 5b (node_reboots 1)");
  client.wait([] { return false; }, 0.3);
  const std::deque<JointStateSample> live = client.joint_states();
  const std::deque<plantar::cli::FootContactView> live_contacts = client.foot_contacts();
  for (auto& [id, pid] : motors) {
    kill(pid, SIGTERM);
    waitpid(pid, nullptr, 0);
  }
  if (imus > 0) {
    kill(imus, SIGTERM);
    waitpid(imus, nullptr, 0);
  }

  // 8. Replay the log: the same joint states.
  fs::path log_file;
  for (const auto& e : fs::directory_iterator(tmp / "log")) log_file = e.path();
  client.joint_states().clear();
  client.foot_contacts().clear();
  const pid_t replay = spawn(
      {(build / "host/plantard/plantard").string(), "--config", (tmp / "plantard.toml").string(),
       "--sim", "--replay", log_file.string(), "--replay-speed", "0.5"},
      (tmp / "replay.log").string());
  int replay_status = 0;
  while (waitpid(replay, &replay_status, WNOHANG) == 0) client.wait([] { return false; }, 0.05);
  client.wait([] { return false; }, 0.5);
  std::map<std::int64_t, const JointStateSample*> replayed;
  for (const JointStateSample& s : client.joint_states()) replayed[s.stamp_ns] = &s;
  // The replay runs at half speed: it publishes every completed cycle (live: one per burst),
  // and a best-effort reader in User-Mode Linux loses samples at full speed.
  // Compared up to the kill: from there on which cycles complete depends on when the daemon's
  // tick declared the node lost, and tick times are not in the log (the replay's ticks fall on
  // the frames' clock). Before it, every live sample must come back bit for bit.
  std::size_t compared = 0, matched = 0, differing = 0;
  for (const JointStateSample& s : live) {
    if (s.stamp_ns >= killed_realtime_ns) continue;
    // A sample with a joint unknown (NaN) comes from a cycle around a node reported lost, and
    // when that happens also depends on the tick (a stall on a loaded machine can do it).
    if (std::any_of(s.position_rad.begin(), s.position_rad.end(),
                    [](double p) { return std::isnan(p); })) {
      continue;
    }
    ++compared;
    const auto it = replayed.find(s.stamp_ns);
    if (it == replayed.end()) continue;
    ++matched;
    for (std::size_t k = 0; k < s.position_rad.size(); ++k) {
      const double a = s.position_rad[k], b = it->second->position_rad[k];
      if (!(a == b || (std::isnan(a) && std::isnan(b)))) {
        ++differing;
        break;
      }
    }
  }
  const double match_pct =
      compared == 0 ? 0 : 100.0 * static_cast<double>(matched) / static_cast<double>(compared);
  check(WIFEXITED(replay_status) && WEXITSTATUS(replay_status) == 0, "replay ran to the end");
  check(compared >= 20 && match_pct >= 99.0 && differing == 0,
        "replay: " + std::to_string(matched) + " of " + std::to_string(compared) +
            " live joint states before the kill re-published (" + std::to_string(match_pct) +
            " %), " + std::to_string(differing) + " differ");

  if (!imu_boards.empty()) check_replayed_contacts(live_contacts, client.foot_contacts());

  std::ofstream(out_json) << "{\"boot_s\": " << boot_s << ", \"node_loss_detect_ms\": " << detect_ms
                          << ", \"replay_match_pct\": " << match_pct
                          << ", \"daemon\": " << (summary_json.empty() ? "{}" : summary_json)
                          << "}\n";
  std::printf("vcan_daemon: daemon summary: %s\n", summary_json.c_str());
  if (g_failures != 0) {
    std::printf("--- plantard log (tail):\n");
    std::system(("tail -30 " + (tmp / "plantard.log").string()).c_str());
  }
  if (g_failures == 0) fs::remove_all(tmp);
  std::printf("vcan_daemon: %s\n",
              g_failures == 0 ? "PASS" : ("FAIL (logs kept in " + tmp.string() + ")").c_str());
  return g_failures == 0 ? 0 : 1;
}
