// plantar-sim-twin: the whole robot on the MuJoCo twin (sim/twin TwinRobot: the 8 motor-driver
// firmwares on their PMSM plants, MuJoCo's mechanics) on the vcan buses of a plantard
// configuration, with the trunk IMU's TrunkImu frames. Issue 24 item 4, DESIGN.md §9.2.
//
//   plantar-sim-twin --config FILE [--lockstep] [--duration S] [--truth FILE.csv]
//                    [--push T:FX:FY:DUR] [--fidelity firmware|ideal] [--seed N]
//
// Per 1 ms period: the drives' sockets are read (the host's commands of the last period), the
// robot advances 1 ms, the period's frames go out (feedback, status, TrunkImu), then SimClock
// with the period's simulated time on every bus. --lockstep: the next period waits for the
// host's SimTickDone for this one on every bus (PX4 SITL's lockstep: the simulator never runs
// ahead of the controller; a slow machine gives the same run, later). Otherwise real time.
// The robot starts standing, its trunk held by a gantry (a stiff spring-damper on the trunk),
// released 0.1 s after every drive is in impedance mode (the walking stack has taken it).
// --push T:FX:FY:DUR: a force on the trunk T s after the release. --truth: the twin's state
// every 10 ms. Exit: 0 at --duration or SIGTERM, 1 on a failure (named), 2 on bad usage.
#include <poll.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "plantar/can/socketcan_controller.hpp"
#include "plantar/common/rotations.hpp"
#include "plantar/plantard/config.hpp"
#include "plantar/sim/twin/twin_robot.hpp"
#include "plantar/simnode/node_filters.hpp"
#include "plantar/simnode/robot_harness.hpp"

