#include "plantar/plantard/supervisor.hpp"

#include <algorithm>

#include "plantar/can/message_lookup.hpp"

namespace plantar::plantard {
namespace {

bool same_frame(const can::Frame& a, const can::Frame& b) {
  return a.id == b.id && a.length == b.length &&
         std::equal(a.data.begin(), a.data.begin() + a.length, b.data.begin());
}

std::string version(const can::Heartbeat& hb) {
  return std::to_string(hb.fw_major) + "." + std::to_string(hb.fw_minor) + "." +
         std::to_string(hb.fw_patch);
}

// Refuses (and counts) a protected frame that fails the E2E check. Data usable: CRC good and
// the counter one ahead of the last, or two (one frame lost); a repeated counter is a
// duplicate, any other jump a frame out of order or too many lost. The Heartbeat is the
// exception: one whose counter jumped, or came round to the last one's with other content,
// starts a new sequence (the node restarted, which resets its counters), and the heartbeat is
// how the host learns of that at once. Only a copy of the last heartbeat is a duplicate.
bool e2e_accept(NodeStatus& s, std::uint32_t base, const can::Frame& frame, std::int64_t now_ns) {
  const auto status = s.e2e[base].on_frame(frame, static_cast<std::uint64_t>(now_ns / 1000));
  const bool heartbeat = base == can::Heartbeat::kInfo.base_id;
  switch (status) {
    case can::E2eStatus::kOk:
    case can::E2eStatus::kOkSomeLost:
      return true;
    case can::E2eStatus::kCrcError:
      ++s.e2e_crc_errors;
      return false;
    case can::E2eStatus::kRepeated:
      if (heartbeat && !same_frame(frame, s.last_heartbeat)) return true;
      ++s.e2e_repeated;
      return false;
    case can::E2eStatus::kWrongSequence:
    case can::E2eStatus::kTimeout:
      if (heartbeat) return true;
      ++s.e2e_wrong_sequence;
      return false;
  }
  return false;
}

}  // namespace

// The protected messages a node sends, from the DBC: those the host sends (NodeControl, the
// commands) must not count as hearing from a node when another host tool sends them.
bool e2e_protected(std::uint32_t base_id) {
  const can::MessageInfo* m = can::find_message(base_id);
  return m != nullptr && m->e2e && m->from_node;
}

NodeSupervisor::NodeSupervisor(const PlantardConfig& config)
    : config_(&config),
      timeout_ns_(static_cast<std::int64_t>(config.daemon.heartbeat_timeout_periods) *
                  can::Heartbeat::kInfo.cycle_time_ms * 1000000) {
  for (const NodeConfig& n : config.nodes) {
    NodeStatus s;
    s.config = &n;
    s.alarm = "not seen yet";
    nodes_.push_back(s);
  }
}

NodeStatus* NodeSupervisor::find(std::size_t bus_index, std::uint8_t node_id) {
  const std::string& bus = config_->buses[bus_index].name;
  for (NodeStatus& s : nodes_) {
    if (s.config->id == node_id && s.config->bus == bus) return &s;
  }
  return nullptr;
}

NodeStatus* NodeSupervisor::find_joint(const std::string& joint) {
  for (NodeStatus& s : nodes_) {
    if (s.config->kind == NodeKind::kMotorDriver && s.config->joint == joint) return &s;
  }
  return nullptr;
}

std::size_t NodeSupervisor::bus_index(const NodeStatus& node) const {
  for (std::size_t i = 0; i < config_->buses.size(); ++i) {
    if (config_->buses[i].name == node.config->bus) return i;
  }
  return 0;
}

void NodeSupervisor::set_alarm(NodeStatus& node, const std::string& alarm) {
  if (node.alarm != alarm) {
    node.alarm = alarm;
    node.changed = true;
  }
}

NodeStatus* NodeSupervisor::on_frame(std::size_t bus_index, const can::Frame& frame,
                                     std::int64_t now_ns) {
  const auto node_id = static_cast<std::uint8_t>(frame.id & can::kNodeIdMask);
  const std::uint32_t base = frame.id & ~can::kNodeIdMask;
  NodeStatus* s = find(bus_index, node_id);
  if (s == nullptr) return nullptr;
  s->frame_used = false;
  if (e2e_protected(base)) {
    if (!e2e_accept(*s, base, frame, now_ns)) return s;
    if (s->alive) s->last_heard_ns = now_ns;
  }
  if (base == can::Heartbeat::kInfo.base_id) {
    can::Heartbeat hb{};
    if (!can::decode(frame, hb).ok()) return s;
    const std::string v = version(hb);
    if (!s->alive || hb.node_state != s->node_state || v != s->firmware_version) s->changed = true;
    if (!s->alive && s->ever_seen) set_alarm(*s, "");  // rejoined
    if (s->alive && hb.uptime_s < s->uptime_s) {       // restarted within the loss timeout
      ++s->reboots;
      s->changed = true;
    }
    s->uptime_s = hb.uptime_s;
    s->last_heartbeat = frame;
    s->alive = true;
    s->ever_seen = true;
    s->last_heartbeat_ns = now_ns;
    s->last_heard_ns = now_ns;
    s->node_state = hb.node_state;
    s->firmware_version = v;
    if (s->alarm == "not seen yet" || s->alarm.rfind("lost", 0) == 0) set_alarm(*s, "");
  } else if (base == can::MotorFeedback::kInfo.base_id) {
    can::MotorFeedback fb{};
    if (!can::decode(frame, fb).ok()) return s;
    const auto drive = static_cast<std::uint8_t>(fb.state);
    if (drive != s->drive_state) s->changed = true;
    s->drive_state = drive;
    s->position_rad = fb.position_rad;
    s->velocity_rad_s = fb.velocity_rad_s;
    s->torque_Nm = fb.torque_Nm;
    s->has_feedback = true;
    s->feedback_ns = now_ns;
  } else if (base == can::MotorStatus::kInfo.base_id) {
    can::MotorStatus st{};
    if (!can::decode(frame, st).ok()) return s;
    const auto code = static_cast<std::uint32_t>(st.fault_code);
    if (code != s->fault_code) s->changed = true;
    s->fault_code = code;
  } else if (base == can::ImuBoardStatus::kInfo.base_id) {
    can::ImuBoardStatus st{};
    if (!can::decode(frame, st).ok()) return s;
    on_imu_board_status(*s, st);
  }
  s->frame_used = true;
  return s;
}

// An IMU board's fault is its current condition (the board clears it when the chip answers
// again), not a latch: the health topic follows it both ways. The alarm names the chips missing
// from the present mask; it never replaces a liveness alarm ("lost...", "not seen yet").
void NodeSupervisor::on_imu_board_status(NodeStatus& s, const can::ImuBoardStatus& st) {
  const auto code = static_cast<std::uint32_t>(st.fault_code);
  if (code != s.fault_code) s.changed = true;
  s.fault_code = code;
  const bool imu_alarm = s.alarm.empty() || s.alarm.rfind(kImuBoardAlarm, 0) == 0;
  if (!imu_alarm) return;
  if (st.fault_code == can::ImuBoardStatusFaultCode::kNone) {
    set_alarm(s, "");
    return;
  }
  const std::string name = can::value_name(st.fault_code);  // "" for a code the DBC lacks
  std::string alarm = kImuBoardAlarm + (name.empty() ? "fault " + std::to_string(code) : name);
  std::string missing;
  for (int k = 0; k < kImusPerBoard; ++k) {
    if ((st.imu_present_mask & (1u << k)) == 0)
      missing += (missing.empty() ? "" : ",") + std::to_string(k);
  }
  if (!missing.empty()) alarm += ", not answering: IMU " + missing;
  if (st.fault_code == can::ImuBoardStatusFaultCode::kSpiError)
    alarm += ", " + std::to_string(st.spi_error_count) + " SPI errors";
  set_alarm(s, alarm);
}

int NodeSupervisor::poll(std::int64_t now_ns) {
  int changed = 0;
  for (NodeStatus& s : nodes_) {
    if (s.alive && now_ns - s.last_heard_ns > timeout_ns_) {
      s.alive = false;
      ++s.losses;
      s.drive_state = kNoDriveState;
      s.has_feedback = false;
      // The loss is the E2E timeout: the node's next frames start new sequences. (Its counters
      // went on while it was unheard: after 16 heartbeat periods, say, its next heartbeat would
      // carry the last one's counter and be refused as a repeat.)
      s.e2e.clear();
      set_alarm(s, "lost: nothing heard for " +
                       std::to_string((now_ns - s.last_heard_ns) / 1000000) + " ms");
      s.changed = true;
      ++changed;
    }
  }
  return changed;
}

bool NodeSupervisor::all_alive() const {
  for (const NodeStatus& s : nodes_) {
    if (!s.alive) return false;
  }
  return true;
}

}  // namespace plantar::plantard
