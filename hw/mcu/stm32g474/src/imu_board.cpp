// The IMU board's SPI, chip-select decoder and cycle timer (imu_board.hpp).
#include "plantar/hw/stm32g474/imu_board.hpp"

#include <initializer_list>

#include "plantar/hw/stm32g474/board.hpp"

namespace plantar::hw::stm32g474 {
namespace {
constexpr std::uintptr_t kSpi = base::kSpi1;
constexpr std::uintptr_t kTim6 = 0x40001000u;  // RM0440 Table 4
constexpr std::uint32_t kFrxth = bit(12);      // CR2: RXNE at 8 bits
constexpr std::uint32_t kDs8 = field(7u, 8, 4);
constexpr std::uint32_t kMode3 = bit(0) | bit(1);  // CPHA | CPOL
constexpr std::uint32_t kBrMask = field_mask(3, 3);
}  // namespace

void ImuSpiBus::init() {
  rcc::kAhb2Enr.set(rcc::kGpioAEn);
  rcc::kApb2Enr.set(rcc::kSpi1En);
  for (unsigned pin : {5u, 6u, 7u}) {
    gpio_alternate(gpio::Port::kA, pin, 5u);
  }
  spi::cr1(kSpi).write(0u);
  spi::cr2(kSpi).write(kDs8 | kFrxth);
  spi::cr1(kSpi).write(kMode3 | spi::kMstr | spi::kSsm | spi::kSsi | spi::baud_div(kSlowCode));
  code_ = kSlowCode;
  spi::cr1(kSpi).set(spi::kSpe);
}

bool ImuSpiBus::fast_transfer(std::uint8_t first_byte) {
  const std::uint8_t reg = first_byte & 0x7Fu;
  return (first_byte & 0x80u) != 0u && reg >= 0x3Au && reg <= 0x60u;
}

void ImuSpiBus::set_rate(std::uint32_t code) {
  if (code == code_) {
    return;
  }
  spi::cr1(kSpi).clear(spi::kSpe);  // BR may change only with the SPI disabled (§39.6.1)
  spi::cr1(kSpi).modify(kBrMask, field(code, 3, 3));
  spi::cr1(kSpi).set(spi::kSpe);
  code_ = code;
}

bool ImuSpiBus::exchange(const std::uint8_t* tx, std::uint8_t* rx, std::size_t length) {
  if (length == 0u || tx == nullptr || rx == nullptr) {
    return false;
  }
  set_rate(fast_transfer(tx[0]) ? kFastCode : kSlowCode);
  for (unsigned i = 0; i < 4u && spi::sr(kSpi).any(spi::kRxne); ++i) {
    (void)spi::dr(kSpi).read8();  // stale bytes (the RX FIFO holds 4)
  }
  // One byte in flight at a time: the RX FIFO can never overrun.
  for (std::size_t k = 0; k < length; ++k) {
    if (!wait_for(spi::sr(kSpi), spi::kTxe, spi::kTxe, kPolls)) {
      ++timeouts_;
      return false;
    }
    spi::dr(kSpi).write8(tx[k]);
    if (!wait_for(spi::sr(kSpi), spi::kRxne, spi::kRxne, kPolls)) {
      ++timeouts_;
      return false;
    }
    rx[k] = spi::dr(kSpi).read8();
  }
  if (!wait_for(spi::sr(kSpi), spi::kBsy, 0u, kPolls)) {  // last clock out before CS rises
    ++timeouts_;
    return false;
  }
  return true;
}

void DecoderChipSelect::init() {
  rcc::kAhb2Enr.set(rcc::kGpioBEn);
  gpio::bsrr(gpio::Port::kB).write(bit(4));  // /E1 high first: nothing selected
  for (unsigned pin = 0; pin <= 4u; ++pin) {
    gpio_output(gpio::Port::kB, pin, pin == 4u);
  }
}

void DecoderChipSelect::drive(const DecoderLines& lines) {
  const std::uint32_t address = lines.address & 0xFu;
  const std::uint32_t set_address = address | ((~address & 0xFu) << 16);  // BSRR: set | reset
  if (lines.enable_low) {
    gpio::bsrr(gpio::Port::kB).write(set_address | bit(4));  // address, enable still high
    gpio::bsrr(gpio::Port::kB).write(bit(4u + 16u));         // then enable low
  } else {
    gpio::bsrr(gpio::Port::kB).write(bit(4));  // enable high first
    gpio::bsrr(gpio::Port::kB).write(set_address);
  }
}

void Tim6Cycle::start(std::uint32_t timer_clock_hz, std::uint32_t period_us,
                      std::uint8_t priority) {
  rcc::kApb1Enr1.set(bit(4));                              // TIM6EN (RM0440 §7.4.18)
  reg(kTim6, 0x00).write(0u);                              // CR1
  reg(kTim6, 0x28).write(timer_clock_hz / 1000000u - 1u);  // PSC: 1 MHz
  reg(kTim6, 0x2C).write(period_us - 1u);                  // ARR
  reg(kTim6, 0x14).write(1u);                              // EGR.UG
  reg(kTim6, 0x10).write(0u);                              // SR: clear UIF from UG
  reg(kTim6, 0x0C).write(1u);                              // DIER.UIE
  enable_irq(kIrq, priority);
  reg(kTim6, 0x00).write(1u);  // CEN
}

bool Tim6Cycle::take_update() {
  const bool pending = reg(kTim6, 0x10).any(1u);
  reg(kTim6, 0x10).write(0u);  // UIF: write 0 to clear (rc_w0)
  return pending;
}

}  // namespace plantar::hw::stm32g474
