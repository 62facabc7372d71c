// CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xor-out 0xFF, no reflection), as used by AUTOSAR
// E2E profiles 1/11. Check value over ASCII "123456789" is 0x4B.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace plantar::can {

inline constexpr std::uint8_t kCrc8Poly = 0x1DU;
inline constexpr std::uint8_t kCrc8Init = 0xFFU;
inline constexpr std::uint8_t kCrc8XorOut = 0xFFU;

namespace detail {
constexpr std::array<std::uint8_t, 256> make_crc8_table() noexcept {
  std::array<std::uint8_t, 256> table{};
  for (std::size_t i = 0; i < table.size(); ++i) {
    auto crc = static_cast<std::uint8_t>(i);
    for (int bit = 0; bit < 8; ++bit) {
      const bool msb = (crc & 0x80U) != 0;
      crc = static_cast<std::uint8_t>(crc << 1U);
      if (msb) crc = static_cast<std::uint8_t>(crc ^ kCrc8Poly);
    }
    table[i] = crc;
  }
  return table;
}
inline constexpr std::array<std::uint8_t, 256> kCrc8Table = make_crc8_table();
}  // namespace detail

// Continues a running (not yet xor-ed) CRC register over `length` bytes.
constexpr std::uint8_t crc8_j1850_update(std::uint8_t reg, const std::uint8_t* data,
                                         std::size_t length) noexcept {
  for (std::size_t i = 0; i < length; ++i) {
    reg = detail::kCrc8Table[static_cast<std::uint8_t>(reg ^ data[i])];
  }
  return reg;
}

constexpr std::uint8_t crc8_j1850(const std::uint8_t* data, std::size_t length) noexcept {
  return static_cast<std::uint8_t>(crc8_j1850_update(kCrc8Init, data, length) ^ kCrc8XorOut);
}

// E2E CRC of a protected frame: over the data id (low byte, then high byte) and the payload
// without its CRC byte (byte 0). Binding the id means a frame re-routed to another node's id,
// or another message's id, fails the check.
constexpr std::uint8_t e2e_crc(std::uint16_t data_id, const std::uint8_t* payload,
                               std::size_t length) noexcept {
  const std::array<std::uint8_t, 2> id_bytes{static_cast<std::uint8_t>(data_id & 0xFFU),
                                             static_cast<std::uint8_t>(data_id >> 8U)};
  std::uint8_t reg = crc8_j1850_update(kCrc8Init, id_bytes.data(), id_bytes.size());
  if (length > 1) reg = crc8_j1850_update(reg, payload + 1, length - 1);
  return static_cast<std::uint8_t>(reg ^ kCrc8XorOut);
}

}  // namespace plantar::can
