// One simulated motor-driver board, as the rest of the system sees it on CAN: at every
// (simulated) reset the bootloader logic of firmware/boot decides, over the emulated program
// flash, whether the application slot holds a valid committed image; then either the
// bootloader serves the update protocol, or the application runs: the motor-driver firmware
// (MotorDriverApp + its CAN node) on the sim port, with the SUNDIALS joint plant.
//
// The sim cannot execute the image's machine code: "running the image" means running this
// build's firmware while reporting the image header's version, which is what a host can
// observe. Everything else - the boot decision, the update protocol, the flash semantics, the
// reboot and enter-bootloader handover - is the firmware's own code.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "plantar/boot/bootloader.hpp"
#include "plantar/hw/can_controller.hpp"
#include "plantar/hw/sim/sim_flash.hpp"
#include "plantar/motor_driver/config.hpp"

namespace plantar::hw::sim {
class SimMotorBoard;
}

namespace plantar::simnode {

struct MotorNodeOptions {
  std::uint8_t node_id = 1;
  boot::Version bootloader_version{1, 0, 0};
  double motor_encoder_offset_rad = 0.0;
  // The drive's command timeout (0: the firmware default, 100 ms). User-Mode Linux stalls a
  // loaded machine for longer than that; tests there pass a longer one (tests/vcan/README.md).
  double command_timeout_s = 0.0;
  // Fault injection: the board loses power once, after this many blocks of an update (-1: never).
  int power_loss_after_blocks = -1;
};

class MotorNodeRuntime {
 public:
  enum class Mode { kApplication, kBootloader, kPoweredOff };

  // `slot` is the application slot, `params` the parameter sector; both outlive the runtime.
  MotorNodeRuntime(hw::CanController& can, hw::sim::SimFlashStorage& slot,
                   hw::sim::SimFlashStorage& params, MotorNodeOptions options);
  ~MotorNodeRuntime();

  // Power-on reset; stay_in_bootloader is the flag the application sets before resetting.
  void reset(bool stay_in_bootloader = false);
  // One millisecond of simulated time.
  void step_1ms();

  Mode mode() const { return mode_; }
  boot::BootDecision last_decision() const { return decision_; }
  std::uint64_t now_us() const;
  int resets() const { return resets_; }
  // The application's board - its sensor and supply models, where sensor faults are injected
  // (simnode/sensor_faults.hpp); nullptr unless the application runs. A reset makes a new one.
  hw::sim::SimMotorBoard* board();

 private:
  struct Application;
  class Clock;

  hw::CanController* can_;
  hw::sim::SimFlashStorage* slot_;
  hw::sim::SimFlashStorage* params_;
  MotorNodeOptions options_;
  Mode mode_{Mode::kPoweredOff};
  boot::BootDecision decision_{};
  std::unique_ptr<Clock> clock_;
  std::unique_ptr<Application> app_;
  std::unique_ptr<boot::BootloaderNode> bootloader_;
  int resets_{0};
};

}  // namespace plantar::simnode
