// The simulated robot in one process for fault injection (issue 12): motor-driver boards
// (SUNDIALS plant + firmware + CAN node, as in plantar-sim-motor) each behind a fault layer
// (FaultInjectingCan) on one SimCanBus, and a host that runs plantard's own supervision and
// recording (NodeSupervisor, Recorder) with the daemon's command policy: every tick (1 ms) it
// reads what arrived, supervises, enables a switch-on-disabled drive (EnableRetry) and
// sends each commandable drive its target (MotorCommand, E2E). The bus's tap keeps every frame
// it carried, with its time, to compare with the host's log.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "plantar/can/candump_log.hpp"
#include "plantar/can/messages.hpp"
#include "plantar/hw/sim/fault_injecting_can.hpp"
#include "plantar/hw/sim/sim_can_bus.hpp"
#include "plantar/hw/sim/sim_flash.hpp"
#include "plantar/hw/sim/sim_motor_board.hpp"
#include "plantar/motor_driver/app.hpp"
#include "plantar/motor_driver/can_node.hpp"
#include "plantar/motor_driver/config_defaults.hpp"
#include "plantar/node/can_port.hpp"
#include "plantar/plantard/config.hpp"
#include "plantar/plantard/enable_policy.hpp"
#include "plantar/plantard/recorder.hpp"
#include "plantar/plantard/supervisor.hpp"
#include "plantar/sim/pmsm_joint_params.hpp"
#include "plantar/simnode/can_faults.hpp"

namespace plantar::test {

namespace md = plantar::motor_driver;
namespace pd = plantar::plantard;
using hw::sim::CanFaultSpec;

struct RigClock final : hw::Clock {
  std::uint64_t now_us() const override { return us; }
  std::uint64_t us = 0;
};

// One motor-driver board as plantar-sim-motor runs it (20 PWM periods per ms, node polled at
// 10 kHz), its CAN behind the fault layer.
struct SimBoard {
  SimBoard(hw::sim::SimCanEndpoint& endpoint, const hw::Clock& clock, std::uint8_t id,
           const CanFaultSpec& spec)
      : config(config_for(id)),
        board(sim::load_pmsm_joint_params(sim::default_joint_config_path()), {}, id),
        app(config, {board, board, board.motor_encoder(), board.output_encoder()}),
        // Corruption hits this board's own E2E frames (its feedback, the commands to it), so
        // that every corruption has one receiver that must catch it.
        can(endpoint, clock, spec,
            [id](const hw::CanFrame& f) {
              return (f.id & can::kNodeIdMask) == id && simnode::e2e_protected_frame(f);
            }),
        flash(16384),
        node(app.driver(), config, md::kDefaultConfig, can, flash, board, {1, 0, 0}) {
    node.boot();
  }
  static md::MotorDriverConfig config_for(std::uint8_t id) {
    md::MotorDriverConfig c = md::kDefaultConfig;
    c.can_node_id = id;
    return c;
  }
  void step_1ms() {
    for (int k = 0; k < 20; ++k) {
      board.run_periods(1);
      if (k % 2 == 1) node.poll();
    }
    can.release_due();
  }
  double angle_rad() { return board.plant().output_angle_rad(); }

  md::MotorDriverConfig config;
  hw::sim::SimMotorBoard board;
  md::MotorDriverApp app;
  hw::sim::FaultInjectingCan can;
  hw::sim::SimFlashStorage flash;
  md::MotorDriverNode node;
};

inline std::string rig_config_text(int boards) {
  std::string text =
      "[daemon]\ndds_config = \"dds.xml\"\n"
      "[[bus]]\nname = \"leg\"\ninterface = \"can0\"\nsim_interface = \"vcan0\"\nfd = true\n";
  for (int id = 1; id <= boards; ++id) {
    text += "[[node]]\nbus = \"leg\"\nid = " + std::to_string(id) +
            "\ntype = \"motor_driver\"\njoint = \"j" + std::to_string(id) +
            "\"\nposition_min_rad = -2.0\nposition_max_rad = 2.0\n";
  }
  return text;
}

// plantard's supervision, recording and command policy on a SimCanBus endpoint.
struct SimHost {
  SimHost(const pd::PlantardConfig& config, hw::sim::SimCanEndpoint& endpoint,
          const std::filesystem::path& log_dir)
      : supervisor(config), recorder(log_dir, 1ull << 40), endpoint(&endpoint) {
    hw::CanFrame stale{};
    while (endpoint.receive(stale)) {
      // a new socket holds nothing from before it was opened
    }
  }

