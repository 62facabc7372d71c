// The STM32G474 motor-driver board (the class of mjbots moteus r4): clocks, interrupts, the
// watchdog, the microsecond clock, flash parameter storage and the whole board's bring-up.
//
// Board map (one motor per board):
//   TIM1 CH1/2/3 PA8/PA9/PA10 (AF6) -> DRV8323 INHA/B/C; INLA/B/C enables PC6/PC7/PC8;
//   DRV8323 ENABLE PC9, nFAULT PB11 (pull-up), SPI2 PB13 SCK / PB14 MISO / PB15 MOSI (AF5),
//   CS PB12
//   phase currents (DRV8323 CSA outputs) PA0 = ADC1_IN1, PA1 = ADC2_IN2, PA2 = ADC1_IN3;
//   bus voltage PA6 = ADC2_IN3; winding temperature PA3 = ADC1_IN4
//   motor encoder SPI1 PA5 SCK / PB4 MISO / PB5 MOSI (AF5), CS PA4 (PA6/PA7 are analogue)
//   output encoder SPI3 PC10/PC11/PC12 (AF6), CS PA15
//   FDCAN1 RX PA11 / TX PA12 (AF9); SWD PA13/PA14
// Every wait on a hardware flag is bounded. Objects live in static storage and are never
// deleted (StaticStorageOnly, as on the F405 port).
#pragma once

#include <cstddef>
#include <cstdint>

#include "plantar/hw/image_flash.hpp"
#include "plantar/hw/motor_io.hpp"
#include "plantar/hw/stm32g474/fdcan.hpp"
#include "plantar/hw/stm32g474/power_stage.hpp"
#include "plantar/hw/stm32g474/registers.hpp"
#include "plantar/hw/stm32g474/spi_devices.hpp"

namespace plantar::hw::stm32g474 {

// ---- clock tree (RM0440 §7.2): HSE 8 MHz -> PLL (/2 x85 /2) -> 170 MHz, all buses 170 MHz ---
struct ClockStatus {
  bool hse_ready;
  bool pll_ready;
  bool switched;            // SWS confirmed the PLL
  std::uint32_t sysclk_hz;  // 170 MHz, or 16 MHz (HSI) when HSE or the PLL failed
};
ClockStatus configure_clock_tree(std::uint32_t ready_polls = 500000u);

// ---- interrupts (PM0214 §4.3), GPIO (RM0440 §9) -------------------------------------------
void install_vector_table();
void enable_irq(unsigned irq, std::uint8_t priority);  // 0 (highest) .. 15
void pend_irq(unsigned irq);
[[noreturn]] void system_reset();
void gpio_alternate(gpio::Port port, unsigned pin, std::uint32_t af);
void gpio_analog(gpio::Port port, unsigned pin);
void gpio_output(gpio::Port port, unsigned pin, bool initial_high);
void gpio_input_pull_up(gpio::Port port, unsigned pin);

class Iwdg final : public Watchdog, public StaticStorageOnly {
 public:
  void start(std::uint32_t timeout_ms);  // LSI 32 kHz, prescaler /32: 1 ms per count
  void kick() override;
};

class Tim2Clock final : public Clock, public StaticStorageOnly {
 public:
  void init(std::uint32_t timer_clock_hz);  // 1 MHz count, 32 bits
  std::uint64_t now_us() const override;

 private:
  mutable std::uint32_t last_ = 0;
  mutable std::uint64_t high_ = 0;
};

// The last two 2 KiB pages of bank 2 (dual-bank mode, the factory default DBANK = 1; RM0440
// §3.3.1 Table 8) hold the parameters: 0x0807F000..0x0807FFFF. Programming is by double word,
// each once after an erase (§3.3.7): 2 KiB of logical storage, one 4-byte word per double word
// (flash_storage.cpp says why). An erase stalls flash fetches: only with the bridge off.
class FlashPageStorage final : public ParameterStorage, public StaticStorageOnly {
 public:
  static constexpr std::uintptr_t kStart = 0x0807F000u;
  static constexpr std::size_t kPhysicalSize = 4096u;
  static constexpr std::size_t kSize = kPhysicalSize / 2u;
  std::size_t size() const override { return kSize; }
  bool read(std::size_t offset, std::uint8_t* data, std::size_t length) override;
  bool erase() override;
  bool write(std::size_t offset, const std::uint8_t* data, std::size_t length) override;
};

// The application slot behind the bootloader (firmware/boot/include/plantar/boot/
// board_layout.hpp, STM32G474): 0x08008000 up to the parameter pages, across both banks.
class AppSlotFlash final : public ImageFlash, public StaticStorageOnly {
 public:
  static constexpr std::uintptr_t kStart = 0x08008000u;
  static constexpr std::size_t kSize = FlashPageStorage::kStart - kStart;  // 476 KiB
  std::size_t slot_size() const override { return kSize; }
  bool erase_range(std::size_t offset, std::size_t length) override;
  bool program(std::size_t offset, const std::uint8_t* data, std::size_t length) override;
  bool read_bytes(std::size_t offset, std::uint8_t* data, std::size_t length) override;
};

// ---- the whole board -----------------------------------------------------------------------
struct MotorBoardSettings {
  std::uint32_t pwm_hz = 20000u;
  OffsetCalibrationSettings calibration{};
};

struct BoardStatus {
  ClockStatus clock;
  GateDriverStatus gate_driver;
  OffsetCalibrationResult offsets;
  BoardFault fault;  // the first start-up fault (kNone: the bridge may be enabled)
};

class MotorBoard {
 public:
  // Clocks, vectors, pins, gate driver, TIM1 (running, bridge off), ADCs, the offset
  // calibration, the clock. Any start-up fault latches: the bridge stays off until reset.
  BoardStatus init(const MotorBoardSettings& settings);
  // FDCAN1 with this node's ids (known once the node has read its stored parameters).
  FdcanInitResult start_can(FdcanSettings settings);
  // The current-loop interrupt's measurements: this period's conversions and the encoder frames
  // started last period; then the next encoder frames start. False: conversions incomplete.
  bool sample(MotorSensorSample& sample);
  // Latches a runtime fault (nFAULT seen low): bridge off until reset; the first one is kept.
  void latch(BoardFault fault);
  BoardFault fault() const { return fault_; }

  Tim1Pwm pwm;
  DualInjectedAdc adc;
  Drv8323 gate_driver;
  As5047Encoder motor_encoder;
  Ssi16Encoder output_encoder;
  Fdcan can;
  Iwdg watchdog;
  FlashPageStorage storage;
  Tim2Clock clock;

 private:
  void init_pins();
  BoardFault fault_ = BoardFault::kNone;
  std::uint32_t sysclk_hz_ = 16000000u;
};

}  // namespace plantar::hw::stm32g474
