// The IMU board as a CAN node (protocol: can_defs/plantar.dbc, README.md): the acquisition plus
// - streaming: ImuQuatA/B/C (FD, E2E) every DBC cycle (2 ms), each IMU's Q15 quaternion and
//   status (a status other than ok: quaternion invalid, sent as zeros); ImuRaw (three frames,
//   IMUs 0..4, 5..9, 10..12) at raw_rate_Hz when non-zero; ImuBoardStatus (10 ms) and Heartbeat
//   (100 ms);
// - configuration: ImuConfig (rate, beta, raw rate, ranges, filter mode, enabled slots) applied as
//   a whole or not at all; ParamRequest read/write of every parameter (parameters.hpp) answered by
//   ParamResponse, and a store command persisting them (firmware/node param_store.hpp);
//   NodeControl reboot restarts the acquisition.
// on_cycle() is the body of the board's acquisition timer interrupt (cycle_period_us()): one
// acquisition cycle, then what is due on the bus, then the received frames. Same code on the MCU
// and against the sim port. Firmware subset: no heap.
#pragma once

#include <cstdint>

#include "plantar/can/e2e.hpp"
#include "plantar/can/messages.hpp"
#include "plantar/hw/can_controller.hpp"
#include "plantar/hw/motor_io.hpp"
#include "plantar/hw/spi.hpp"
#include "plantar/imu_board/acquisition.hpp"
#include "plantar/imu_board/parameters.hpp"
#include "plantar/node/can_port.hpp"
#include "plantar/node/periodic.hpp"

namespace plantar::imu_board {

inline constexpr std::uint8_t kFirmwareVersion[3] = {0, 1, 0};

struct NodeCounters {
  std::uint32_t frames_received = 0;
  std::uint32_t decode_errors = 0;    // frames for this node the codec refused
  std::uint32_t config_accepted = 0;  // ImuConfig frames applied
  std::uint32_t config_rejected = 0;  // ImuConfig frames whose values the board cannot honour
  std::uint32_t param_requests = 0;
  std::uint32_t stores = 0;
};

class ImuBoardNode {
 public:
  // storage may be null (nothing persisted). The node id is config.node_id.
  ImuBoardNode(hw::CanController& can, hw::SpiMaster& spi, hw::ParameterStorage* storage,
               const ImuBoardConfig& defaults);

  // Loads stored parameters (if any are valid), starts the acquisition. false if neither the
  // stored nor the default configuration is valid.
  bool start(std::uint64_t now_us);
  void on_cycle(std::uint64_t now_us);
  std::uint32_t cycle_period_us() const;

  // The board's supply as its ADC measures it (ImuBoardStatus).
  void set_supply_voltage(float volts) { supply_V_ = volts; }

  const Acquisition& acquisition() const { return acq_; }
  const ImuBoardConfig& config() const { return config_; }
  can::NodeState state() const { return state_; }
  const NodeCounters& counters() const { return counters_; }
  const node::TxCounters& tx_counters() const { return port_.tx_counters(); }

 private:
  bool apply(const ImuBoardConfig& candidate);
  void reset_schedules();
  void update_state();
  void stream(std::uint64_t now_us);
  void send_quaternions();
  void send_raw();
  void send_board_status();
  void send_heartbeat(std::uint64_t now_us);
  void receive();
  void handle(const can::ImuConfig& m);
  void handle(const can::ParamRequest& m);
  void handle(const can::NodeControl& m);

  node::CanPort port_;
  hw::ParameterStorage* storage_;
  ImuBoardConfig config_;
  Acquisition acq_;
  can::NodeState state_ = can::NodeState::kBoot;
  node::Periodic quat_period_;
  node::Periodic status_period_;
  node::Periodic heartbeat_period_;
  node::Periodic raw_period_;
  can::E2eCounter quat_counter_[3];
  can::E2eCounter raw_counter_;
  can::E2eCounter status_counter_;
  can::E2eCounter heartbeat_counter_;
  std::uint32_t last_spi_errors_ = 0;
  float supply_V_ = 0.0f;
  NodeCounters counters_{};
};

}  // namespace plantar::imu_board
