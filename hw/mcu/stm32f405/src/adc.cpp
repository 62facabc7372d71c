// Phase currents (ADC1) and bus voltage / temperature (ADC2) as injected sequences started by
// TIM1's TRGO (RM0090 §13.3.8 injected channel management, §13.6 external triggers).
#include "plantar/hw/stm32f405/board.hpp"

namespace plantar::hw::stm32f405 {
namespace {

constexpr std::uint32_t kCurrentChannels[3] = {10u, 11u, 12u};  // PC0, PC1, PC2
constexpr std::uint32_t kAuxChannels[2] = {1u, 2u};             // PA1 bus, PA2 temperature

void configure(std::uintptr_t b, const std::uint32_t* channels, unsigned n) {
  adc::cr2(b).write(0u);
  adc::cr1(b).write(adc::kScan);  // 12-bit, scan the sequence
  std::uint32_t smpr1 = 0u, smpr2 = 0u;
  for (unsigned k = 0; k < n; ++k) {
    const std::uint32_t ch = channels[k];
    if (ch >= 10u) {
      smpr1 |= field(adc::kSample15, 3u * (ch - 10u), 3);  // SMPR1: channels 10..18 (§13.13.4)
    } else {
      smpr2 |= field(adc::kSample15, 3u * ch, 3);  // SMPR2: channels 0..9 (§13.13.5)
    }
  }
  adc::smpr1(b).write(smpr1);
  adc::smpr2(b).write(smpr2);
  adc::jsqr(b).write(adc::jsqr_sequence(channels, n));
  adc::sr(b).write(0u);
  adc::cr2(b).write(adc::kJextselTim1Trgo | adc::kJextenRising | adc::kAdon);
}

std::uint16_t result(std::uintptr_t b, unsigned n) {
  return static_cast<std::uint16_t>(adc::jdr(b, n).read() & 0x0FFFu);  // right-aligned 12 bit
}

}  // namespace

void Stm32MotorAdc::init() {
  rcc::kAhb1Enr.set(rcc::kGpioAEn | rcc::kGpioCEn);
  rcc::kApb2Enr.set(rcc::kAdc1En | rcc::kAdc2En);
  for (unsigned pin = 0u; pin <= 2u; ++pin) {
    gpio_analog(gpio::Port::kC, pin);
  }
  gpio_analog(gpio::Port::kA, 1u);
  gpio_analog(gpio::Port::kA, 2u);
  adc::kCcr.modify(adc::kAdcPreMask, adc::kAdcPreDiv4);  // independent mode, f_ADC = PCLK2 / 4
  configure(base::kAdc1, kCurrentChannels, 3u);
  configure(base::kAdc2, kAuxChannels, 2u);
}

void Stm32MotorAdc::read(MotorSensorSample& sample) {
  const bool currents = wait_for(adc::sr(base::kAdc1), adc::kJeoc, adc::kJeoc, kConversionPolls);
  const bool aux = wait_for(adc::sr(base::kAdc2), adc::kJeoc, adc::kJeoc, kConversionPolls);
  complete_ = currents && aux;
  if (!complete_) {
    ++timeouts_;
  }
  if (currents) {
    for (unsigned k = 0; k < 3u; ++k) {
      sample.current_counts[k] = result(base::kAdc1, k + 1u);
    }
  }
  if (aux) {
    sample.bus_voltage_counts = result(base::kAdc2, 1u);
    sample.temperature_counts = result(base::kAdc2, 2u);
  }
  // SR flags are rc_w0: clear JEOC and JSTRT for the next trigger.
  adc::sr(base::kAdc1).write(~(adc::kJeoc | adc::kJstrt));
  adc::sr(base::kAdc2).write(~(adc::kJeoc | adc::kJstrt));
}

}  // namespace plantar::hw::stm32f405
