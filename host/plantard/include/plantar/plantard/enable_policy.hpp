// When plantard (daemon.enable_on_start) sends a motor driver its enable: once the node is alive
// and switch-on-disabled, and again every kRetryNs while it stays so - a NodeControl lost on a
// lossy bus must not leave the drive disabled for good - until the drive leaves
// switch-on-disabled (the enable took) or kMaxTries went out. Once per alive episode (the
// node's start, a rejoin after a loss, a reboot: supervisor.hpp's episode()): a drive that falls
// back to switch-on-disabled later in the episode (an operator's disable or fault reset) is not
// re-enabled behind the operator's back, and one that restarted is enabled as at its first start.
#pragma once

#include <cstdint>

#include "plantar/can/messages.hpp"

namespace plantar::plantard {

class EnableRetry {
 public:
  static constexpr std::int64_t kRetryNs = 100000000;  // a heartbeat period
  static constexpr int kMaxTries = 10;

  // Whether to send the enable now; `episode` counts the node's alive episodes (episode()).
  bool due(std::uint32_t episode, bool alive, std::uint8_t drive_state, std::int64_t now_ns) {
    if (episode != episode_) {
      episode_ = episode;
      tries_ = 0;
      took_ = false;
    }
    if (!alive) return false;
    if (drive_state != static_cast<std::uint8_t>(can::State::kSwitchOnDisabled)) {
      if (tries_ > 0) took_ = true;
      return false;
    }
    if (took_ || tries_ >= kMaxTries) return false;
    if (tries_ > 0 && now_ns - last_ns_ < kRetryNs) return false;
    ++tries_;
    last_ns_ = now_ns;
    return true;
  }
  // Whether an enable went out in this episode (the drive is then commanded from that moment).
  bool sent(std::uint32_t episode) const { return episode_ == episode && tries_ > 0; }
  int tries() const { return tries_; }

 private:
  std::uint32_t episode_ = 0;
  int tries_ = 0;
  std::int64_t last_ns_ = 0;
  bool took_ = false;
};

}  // namespace plantar::plantard