  void tick(std::int64_t now_ns) {
    hw::CanFrame raw{};
    while (endpoint->receive(raw)) {
      const can::Frame f = node::to_protocol(raw);
      can::TimedFrame tf{f, static_cast<std::uint8_t>(f.fd ? can::kFdFlagFdf : 0), now_ns};
      if (f.fd && f.bit_rate_switch) tf.fd_flags |= can::kFdFlagBrs;
      recorder.record(tf, "vcan0");
      pd::NodeStatus* n = supervisor.on_frame(0, f, now_ns);
      if (n != nullptr && n->frame_used && on_used) on_used(*n, f);
    }
    supervisor.poll(now_ns);
    for (pd::NodeStatus& s : supervisor.nodes()) {
      const int id = s.config->id;
      if (enable_retry[id].due(s.losses + 1, s.alive, s.drive_state, now_ns)) {
        control(id, can::Command::kEnable, now_ns);  // plantard's policy (enable_policy.hpp)
      }
      if (commandable(s)) {
        can::MotorCommand m{};
        m.alive_counter = command_counters[id].next();
        m.mode = can::Mode::kPosition;
        m.position_rad = static_cast<float>(target_rad[id]);
        send(m, id, now_ns);
      }
    }
  }
  bool commandable(const pd::NodeStatus& s) const {
    if (!s.alive) return false;
    if (s.drive_state == static_cast<std::uint8_t>(can::State::kOperationEnabled)) return true;
    const auto it = enable_retry.find(s.config->id);
    return s.drive_state == static_cast<std::uint8_t>(can::State::kSwitchOnDisabled) &&
           it != enable_retry.end() && it->second.sent(s.losses + 1);
  }
  void control(int id, can::Command c, std::int64_t now_ns) {
    can::NodeControl m{};
    m.alive_counter = control_counters[id].next();
    m.command = c;
    send(m, id, now_ns);
  }
  template <typename Message>
  void send(const Message& m, int id, std::int64_t now_ns) {
    can::Frame f{};
    if (!can::encode(m, f, static_cast<std::uint8_t>(id)).ok()) throw std::runtime_error("encode");
    if (endpoint->send(node::to_link(f))) {
      can::TimedFrame tf{f, static_cast<std::uint8_t>(f.fd ? can::kFdFlagFdf : 0), now_ns};
      recorder.record(tf, "vcan0");
    }
  }
  pd::NodeStatus& node(int id) { return supervisor.nodes()[static_cast<std::size_t>(id - 1)]; }
  bool operational(int id) {
    const pd::NodeStatus& s = node(id);
    return s.alive && s.drive_state == static_cast<std::uint8_t>(can::State::kOperationEnabled);
  }
  std::vector<can::LogRecord> log() {
    recorder.flush();
    std::vector<can::LogRecord> all;
    for (const auto& file : recorder.files()) {
      auto r = can::read_log_file(file.string());
      if (!r.errors.empty()) throw std::runtime_error("log: " + r.errors.front().message);
      all.insert(all.end(), r.records.begin(), r.records.end());
    }
    return all;
  }

