// plantar-sim-imu: simulated IMU boards (firmware/imu_board on the sim port: 13 simulated
// MPU-9250s on the SPI bus, the board's acquisition, Madgwick filters and CAN node) on a SocketCAN
// interface, paced to real time. Each board sits on a SoftFoot under a load profile (the foot's
// quasi-static equilibria, simnode/foot_load.hpp): the IMUs see the links move as the load changes.
// Node 33 is the left foot, 34 the right (can_defs/README.md); --node 33,34 runs both boards in
// this process (processes are expensive in User-Mode Linux: tests/vcan/README.md).
//
//   plantar-sim-imu --bus IFACE --node 33[,34] [--load t:W,t:W,...] [--duration S] [--seed N]
//                   [--truth FILE] [--fault-imu BOARD:IMU:MODE@S[:DURATION][,...]]
//
// --load: the load on each foot in newtons over time (default 0:0,3:0,4:12: in the air for 3 s,
// then 12 N within 1 s). --truth FILE writes, per board, the simulated equilibrium (pad forces,
// tendon tension) at each load of the profile, and the wall time of the profile's t = 0, as JSON
// (simnode/foot_truth.hpp reads it). --fault-imu fails IMU k of a board (absent, stuck, saturated,
// wrong chip) from S for DURATION s or for ever, on the board's simulated clock
// (simnode/sensor_faults.hpp; each change is logged to stderr). SIGTERM/SIGINT end it
// cleanly (exit 0); bad options exit 2 before any bus is opened.
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "plantar/can/socketcan_controller.hpp"
#include "plantar/hw/sim/sim_imu_board.hpp"
#include "plantar/imu_board/config_defaults.hpp"
#include "plantar/imu_board/imu_board_node.hpp"
#include "plantar/sim/mpu9250_model.hpp"
#include "plantar/sim/softfoot_params.hpp"
#include "plantar/simnode/foot_load.hpp"
#include "plantar/simnode/robot_harness.hpp"
#include "plantar/simnode/sensor_faults.hpp"

namespace {

namespace ps = plantar::simnode;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

constexpr int kSliceMs = 10;  // cycles computed per wake-up; their frames leave together
constexpr char kDefaultLoad[] = "0:0,3:0,4:12";

[[noreturn]] void usage(const std::string& error) {
  std::cerr << "plantar-sim-imu: " << error << "\n"
            << "usage: plantar-sim-imu --bus IFACE --node 33[,34] [--load t:W,t:W,...]\n"
            << "                       [--duration S] [--seed N] [--truth FILE]\n"
            << "                       [--fault-imu BOARD:IMU:MODE@S[:D][,...]]\n"
            << ps::kImuFaultOptionsHelp;
  std::exit(2);
}

std::vector<int> parse_nodes(const std::string& text) {
  std::vector<int> ids;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item != "33" && item != "34") return {};
    const int id = std::stoi(item);
    if (std::find(ids.begin(), ids.end(), id) != ids.end()) return {};
    ids.push_back(id);
  }
  return ids;
}

// Frames addressed to this board and TimeSync, as the board's CAN controller filters them.
void accept_addressed_frames_only(plantar::can::SocketCanController& can, int node_id) {
  namespace pc = plantar::can;
  const std::error_code ec = can.bus().set_filters(
      {{static_cast<std::uint32_t>(node_id), static_cast<std::uint32_t>(pc::kNodeIdMask)},
       {pc::TimeSync::kInfo.base_id, pc::kStandardIdMask}});
  if (ec) throw std::system_error(ec, "CAN acceptance filter");
}

std::vector<const plantar::sim::MotionSource*> pointers(
    const std::vector<std::unique_ptr<plantar::sim::MotionSource>>& motions) {
  std::vector<const plantar::sim::MotionSource*> out;
  for (const auto& m : motions) out.push_back(m.get());
  return out;
}

plantar::imu_board::ImuBoardConfig config_for(int node_id) {
  plantar::imu_board::ImuBoardConfig c = plantar::imu_board::kDefaultConfig;
  c.node_id = node_id;
  return c;
}

// One board on its foot: the foot's motion (both feet share one scenario: the same load, the
// equilibria solved once), the chips, the socket, the firmware.
struct SimImuBoard {
  SimImuBoard(const std::string& bus, int node_id, const ps::FootLoadScenario& foot,
              std::uint64_t seed, const std::vector<ps::ImuFaultSpec>& fault_specs)
      : node(node_id),
        faults(fault_specs),
        scenario(foot),
        motions(foot.imu_motions(node_id == 33 ? 0.3 : -0.3)),
        chips(plantar::sim::load_imu_sensor_params(plantar::sim::default_imu_config_path()),
              pointers(motions), seed + static_cast<std::uint64_t>(node_id)),
        can(bus),
        firmware(can, chips.spi(), nullptr, config_for(node_id)) {
    can.open();
    accept_addressed_frames_only(can, node_id);
    firmware.set_supply_voltage(5.0f);
    if (!firmware.start(0)) throw std::runtime_error("the board's configuration is invalid");
    std::fprintf(stderr, "plantar-sim-imu: node %d (%s foot) on %s\n", node_id,
                 node_id == 33 ? "left" : "right", bus.c_str());
  }
  // The IMU faults due at t_s (the chips' own fault modes, as the in-process tests set them).
  void apply_faults(double t_s) {
    for (std::size_t k = 0; k < chips.imu_count() && !faults.empty(); ++k) {
      const auto fault = ps::imu_fault_at(faults, node, static_cast<int>(k), t_s);
      if (!fault || *fault == chips.imu(k).fault()) continue;
      chips.imu(k).set_fault(*fault);
      std::fprintf(stderr, "plantar-sim-imu: node %d: IMU %zu %s at %.3f s (injected)\n", node, k,
                   ps::imu_fault_name(*fault), t_s);
    }
  }
  void cycle() {
    const double t_s = static_cast<double>(t_us) * 1e-6;
    apply_faults(t_s);
    chips.advance_to(t_s);
    firmware.on_cycle(t_us);
    t_us += firmware.cycle_period_us();
  }
  int node;
  std::vector<ps::ImuFaultSpec> faults;
  const ps::FootLoadScenario& scenario;
  std::vector<std::unique_ptr<plantar::sim::MotionSource>> motions;
  plantar::hw::sim::SimImuBoard chips;
  plantar::can::SocketCanController can;
  plantar::imu_board::ImuBoardNode firmware;
  std::uint64_t t_us = 0;
};

