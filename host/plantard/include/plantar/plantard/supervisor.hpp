// Node supervision: what each configured node last said (heartbeat: node state and firmware
// version; MotorFeedback: drive state, joint state; MotorStatus: fault code) and whether it is
// alive: a heartbeat makes it alive, and it stays alive while it is heard - a heartbeat or an
// E2E-valid frame - within heartbeat_timeout_periods x the DBC's heartbeat period (a lossy bus
// that takes three heartbeats in a row while the 1 kHz feedback gets through is not a lost
// node). E2E-protected frames (MotorFeedback, ImuQuatA/B/C, ImuRaw) are used only when their
// CRC holds and their alive counter follows the last one; the others are counted and dropped
// (a corrupted, duplicated or late frame never reaches a topic). Changes are reported so the
// daemon publishes NodeHealth on change. Time is any monotonic nanosecond clock: the kernel
// receive time of frames live, the log's time in replay.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "plantar/can/e2e.hpp"
#include "plantar/can/messages.hpp"
#include "plantar/plantard/config.hpp"

namespace plantar::plantard {

inline constexpr std::uint8_t kNoDriveState = 255;
inline constexpr int kImusPerBoard = 13;  // ImuBoardStatus.imu_present_mask: bit k = IMU k
// The prefix of the alarms an IMU board's own status raises (the board's fault code follows).
inline constexpr const char* kImuBoardAlarm = "imu board: ";

struct NodeStatus {
  const NodeConfig* config = nullptr;
  bool alive = false;
  bool ever_seen = false;
  std::int64_t last_heartbeat_ns = 0;
  can::NodeState node_state = can::NodeState::kBoot;
  std::uint8_t drive_state = kNoDriveState;  // can::State of a motor driver
  std::string firmware_version;
  std::uint32_t fault_code = 0;  // motor drivers: first latched (MotorStatus); IMU boards: current
  std::string alarm;
  // Motor drivers: the latest feedback.
  double position_rad = 0, velocity_rad_s = 0, torque_Nm = 0;
  bool has_feedback = false;
  std::int64_t feedback_ns = 0;
  std::uint32_t losses = 0;  // times it was declared lost
  // Restarts seen while alive: the Heartbeat's uptime went back (a reset shorter than the loss
  // timeout, or the bootloader handing over to a new application).
  std::uint32_t reboots = 0;
  std::uint32_t uptime_s = 0;   // the last Heartbeat's
  can::Frame last_heartbeat{};  // the last one taken, whole: what a duplicate repeats
  bool changed = true;          // to publish
  // Liveness: the last heartbeat or E2E-valid frame.
  std::int64_t last_heard_ns = 0;
  // Whether the frame on_frame last handled was used (false: not decodable, or refused by E2E).
  bool frame_used = false;
  // E2E receivers of the protected messages it sends, by base id.
  std::map<std::uint32_t, can::E2eReceiver> e2e;
  // Protected frames refused: CRC wrong, alive counter repeated, or out of sequence.
  std::uint64_t e2e_crc_errors = 0, e2e_repeated = 0, e2e_wrong_sequence = 0;
};

// The node's alive episodes so far: its first, then one more for each loss and each reboot.
inline std::uint32_t episode(const NodeStatus& s) {
  return s.losses + s.reboots + 1;
}

// Whether frames of this base id carry E2E protection (CRC-8 + alive counter, the DBC's).
bool e2e_protected(std::uint32_t base_id);

class NodeSupervisor {
 public:
  explicit NodeSupervisor(const PlantardConfig& config);

  // A frame from bus `bus_index` (the config's order). Returns the node it concerned, if any.
  NodeStatus* on_frame(std::size_t bus_index, const can::Frame& frame, std::int64_t now_ns);
  // Declares nodes lost whose heartbeat is overdue; returns how many changed state.
  int poll(std::int64_t now_ns);
  void set_alarm(NodeStatus& node, const std::string& alarm);

  std::vector<NodeStatus>& nodes() { return nodes_; }
  NodeStatus* find(std::size_t bus_index, std::uint8_t node_id);
  NodeStatus* find_joint(const std::string& joint);
  std::size_t bus_index(const NodeStatus& node) const;
  bool all_alive() const;
  std::int64_t timeout_ns() const { return timeout_ns_; }

 private:
  void on_imu_board_status(NodeStatus& s, const can::ImuBoardStatus& st);

  const PlantardConfig* config_;
  std::vector<NodeStatus> nodes_;
  std::int64_t timeout_ns_;
};

}  // namespace plantar::plantard
