// A frame as the host sees it on SocketCAN or in a candump log: the codec's Frame plus the
// Linux id flags, the FD flags and the receive time.
#pragma once

#include <cstdint>

#include <plantar/can/frame.hpp>

namespace plantar::can {

// Linux can_id flag bits (linux/can.h), kept here so log code needs no Linux header.
inline constexpr std::uint32_t kEffFlag = 0x80000000U;  // 29-bit extended id
inline constexpr std::uint32_t kRtrFlag = 0x40000000U;  // remote request
inline constexpr std::uint32_t kErrFlag = 0x20000000U;  // error frame
inline constexpr std::uint32_t kEffMask = 0x1FFFFFFFU;
// FD flags (linux/can.h): the hex digit after "##" in candump logs.
inline constexpr std::uint8_t kFdFlagBrs = 0x01;
inline constexpr std::uint8_t kFdFlagEsi = 0x02;
inline constexpr std::uint8_t kFdFlagFdf = 0x04;

struct TimedFrame {
  Frame frame;                    // frame.id carries the flag bits above, as Linux's can_id
  std::uint8_t fd_flags = 0;      // BRS/ESI/FDF as received (FD frames only)
  std::int64_t timestamp_ns = 0;  // kernel receive time (CLOCK_REALTIME), or the log's time

  bool is_error_frame() const noexcept { return (frame.id & kErrFlag) != 0; }
  bool is_extended() const noexcept { return (frame.id & kEffFlag) != 0; }
  bool is_remote() const noexcept { return (frame.id & kRtrFlag) != 0; }
};

}  // namespace plantar::can