std::int64_t realtime_ns() {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  return std::int64_t{t.tv_sec} * 1000000000 + t.tv_nsec;
}

// start_realtime_ns: the wall time of the boards' t = 0 (the profile's clock).
void write_truth(const std::string& path, const std::vector<std::unique_ptr<SimImuBoard>>& boards,
                 std::int64_t start_realtime_ns) {
  std::ofstream out(path);
  out << "{\"start_realtime_ns\": " << start_realtime_ns << ", \"boards\": [";
  for (std::size_t b = 0; b < boards.size(); ++b) {
    const ps::FootLoadScenario& s = boards[b]->scenario;
    out << (b ? ", " : "") << "{\"node\": " << boards[b]->node << ", \"foot\": \""
        << (boards[b]->node == 33 ? "left" : "right") << "\", \"loads\": [";
    for (std::size_t i = 0; i < s.profile().size(); ++i) {
      const plantar::sim::SoftFootEquilibrium& eq = s.equilibrium(s.profile()[i].load_N);
      out << (i ? ", " : "") << "{\"t_s\": " << s.profile()[i].t_s << ", \"load_N\": " << eq.load_N
          << ", \"tendon_N\": " << eq.tendon_tension_N << ", \"pads_N\": [";
      for (int k = 0; k < plantar::softfoot::kPadCount; ++k) {
        out << (k ? ", " : "") << eq.pads[k].force_N;
      }
      out << "]}";
    }
    out << "]}";
  }
  out << "]}\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::string bus, truth, load_text = kDefaultLoad;
  std::vector<int> nodes;
  double duration_s = 0;
  std::uint64_t seed = 1;
  std::vector<ps::ImuFaultSpec> imu_faults;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) usage(arg + " needs a value");
    const std::string v = argv[++i];
    if (arg == "--bus")
      bus = v;
    else if (arg == "--node")
      nodes = parse_nodes(v);
    else if (arg == "--load")
      load_text = v;
    else if (arg == "--duration")
      duration_s = std::atof(v.c_str());
    else if (arg == "--seed")
      seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (arg == "--truth")
      truth = v;
    else if (arg == "--fault-imu") {
      try {
        const auto more = ps::parse_imu_faults(arg, v);
        imu_faults.insert(imu_faults.end(), more.begin(), more.end());
      } catch (const std::invalid_argument& e) {
        usage(e.what());
      }
    } else
      usage("unknown option " + arg);
  }
  if (bus.empty()) usage("--bus is required");
  if (nodes.empty()) usage("--node must be 33, 34 or 33,34");
  for (const ps::ImuFaultSpec& f : imu_faults) {
    if (std::find(nodes.begin(), nodes.end(), f.board) == nodes.end())
      usage("--fault-imu: board " + std::to_string(f.board) + " is not one of --node");
  }
  std::vector<ps::LoadPoint> load;
  try {
    load = ps::parse_load_profile(load_text);
  } catch (const std::invalid_argument& e) {
    usage(std::string("--load: ") + e.what());
  }
  try {
    const plantar::sim::SoftFootParams foot =
        plantar::sim::load_softfoot_params(plantar::sim::default_softfoot_config_path());
    const ps::FootLoadScenario scenario(foot, ps::experiment_terrain(foot.model), load);
    std::vector<std::unique_ptr<SimImuBoard>> boards;
    for (const int node : nodes) {
      boards.push_back(std::make_unique<SimImuBoard>(bus, node, scenario, seed, imu_faults));
    }
    std::signal(SIGTERM, on_signal);
    std::signal(SIGINT, on_signal);
    timespec t = plantar::simnode::start_simulated_clock("plantar-sim-imu");
    if (!truth.empty()) write_truth(truth, boards, realtime_ns());
    const long slices = duration_s > 0 ? static_cast<long>(duration_s * 1000.0 / kSliceMs) : -1;
    for (long done = 0; !g_stop && (slices < 0 || done < slices); ++done) {
      for (auto& b : boards) {
        const std::uint64_t end_us = b->t_us + kSliceMs * 1000u;
        while (b->t_us < end_us) b->cycle();
      }
      for (auto& b : boards) b->can.pump();
      plantar::simnode::sleep_until_next(t, 1000000L * kSliceMs);
    }
    for (auto& b : boards) b->can.pump();
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "plantar-sim-imu: " << e.what() << "\n";
    return 1;
  }
}
