// Board identity and program-flash layout of the motor-driver boards. The image header carries
// the board id, so an image for one board is refused by the other's bootloader (and by
// plantar-flash before anything is written).
//
// STM32F405 (RM0090 Table 5): sectors 0-1 (32 KiB) the bootloader, sectors 2-10 the application
// slot (header region + application), sector 11 the parameters (param_sector.ld).
// STM32G474 (RM0440 §3.3.1, dual-bank mode, 2 KiB pages): bank 1 pages 0-15 (32 KiB) the
// bootloader, 0x08008000..0x0807F000 the slot (476 KiB across both banks), bank 2 pages 126-127
// the parameters. No bank swap: one slot, verified (CRC) and committed before it is booted.
//
// The build selects the board (PLANTAR_BOARD_STM32G474, PLANTAR_BOARD_IMU_STM32G474; default
// the F405, which the simulated driver also uses, so an image for the sim is an image for the
// F405). kMotorDriverBoardId is this build's board id (the name predates the IMU board).
#pragma once

#include <cstddef>
#include <cstdint>

namespace plantar::boot {

struct FlashLayout {
  std::uint16_t board_id;
  std::uint32_t slot_base;  // header region first, then the application
  std::uint32_t slot_end;   // first byte after the slot
};

inline constexpr FlashLayout kStm32f405Layout{0x0001, 0x08008000u, 0x080E0000u};  // rev A
inline constexpr FlashLayout kStm32g474Layout{0x0002, 0x08008000u, 0x0807F000u};  // CAN FD, rev A
// The IMU board on the same MCU (firmware/imu_board/README.md): the G474 layout, its own id.
inline constexpr FlashLayout kImuStm32g474Layout{0x0003, 0x08008000u, 0x0807F000u};

#if defined(PLANTAR_BOARD_IMU_STM32G474)
inline constexpr FlashLayout kBoardLayout = kImuStm32g474Layout;
#elif defined(PLANTAR_BOARD_STM32G474)
inline constexpr FlashLayout kBoardLayout = kStm32g474Layout;
#else
inline constexpr FlashLayout kBoardLayout = kStm32f405Layout;
#endif

inline constexpr std::uint16_t kMotorDriverBoardId = kBoardLayout.board_id;
inline constexpr std::uint32_t kFlashBase = 0x08000000u;
inline constexpr std::uint32_t kBootloaderBytes = 0x8000u;  // 32 KiB on both boards
inline constexpr std::uint32_t kSlotBase = kBoardLayout.slot_base;
inline constexpr std::uint32_t kSlotEnd = kBoardLayout.slot_end;
inline constexpr std::size_t kSlotBytes = kSlotEnd - kSlotBase;
inline constexpr std::uint32_t kApplicationBase = kSlotBase + 0x200u;  // vector table
static_assert(kSlotBase == kFlashBase + kBootloaderBytes);

}  // namespace plantar::boot
