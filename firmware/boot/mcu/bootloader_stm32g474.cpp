// The motor driver's bootloader for the STM32G474 (the first 32 KiB, hw/mcu/boards/
// stm32g474_bootloader.ld): the same decision and update protocol as the F405's
// (bootloader_main.hpp, firmware/boot), over FDCAN at 1 Mbit/s nominal and 5 Mbit/s data
// (BootData in 64-byte FD frames; BootDataClassic is accepted as well). Built with
// PLANTAR_BOARD_STM32G474: board id 2, the G474 slot (board_layout.hpp). With
// PLANTAR_BOARD_IMU_STM32G474 the same file is the IMU board's bootloader (board id 3, its node
// id from the IMU board's parameters, no group-command filter).
//
// PLANTAR_QEMU_SMOKE: the decision on QEMU's netduinoplus2 (its flash at 0x08000000 holds the
// slot image the test loads), reported over semihosting; staying ends the emulation (there is
// no FDCAN there: the protocol itself is tested on the host against the same code, tests/flash).
#include "bootloader_main.hpp"
#include "plantar/hw/stm32g474/board.hpp"
#include "plantar/hw/stm32g474/node_filters.hpp"
#if defined(PLANTAR_BOARD_IMU_STM32G474)
#include "plantar/imu_board/config_defaults.hpp"
#include "plantar/imu_board/parameters.hpp"
#else
#include "plantar/motor_driver/config_defaults.hpp"
#include "plantar/motor_driver/parameters.hpp"
#endif

namespace {

namespace boot = plantar::boot;
namespace g4 = plantar::hw::stm32g474;
using boot::mcu::construct_once;

#if defined(PLANTAR_BOARD_IMU_STM32G474)
static_assert(boot::kMotorDriverBoardId == boot::kImuStm32g474Layout.board_id);
constexpr const char* kName = "bootloader_imu_g474";
constexpr bool kGroupCommands = false;
std::uint8_t stored_node_id(g4::FlashPageStorage& params) {
  namespace ib = plantar::imu_board;
  return boot::mcu::node_id_from_parameters(ib::kParamTable, ib::kDefaultConfig,
                                            &ib::ImuBoardConfig::node_id, params);
}
#else
static_assert(boot::kMotorDriverBoardId == boot::kStm32g474Layout.board_id,
              "build the G474 bootloader with PLANTAR_BOARD_STM32G474");
constexpr const char* kName = "bootloader_g474";
constexpr bool kGroupCommands = true;
std::uint8_t stored_node_id(g4::FlashPageStorage& params) {
  namespace md = plantar::motor_driver;
  return boot::mcu::node_id_from_parameters(md::parameter_table(), md::kDefaultConfig,
                                            &md::MotorDriverConfig::can_node_id, params);
}
#endif
static_assert(boot::kSlotBase == g4::AppSlotFlash::kStart, "slot: board layout vs the port");
static_assert(boot::kSlotBytes == g4::AppSlotFlash::kSize, "slot size: board layout vs the port");

// FDCAN1 only (board.cpp's subset): GPIOA PA11/PA12 AF9, the kernel clock from PCLK1.
g4::FdcanInitResult start_can(g4::Fdcan& can, std::uint32_t sysclk_hz, std::uint8_t node_id) {
  g4::rcc::kAhb2Enr.set(g4::rcc::kGpioAEn);
  g4::rcc::kApb1Enr1.set(g4::rcc::kFdcanEn);
  g4::rcc::kCcipr.modify(g4::rcc::kFdcanSelMask, g4::rcc::kFdcanSelPclk1);
  g4::gpio_alternate(g4::gpio::Port::kA, 11u, 9u);
  g4::gpio_alternate(g4::gpio::Port::kA, 12u, 9u);
  const g4::NodeFilters filters = g4::node_filters(node_id, kGroupCommands);
  g4::FdcanSettings settings{};
  settings.kernel_clock_hz = sysclk_hz;
  filters.apply(settings);
  const g4::FdcanInitResult fd = can.init(settings);
  if (fd != g4::FdcanInitResult::kNoDataTiming) {
    return fd;
  }
  settings.fd = false;  // no data-phase timing at this clock (HSI fallback): classic only
  return can.init(settings);
}

}  // namespace

int main() {
  g4::AppSlotFlash& slot = construct_once<g4::AppSlotFlash>();
  const boot::mcu::ResetDecision reset = boot::mcu::decide_at_reset(slot, kName);
  if (reset.decision.run_application()) {
    boot::mcu::jump_to_application();
  }
#if defined(PLANTAR_QEMU_SMOKE)
  return 0;
#endif
  const g4::ClockStatus clock = g4::configure_clock_tree();
  g4::Tim2Clock& timer = construct_once<g4::Tim2Clock>();
  timer.init(clock.sysclk_hz);
  g4::FlashPageStorage& params = construct_once<g4::FlashPageStorage>();
  const std::uint8_t node_id = reset.node_id != 0u ? reset.node_id : stored_node_id(params);
  g4::Fdcan& can = construct_once<g4::Fdcan>();
  (void)start_can(can, clock.sysclk_hz, node_id);
  static boot::BootloaderNode node(slot, can, timer, node_id, boot::kMotorDriverBoardId,
                                   boot::mcu::kBootloaderVersion);
  for (;;) {
    node.poll();
    if (node.leave_requested()) {
      g4::system_reset();  // the next decision finds the committed image and starts it
    }
  }
}
