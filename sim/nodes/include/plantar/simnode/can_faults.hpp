// The simulated nodes' CAN faults (issue 12): which frames corruption may hit, and the
// --fault-* command-line options of plantar-sim-motor (hw/sim/fault_injecting_can.hpp does the
// injecting).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "plantar/can/message_lookup.hpp"
#include "plantar/can/messages.hpp"
#include "plantar/hw/can_controller.hpp"
#include "plantar/hw/sim/fault_injecting_can.hpp"

namespace plantar::simnode {

// Frames of the E2E-protected messages (CRC-8 + alive counter, the DBC's PlantarE2E), in either
// direction: what corruption beyond the CAN CRC can hit and the receivers' E2E checks must catch.
inline bool e2e_protected_frame(const hw::CanFrame& f) {
  const can::MessageInfo* m = can::find_message(f.id & ~can::kNodeIdMask);
  return m != nullptr && m->e2e;
}

// Node-side fault options; --help text of plantar-sim-motor.
inline constexpr const char* kCanFaultOptionsHelp =
    "  CAN faults on every board of this process (seeded, both directions; tests/faults):\n"
    "    --fault-loss P          lose a frame with probability P (0..1)\n"
    "    --fault-corrupt P       flip one bit of an E2E-protected frame with probability P\n"
    "    --fault-dup P           send / receive a frame twice with probability P\n"
    "    --fault-delay P         hold a frame back with probability P ...\n"
    "    --fault-delay-ms MS     ... by MS milliseconds (default 5)\n"
    "    --fault-seed N          random seed (default 1; board k uses N + k)\n"
    "    --fault-bus-off-at S    go bus-off S seconds after start ...\n"
    "    --fault-bus-off-ms MS   ... for MS milliseconds (default 1000), then recover\n"
    "    --fault-reboot-at S     reset the boards S seconds after start (a watchdog reset)\n"
    "  Signals: SIGUSR1 puts every board bus-off now (for --fault-bus-off-ms), SIGUSR2\n"
    "  reboots every board now.\n";

// `value` as a number in [lo, hi], the whole of it; throws std::invalid_argument naming
// `option` otherwise (a command-line option's value).
inline double option_number(const std::string& option, const std::string& value, double lo,
                            double hi) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (value.empty() || used != value.size() || !(v >= lo && v <= hi)) {  // "" is no number
    throw std::invalid_argument(option + " must be a number in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "], not '" + value + "'");
  }
  return v;
}

struct CanFaultOptions {
  CanFaultOptions() { spec.delay_us = 5000; }
  hw::sim::CanFaultSpec spec;
  double bus_off_at_s = -1;  // < 0: never
  double bus_off_ms = 1000;
  double reboot_at_s = -1;  // < 0: never

  // Takes `option` (with its `value`) if it is one of the --fault-* options; throws
  // std::invalid_argument with a message on a bad value.
  bool parse(const std::string& option, const std::string& value) {
    double* target = nullptr;
    if (option == "--fault-loss") target = &spec.loss;
    if (option == "--fault-corrupt") target = &spec.corrupt;
    if (option == "--fault-dup") target = &spec.duplicate;
    if (option == "--fault-delay") target = &spec.delay;
    if (option == "--fault-bus-off-at") target = &bus_off_at_s;
    if (option == "--fault-bus-off-ms") target = &bus_off_ms;
    if (option == "--fault-reboot-at") target = &reboot_at_s;
    if (option == "--fault-delay-ms") {
      spec.delay_us = static_cast<std::uint32_t>(option_number(option, value, 0, 1000) * 1000.0);
      return true;
    }
    if (option == "--fault-seed") {
      spec.seed = static_cast<std::uint64_t>(option_number(option, value, 0, 1e15));
      return true;
    }
    if (target == nullptr) return false;
    const bool probability = target == &spec.loss || target == &spec.corrupt ||
                             target == &spec.duplicate || target == &spec.delay;
    *target = option_number(option, value, probability ? 0 : -1, probability ? 1 : 1e6);
    return true;
  }
  bool any() const { return spec.any() || bus_off_at_s >= 0 || reboot_at_s >= 0; }
};

}  // namespace plantar::simnode
