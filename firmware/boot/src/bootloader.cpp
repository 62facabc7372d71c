#include "plantar/boot/bootloader.hpp"

#include "plantar/can/heartbeat.hpp"

namespace plantar::boot {

BootDecision decide(hw::ImageFlash& flash, std::uint16_t board_id, bool stay_requested) {
  BootDecision d{BootReason::kRunApplication, check_image(flash, board_id, true)};
  if (stay_requested) {
    d.reason = BootReason::kStayRequested;
  } else if (d.image.status != ImageStatus::kValid) {
    d.reason = BootReason::kNoValidImage;
  }
  return d;
}

BootloaderNode::BootloaderNode(hw::ImageFlash& flash, hw::CanController& can,
                               const hw::Clock& clock, std::uint8_t node_id, std::uint16_t board_id,
                               Version version)
    : flash_(&flash),
      clock_(&clock),
      board_id_(board_id),
      version_(version),
      port_(can, node_id),
      server_(flash, port_, board_id, version),
      control_rx_(can::E2eConfig{3, 0xFFFFFFFFu}),
      heartbeat_every_(static_cast<std::uint32_t>(can::Heartbeat::kInfo.cycle_time_ms) * 1000u),
      start_us_(clock.now_us()) {}

void BootloaderNode::poll(std::uint32_t max_frames) {
  const std::uint64_t now_us = clock_->now_us();
  can::Frame frame{};
  for (std::uint32_t n = 0; n < max_frames && port_.receive(frame); ++n) {
    if ((frame.id & ~can::kNodeIdMask) == can::NodeControl::kInfo.base_id) {
      on_node_control(frame, now_us);
    } else {
      server_.on_frame(frame);
    }
  }
  leave_ = leave_ || server_.boot_requested();
  if (heartbeat_every_.due(now_us)) {
    send_heartbeat(now_us);
  }
}

void BootloaderNode::on_node_control(const can::Frame& frame, std::uint64_t now_us) {
  can::NodeControl m{};
  if ((frame.id & can::kNodeIdMask) != port_.node_id() || !can::decode(frame, m).ok()) {
    return;
  }
  const can::E2eStatus s = control_rx_.on_frame(frame, now_us);
  if (s != can::E2eStatus::kOk && s != can::E2eStatus::kOkSomeLost) {
    return;
  }
  // "reboot" leaves for a valid application; with none there is nowhere to go: stay.
  if (m.command == can::Command::kReboot &&
      check_image(*flash_, board_id_, true).status == ImageStatus::kValid) {
    leave_ = true;
  }
}

void BootloaderNode::send_heartbeat(std::uint64_t now_us) {
  can::Heartbeat m{};
  m.alive_counter = heartbeat_counter_.next();
  m.node_state = can::NodeState::kBootloader;
  m.node_type = can::NodeType::kMotorDriver;
  m.uptime_s = can::heartbeat_uptime_s(now_us - start_us_);
  m.fw_major = version_.major;
  m.fw_minor = version_.minor;
  m.fw_patch = version_.patch;
  port_.send(m);
}

}  // namespace plantar::boot
