// plantar-sim-motor: simulated motor drivers (bootloader + application firmware on the sim
// port, SUNDIALS joint plant) on a SocketCAN interface, paced to real time. --node takes one id
// or a comma-separated list: the boards of a list share this process (each with its own socket,
// flash and plant) because in User-Mode Linux a context switch between processes costs far more
// than the simulation of a board; one board per process is what a node-loss test kills.
//
//   plantar-sim-motor --bus IFACE --node N[,N...] --flash-dir DIR
//                     [--provision IMAGE | --factory-image] [--power-loss-after-blocks K]
//                     [--duration S] [--command-timeout S] [--fault-* ...]
//
// DIR holds the board's flash across runs: node<N>_slot.bin (the application slot) and
// node<N>_params.bin (the parameter sector). --provision writes IMAGE into an empty slot, as
// the factory programmer would; --factory-image writes an image of this build's version
// (payload: a marker, the sim runs this build's firmware anyway). --power-loss-after-blocks K cuts
// the power after K blocks of an update (the process exits with code 3). The --fault-* options
// put a seeded fault layer (hw/sim/fault_injecting_can.hpp) between each board and its socket:
// frame loss, corruption, duplication, delay, bus-off, a reboot (simnode/can_faults.hpp; a
// summary of what was injected goes to stderr at exit). --fault-encoder-at and --fault-vbus
// schedule sensor faults on the boards' simulated clock (simnode/sensor_faults.hpp): the motor
// encoder disconnected, the bus voltage profile. Bad option values exit 2 before any bus is
// opened. SIGTERM/SIGINT end it cleanly (code 0).
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "plantar/boot/board_layout.hpp"
#include "plantar/can/socketcan_controller.hpp"
#include "plantar/flash/image_file.hpp"
#include "plantar/hw/sim/sim_motor_board.hpp"
#include "plantar/motor_driver/can_node.hpp"
#include "plantar/simnode/can_faults.hpp"
#include "plantar/simnode/motor_node_runtime.hpp"
#include "plantar/simnode/node_filters.hpp"
#include "plantar/simnode/robot_harness.hpp"
#include "plantar/simnode/sensor_faults.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}
// SIGUSR1: every board of the process goes bus-off now (for --fault-bus-off-ms); SIGUSR2: every
// board reboots now. Tests trigger faults at a moment of their choosing this way.
volatile std::sig_atomic_t g_bus_off_now = 0, g_reboot_now = 0;
void on_fault_signal(int signal) {
  (signal == SIGUSR1 ? g_bus_off_now : g_reboot_now) = 1;
}

constexpr std::size_t kSimSectorBytes = 16 * 1024;
constexpr std::size_t kParamBytes = 16 * 1024;
constexpr int kAppSliceMs = 10;

std::string usage_text() {
  return std::string(
             "usage: plantar-sim-motor --bus IFACE --node N[,N...] --flash-dir DIR\n"
             "                         [--provision IMAGE | --factory-image]\n"
             "                         [--power-loss-after-blocks K] [--duration S]\n"
             "                         [--command-timeout S] [--fault-* ...]\n") +
         plantar::simnode::kCanFaultOptionsHelp + plantar::simnode::kMotorSensorFaultOptionsHelp;
}

[[noreturn]] void usage(const std::string& error) {
  std::cerr << "plantar-sim-motor: " << error << "\n" << usage_text();
  std::exit(2);
}

void provision(plantar::hw::sim::SimFlashStorage& slot, const std::string& path) {
  if (plantar::boot::check_image(slot, plantar::boot::kMotorDriverBoardId, true).status ==
      plantar::boot::ImageStatus::kValid) {
    return;  // the board already has firmware
  }
  plantar::flash::ImageFile image;
  if (path.empty()) {
    const std::string marker = "plantar simulated motor-driver application";
    const auto& v = plantar::motor_driver::kFirmwareVersion;
    image = plantar::flash::parse_image(plantar::flash::make_image(
        {marker.begin(), marker.end()}, plantar::boot::kMotorDriverBoardId,
        {v.major, v.minor, v.patch}));
  } else {
    image = plantar::flash::read_image_file(path);
  }
  slot.erase_range(0, image.bytes.size());
  slot.program(0, image.bytes.data(), image.bytes.size());
  const std::uint8_t committed[4] = {0, 0, 0, 0};
  slot.program(plantar::boot::kCommitOffset, committed, 4);
}

std::vector<int> parse_node_list(const std::string& text) {
  std::vector<int> ids;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const long id = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || id < 1 || id > 12 ||
        std::find(ids.begin(), ids.end(), id) != ids.end()) {
      return {};  // the caller reports the whole option as invalid
    }
    ids.push_back(static_cast<int>(id));
  }
  return ids;
}

// The boards' time for the fault layer: simulated milliseconds since start (a clock read per
// frame would cost ~70 us each in User-Mode Linux).
struct StepClock final : plantar::hw::Clock {
  std::uint64_t now_us() const override { return us; }
  std::uint64_t us = 0;
};

