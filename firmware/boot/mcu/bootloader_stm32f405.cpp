// The motor driver's bootloader for the STM32F405 (flash sectors 0-1, hw/mcu/boards/
// stm32f405_bootloader.ld). At reset: if the application did not ask to stay and the slot holds
// a valid committed image for this board, jump to it at once (no clock or peripheral set up,
// so the application starts from reset state). Otherwise bring up clock, bxCAN and TIM2 and
// serve the update protocol (firmware/boot) until a valid image is booted, then reset.
//
// With PLANTAR_QEMU_SMOKE the decision is reported over semihosting and, when it stays, the
// emulation ends (QEMU models no bxCAN or flash interface; the update protocol itself is
// tested on the host against the same code: tests/flash).
#include "bootloader_main.hpp"
#include "plantar/hw/stm32f405/board.hpp"
#include "plantar/motor_driver/config_defaults.hpp"
#include "plantar/motor_driver/parameters.hpp"

namespace {

namespace boot = plantar::boot;
namespace stm = plantar::hw::stm32f405;
using boot::mcu::construct_once;

static_assert(boot::kSlotBase == stm::flash::kAppSlotBase, "slot: board layout vs the port");
static_assert(boot::kSlotBytes == stm::flash::kAppSlotSize, "slot size: board layout vs the port");

}  // namespace

int main() {
  stm::AppSlotFlash& slot = construct_once<stm::AppSlotFlash>();
  const boot::mcu::ResetDecision reset = boot::mcu::decide_at_reset(slot, "bootloader");
  if (reset.decision.run_application()) {
    boot::mcu::jump_to_application();
  }
#if defined(PLANTAR_QEMU_SMOKE)
  return 0;
#endif
  const stm::ClockStatus clock = stm::configure_clock_tree();
  stm::BxCan& can = construct_once<stm::BxCan>();
  stm::Tim2Clock& timer = construct_once<stm::Tim2Clock>();
  (void)can.init(clock.frequencies.pclk1_hz, 1000000u);
  timer.init(clock.frequencies.tim_apb1_hz);
  stm::FlashSectorStorage& params = construct_once<stm::FlashSectorStorage>();
  namespace md = plantar::motor_driver;
  const std::uint8_t node_id =
      reset.node_id != 0u
          ? reset.node_id
          : boot::mcu::node_id_from_parameters(md::parameter_table(), md::kDefaultConfig,
                                               &md::MotorDriverConfig::can_node_id, params);
  static boot::BootloaderNode node(slot, can, timer, node_id, boot::kMotorDriverBoardId,
                                   boot::mcu::kBootloaderVersion);
  for (;;) {
    node.poll();
    if (node.leave_requested()) {
      stm::system_reset();  // the next decision finds the committed image and starts it
    }
  }
}
