// A CAN / CAN FD frame as the codec sees it: independent of SocketCAN so firmware can use it.
#pragma once

#include <array>
#include <cstdint>

namespace plantar::can {

inline constexpr std::uint8_t kClassicMaxLength = 8;
inline constexpr std::uint8_t kFdMaxLength = 64;
inline constexpr std::uint32_t kStandardIdMask = 0x7FFU;

struct Frame {
  std::uint32_t id = 0;          // 11-bit standard identifier (the protocol uses no extended ids)
  std::uint8_t length = 0;       // payload bytes: 0..8 classic, 0..8/12/16/20/24/32/48/64 FD
  bool fd = false;               // FD frame format (FDF)
  bool bit_rate_switch = false;  // BRS, FD only
  std::array<std::uint8_t, kFdMaxLength> data{};
};

// CAN FD only allows these payload lengths (DLC 0..15 mapping).
constexpr bool is_valid_fd_length(std::uint8_t length) noexcept {
  return length <= 8 || length == 12 || length == 16 || length == 20 || length == 24 ||
         length == 32 || length == 48 || length == 64;
}

constexpr std::uint8_t dlc_from_length(std::uint8_t length) noexcept {
  constexpr std::array<std::uint8_t, 7> kFdLengths{12, 16, 20, 24, 32, 48, 64};
  if (length <= 8) return length;
  for (std::uint8_t i = 0; i < kFdLengths.size(); ++i) {
    if (length <= kFdLengths[i]) return static_cast<std::uint8_t>(9 + i);
  }
  return 15;
}

constexpr std::uint8_t length_from_dlc(std::uint8_t dlc) noexcept {
  constexpr std::array<std::uint8_t, 16> kLengths{0, 1,  2,  3,  4,  5,  6,  7,
                                                  8, 12, 16, 20, 24, 32, 48, 64};
  return kLengths[dlc & 0x0FU];
}

}  // namespace plantar::can
