// SocketCAN error frames (linux/can/error.h) -> controller state. Pure functions, unit-testable
// with hand-built frames; the transport feeds every received error frame through them.
#pragma once

#include <cstdint>
#include <string_view>

#include <plantar/can/timed_frame.hpp>

namespace plantar::can {

enum class BusState : std::uint8_t { kErrorActive, kErrorWarning, kErrorPassive, kBusOff };

std::string_view to_string(BusState state) noexcept;

struct ErrorFrameInfo {
  std::uint32_t error_class = 0;  // CAN_ERR_* class bits of the id
  bool tx_timeout = false;
  bool lost_arbitration = false;
  bool controller_problem = false;
  bool protocol_violation = false;
  bool transceiver_problem = false;
  bool no_ack = false;
  bool bus_off = false;
  bool bus_error = false;
  bool restarted = false;
  bool rx_overflow = false;
  bool tx_overflow = false;
  bool warning = false;         // rx or tx error counter >= 96
  bool error_passive = false;   // rx or tx error counter >= 128
  bool back_to_active = false;  // controller reports error-active again
  std::uint8_t tx_error_counter = 0;
  std::uint8_t rx_error_counter = 0;
};

// Decodes an error frame (frame.id has kErrFlag); returns false for a non-error frame.
bool parse_error_frame(const Frame& frame, ErrorFrameInfo& info) noexcept;

// Next controller state after an error frame; unchanged if the frame says nothing about it.
BusState next_bus_state(BusState current, const ErrorFrameInfo& info) noexcept;

}  // namespace plantar::can
