// SPI master and its devices (spi_devices.hpp; RM0440 §39.4, TI SLVSDJ3 for the DRV8323).
#include "plantar/hw/stm32g474/spi_devices.hpp"

namespace plantar::hw::stm32g474 {
namespace {
void cs(const SpiPort& p, bool high) {
  gpio::bsrr(p.cs_port).write(high ? bit(p.cs_pin) : bit(p.cs_pin + 16u));
}
}  // namespace

void Spi16::init(std::uint32_t cr1_mode) {
  cs(port_, true);
  spi::cr1(port_.base).write(0u);
  spi::cr2(port_.base).write(spi::kDs16);
  spi::cr1(port_.base).write(cr1_mode | spi::kMstr | spi::kSsm | spi::kSsi);
  spi::cr1(port_.base).set(spi::kSpe);
}

void Spi16::start(std::uint16_t word) {
  if (started_) {
    return;
  }
  // Stale words out (the RX FIFO holds 32 bits: two frames, §39.4.9), so that RXNE means this
  // frame's answer; bounded like every wait on a flag.
  for (unsigned i = 0; i < 2u && spi::sr(port_.base).any(spi::kRxne); ++i) {
    (void)spi::dr(port_.base).read();
  }
  cs(port_, false);
  if (wait_for(spi::sr(port_.base), spi::kTxe, spi::kTxe, kPolls)) {
    spi::dr(port_.base).write(word);
    started_ = true;
  }
}

bool Spi16::finish(std::uint16_t& response) {
  bool ok = started_ && wait_for(spi::sr(port_.base), spi::kRxne, spi::kRxne, kPolls);
  if (ok) {
    response = static_cast<std::uint16_t>(spi::dr(port_.base).read());
    ok = wait_for(spi::sr(port_.base), spi::kBsy, 0u, kPolls);
  }
  cs(port_, true);
  started_ = false;
  if (!ok) {
    ++errors_;
  }
  return ok;
}

bool Drv8323::read_register(std::uint8_t address, std::uint16_t& value) {
  std::uint16_t answer = 0;
  if (!spi_.transfer(drv8323::frame(true, address, 0u), answer)) {
    return false;
  }
  value = static_cast<std::uint16_t>(answer & 0x7FFu);
  return true;
}

bool Drv8323::write_checked(std::uint8_t address, std::uint16_t value) {
  std::uint16_t ignored = 0;
  std::uint16_t back = 0;
  return spi_.transfer(drv8323::frame(false, address, value), ignored) &&
         read_register(address, back) && back == (value & 0x7FFu);
}

bool Drv8323::fault_pin_low() const {
  return !gpio::idr(pins_.nfault_port).any(bit(pins_.nfault_pin));
}

GateDriverStatus Drv8323::read_status() {
  GateDriverStatus s{};
  s.nfault_low = fault_pin_low();
  if (!read_register(drv8323::kFaultStatus1, s.fault_status_1) ||
      !read_register(drv8323::kVgsStatus2, s.vgs_status_2)) {
    s.fault = BoardFault::kGateDriverNoAnswer;
    return s;
  }
  if (s.nfault_low || (s.fault_status_1 & drv8323::kFaultBit) != 0u) {
    s.fault = BoardFault::kGateDriverFault;
  }
  return s;
}

GateDriverStatus Drv8323::init(const GateDriverPins& pins, std::uint32_t wake_loops) {
  pins_ = pins;
  // SPI2 mode 1 (CPOL 0, CPHA 1: SLVSDJ3 §8.5.1, data captured on SCLK falling edges),
  // 170 MHz / 32 = 5.3 MHz (<= 10 MHz).
  spi_.init(spi::kCpha | spi::baud_div(4));
  gpio::bsrr(pins_.enable_port).write(bit(pins_.enable_pin));
  spin(wake_loops);
  GateDriverStatus s{};
  if (!write_checked(drv8323::kDriverControl, drv8323::kPwmMode3x) ||
      !write_checked(drv8323::kCsaControl, drv8323::kCsaSetting)) {
    s.fault = BoardFault::kGateDriverNoAnswer;
    return s;
  }
  return read_status();
}

void As5047Encoder::init() {
  spi_.init(spi::kCpha | spi::baud_div(4));  // mode 1, 170 MHz / 32 = 5.3 MHz (<= 10 MHz)
}

bool As5047Encoder::decode(std::uint16_t frame, std::uint32_t& counts) {
  const bool parity_even = (__builtin_popcount(frame) & 1) == 0;
  if (!parity_even || (frame & 0x4000u) != 0u) {
    return false;
  }
  counts = frame & 0x3FFFu;
  return true;
}

bool As5047Encoder::read(std::uint32_t& counts) {
  std::uint16_t frame = 0;
  return spi_.finish(frame) && decode(frame, counts);
}

void Ssi16Encoder::init() {
  spi_.init(spi::kCpha | spi::baud_div(4));
}

bool Ssi16Encoder::read(std::uint32_t& counts) {
  std::uint16_t frame = 0;
  if (!spi_.finish(frame)) {
    return false;
  }
  counts = frame;
  return true;
}

}  // namespace plantar::hw::stm32g474
