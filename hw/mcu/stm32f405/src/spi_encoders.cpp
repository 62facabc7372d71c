// Encoders on SPI1 (motor) and SPI3 (output): full-duplex master, 16-bit frames, software CS
// (RM0090 §28.3.3 master mode, §28.3.7 status flags).
#include "plantar/hw/stm32f405/board.hpp"

namespace plantar::hw::stm32f405 {

void SpiEncoderBase::init_spi(std::uint32_t cr1_mode_and_baud) {
  gpio_output(port_.cs_port, port_.cs_pin, true);  // CS idle high
  spi::cr1(port_.base).write(0u);
  // Master, software NSS held high (SSM + SSI, else MODF: §28.3.10), 16-bit frames.
  spi::cr1(port_.base).write(cr1_mode_and_baud | spi::kMstr | spi::kSsm | spi::kSsi | spi::kDff16);
  spi::cr2(port_.base).write(0u);
  spi::cr1(port_.base).set(spi::kSpe);
}

void SpiEncoderBase::start_transfer() {
  if (started_) {
    return;
  }
  (void)spi::dr(port_.base).read();  // drop a stale word so RXNE means this frame's answer
  gpio_write(port_.cs_port, port_.cs_pin, false);
  if (wait_for(spi::sr(port_.base), spi::kTxe, spi::kTxe, kPolls)) {
    spi::dr(port_.base).write(command_);
    started_ = true;
  }
}

bool SpiEncoderBase::finish_transfer(std::uint16_t& response) {
  if (!started_) {
    start_transfer();
  }
  bool ok = started_ && wait_for(spi::sr(port_.base), spi::kRxne, spi::kRxne, kPolls);
  if (ok) {
    response = static_cast<std::uint16_t>(spi::dr(port_.base).read());
    ok = wait_for(spi::sr(port_.base), spi::kBsy, 0u, kPolls);  // last bit out before CS rises
  }
  gpio_write(port_.cs_port, port_.cs_pin, true);
  started_ = false;
  if (!ok) {
    count_error();
  }
  return ok;
}

void As5047MotorEncoder::init() {
  rcc::kAhb1Enr.set(rcc::kGpioAEn);
  rcc::kApb2Enr.set(rcc::kSpi1En);
  for (unsigned pin = 5u; pin <= 7u; ++pin) {
    gpio_alternate(gpio::Port::kA, pin, gpio::kAf5);
  }
  // SPI mode 1 (CPOL 0, CPHA 1: AS5047P datasheet §"SPI timing"); 84 MHz / 16 = 5.25 MHz
  // (<= 10 MHz).
  init_spi(spi::kCpha | spi::baud_div(4));
}

bool As5047MotorEncoder::decode(std::uint16_t frame, std::uint32_t& counts) {
  const bool even_parity = (__builtin_popcount(frame) & 1) == 0;
  const bool error_flag = (frame & 0x4000u) != 0u;
  if (!even_parity || error_flag) {
    return false;
  }
  counts = frame & 0x3FFFu;
  return true;
}

bool As5047MotorEncoder::read(std::uint32_t& counts) {
  std::uint16_t frame = 0;
  if (!finish_transfer(frame)) {
    return false;
  }
  if (!decode(frame, counts)) {
    count_error();
    return false;
  }
  return true;
}

void Ssi16OutputEncoder::init() {
  rcc::kAhb1Enr.set(rcc::kGpioAEn | rcc::kGpioCEn);
  rcc::kApb1Enr.set(rcc::kSpi3En);
  for (unsigned pin = 10u; pin <= 12u; ++pin) {
    gpio_alternate(gpio::Port::kC, pin, gpio::kAf6);
  }
  // SPI mode 1 as well; 42 MHz / 8 = 5.25 MHz.
  init_spi(spi::kCpha | spi::baud_div(3));
}

bool Ssi16OutputEncoder::read(std::uint32_t& counts) {
  std::uint16_t frame = 0;
  if (!finish_transfer(frame)) {
    return false;
  }
  counts = frame;
  return true;
}

}  // namespace plantar::hw::stm32f405
