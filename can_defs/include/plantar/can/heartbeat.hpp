// The Heartbeat's uptime signal, as every node (motor driver, bootloader, IMU board) fills it.
#pragma once

#include <cstdint>

#include "plantar/can/messages.hpp"

namespace plantar::can {

// The DBC's maximum of Heartbeat.uptime_s (the field is 23 bits since the E2E header took 12).
constexpr std::uint64_t heartbeat_uptime_max_s() noexcept {
  for (const SignalInfo& s : Heartbeat::kSignals) {
    if (s.name == "uptime_s") return static_cast<std::uint64_t>(s.maximum);
  }
  return 0;
}

// Whole seconds since the node started, saturating at the maximum (97 days) rather than
// wrapping: the host takes an uptime that went back for a reboot.
constexpr std::uint32_t heartbeat_uptime_s(std::uint64_t since_start_us) noexcept {
  constexpr std::uint64_t kMax = heartbeat_uptime_max_s();
  static_assert(kMax > 0 && kMax <= 0xFFFFFFFFu);
  const std::uint64_t s = since_start_us / 1000000u;
  return static_cast<std::uint32_t>(s < kMax ? s : kMax);
}

}  // namespace plantar::can
