// plantar-demo: the README's main job, run inside a kernel with vcan (./plantar demo puts it in
// User-Mode Linux). It starts plantard on the robot's configuration and the simulated robot
// (plantar-sim-robot), then plays a short scenario as a DDS client on loopback - enable every
// drive, stand (all joints to their stand posture), move every joint on a slow sine - while the
// simulated feet hang unloaded (the daemon calibrates their IMUs), then carry 6 N and 12 N
// (kFootLoad) - printing the live rates and foot loads each second; it stops the daemon
// (SIGTERM) and the robot, and writes
//   OUT/summary.json   nodes_operational, frames_lost, latency_us_median, latency_us_p99,
//                      duration_s (the daemon's), tracking and sample-rate figures
//   OUT/joints.csv     per sample: time, each joint's target and position
//   OUT/joints.png     the same as a plot (python3 + matplotlib, when present)
//   OUT/feet.csv       every SoftFoot estimate (load, tendon, heel and metacarpus forces)
//   OUT/feet.png       the estimates against the simulated loads; summary.json "feet": each
//                      held load, estimated against the simulated equilibrium
//   OUT/can/*.log      every CAN frame (candump -l), OUT/*.log the processes' logs
//
//   plantar-demo --build DIR --source DIR --out DIR [--per-bus N] [--move-s S] [--nice N]
//                [--realtime P]
// --per-bus keeps the first N boards of each bus (default 2: User-Mode Linux has one slow CPU,
// tests/vcan/README.md; 0 keeps the whole robot). --nice N runs plantard's loop at nice N
// (default -10; 0: as started): the boards share its one CPU here, and the loop should get that
// CPU first when a frame comes in, yet leave the boards theirs. --realtime P runs the loop at
// SCHED_FIFO P instead, as the systemd unit does on the NUC; in User-Mode Linux the boards then
// starve, as they do at nice -20 (tests/vcan/README.md, "The floor").
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "plantar/cli/robot_client.hpp"
#include "plantar/dds/dds.hpp"
#include "plantar/plantard/config.hpp"
#include "plantar/simnode/foot_truth.hpp"
#include "plantar/simnode/robot_harness.hpp"

namespace {

namespace fs = std::filesystem;

// The load on each simulated foot over time (plantar-sim-imu --load): in the air for the IMU
// calibration, then 6 N, then 12 N (seed 001's experiment load).
constexpr char kFootLoad[] = "0:0,4:0,5:6,8:6,9:12,600:12";
using Clock = std::chrono::steady_clock;

struct Options {
  fs::path build, source, out;
  int per_bus = 2;
  double move_s = 8.0;
  int realtime = 0;  // plantard's --realtime (SCHED_FIFO of its loop, as the systemd unit can)
  int nice = -10;    // plantard's --nice (its loop's nice value; 0: as started)
};

[[noreturn]] void usage(const std::string& error) {
  std::cerr << "plantar-demo: " << error << "\n"
            << "usage: plantar-demo --build DIR --source DIR --out DIR [--per-bus N] "
               "[--move-s S] [--nice N] [--realtime P]\n";
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; i += 2) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage(a + " needs a value");
    const std::string v = argv[i + 1];
    if (a == "--build")
      o.build = fs::absolute(v);
    else if (a == "--source")
      o.source = fs::absolute(v);
    else if (a == "--out")
      o.out = fs::absolute(v);
    else if (a == "--per-bus")
      o.per_bus = std::atoi(v.c_str());
    else if (a == "--move-s")
      o.move_s = std::atof(v.c_str());
    else if (a == "--realtime")
      o.realtime = std::atoi(v.c_str());
    else if (a == "--nice")
      o.nice = std::atoi(v.c_str());
    else
      usage("unknown option " + a);
  }
  if (o.build.empty() || o.source.empty() || o.out.empty()) usage("--build, --source, --out");
  if (o.per_bus < 0 || !(o.move_s > 0 && o.move_s <= 600)) usage("bad --per-bus or --move-s");
  if (o.realtime < 0 || o.realtime > 99) usage("--realtime must be 1..99 (0: off)");
  if (o.nice < -20 || o.nice > 19) usage("--nice must be -20..19 (0: as started)");
  return o;
}

