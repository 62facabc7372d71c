#include <plantar/can/error_frame.hpp>

#include <linux/can.h>
#include <linux/can/error.h>

namespace plantar::can {

std::string_view to_string(BusState state) noexcept {
  switch (state) {
    case BusState::kErrorActive:
      return "error_active";
    case BusState::kErrorWarning:
      return "error_warning";
    case BusState::kErrorPassive:
      return "error_passive";
    case BusState::kBusOff:
      return "bus_off";
  }
  return "?";
}

bool parse_error_frame(const Frame& frame, ErrorFrameInfo& info) noexcept {
  if ((frame.id & CAN_ERR_FLAG) == 0) return false;
  info = ErrorFrameInfo{};
  const std::uint32_t cls = frame.id & CAN_ERR_MASK;
  info.error_class = cls;
  info.tx_timeout = (cls & CAN_ERR_TX_TIMEOUT) != 0;
  info.lost_arbitration = (cls & CAN_ERR_LOSTARB) != 0;
  info.controller_problem = (cls & CAN_ERR_CRTL) != 0;
  info.protocol_violation = (cls & CAN_ERR_PROT) != 0;
  info.transceiver_problem = (cls & CAN_ERR_TRX) != 0;
  info.no_ack = (cls & CAN_ERR_ACK) != 0;
  info.bus_off = (cls & CAN_ERR_BUSOFF) != 0;
  info.bus_error = (cls & CAN_ERR_BUSERROR) != 0;
  info.restarted = (cls & CAN_ERR_RESTARTED) != 0;
  if (info.controller_problem) {
    const std::uint8_t ctrl = frame.data[1];  // CAN_ERR_CRTL_* in data[1]
    info.rx_overflow = (ctrl & CAN_ERR_CRTL_RX_OVERFLOW) != 0;
    info.tx_overflow = (ctrl & CAN_ERR_CRTL_TX_OVERFLOW) != 0;
    info.warning = (ctrl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0;
    info.error_passive = (ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0;
    info.back_to_active = (ctrl & CAN_ERR_CRTL_ACTIVE) != 0;
  }
  // Error counters in data[6] (tx) and data[7] (rx) when the driver reports them.
  if (frame.length >= 8 && (cls & CAN_ERR_CNT) != 0) {
    info.tx_error_counter = frame.data[6];
    info.rx_error_counter = frame.data[7];
  }
  return true;
}

BusState next_bus_state(BusState current, const ErrorFrameInfo& info) noexcept {
  if (info.bus_off) return BusState::kBusOff;
  if (info.restarted || info.back_to_active) return BusState::kErrorActive;
  if (info.error_passive) return BusState::kErrorPassive;
  if (info.warning) return current == BusState::kErrorPassive ? current : BusState::kErrorWarning;
  return current;
}

}  // namespace plantar::can
