// The IMU board on an STM32G474 (firmware/imu_board/README.md says why this part): 13 MPU-9250s
// on SPI1 with chip selects through a 4-to-16 decoder (as the PSoC board of seed 001), FDCAN1
// to the foot bus, TIM6 as the acquisition timer, the same clock, flash, watchdog and bootloader
// scheme as the G474 motor driver (board.hpp).
//
// Pin map: SPI1 PA5 SCK / PA6 MISO / PA7 MOSI (AF5); decoder A0..A3 PB0..PB3, /E1 PB4 (an
// external pull-up keeps every chip select high during reset); FDCAN1 PA11/PA12 (AF9).
#pragma once

#include <cstddef>
#include <cstdint>

#include "plantar/hw/spi.hpp"
#include "plantar/hw/stm32g474/registers.hpp"

namespace plantar::hw::stm32g474 {

// SPI1 in mode 3, 8-bit frames (byte accesses to DR, FRXTH = 1). The MPU-9250 allows 1 MHz for
// every register and 20 MHz for reading the sensor and interrupt registers (product
// specification rev 1.1, §7.5): each transfer picks its rate from its first byte (read bit and
// register 0x3A..0x60: fast, otherwise slow).
class ImuSpiBus final : public SpiBus, public StaticStorageOnly {
 public:
  // BR codes: f_PCLK2 / 2^(code + 1). At 170 MHz: 7 -> 664 kHz, 3 -> 10.6 MHz.
  static constexpr std::uint32_t kSlowCode = 7u, kFastCode = 3u;
  void init();
  bool exchange(const std::uint8_t* tx, std::uint8_t* rx, std::size_t length) override;
  static bool fast_transfer(std::uint8_t first_byte);
  std::uint32_t timeouts() const { return timeouts_; }

  static constexpr std::uint32_t kPolls = 20000u;  // > 12 us: one byte at 664 kHz

 private:
  void set_rate(std::uint32_t code);
  std::uint32_t code_ = 0xFFu;
  std::uint32_t timeouts_ = 0;
};

class DecoderChipSelect final : public ChipSelectDecoder, public StaticStorageOnly {
 public:
  explicit DecoderChipSelect(std::uint8_t slots) : slots_(slots) {}
  void init();  // PB0..PB4 outputs, idle (enable high)
  // Select: address first, then enable low; deselect: enable high first (one BSRR write each).
  void drive(const DecoderLines& lines) override;
  std::uint8_t slot_count() const override { return slots_; }

 private:
  std::uint8_t slots_;
};

// TIM6 (RM0440 §30): a periodic update interrupt (TIM6_DAC, IRQ 54) every period_us.
class Tim6Cycle : public StaticStorageOnly {
 public:
  static constexpr unsigned kIrq = irq::kTim6;
  void start(std::uint32_t timer_clock_hz, std::uint32_t period_us, std::uint8_t priority);
  static bool take_update();  // clears UIF; true if it was set
};

}  // namespace plantar::hw::stm32g474
