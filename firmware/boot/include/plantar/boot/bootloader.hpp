// The bootloader: at reset, decide() runs the application only if the slot holds a valid,
// committed image for this board and nobody asked to stay (the application's "enter
// bootloader" command sets a flag that survives the reset). Otherwise BootloaderNode serves the
// update protocol, sends its heartbeat (node state "bootloader", the bootloader's version) and
// answers a "boot" command or a NodeControl reboot once a valid image is in place.
#pragma once

#include <cstdint>

#include "plantar/boot/image.hpp"
#include "plantar/boot/update_server.hpp"
#include "plantar/can/e2e.hpp"
#include "plantar/hw/can_controller.hpp"
#include "plantar/hw/motor_io.hpp"
#include "plantar/node/can_port.hpp"
#include "plantar/node/periodic.hpp"

namespace plantar::boot {

enum class BootReason : std::uint8_t {
  kRunApplication = 0,
  kStayRequested = 1,  // the application asked for the bootloader
  kNoValidImage = 2,   // see the ImageCheck for why
};

struct BootDecision {
  BootReason reason;
  ImageCheck image;
  bool run_application() const { return reason == BootReason::kRunApplication; }
};

BootDecision decide(hw::ImageFlash& flash, std::uint16_t board_id, bool stay_requested);

class BootloaderNode {
 public:
  BootloaderNode(hw::ImageFlash& flash, hw::CanController& can, const hw::Clock& clock,
                 std::uint8_t node_id, std::uint16_t board_id, Version version);
  void poll(std::uint32_t max_frames = 64);
  // A valid image was booted by command (update finished, or the host said "reboot").
  bool leave_requested() const { return leave_; }
  const UpdateServer& server() const { return server_; }

 private:
  void on_node_control(const can::Frame& frame, std::uint64_t now_us);
  void send_heartbeat(std::uint64_t now_us);

  hw::ImageFlash* flash_;
  const hw::Clock* clock_;
  std::uint16_t board_id_;
  Version version_;
  node::CanPort port_;
  UpdateServer server_;
  can::E2eReceiver control_rx_;
  can::E2eCounter heartbeat_counter_;
  node::Periodic heartbeat_every_;
  std::uint64_t start_us_;
  bool leave_{false};
};

}  // namespace plantar::boot