// One board: its flash (files under the flash directory), its CAN socket behind the fault
// layer (which passes every frame unchanged unless faults are asked for), its firmware.
struct SimBoard {
  SimBoard(const std::string& bus, const std::string& dir, int node_id,
           plantar::simnode::MotorNodeOptions options, const std::string& image, bool factory,
           const plantar::simnode::CanFaultOptions& fault_options,
           const plantar::simnode::MotorSensorFaults& sensor_fault_options)
      : node(node_id),
        slot(stem(dir, node_id) + "_slot.bin", plantar::boot::kSlotBytes, kSimSectorBytes),
        params(stem(dir, node_id) + "_params.bin", kParamBytes, kParamBytes),
        can(bus),
        faults(fault_options),
        sensor_faults(sensor_fault_options),
        faulty(faulty_link(can, clock, fault_options, node_id)),
        runtime(*faulty, slot, params, with_node(options, node_id)) {
    if (!image.empty() || factory) provision(slot, image);
    can.open();
    plantar::simnode::accept_addressed_frames_only(can, node_id);
    runtime.reset();
    std::fprintf(stderr, "plantar-sim-motor: node %d on %s: %s (%s)\n", node, bus.c_str(),
                 runtime.mode() == plantar::simnode::MotorNodeRuntime::Mode::kApplication
                     ? "application"
                     : "bootloader",
                 plantar::boot::image_status_name(runtime.last_decision().image.status));
  }
  static std::string stem(const std::string& dir, int node_id) {
    return dir + "/node" + std::to_string(node_id);
  }
  static plantar::simnode::MotorNodeOptions with_node(plantar::simnode::MotorNodeOptions o,
                                                      int node_id) {
    o.node_id = static_cast<std::uint8_t>(node_id);
    return o;
  }
  static std::unique_ptr<plantar::hw::sim::FaultInjectingCan> faulty_link(
      plantar::can::SocketCanController& can, const StepClock& clock,
      const plantar::simnode::CanFaultOptions& o, int node_id) {
    plantar::hw::sim::CanFaultSpec spec = o.spec;
    spec.seed += static_cast<std::uint64_t>(node_id);
    return std::make_unique<plantar::hw::sim::FaultInjectingCan>(
        can, clock, spec, plantar::simnode::e2e_protected_frame);
  }
  // The sensor faults due at t_s, through the board's own models (as the in-process tests);
  // again every millisecond, so that they also hold on the new board a reboot makes.
  void apply_sensor_faults(double t_s) {
    plantar::hw::sim::SimMotorBoard* board = runtime.board();
    if (board == nullptr) return;
    if (!sensor_faults.encoder.empty()) {
      const bool gone = sensor_faults.encoder_disconnected(t_s);
      if (gone != encoder_gone) {
        std::fprintf(stderr, "plantar-sim-motor: node %d: motor encoder %s at %.3f s (injected)\n",
                     node, gone ? "disconnected" : "back", t_s);
        encoder_gone = gone;
      }
      board->sensors().faults().motor_encoder_disconnected = gone;
    }
    if (const auto bus_V = plantar::simnode::voltage_at(sensor_faults.bus_voltage, t_s)) {
      if (*bus_V != injected_bus_V) {
        std::fprintf(stderr,
                     "plantar-sim-motor: node %d: bus voltage %.2f V at %.3f s (injected)\n", node,
                     *bus_V, t_s);
        injected_bus_V = *bus_V;
      }
      board->set_bus_voltage(*bus_V);
    }
  }
  // One millisecond: the scheduled faults, then the firmware.
  void step_1ms() {
    clock.us += 1000;
    const double t_s = static_cast<double>(clock.us) * 1e-6;
    apply_sensor_faults(t_s);
    if (faults.bus_off_at_s >= 0 && t_s >= faults.bus_off_at_s) {
      faulty->bus_off_until(clock.us + static_cast<std::uint64_t>(faults.bus_off_ms * 1000.0));
      std::fprintf(stderr, "plantar-sim-motor: node %d: bus-off for %.0f ms (injected)\n", node,
                   faults.bus_off_ms);
      faults.bus_off_at_s = -1;
    }
    if (faults.reboot_at_s >= 0 && t_s >= faults.reboot_at_s) {
      std::fprintf(stderr, "plantar-sim-motor: node %d: reboot (injected)\n", node);
      runtime.reset();
      faults.reboot_at_s = -1;
    }
    runtime.step_1ms();
    faulty->release_due();
  }
  void report_faults() const {
    if (!faults.any() && faulty->tx_counters().bus_off == 0) return;
    const auto& tx = faulty->tx_counters();
    const auto& rx = faulty->rx_counters();
    std::fprintf(stderr,
                 "plantar-sim-motor: node %d faults: tx %llu frames, lost %llu, corrupted %llu, "
                 "duplicated %llu, delayed %llu, bus-off %llu; rx %llu frames, lost %llu, "
                 "corrupted %llu, duplicated %llu, delayed %llu, bus-off %llu\n",
                 node, ull(tx.frames), ull(tx.lost), ull(tx.corrupted), ull(tx.duplicated),
                 ull(tx.delayed), ull(tx.bus_off), ull(rx.frames), ull(rx.lost), ull(rx.corrupted),
                 ull(rx.duplicated), ull(rx.delayed), ull(rx.bus_off));
  }
  static unsigned long long ull(std::uint64_t v) { return v; }
  int node;
  plantar::hw::sim::SimFlashStorage slot;
  plantar::hw::sim::SimFlashStorage params;
  plantar::can::SocketCanController can;
  StepClock clock;
  plantar::simnode::CanFaultOptions faults;
  plantar::simnode::MotorSensorFaults sensor_faults;
  bool encoder_gone = false;
  double injected_bus_V = -1;
  std::unique_ptr<plantar::hw::sim::FaultInjectingCan> faulty;
  plantar::simnode::MotorNodeRuntime runtime;
};

}  // namespace

