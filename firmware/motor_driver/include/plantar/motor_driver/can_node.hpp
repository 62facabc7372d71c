// The motor driver's CAN node (can_defs/README.md): receives NodeControl, MotorCommand,
// JointCommandGroup (its slot), ParamRequest and TimeSync; sends MotorFeedback (1 kHz),
// MotorStatus (100 Hz) and Heartbeat (10 Hz) at the DBC's cycle times. Commands pass the E2E
// check (CRC bound to the CAN id, alive counter) or are dropped and counted. Parameters are
// read and written through the parameter table (parameters.hpp), only with the power stage off
// (a write rebuilds the control loops), and saved to / loaded from the parameter storage.
//
// poll() runs outside the PWM interrupt (the main loop on the MCU, the simulation loop on the
// host): it never blocks and does a bounded amount of work per call.
#pragma once

#include <cstdint>

#include "plantar/can/e2e.hpp"
#include "plantar/can/joint_command_group.hpp"
#include "plantar/hw/can_controller.hpp"
#include "plantar/hw/motor_io.hpp"
#include "plantar/motor_driver/motor_driver.hpp"
#include "plantar/motor_driver/parameters.hpp"
#include "plantar/node/can_port.hpp"
#include "plantar/node/param_store.hpp"
#include "plantar/node/periodic.hpp"

namespace plantar::motor_driver {

struct FirmwareVersion {
  std::uint8_t major, minor, patch;
};

// This build's version (the project version in the top-level CMakeLists.txt).
inline constexpr FirmwareVersion kFirmwareVersion{
    PLANTAR_FW_VERSION_MAJOR, PLANTAR_FW_VERSION_MINOR, PLANTAR_FW_VERSION_PATCH};

struct NodeCounters {
  CommandOutcome last_command = CommandOutcome::kAccepted;
  std::uint32_t commands = 0;
  std::uint32_t clamped = 0;
  std::uint32_t rejected = 0;
  std::uint32_t e2e_errors = 0;  // every protected frame refused: CRC, repeated, out of sequence
  std::uint32_t e2e_crc_errors = 0;  // of those, the CRC failures (corruption)
  std::uint32_t decode_errors = 0;
};

enum class NodeRequest : std::uint8_t { kNone, kReboot, kEnterBootloader };

class MotorDriverNode {
 public:
  // `config` is the configuration the driver was built with (the node writes parameters into
  // it); `defaults` is what "restore defaults" goes back to.
  MotorDriverNode(MotorDriver& driver, MotorDriverConfig& config, const MotorDriverConfig& defaults,
                  hw::CanController& can, hw::ParameterStorage& storage, const hw::Clock& clock,
                  FirmwareVersion version);

  // Loads the stored parameters (falling back to the defaults on any error) and applies them.
  node::StoreResult boot();
  // Handles at most max_frames received frames, then sends what is due.
  void poll(std::uint32_t max_frames = 32);

  std::uint8_t node_id() const { return port_.node_id(); }
  NodeRequest pending_request() const { return request_; }
  const NodeCounters& counters() const { return counters_; }
  const node::TxCounters& tx_counters() const { return port_.tx_counters(); }
  std::int64_t host_time_offset_us() const { return host_offset_us_; }

 private:
  void on_frame(const can::Frame& frame, std::uint64_t now_us);
  bool e2e_accept(can::E2eReceiver& receiver, const can::Frame& frame, std::uint64_t now_us);
  // Decodes an E2E-protected message and passes it through its receiver; counts failures.
  template <typename Message>
  bool decode_protected(const can::Frame& frame, Message& m, can::E2eReceiver& receiver,
                        std::uint64_t now_us);
  void on_node_control(const can::NodeControl& m);
  // has_gains: the frame carries kp/kd (JointCommandGroup), so impedance mode is possible.
  void on_joint_command(can::Mode mode, const can::JointSlotCommand& command, bool has_gains);
  void on_param_request(const can::ParamRequest& m);
  node::ParamOutcome handle_special_param(const can::ParamRequest& m, bool& handled);
  node::ParamOutcome read_diagnostic(std::uint8_t subindex) const;
  void finish_calibration();
  void send_feedback();
  void send_status();
  void send_heartbeat(std::uint64_t now_us);

  MotorDriver* driver_;
  MotorDriverConfig* config_;
  const MotorDriverConfig* defaults_;
  hw::ParameterStorage* storage_;
  const hw::Clock* clock_;
  FirmwareVersion version_;
  node::CanPort port_;
  std::uint8_t group_;  // JointCommandGroup this node listens to (1 or 2)
  std::uint8_t slot_;   // its slot in the group (0..5)
  can::E2eReceiver control_rx_;
  can::E2eReceiver command_rx_;
  can::E2eReceiver group_rx_;
  can::E2eCounter feedback_counter_;
  can::E2eCounter status_counter_;
  can::E2eCounter heartbeat_counter_;
  node::Periodic feedback_every_;
  node::Periodic status_every_;
  node::Periodic heartbeat_every_;
  NodeCounters counters_{};
  node::StoreResult store_status_{node::StoreResult::kEmpty};
  NodeRequest request_{NodeRequest::kNone};
  CalibrationStatus seen_calibration_{CalibrationStatus::kIdle};
  bool holding_{false};
  float hold_position_rad_{0};
  std::int64_t host_offset_us_{0};
  std::uint64_t boot_us_{0};
};

}  // namespace plantar::motor_driver