// The robot's configuration with this run's paths, cut to `per_bus` boards per bus.
fs::path write_config(const Options& o) {
  std::ifstream in(o.source / "config/plantard.toml");
  if (!in) usage("no " + (o.source / "config/plantard.toml").string());
  std::stringstream text;
  text << in.rdbuf();
  const std::string cfg =
      plantar::simnode::config_for_run(text.str(), o.source, o.out / "can", o.per_bus);
  const fs::path path = o.out / "plantard.toml";
  std::ofstream(path) << cfg;
  return path;
}

// A joint's stand posture: 0 rad, or the nearest point 0.25 rad inside its limits.
double stand_rad(const plantar::plantard::NodeConfig& n) {
  return std::clamp(0.0, n.limits.position_min_rad + 0.25, n.limits.position_max_rad - 0.25);
}

struct Scenario {
  plantar::cli::RobotClient& client;
  std::vector<const plantar::plantard::NodeConfig*> joints;
  std::ofstream csv;
  Clock::time_point t0 = Clock::now();
  double sum_sq_error = 0;
  std::size_t error_samples = 0;

  // Sends `target(t)` at 50 Hz for `seconds`, logging and printing live rates each second.
  void run(const std::string& phase, double seconds,
           const std::function<double(const plantar::plantard::NodeConfig&, double)>& target) {
    const auto start = Clock::now();
    auto next_send = start, next_print = start + std::chrono::seconds(1);
    std::uint64_t states_at_print = client.samples("joint_states");
    std::uint64_t contacts_at_print = client.samples("foot_contacts");
    while (Clock::now() - start < std::chrono::duration<double>(seconds)) {
      client.pump();
      note_plan();
      const auto now = Clock::now();
      const double t = std::chrono::duration<double>(now - start).count();
      if (now >= next_send) {
        send(phase, t, target);
        next_send += std::chrono::milliseconds(20);
      }
      if (now >= next_print) {
        const std::uint64_t states = client.samples("joint_states");
        const std::uint64_t contacts = client.samples("foot_contacts");
        std::printf(
            "plantar-demo: %-6s t=%5.1f s  joint_states %4llu /s  foot_contacts %4llu /s  "
            "operational %d/%zu%s\n",
            phase.c_str(), std::chrono::duration<double>(now - t0).count(),
            static_cast<unsigned long long>(states - states_at_print),
            static_cast<unsigned long long>(contacts - contacts_at_print), client.operational(),
            client.nodes().size(), feet_line().c_str());
        contacts_at_print = contacts;
        std::fflush(stdout);
        states_at_print = states;
        next_print += std::chrono::seconds(1);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  // "  left 11.9 N  right 12.1 N" (the latest estimates' loads), or why not valid.
  std::string feet_line() const {
    std::string line;
    for (const char* foot : {"left", "right"}) {
      const plantar::cli::FootContactView* c = client.latest_contact(foot);
      if (c == nullptr) continue;
      char item[96];
      if (c->valid) {
        std::snprintf(item, sizeof item, "  %s %.1f N", foot, c->load_N);
      } else {
        std::snprintf(item, sizeof item, "  %s (%s)", foot, c->reason.c_str());
      }
      line += item;
    }
    return line;
  }

  void send(const std::string& phase, double t,
            const std::function<double(const plantar::plantard::NodeConfig&, double)>& target) {
    std::vector<std::string> names;
    std::vector<double> targets;
    csv << std::chrono::duration<double>(Clock::now() - t0).count() << "," << phase;
    for (const auto* j : joints) {
      names.push_back(j->joint);
      targets.push_back(target(*j, t));
      const double p = client.position(j->joint);
      csv << "," << targets.back() << "," << p;
      if (phase == "move" && std::isfinite(p)) {
        sum_sq_error += (p - targets.back()) * (p - targets.back());
        ++error_samples;
      }
    }
    csv << "\n";
    client.command(names, targets);
    const bool right_swings = phase == "move" && t >= kSwingStart_s && t < kSwingEnd_s;
    stand_on_soles(right_swings);
    publish_body(right_swings);
  }

  // The right foot lifts for a second in the move phase: the walking MPC then plans on the left
  // foot alone and the impact MPC plans the right foot's touchdown.
  static constexpr double kSwingStart_s = 2.0, kSwingEnd_s = 3.0;

  // The trunk at rest at gait.toml's COM height (0.9 m), over the feet's midpoint, or over the
  // left foot (y = step_width / 2 = 0.15 m) while the right one is in the air.
  void publish_body(bool right_swings) {
    const double com[3] = {0.0, right_swings ? 0.15 : 0.0, 0.9};
    const double quat[4] = {1.0, 0.0, 0.0, 0.0}, zero[3] = {0.0, 0.0, 0.0};
    client.body_state(com, quat, zero, zero);
  }

  // The walking MPC's plans, sampled after each pump, by support phase.
  struct SupportStats {
    double left_N = 0, right_N = 0;
    std::size_t plans = 0, optimal = 0;
  };
  SupportStats double_support, single_support;
  std::uint64_t plans_seen = 0;
  void note_plan() {
    const plantar::cli::WalkingPlanView& p = client.walking_plan();
    if (p.count == plans_seen) return;
    plans_seen = p.count;
    SupportStats& s = p.right_stance ? double_support : single_support;
    s.left_N += p.left_force_z_N;
    s.right_N += p.right_force_z_N;
    ++s.plans;
    s.optimal += p.status == 0;
  }

  // Standing in double support: each sole carries half of the sole model's robot weight, the
  // ZMP under its centre (feet 0.19 m apart); the daemon's sole estimator answers with the foot
  // pose and ankle reference.
  void stand_on_soles(bool right_swings) {
    constexpr double kHalfWeight_N = 0.5 * 39.0 * 9.81;  // config/sole.toml [walk] body mass
    const double half[3] = {0.0, 0.0, kHalfWeight_N}, all[3] = {0.0, 0.0, 2 * kHalfWeight_N};
    const double none[3] = {0.0, 0.0, 0.0};
    client.stance_reference("left", true, right_swings ? all : half, 0.0, 0.095, 0.0, 0.095);
    client.stance_reference("right", !right_swings, right_swings ? none : half, 0.0, -0.095, 0.0,
                            -0.095);
  }
};

// The walking MPC's planned vertical forces in double and single support (means of the sampled
// plans; gait.toml's 40 kg: 392 N in all) and the right foot's touchdown plans during its swing.
nlohmann::json mpc_summary(const Scenario& s, const plantar::cli::RobotClient& client) {
  const auto support = [](const Scenario::SupportStats& st) {
    const double n = st.plans > 0 ? static_cast<double>(st.plans) : 1.0;
    return nlohmann::json{{"plans_sampled", st.plans},
                          {"optimal", st.optimal},
                          {"left_force_z_N", st.left_N / n},
                          {"right_force_z_N", st.right_N / n}};
  };
  nlohmann::json impact = nlohmann::json::object();
  for (const auto& [foot, p] : client.impact_plans()) {
    impact[foot] = {{"plans", p.count},
                    {"status", p.status},
                    {"pre_impact_velocity_mps", p.pre_impact_velocity_mps},
                    {"final_force_N", p.final_force_N}};
  }
  return {{"walking_plans", client.walking_plan().count},
          {"double_support", support(s.double_support)},
          {"single_support", support(s.single_support)},
          {"impact", impact}};
}

// Every contact estimate to feet.csv, and each hold of the load profile: the estimates against
// the simulated equilibrium (plantar-sim-imu --truth).
nlohmann::json feet_summary(plantar::cli::RobotClient& client, const Options& o) {
  std::vector<plantar::simnode::ContactSample> samples;
  std::ofstream csv(o.out / "feet.csv");
  csv << "foot,t_s,valid,load_N,tendon_N,heel_N,metacarpus_N\n";
  plantar::simnode::FootTruth truth;
  try {
    truth = plantar::simnode::read_foot_truth((o.out / "feet_truth.json").string());
  } catch (const std::exception& e) {
    std::printf("plantar-demo: feet: %s\n", e.what());
    return nullptr;
  }
  for (const plantar::cli::FootContactView& c : client.foot_contacts()) {
    samples.push_back({c.foot, c.stamp_ns, c.valid, c.load_N, c.tendon_N, c.force_N});
    csv << c.foot << "," << 1e-9 * static_cast<double>(c.stamp_ns - truth.start_realtime_ns) << ","
        << c.valid << "," << c.load_N << "," << c.tendon_N << ","
        << (c.force_N.size() == 9 ? c.force_N[0] : NAN) << ","
        << (c.force_N.size() == 9 ? c.force_N[7] : NAN) << "\n";
  }
  plantar::simnode::compare_holds(truth, samples);
  nlohmann::json holds = nlohmann::json::array();
  for (const auto& h : truth.holds) {
    if (h.samples == 0) continue;  // the demo ended before this hold
    holds.push_back({{"foot", h.foot},
                     {"load_true_N", h.load_N},
                     {"load_estimated_N", h.load_est_N},
                     {"tendon_true_N", h.tendon_N},
                     {"tendon_estimated_N", h.tendon_est_N},
                     {"max_pad_error_N", h.max_pad_error_N},
                     {"samples", h.samples},
                     {"valid", h.valid}});
    std::printf(
        "plantar-demo: feet: %-5s held at %5.2f N: estimated %6.3f N, tendon %.3f N "
        "(true %.3f), largest pad error %.3f N, %d of %d valid\n",
        h.foot.c_str(), h.load_N, h.load_est_N, h.tendon_est_N, h.tendon_N, h.max_pad_error_N,
        h.valid, h.samples);
  }
  return holds;
}

// The last sole estimate of each foot: how far the soft sole lowers the ankle under half the
// weight (against a rigid sole's 0.09 m: config/sole.toml [foot]).
nlohmann::json soles_summary(const plantar::cli::RobotClient& client) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [foot, s] : client.soles()) {
    out[foot] = {{"valid", s.valid},
                 {"reason", s.reason},
                 {"ankle_z_m", s.ankle_z_m},
                 {"ankle_lowered_mm", 1e3 * (0.09 - s.ankle_z_m)},
                 {"max_compression_mm", 1e3 * s.max_compression_m},
                 {"contact_area_cm2", 1e4 * s.contact_area_m2}};
    std::printf(
        "plantar-demo: sole: %-5s %s ankle %.4f m (lowered %.3f mm), compression %.3f mm, "
        "contact %.1f cm2\n",
        foot.c_str(), s.valid ? "valid" : ("NOT VALID: " + s.reason).c_str(), s.ankle_z_m,
        1e3 * (0.09 - s.ankle_z_m), 1e3 * s.max_compression_m, 1e4 * s.contact_area_m2);
  }
  out["estimates"] = client.samples("sole");
  return out;
}

int wait_exit(pid_t pid, double seconds) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (Clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  fs::create_directories(o.out);
  fs::remove_all(o.out / "flash");
  const fs::path config_path = write_config(o);
  const auto config = plantar::plantard::load_config(config_path, true);
  plantar::dds::use_config_unless_set((o.source / "config/cyclonedds-loopback.xml").string());
  const auto wall_start = Clock::now();

  std::vector<std::string> daemon_args = {(o.build / "host/plantard/plantard").string(),
                                          "--config",
                                          config_path.string(),
                                          "--sim",
                                          "--summary",
                                          (o.out / "daemon_summary.json").string()};
  if (o.realtime > 0)
    daemon_args.insert(daemon_args.end(), {"--realtime", std::to_string(o.realtime)});
  if (o.nice != 0) daemon_args.insert(daemon_args.end(), {"--nice", std::to_string(o.nice)});
  const pid_t daemon = plantar::simnode::spawn(daemon_args, (o.out / "plantard.log").string());
  plantar::cli::RobotClient client;
  const auto n = config.nodes.size();
  if (!client.wait([&] { return client.nodes().size() == n; }, 30)) {
    std::fprintf(stderr, "plantar-demo: the daemon did not come up (see %s)\n",
                 (o.out / "plantard.log").c_str());
    kill(daemon, SIGTERM);
    return 1;
  }
  std::printf("plantar-demo: plantard up, %zu nodes configured; starting the simulated robot\n", n);
  // The drives' command timeout is 1 s here: User-Mode Linux stalls longer than the 100 ms
  // default on a loaded machine (tests/vcan/README.md).
  client.watch_sole("left");
  client.watch_sole("right");
  client.watch_plans();
  // The feet: in the air while the daemon calibrates their IMUs, then loaded (kFootLoad).
  for (const auto& node : config.nodes) {
    if (node.kind == plantar::plantard::NodeKind::kImuBoard) client.watch_foot(node.foot);
  }
  const pid_t robot = plantar::simnode::spawn(
      {(o.build / "sim/nodes/plantar-sim-robot").string(), "--config", config_path.string(),
       "--flash-dir", (o.out / "flash").string(), "--command-timeout", "1.0", "--load", kFootLoad,
       "--truth", (o.out / "feet_truth.json").string()},
      (o.out / "sim.log").string());
  const auto alive = [&] {
    return std::count_if(client.nodes().begin(), client.nodes().end(),
                         [](const auto& kv) { return kv.second.alive; });
  };
  const bool booted = client.wait([&] { return static_cast<std::size_t>(alive()) == n; }, 30);
  std::printf("plantar-demo: boot: %ld of %zu nodes alive\n", static_cast<long>(alive()), n);
  if (!client.request("", 0, 1)) {  // enable every motor driver
    std::printf("plantar-demo: enable: plantard did not acknowledge the request\n");
  }
  const bool enabled =
      client.wait([&] { return static_cast<std::size_t>(client.operational()) == n; }, 15);
  std::printf("plantar-demo: enable: %d of %zu operational\n", client.operational(), n);

  Scenario scenario{client, {}, std::ofstream(o.out / "joints.csv"), Clock::now(), 0, 0, {}, {}, 0};
  scenario.csv << "t_s,phase";
  for (const auto& node : config.nodes) {
    if (node.kind != plantar::plantard::NodeKind::kMotorDriver) continue;
    scenario.joints.push_back(&node);
    scenario.csv << "," << node.joint << "_target_rad," << node.joint << "_rad";
  }
  scenario.csv << "\n";
  if (booted && enabled) {
    scenario.run("stand", 3.0, [](const auto& j, double) { return stand_rad(j); });
    scenario.run("move", o.move_s, [](const auto& j, double t) {
      return stand_rad(j) + 0.2 * std::sin(2 * M_PI * 0.25 * t);  // 0.2 rad at 0.25 Hz
    });
  }
  scenario.csv.close();

  kill(daemon, SIGTERM);  // first: its summary is of a running robot
  const int daemon_status = wait_exit(daemon, 20);
  kill(robot, SIGTERM);
  wait_exit(robot, 20);

  nlohmann::json summary;
  std::ifstream daemon_summary(o.out / "daemon_summary.json");
  if (daemon_summary) summary = nlohmann::json::parse(daemon_summary, nullptr, false);
  if (!summary.is_object()) summary = nlohmann::json::object();
  summary["daemon_exit_ok"] = WIFEXITED(daemon_status) && WEXITSTATUS(daemon_status) == 0;
  summary["boards_per_bus"] = o.per_bus;
  summary["move_tracking_rmse_rad"] =
      scenario.error_samples == 0
          ? nlohmann::json(nullptr)
          : nlohmann::json(
                std::sqrt(scenario.sum_sq_error / static_cast<double>(scenario.error_samples)));
  summary["client_joint_states"] = client.samples("joint_states");
  summary["feet"] = feet_summary(client, o);
  summary["soles"] = soles_summary(client);
  summary["mpc"] = mpc_summary(scenario, client);
  summary["demo_wall_s"] = std::chrono::duration<double>(Clock::now() - wall_start).count();
  std::ofstream(o.out / "summary.json") << summary.dump(2) << "\n";
  std::printf("plantar-demo: summary %s\n%s\n", (o.out / "summary.json").c_str(),
              summary.dump(2).c_str());
  const std::string plot = "python3 " + (o.source / "sim/nodes/plot_demo.py").string() + " " +
                           (o.out / "joints.csv").string() + " " + (o.out / "joints.png").string();
  if (std::system(plot.c_str()) != 0) std::printf("plantar-demo: no plot (python3/matplotlib)\n");
  const std::string plot_feet = "python3 " + (o.source / "sim/nodes/plot_feet.py").string() + " " +
                                (o.out / "feet.csv").string() + " " + (o.out / "feet.png").string();
  if (std::system(plot_feet.c_str()) != 0) std::printf("plantar-demo: no feet plot\n");
  const bool ok = booted && enabled && summary.value("daemon_exit_ok", false) &&
                  summary.value("nodes_operational", 0) == static_cast<int>(n);
  std::printf("plantar-demo: %s\n", ok ? "done" : "FAILED (logs in the out directory)");
  return ok ? 0 : 1;
}
