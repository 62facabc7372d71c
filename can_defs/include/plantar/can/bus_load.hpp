// Bus-load budget with worst-case bit stuffing, for classic CAN and CAN FD, 11-bit ids.
//
// Classic (Davis, Burns, Bril, Lukkien 2007): 8n + 47 + floor((34 + 8n - 1) / 4) bits, i.e.
// 34 + 8n stuffable bits (SOF .. CRC), 13 fixed bits (CRC delim, ACK, ACK delim, EOF 7) and the
// 3-bit intermission. 8 bytes -> 135 bits.
//
// CAN FD (ISO 11898-1:2015) with bit-rate switch:
//   nominal rate: SOF, id 11, RRS, IDE, FDF, res, BRS = 17 bits + floor(16/4) = 4 stuff bits,
//                 and CRC delim, ACK, ACK delim, EOF 7, intermission 3 = 13 bits     -> 34 bits
//   data rate:    ESI, DLC 4, 8n data bits, the dynamic stuff bits of the whole SOF..data run
//                 minus the 4 already counted, stuff count 4, CRC 17 (n <= 16) or 21, and the
//                 fixed stuff bits ceil((4 + crc) / 4).
// Without BRS all bits run at the nominal rate. The CRC delimiter is counted at the nominal rate
// (it is where the switch back happens), which errs on the safe side.
#pragma once

#include <cstddef>
#include <cstdint>

#include <plantar/can/codec_support.hpp>

namespace plantar::can {

struct BusConfig {
  bool fd = false;                        // FD-capable bus: every frame is sent as FD
  std::uint32_t nominal_bps = 1'000'000;  // arbitration rate
  std::uint32_t data_bps = 1'000'000;     // data-phase rate with BRS (FD only)
};

inline constexpr BusConfig kClassic1M{false, 1'000'000, 1'000'000};
inline constexpr BusConfig kFd1M5M{true, 1'000'000, 5'000'000};
inline constexpr BusConfig kFd1M8M{true, 1'000'000, 8'000'000};  // FDCAN's and MCP2518FD's maximum

constexpr std::uint32_t classic_frame_bits(std::uint32_t payload_bytes) noexcept {
  const std::uint32_t data_bits = 8U * payload_bytes;
  return data_bits + 47U + (34U + data_bits - 1U) / 4U;
}

struct FdFrameBits {
  std::uint32_t nominal_bits;  // at the arbitration rate
  std::uint32_t data_bits;     // at the data rate (with BRS)
};

constexpr FdFrameBits fd_frame_bits(std::uint32_t payload_bytes) noexcept {
  constexpr std::uint32_t kArbitrationBits = 17;
  constexpr std::uint32_t kArbitrationStuff = (kArbitrationBits - 1U) / 4U;
  constexpr std::uint32_t kTailBits = 13;
  const std::uint32_t data_field_bits = 5U + 8U * payload_bytes;  // ESI + DLC + data
  const std::uint32_t dynamic_stuff =
      (kArbitrationBits + data_field_bits - 1U) / 4U - kArbitrationStuff;
  const std::uint32_t crc_bits = payload_bytes <= 16 ? 17U : 21U;
  const std::uint32_t fixed_stuff = (4U + crc_bits + 3U) / 4U;
  return {kArbitrationBits + kArbitrationStuff + kTailBits,
          data_field_bits + dynamic_stuff + 4U + crc_bits + fixed_stuff};
}

// Worst-case transmission time of one instance of `message` on `bus`, in nanoseconds. On a
// classic bus a message longer than 8 bytes cannot be sent at all; it is costed as
// ceil(length / 8) full classic frames (a lower bound) and flagged by fits_classic().
constexpr double frame_time_ns(const MessageInfo& message, const BusConfig& bus) noexcept {
  const double nominal_bit_ns = 1e9 / static_cast<double>(bus.nominal_bps);
  if (!bus.fd) {
    const std::uint32_t frames = (message.length + 7U) / 8U;
    const std::uint32_t last = message.length - 8U * (frames > 0 ? frames - 1U : 0U);
    const std::uint32_t bits = (frames > 0 ? (frames - 1U) * classic_frame_bits(8) : 0U) +
                               classic_frame_bits(frames > 0 ? last : 0U);
    return static_cast<double>(bits) * nominal_bit_ns;
  }
  // On an FD bus every node sends FD frames with BRS (the DBC's VFrameFormat says which
  // messages need FD; the shorter ones gain from BRS too).
  const FdFrameBits bits = fd_frame_bits(message.length);
  const double data_bit_ns = 1e9 / static_cast<double>(bus.data_bps);
  return static_cast<double>(bits.nominal_bits) * nominal_bit_ns +
         static_cast<double>(bits.data_bits) * data_bit_ns;
}

constexpr bool fits_classic(const MessageInfo& message) noexcept {
  return message.length <= kClassicMaxLength;
}

// `instances` copies of a periodic message (e.g. 6 drivers each sending MotorFeedback).
struct LoadEntry {
  const MessageInfo* message;
  std::uint16_t instances;
};

// Fraction of the bus time (0..1+) used by the periodic messages; event messages (cycle 0)
// are not part of the budget (the margin to 50 % is there for them).
template <std::size_t N>
constexpr double bus_load(const LoadEntry (&entries)[N], const BusConfig& bus) noexcept {
  double busy_ns_per_s = 0.0;
  for (const LoadEntry& entry : entries) {
    if (entry.message->cycle_time_ms == 0) continue;
    const double per_second = 1000.0 / static_cast<double>(entry.message->cycle_time_ms);
    busy_ns_per_s +=
        static_cast<double>(entry.instances) * per_second * frame_time_ns(*entry.message, bus);
  }
  return busy_ns_per_s / 1e9;
}

}  // namespace plantar::can