  pd::NodeSupervisor supervisor;
  pd::Recorder recorder;
  hw::sim::SimCanEndpoint* endpoint;
  std::map<int, double> target_rad;
  std::map<int, pd::EnableRetry> enable_retry;
  std::map<int, can::E2eCounter> command_counters, control_counters;
  std::function<void(const pd::NodeStatus&, const can::Frame&)> on_used;
};

struct TapRecord {
  std::uint64_t t_us;
  hw::CanFrame frame;
};

class SimRobot {
 public:
  SimRobot(const std::vector<CanFaultSpec>& specs, const std::filesystem::path& dir)
      : specs_(specs),
        dir_(dir),
        config_(pd::parse_config(rig_config_text(static_cast<int>(specs.size())),
                                 (dir / "plantard.toml").string())) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    bus_.set_tap([this](const hw::CanFrame& f) { tap_.push_back({clock_.us, f}); });
    host_endpoint_ = &bus_.attach(1 << 20);
    for (std::size_t k = 0; k < specs.size(); ++k) {
      endpoints_.push_back(&bus_.attach(4096));
      boards_.push_back(make_board(k));
    }
    start_host();
  }

  void step_1ms() {
    clock_.us += 1000;
    for (auto& b : boards_) {
      if (b) b->step_1ms();
    }
    if (host_) host_->tick(static_cast<std::int64_t>(clock_.us) * 1000);
  }
  // Runs until `done` (checked after each ms) or max_ms; returns the ms it took, -1 if never.
  long run_until(const std::function<bool()>& done, long max_ms) {
    for (long k = 1; k <= max_ms; ++k) {
      step_1ms();
      if (done()) return k;
    }
    return -1;
  }
  void run_ms(long ms) {
    for (long k = 0; k < ms; ++k) step_1ms();
  }

  // Faults of the whole robot.
  void power_off(std::size_t k) { boards_[k].reset(); }
  void power_on(std::size_t k) {
    hw::CanFrame stale{};
    while (endpoints_[k]->receive(stale)) {
      // a reset loses what the controller had received
    }
    boards_[k] = make_board(k);
  }
  void stop_host() {
    host_log_.push_back({host_started_us_, clock_.us, host_->log()});
    host_.reset();
  }
  void start_host() {
    host_ = std::make_unique<SimHost>(config_, *host_endpoint_,
                                      dir_ / ("log" + std::to_string(host_log_.size())));
    host_started_us_ = clock_.us;
  }

  SimHost& host() { return *host_; }
  SimBoard& board(std::size_t k) { return *boards_[k]; }
  std::uint64_t now_us() const { return clock_.us; }
  const std::vector<TapRecord>& tap() const { return tap_; }

  struct HostLog {
    std::uint64_t from_us, to_us;  // the host ran from (exclusive) to (inclusive)
    std::vector<can::LogRecord> records;
  };
  // Every host's log with the window it ran in (stops the running host).
  const std::vector<HostLog>& logs() {
    if (host_) stop_host();
    return host_log_;
  }

 private:
  std::unique_ptr<SimBoard> make_board(std::size_t k) {
    CanFaultSpec spec = specs_[k];
    spec.seed += 1000 * ++generation_;  // a rebooted board draws new faults
    return std::make_unique<SimBoard>(*endpoints_[k], clock_, static_cast<std::uint8_t>(k + 1),
                                      spec);
  }

  std::vector<CanFaultSpec> specs_;
  std::filesystem::path dir_;
  pd::PlantardConfig config_;
  RigClock clock_;
  hw::sim::SimCanBus bus_{true};
  hw::sim::SimCanEndpoint* host_endpoint_ = nullptr;
  std::vector<hw::sim::SimCanEndpoint*> endpoints_;
  std::vector<std::unique_ptr<SimBoard>> boards_;
  std::unique_ptr<SimHost> host_;
  std::uint64_t host_started_us_ = 0;
  std::vector<HostLog> host_log_;
  std::vector<TapRecord> tap_;
  std::uint64_t generation_ = 0;
};

}  // namespace plantar::test