namespace {

namespace pc = plantar::can;
namespace tw = plantar::sim::twin;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

[[noreturn]] void usage(const std::string& error) {
  std::cerr << "plantar-sim-twin: " << error
            << "\nusage: plantar-sim-twin --config FILE [--lockstep] [--duration S] [--truth FILE]\n"
               "                        [--push T:FX:FY:DUR] [--fidelity firmware|ideal] [--seed N]\n";
  std::exit(2);
}

struct Push {
  double after_release_s = -1, fx_N = 0, fy_N = 0, duration_s = 0;
};

Push parse_push(const std::string& v) {
  Push p;
  if (std::sscanf(v.c_str(), "%lf:%lf:%lf:%lf", &p.after_release_s, &p.fx_N, &p.fy_N, &p.duration_s) != 4 ||
      !(p.after_release_s >= 0) || !(p.duration_s > 0) || !std::isfinite(p.fx_N) || !std::isfinite(p.fy_N)) {
    usage("--push must be T:FX:FY:DUR with T >= 0, DUR > 0 (s, N)");
  }
  return p;
}

// The simulator's own socket on a bus: SimClock out, SimTickDone in (nothing else reaches it).
std::unique_ptr<pc::SocketCanBus> clock_socket(const std::string& iface) {
  pc::SocketCanOptions o;
  o.fd_frames = true;
  auto b = std::make_unique<pc::SocketCanBus>(iface, o);
  if (const std::error_code ec = b->open()) throw std::runtime_error(iface + ": " + ec.message());
  if (const std::error_code ec = b->set_filters({{pc::SimTickDone::kInfo.base_id, pc::kStandardIdMask}})) {
    throw std::runtime_error(iface + ": filter: " + ec.message());
  }
  return b;
}

template <typename Message>
pc::Frame frame_of(const Message& m, std::uint8_t node) {
  pc::Frame f{};
  if (!pc::encode(m, f, node).ok()) throw std::runtime_error("encode " + std::string(Message::kInfo.name));
  return f;
}

// The latest SimTickDone time each clock socket has seen.
struct TickDones {
  std::vector<std::uint64_t> latest_us;
  std::vector<bool> any;
  bool seen = false;  // every socket has seen one
  void attach(std::vector<std::unique_ptr<pc::SocketCanBus>>& clocks) {
    latest_us.assign(clocks.size(), 0);
    any.assign(clocks.size(), false);
    for (std::size_t i = 0; i < clocks.size(); ++i) {
      clocks[i]->on_frame([this, i](const pc::TimedFrame& tf) {
        pc::SimTickDone d{};
        if (!pc::decode(tf.frame, d).ok()) return;
        latest_us[i] = std::max<std::uint64_t>(latest_us[i], d.sim_time_us);
        any[i] = true;
        seen = std::all_of(any.begin(), any.end(), [](bool b) { return b; });
      });
    }
  }
};

// Blocks until every clock socket has seen SimTickDone(t_us). False after 10 s (the host died).
bool wait_tick_done(std::vector<std::unique_ptr<pc::SocketCanBus>>& clocks, TickDones& dones,
                    std::uint64_t t_us) {
  std::vector<pollfd> fds;
  for (auto& c : clocks) fds.push_back({c->fd(), POLLIN, 0});
  const auto all = [&] {
    return std::all_of(dones.latest_us.begin(), dones.latest_us.end(), [&](std::uint64_t v) { return v >= t_us; });
  };
  while (!all() && !g_stop) {
    if (poll(fds.data(), fds.size(), 10000) <= 0) return false;
    for (auto& c : clocks) c->receive_all();
  }
  return all();
}

// Lock-step starts with SimClock(0), repeated until the host answers it on every bus: the host
// may start after the simulator, and nothing of the robot's (its drives' frames wait in their
// sockets' queues) may go out before the host listens, or two runs would differ.
void handshake(std::vector<std::unique_ptr<pc::SocketCanBus>>& clocks, TickDones& dones) {
  pc::SimClock c{};
  c.sim_time_us = 0;
  const pc::Frame f = frame_of(c, 0);
  std::vector<pollfd> fds;
  for (auto& b : clocks) fds.push_back({b->fd(), POLLIN, 0});
  for (int attempt = 0; attempt < 600 && !g_stop; ++attempt) {  // 60 s
    for (auto& b : clocks) b->send_batch(&f, 1);
    poll(fds.data(), fds.size(), 100);
    for (auto& b : clocks) b->receive_all();
    if (std::all_of(dones.latest_us.begin(), dones.latest_us.end(), [](std::uint64_t v) { return v == 0; }) &&
        dones.seen) {
      return;
    }
  }
  throw std::runtime_error("no host answered SimClock(0) within 60 s");
}

void write_truth_header(std::ofstream& out) {
  out << "t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,vx_mps,vy_mps,vz_mps,com_x_m,com_y_m,fz_left_N,"
         "fz_right_N,cop_left_x_m,cop_right_x_m,cop_left_y_m,cop_right_y_m,push_x_N,push_y_N";
  for (int j = 0; j < tw::kJoints; ++j) out << ",q" << j << "_rad,tau" << j << "_Nm,mode" << j;
  out << ",gantry\n";
}

void write_truth(std::ofstream& out, tw::TwinRobot& robot, bool gantry, const Eigen::Vector2d& push) {
  const tw::TwinTruth& t = robot.truth();
  const auto rpy = plantar::rpy_from_rotation(Eigen::Matrix3d(t.base_quat_world.toRotationMatrix()));
  out << t.t_s << ',' << t.base_pos_world_m.x() << ',' << t.base_pos_world_m.y() << ',' << t.base_pos_world_m.z()
      << ',' << rpy.roll_rad << ',' << rpy.pitch_rad << ',' << rpy.yaw_rad << ',' << t.base_vel_world_mps.x() << ',' << t.base_vel_world_mps.y() << ','
      << t.base_vel_world_mps.z() << ',' << t.com_world_m.x() << ',' << t.com_world_m.y() << ','
      << t.feet[0].force_world_N.z() << ',' << t.feet[1].force_world_N.z() << ',' << t.feet[0].cop_world_m.x()
      << ',' << t.feet[1].cop_world_m.x() << ',' << t.feet[0].cop_world_m.y() << ',' << t.feet[1].cop_world_m.y()
      << ',' << push.x() << ',' << push.y();
  for (int j = 0; j < tw::kJoints; ++j) {
    out << ',' << t.q_rad[j] << ',' << robot.drive_torque_Nm()[j] << ','
        << static_cast<int>(robot.driver(j).joint_loop().mode());
  }
  out << ',' << (gantry ? 1 : 0) << '\n';
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path, truth_path;
  bool lockstep = false;
  double duration_s = 0;
  Push push;
  tw::TwinRobotConfig rc = tw::default_twin_robot_config();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--lockstep") { lockstep = true; continue; }
    if (i + 1 >= argc) usage(a + " needs a value");
    const std::string v = argv[++i];
    if (a == "--config") config_path = v;
    else if (a == "--truth") truth_path = v;
    else if (a == "--duration") {
      duration_s = std::atof(v.c_str());
      if (!(duration_s > 0)) usage("--duration must be > 0 s");
    } else if (a == "--push") push = parse_push(v);
    else if (a == "--seed") rc.seed = rc.plant.seed = static_cast<std::uint32_t>(std::strtoul(v.c_str(), nullptr, 10));
    else if (a == "--fidelity") {
      if (v != "firmware" && v != "ideal") usage("--fidelity must be firmware or ideal");
      rc.fidelity = v == "ideal" ? tw::DriveFidelity::kIdealCurrent : tw::DriveFidelity::kFirmwarePmsm;
    } else usage("unknown option " + a);
  }
  if (config_path.empty()) usage("--config is required");
  try {
    const plantar::plantard::PlantardConfig cfg = plantar::plantard::load_config(config_path, true);
    if (!cfg.locomotion) usage(config_path + ": no [locomotion]: the twin needs its joints and trunk IMU");
    const auto& loco = *cfg.locomotion;
    // The twin's joints are the walking stack's, in its order.
    std::vector<std::unique_ptr<pc::SocketCanController>> drive_sockets;
    std::array<plantar::hw::CanController*, tw::kJoints> drive_can{};
    for (int j = 0; j < tw::kJoints; ++j) {
      const auto* node = [&]() -> const plantar::plantard::NodeConfig* {
        for (const auto& n : cfg.nodes) if (n.joint == loco.joints[j]) return &n;
        return nullptr;
      }();
      drive_sockets.push_back(std::make_unique<pc::SocketCanController>(cfg.bus(node->bus)->interface));
      drive_sockets.back()->open();
      plantar::simnode::accept_addressed_frames_only(*drive_sockets.back(), node->id);
      rc.node_ids[j] = node->id;
      drive_can[j] = drive_sockets.back().get();
    }
    pc::SocketCanOptions imu_options;
    imu_options.fd_frames = true;
    pc::SocketCanBus imu_bus(cfg.bus(loco.trunk_imu_bus)->interface, imu_options);
    if (const std::error_code ec = imu_bus.open()) throw std::runtime_error("trunk IMU bus: " + ec.message());
    (void)imu_bus.set_filters({{0x7FF, pc::kStandardIdMask}});  // it only sends
    std::vector<std::unique_ptr<pc::SocketCanBus>> clocks;
    for (const auto& b : cfg.buses) clocks.push_back(clock_socket(b.interface));
    TickDones dones;
    dones.attach(clocks);

    tw::TwinRobot robot(rc, drive_can);
    robot.reset_standing(1.18);
    const Eigen::Vector3d hold_pos = robot.truth().base_pos_world_m;
    std::ofstream truth;
    if (!truth_path.empty()) {
      truth.open(truth_path);
      if (!truth) throw std::runtime_error(truth_path + ": cannot open");
      write_truth_header(truth);
    }
    std::signal(SIGTERM, on_signal);
    std::signal(SIGINT, on_signal);
    timespec wall = plantar::simnode::start_simulated_clock("plantar-sim-twin");
    pc::E2eCounter imu_counter;
    double release_s = -1, impedance_since_s = -1;
    bool pushed = false;
    double push_start_s = -1;
    std::uint64_t t_us = 0;
    if (lockstep) handshake(clocks, dones);
    for (long k = 0; !g_stop && (duration_s <= 0 || robot.time_s() < duration_s); ++k) {
      if (lockstep && !wait_tick_done(clocks, dones, t_us)) {
        if (g_stop) break;
        throw std::runtime_error("no SimTickDone for t = " + std::to_string(t_us) + " us within 10 s");
      }
      for (auto& s : drive_sockets) s->pump();  // the host's commands
      const bool gantry = release_s < 0;
      if (gantry) {  // a stiff spring-damper holds the trunk where it stood
        const tw::TwinTruth& t = robot.truth();
        const Eigen::Vector3d f = 20000.0 * (hold_pos - t.base_pos_world_m) - 2000.0 * t.base_vel_world_mps;
        robot.plant().apply_push_world_N(f, 1e-3);
        bool all_impedance = true;
        for (int j = 0; j < tw::kJoints; ++j) {
          all_impedance = all_impedance && robot.driver(j).joint_loop().mode() == plantar::motor_driver::JointMode::kImpedance;
        }
        if (all_impedance && impedance_since_s < 0) impedance_since_s = robot.time_s();
        if (impedance_since_s >= 0 && robot.time_s() - impedance_since_s >= 0.1) {
          release_s = robot.time_s();
          robot.plant().apply_push_world_N(Eigen::Vector3d::Zero(), 1e-3);
          std::fprintf(stderr, "plantar-sim-twin: gantry released at %.3f s\n", release_s);
        }
      } else if (!pushed && push.after_release_s >= 0 && robot.time_s() >= release_s + push.after_release_s) {
        robot.plant().apply_push_world_N(Eigen::Vector3d(push.fx_N, push.fy_N, 0), push.duration_s);
        pushed = true;
        push_start_s = robot.time_s();
        std::fprintf(stderr, "plantar-sim-twin: push %.0f,%.0f N for %.3f s at %.3f s\n", push.fx_N, push.fy_N,
                     push.duration_s, robot.time_s());
      }
      robot.step_period_1ms();
      t_us += 1000;
      const tw::ImuSample imu = robot.plant().trunk_imu();
      pc::TrunkImu m{};
      m.alive_counter = imu_counter.next();
      // The sensor saturates at its range (+-8 g, +-2000 deg/s), as the DBC's signals end there.
      const auto sat = [](double v, double range) { return static_cast<float>(std::clamp(v, -range, range)); };
      constexpr double kAccelRange = 78.45, kGyroRange = 34.87;
      m.accel_x_mps2 = sat(imu.accel_body_mps2.x(), kAccelRange);
      m.accel_y_mps2 = sat(imu.accel_body_mps2.y(), kAccelRange);
      m.accel_z_mps2 = sat(imu.accel_body_mps2.z(), kAccelRange);
      m.gyro_x_rad_s = sat(imu.gyro_body_radps.x(), kGyroRange);
      m.gyro_y_rad_s = sat(imu.gyro_body_radps.y(), kGyroRange);
      m.gyro_z_rad_s = sat(imu.gyro_body_radps.z(), kGyroRange);
      for (auto& s : drive_sockets) s->pump();  // the period's frames
      const pc::Frame imu_frame = frame_of(m, static_cast<std::uint8_t>(loco.trunk_imu_node));
      imu_bus.send_batch(&imu_frame, 1);
      pc::SimClock c{};
      c.sim_time_us = t_us;
      const pc::Frame clock_frame = frame_of(c, 0);
      for (auto& b : clocks) b->send_batch(&clock_frame, 1);
      if (truth.is_open() && k % 10 == 9) {  // t = 10, 20, ... ms: plantard's log times
        const bool pushing = pushed && robot.time_s() < push_start_s + push.duration_s;
        write_truth(truth, robot, gantry, pushing ? Eigen::Vector2d(push.fx_N, push.fy_N) : Eigen::Vector2d::Zero());
      }
      if (!lockstep) plantar::simnode::sleep_until_next(wall, 1000000L);
    }
    std::fprintf(stderr, "plantar-sim-twin: stopped at %.3f s of robot time\n", robot.time_s());
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "plantar-sim-twin: " << e.what() << "\n";
    return 1;
  }
}
