// SPI devices of the G474 motor driver: a 16-bit full-duplex master (RM0440 §39.4.7), the
// DRV8323 gate driver on SPI2 and the two encoders on SPI1/SPI3 (the same parts as the F405
// board: AS5047P-class motor encoder, 16-bit SSI-class output encoder).
#pragma once

#include <cstdint>

#include "plantar/hw/motor_io.hpp"
#include "plantar/hw/stm32g474/power_stage.hpp"
#include "plantar/hw/stm32g474/registers.hpp"

namespace plantar::hw::stm32g474 {

struct SpiPort {
  std::uintptr_t base;
  gpio::Port cs_port;
  unsigned cs_pin;
};

class Spi16 {
 public:
  explicit Spi16(SpiPort port) : port_(port) {}
  // Master, software NSS, 16-bit frames; cr1_mode: CPOL/CPHA and baud-rate bits.
  void init(std::uint32_t cr1_mode);
  // Split transfer (two devices can shift at once): start, then finish; false on a time-out.
  void start(std::uint16_t word);
  bool finish(std::uint16_t& response);
  bool transfer(std::uint16_t word, std::uint16_t& response) {
    start(word);
    return finish(response);
  }
  std::uint32_t errors() const { return errors_; }

  static constexpr std::uint32_t kPolls = 2000u;

 private:
  SpiPort port_;
  bool started_ = false;
  std::uint32_t errors_ = 0;
};

// DRV8323S register map (TI SLVSDJ3, §8.6: 16-bit frames, bit 15 = read, bits 14..11 address,
// bits 10..0 data; the answer to a read is the register's 11 bits in the same frame).
namespace drv8323 {
inline constexpr std::uint8_t kFaultStatus1 = 0x0, kVgsStatus2 = 0x1, kDriverControl = 0x2,
                              kGateDriveHs = 0x3, kGateDriveLs = 0x4, kOcpControl = 0x5,
                              kCsaControl = 0x6;
inline constexpr std::uint16_t kFaultBit = 1u << 10;    // FAULT (mirrors nFAULT)
inline constexpr std::uint16_t kPwmMode3x = 1u << 5;    // Driver Control PWM_MODE = 01
inline constexpr std::uint16_t kClearFaults = 1u << 0;  // Driver Control CLR_FLT
// CSA Control: VREF_DIV (bit 9: offset VREF/2, bidirectional), CSA_GAIN 20 V/V (bits 7..6 =
// 10), SEN_LVL 1 V (bits 1..0 = 11)
inline constexpr std::uint16_t kCsaSetting = (1u << 9) | (2u << 6) | 3u;
constexpr std::uint16_t frame(bool read, std::uint8_t address, std::uint16_t data) {
  return static_cast<std::uint16_t>((read ? 1u << 15 : 0u) | ((address & 0xFu) << 11) |
                                    (data & 0x7FFu));
}
}  // namespace drv8323

struct GateDriverStatus {
  BoardFault fault = BoardFault::kNone;
  std::uint16_t fault_status_1 = 0;  // the raw registers, for the fault report
  std::uint16_t vgs_status_2 = 0;
  bool nfault_low = false;
};

struct GateDriverPins {
  gpio::Port enable_port = gpio::Port::kC;
  unsigned enable_pin = 9u;
  gpio::Port nfault_port = gpio::Port::kB;
  unsigned nfault_pin = 11u;
};

class Drv8323 {
 public:
  Drv8323() : spi_({base::kSpi2, gpio::Port::kB, 12u}) {}
  // ENABLE high, wait for the device (>= 1 ms, SLVSDJ3 §7.6 t_wake), 3x PWM mode, current-sense
  // amplifiers, read back every register written, then the fault registers and nFAULT.
  GateDriverStatus init(const GateDriverPins& pins = {}, std::uint32_t wake_loops = 200000u);
  // nFAULT only (one GPIO read): cheap enough for every period.
  bool fault_pin_low() const;
  // Reads both status registers (two SPI frames): for the lower-priority handler.
  GateDriverStatus read_status();

 private:
  bool write_checked(std::uint8_t address, std::uint16_t value);
  bool read_register(std::uint8_t address, std::uint16_t& value);
  Spi16 spi_;
  GateDriverPins pins_{};
};

class As5047Encoder final : public AbsoluteEncoder, public StaticStorageOnly {
 public:
  As5047Encoder() : spi_({base::kSpi1, gpio::Port::kA, 4u}) {}
  void init();
  void start_transfer() { spi_.start(0xFFFFu); }  // read ANGLECOM (answer in the next frame)
  bool read(std::uint32_t& counts) override;
  std::uint32_t bits() const override { return 14u; }
  // Answer: bit 15 even parity over the frame, bit 14 error flag, bits 13..0 angle.
  static bool decode(std::uint16_t frame, std::uint32_t& counts);

 private:
  Spi16 spi_;
};

class Ssi16Encoder final : public AbsoluteEncoder, public StaticStorageOnly {
 public:
  Ssi16Encoder() : spi_({base::kSpi3, gpio::Port::kA, 15u}) {}
  void init();
  void start_transfer() { spi_.start(0x0000u); }
  bool read(std::uint32_t& counts) override;
  std::uint32_t bits() const override { return 16u; }

 private:
  Spi16 spi_;
};

}  // namespace plantar::hw::stm32g474
