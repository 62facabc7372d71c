// A simulated motor driver's acceptance filter, as a bxCAN's or FDCAN's would be: frames
// addressed to this node, its joint-command group's frame, and TimeSync (addressed to 0).
// Other boards' traffic then never reaches its socket, which in User-Mode Linux saves the
// kernel a delivery per frame and board, and the board a decode.
#pragma once

#include <system_error>

#include "plantar/can/messages.hpp"
#include "plantar/can/socketcan_controller.hpp"

namespace plantar::simnode {

inline void accept_addressed_frames_only(can::SocketCanController& c, int node_id) {
  const auto node_mask = static_cast<std::uint32_t>(can::kNodeIdMask);
  const std::uint32_t exact = can::kStandardIdMask;
  const auto group = static_cast<std::uint32_t>((node_id - 1) / 6 + 1);
  const std::error_code ec =
      c.bus().set_filters({{static_cast<std::uint32_t>(node_id), node_mask},
                           {can::JointCommandGroup::kInfo.base_id | group, exact},
                           {can::TimeSync::kInfo.base_id, exact}});
  if (ec) throw std::system_error(ec, "CAN acceptance filter");
}

}  // namespace plantar::simnode
