// E2E protection in the style of AUTOSAR profiles 1/11: byte 0 = CRC-8 SAE J1850 over the data
// id (the frame's CAN id) and bytes 1..n-1, byte 1 bits 0..3 = alive counter (0..15, +1 per
// transmission). The sender side is E2eCounter; the receiver side is E2eReceiver, a state
// machine per (message, node) that classifies every frame and counts each outcome.
#pragma once

#include <cstdint>

#include <plantar/can/crc8.hpp>
#include <plantar/can/frame.hpp>

namespace plantar::can {

inline constexpr std::uint8_t kAliveCounterModulo = 16;

constexpr std::uint8_t alive_counter_of(const Frame& frame) noexcept {
  return static_cast<std::uint8_t>(frame.data[1] & 0x0FU);
}

constexpr bool e2e_crc_ok(const Frame& frame) noexcept {
  return frame.length >= 2 && frame.data[0] == e2e_crc(static_cast<std::uint16_t>(frame.id),
                                                       frame.data.data(), frame.length);
}

// Sender side: the counter to put in the next frame.
class E2eCounter {
 public:
  constexpr std::uint8_t next() noexcept {
    const std::uint8_t value = value_;
    value_ = static_cast<std::uint8_t>((value_ + 1U) % kAliveCounterModulo);
    return value;
  }

 private:
  std::uint8_t value_ = 0;
};

enum class E2eStatus : std::uint8_t {
  kOk,             // CRC good, counter = last + 1 (or first frame after start / timeout)
  kOkSomeLost,     // CRC good, 1 < counter delta <= max_delta: frames were dropped, data usable
  kRepeated,       // CRC good, same counter as before: a stuck or duplicated sender
  kWrongSequence,  // CRC good, counter delta > max_delta: too many lost (or reordered)
  kCrcError,       // corrupted frame (or a frame for another id)
  kTimeout,        // no valid frame within timeout_us: stale data
};

struct E2eConfig {
  std::uint8_t max_delta_counter = 2;  // tolerated jump (1 = no loss tolerated)
  std::uint32_t timeout_us = 3000;     // e.g. 3 cycles of a 1 kHz message
};

struct E2eCounters {
  std::uint32_t ok = 0;
  std::uint32_t ok_some_lost = 0;
  std::uint32_t lost_frames = 0;  // sum of (delta - 1) over kOkSomeLost and kWrongSequence
  std::uint32_t repeated = 0;
  std::uint32_t wrong_sequence = 0;
  std::uint32_t crc_error = 0;
  std::uint32_t timeout = 0;  // timeout episodes, counted once each
};

class E2eReceiver {
 public:
  constexpr explicit E2eReceiver(E2eConfig config = {}) noexcept : config_(config) {}

  // Classifies a received frame; time in microseconds of any monotonic clock.
  constexpr E2eStatus on_frame(const Frame& frame, std::uint64_t now_us) noexcept {
    if (!e2e_crc_ok(frame)) {
      ++counters_.crc_error;
      return E2eStatus::kCrcError;
    }
    const std::uint8_t counter = alive_counter_of(frame);
    const E2eStatus status = classify(counter);
    count(status, counter);
    if (status == E2eStatus::kOk || status == E2eStatus::kOkSomeLost ||
        status == E2eStatus::kWrongSequence) {
      // Re-synchronise on the newest counter (AUTOSAR re-syncs after a wrong sequence too).
      last_counter_ = counter;
      synced_ = true;
    }
    if (status == E2eStatus::kOk || status == E2eStatus::kOkSomeLost) {
      last_valid_us_ = now_us;
      has_valid_ = true;
      timed_out_ = false;
    }
    return status;
  }

  // Called periodically: kTimeout once when the data became stale, then kTimeout on every call
  // while it stays stale (counted once per episode), kOk otherwise.
  constexpr E2eStatus poll(std::uint64_t now_us) noexcept {
    if (!has_valid_ || now_us - last_valid_us_ <= config_.timeout_us) return E2eStatus::kOk;
    if (!timed_out_) {
      ++counters_.timeout;
      timed_out_ = true;
      synced_ = false;  // after a timeout the next frame starts a new sequence
    }
    return E2eStatus::kTimeout;
  }

  constexpr const E2eCounters& counters() const noexcept { return counters_; }
  constexpr bool data_valid(std::uint64_t now_us) const noexcept {
    return has_valid_ && now_us - last_valid_us_ <= config_.timeout_us;
  }

 private:
  constexpr std::uint8_t delta_to(std::uint8_t counter) const noexcept {
    return static_cast<std::uint8_t>((counter + kAliveCounterModulo - last_counter_) %
                                     kAliveCounterModulo);
  }

  constexpr E2eStatus classify(std::uint8_t counter) const noexcept {
    if (!synced_) return E2eStatus::kOk;
    const std::uint8_t delta = delta_to(counter);
    if (delta == 0) return E2eStatus::kRepeated;
    if (delta == 1) return E2eStatus::kOk;
    if (delta <= config_.max_delta_counter) return E2eStatus::kOkSomeLost;
    return E2eStatus::kWrongSequence;
  }

  constexpr void count(E2eStatus status, std::uint8_t counter) noexcept {
    switch (status) {
      case E2eStatus::kOk:
        ++counters_.ok;
        break;
      case E2eStatus::kOkSomeLost:
        ++counters_.ok_some_lost;
        counters_.lost_frames += static_cast<std::uint32_t>(delta_to(counter) - 1U);
        break;
      case E2eStatus::kRepeated:
        ++counters_.repeated;
        break;
      case E2eStatus::kWrongSequence:
        ++counters_.wrong_sequence;
        counters_.lost_frames += static_cast<std::uint32_t>(delta_to(counter) - 1U);
        break;
      case E2eStatus::kCrcError:
      case E2eStatus::kTimeout:
        break;
    }
  }

  E2eConfig config_;
  E2eCounters counters_{};
  std::uint64_t last_valid_us_ = 0;
  std::uint8_t last_counter_ = 0;
  bool synced_ = false;
  bool has_valid_ = false;
  bool timed_out_ = false;
};

}  // namespace plantar::can