int main(int argc, char** argv) {
  std::string bus, dir, image;
  bool factory = false;
  std::vector<int> nodes;
  plantar::simnode::MotorNodeOptions options;
  plantar::simnode::CanFaultOptions faults;
  plantar::simnode::MotorSensorFaults sensor_faults;
  double duration_s = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << usage_text();
      return 0;
    }
    if (arg == "--factory-image") {
      factory = true;
      continue;
    }
    if (i + 1 >= argc) usage(arg + " needs a value");
    const std::string v = argv[++i];
    try {
      if (faults.parse(arg, v) || sensor_faults.parse(arg, v)) continue;
    } catch (const std::invalid_argument& e) {
      usage(e.what());
    }
    if (arg == "--bus")
      bus = v;
    else if (arg == "--node")
      nodes = parse_node_list(v);
    else if (arg == "--flash-dir")
      dir = v;
    else if (arg == "--provision")
      image = v;
    else if (arg == "--power-loss-after-blocks")
      options.power_loss_after_blocks = std::atoi(v.c_str());
    else if (arg == "--duration")
      duration_s = std::atof(v.c_str());
    else if (arg == "--command-timeout") {
      options.command_timeout_s = std::atof(v.c_str());
      if (!(options.command_timeout_s >= 0.002 && options.command_timeout_s <= 10.0)) {
        usage("--command-timeout must be 0.002 .. 10 s (the parameter's range)");
      }
    } else
      usage("unknown option " + arg);
  }
  if (bus.empty() || dir.empty()) usage("--bus and --flash-dir are required");
  if (nodes.empty()) usage("--node must be 1..12, or a comma-separated list of such ids");
  try {
    std::filesystem::create_directories(dir);
    std::vector<std::unique_ptr<SimBoard>> boards;
    for (const int node : nodes) {
      boards.push_back(std::make_unique<SimBoard>(bus, dir, node, options, image, factory, faults,
                                                  sensor_faults));
    }
    std::signal(SIGTERM, on_signal);
    std::signal(SIGINT, on_signal);
    std::signal(SIGUSR1, on_fault_signal);
    std::signal(SIGUSR2, on_fault_signal);
    timespec t = plantar::simnode::start_simulated_clock("plantar-sim-motor");
    // The application advances in slices of kAppSliceMs (its frames leave in one batch per
    // slice: a dozen boards must fit in User-Mode Linux); the bootloader in 1 ms steps (an
    // update is a request/answer protocol: its throughput is the round trip).
    const long steps = duration_s > 0 ? static_cast<long>(duration_s * 1000.0) : -1;
    long done = 0;
    while (!g_stop && (steps < 0 || done < steps)) {
      const bool app = std::all_of(boards.begin(), boards.end(), [](const auto& b) {
        return b->runtime.mode() == plantar::simnode::MotorNodeRuntime::Mode::kApplication;
      });
      const int slice = app ? kAppSliceMs : 1;
      // Compute the slice, then send its frames and sleep at once: a receiver then runs while
      // this process sleeps, instead of waiting for the next slice's computation.
      // Taken, then cleared, before the slice: a signal during the slice waits for the next.
      const bool bus_off_now = g_bus_off_now != 0, reboot_now = g_reboot_now != 0;
      g_bus_off_now = 0;
      g_reboot_now = 0;
      for (auto& b : boards) {
        if (bus_off_now) b->faults.bus_off_at_s = 0;  // the next step: now
        if (reboot_now) b->faults.reboot_at_s = 0;
        for (int k = 0; k < slice; ++k) b->step_1ms();
        if (b->runtime.mode() == plantar::simnode::MotorNodeRuntime::Mode::kPoweredOff) {
          std::fprintf(stderr, "plantar-sim-motor: node %d: power lost (injected)\n", b->node);
          return 3;
        }
      }
      for (auto& b : boards) b->can.pump();
      done += slice;
      plantar::simnode::sleep_until_next(t, 1000000L * slice);
    }
    for (auto& b : boards) {
      b->can.pump();
      b->report_faults();
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "plantar-sim-motor: " << e.what() << "\n";
    return 1;
  }
}
