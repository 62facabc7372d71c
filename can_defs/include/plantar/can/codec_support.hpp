// Building blocks of the generated codec (plantar/can/messages.hpp): status type, signal
// metadata, little-endian (Intel) bit packing and rounding. constexpr, no heap, no exceptions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include <plantar/can/crc8.hpp>
#include <plantar/can/frame.hpp>

namespace plantar::can {

enum class Error : std::uint8_t {
  kOk = 0,
  kUnknownId,    // id maps to no message of the DBC
  kWrongLength,  // DLC / payload length differs from the DBC's
  kWrongFormat,  // FD-only message in a classic frame
  kBadNodeId,    // node id outside 1..63 for a node-addressed message
  kOutOfRange,   // physical (encode) or raw (decode) value outside the DBC's [min|max]
  kCrcError,     // E2E CRC mismatch
};
inline constexpr std::size_t kErrorCount = 7;

constexpr std::string_view to_string(Error e) noexcept {
  switch (e) {
    case Error::kOk:
      return "ok";
    case Error::kUnknownId:
      return "unknown_id";
    case Error::kWrongLength:
      return "wrong_length";
    case Error::kWrongFormat:
      return "wrong_format";
    case Error::kBadNodeId:
      return "bad_node_id";
    case Error::kOutOfRange:
      return "out_of_range";
    case Error::kCrcError:
      return "crc_error";
  }
  return "?";
}

inline constexpr std::uint8_t kNoSignal = 0xFFU;

// Result of encode/decode: the error and, for kOutOfRange, which signal (index in kSignals).
struct Status {
  Error error = Error::kOk;
  std::uint8_t signal = kNoSignal;
  constexpr bool ok() const noexcept { return error == Error::kOk; }
  friend constexpr bool operator==(const Status&, const Status&) = default;
};

// One SG_ line of the DBC, as the generator read it (tests compare it with their own parse).
struct SignalInfo {
  std::string_view name;
  std::uint16_t start_bit;
  std::uint8_t length_bits;
  bool little_endian;
  bool is_signed;
  double factor;
  double offset;
  double minimum;
  double maximum;
  std::string_view unit;
};

// One BO_ of the DBC plus its attributes.
struct MessageInfo {
  std::string_view name;
  std::uint32_t base_id;
  std::uint8_t length;
  bool fd;
  bool bit_rate_switch;
  std::uint16_t cycle_time_ms;  // 0 = event-driven
  bool node_addressed;          // id = base_id | node id
  bool e2e;                     // byte 0 CRC, byte 1 bits 0..3 alive counter
  bool from_node;               // sent by the nodes (the DBC's transmitter is not the Host)
};

inline constexpr std::uint32_t kNodeIdMask = 0x3FU;
inline constexpr std::uint8_t kMinNodeId = 1;
inline constexpr std::uint8_t kMaxNodeId = 63;

namespace detail {

// Reads `length` bits starting at bit `start` (Intel order: bit i is bit i%8 of byte i/8).
constexpr std::uint64_t get_bits_le(const std::uint8_t* data, unsigned start,
                                    unsigned length) noexcept {
  std::uint64_t value = 0;
  for (unsigned i = 0; i < length; ++i) {
    const unsigned bit = start + i;
    const auto b = static_cast<std::uint64_t>((data[bit / 8U] >> (bit % 8U)) & 1U);
    value |= b << i;
  }
  return value;
}

constexpr void set_bits_le(std::uint8_t* data, unsigned start, unsigned length,
                           std::uint64_t value) noexcept {
  for (unsigned i = 0; i < length; ++i) {
    const unsigned bit = start + i;
    const auto mask = static_cast<std::uint8_t>(1U << (bit % 8U));
    if (((value >> i) & 1U) != 0) {
      data[bit / 8U] = static_cast<std::uint8_t>(data[bit / 8U] | mask);
    } else {
      data[bit / 8U] = static_cast<std::uint8_t>(data[bit / 8U] & ~mask);
    }
  }
}

constexpr std::int64_t sign_extend(std::uint64_t raw, unsigned length) noexcept {
  if (length >= 64) return static_cast<std::int64_t>(raw);
  const std::uint64_t sign_bit = std::uint64_t{1} << (length - 1U);
  if ((raw & sign_bit) == 0) return static_cast<std::int64_t>(raw);
  return static_cast<std::int64_t>(raw | ~((sign_bit << 1U) - 1U));
}

constexpr std::uint64_t to_twos_complement(std::int64_t raw, unsigned length) noexcept {
  const auto bits = static_cast<std::uint64_t>(raw);
  if (length >= 64) return bits;
  return bits & ((std::uint64_t{1} << length) - 1U);
}

// Round half away from zero; the caller has range-checked x so the cast is defined.
constexpr std::int64_t round_to_int(float x) noexcept {
  return static_cast<std::int64_t>(x >= 0.0F ? x + 0.5F : x - 0.5F);
}

constexpr bool id_matches(std::uint32_t id, std::uint32_t base_id, bool node_addressed) noexcept {
  return node_addressed ? (id & ~kNodeIdMask) == base_id : id == base_id;
}

// Common checks of a received frame against a message definition.
constexpr Status check_frame(const Frame& frame, const MessageInfo& info) noexcept {
  if (!id_matches(frame.id, info.base_id, info.node_addressed)) return {Error::kUnknownId};
  if (info.node_addressed && (frame.id & kNodeIdMask) < kMinNodeId) return {Error::kBadNodeId};
  if (frame.length != info.length) return {Error::kWrongLength};
  if (info.length > kClassicMaxLength && !frame.fd) return {Error::kWrongFormat};
  if (info.e2e && frame.data[0] != e2e_crc(static_cast<std::uint16_t>(frame.id), frame.data.data(),
                                           frame.length)) {
    return {Error::kCrcError};
  }
  return {};
}

constexpr Status start_frame(Frame& frame, const MessageInfo& info, std::uint8_t node_id) noexcept {
  if (info.node_addressed && (node_id < kMinNodeId || node_id > kMaxNodeId)) {
    return {Error::kBadNodeId};
  }
  frame = Frame{};
  frame.id = info.node_addressed ? (info.base_id | node_id) : info.base_id;
  frame.length = info.length;
  frame.fd = info.fd;
  frame.bit_rate_switch = info.fd && info.bit_rate_switch;
  return {};
}

constexpr void finish_frame(Frame& frame, const MessageInfo& info) noexcept {
  if (info.e2e) {
    frame.data[0] = e2e_crc(static_cast<std::uint16_t>(frame.id), frame.data.data(), frame.length);
  }
}

}  // namespace detail

// Per-error counters for a receiver ("typed error, counted").
struct DecodeCounters {
  std::uint32_t by_error[kErrorCount]{};
  constexpr void count(Status s) noexcept { ++by_error[static_cast<std::size_t>(s.error)]; }
  constexpr std::uint32_t operator[](Error e) const noexcept {
    return by_error[static_cast<std::size_t>(e)];
  }
};

}  // namespace plantar::can
