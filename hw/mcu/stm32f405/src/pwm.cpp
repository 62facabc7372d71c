// TIM1: centre-aligned complementary three-phase PWM with dead time (RM0090 §17.3.10-11, §17.3.13).
#include <cmath>

#include "plantar/hw/stm32f405/board.hpp"

namespace plantar::hw::stm32f405 {
namespace {

Tim1Pwm* g_tim1 = nullptr;

std::uint32_t duty_to_compare(float duty, std::uint32_t arr) {
  // PWM mode 1 up/down: the high side is on while CNT < CCR, i.e. for CCR/ARR of the period.
  if (!(duty > 0.0f)) {  // also NaN
    return 0u;
  }
  if (duty >= 1.0f) {
    return arr;
  }
  return static_cast<std::uint32_t>(std::lround(duty * static_cast<float>(arr)));
}

}  // namespace

std::uint32_t Tim1Pwm::dead_time_code(std::uint32_t ticks) {
  // BDTR.DTG (§17.4.18), t_DTS = timer clock (CKD = 00):
  //   0xxxxxxx: DT = DTG * t_DTS                (0..127)
  //   10xxxxxx: DT = (64 + DTG[5:0]) * 2 t_DTS   (128..254)
  //   110xxxxx: DT = (32 + DTG[4:0]) * 8 t_DTS   (256..504)
  //   111xxxxx: DT = (32 + DTG[4:0]) * 16 t_DTS  (512..1008)
  if (ticks <= 127u) {
    return ticks;
  }
  if (ticks <= 254u) {
    return 0x80u | ((ticks / 2u - 64u) & 0x3Fu);
  }
  if (ticks <= 504u) {
    return 0xC0u | ((ticks / 8u - 32u) & 0x1Fu);
  }
  if (ticks <= 1008u) {
    return 0xE0u | ((ticks / 16u - 32u) & 0x1Fu);
  }
  return 0xFFu;
}

void Tim1Pwm::init(std::uint32_t timer_clock_hz, std::uint32_t pwm_hz, std::uint32_t dead_time_ns) {
  g_tim1 = this;
  rcc::kAhb1Enr.set(rcc::kGpioAEn | rcc::kGpioBEn);
  rcc::kApb2Enr.set(rcc::kTim1En);
  // Pins: CH1..3 PA8..PA10, CH1N..3N PB13..PB15, AF1 (DS8626 Table 9).
  for (unsigned pin = 8u; pin <= 10u; ++pin) {
    gpio_alternate(gpio::Port::kA, pin, gpio::kAf1);
  }
  for (unsigned pin = 13u; pin <= 15u; ++pin) {
    gpio_alternate(gpio::Port::kB, pin, gpio::kAf1);
  }

  tim1::kCr1.write(0u);   // stopped while configuring
  tim1::kBdtr.write(0u);  // MOE = 0: outputs off
  // Centre-aligned: the counter runs 0 -> ARR -> 0, one PWM period = 2 ARR timer clocks.
  arr_ = timer_clock_hz / (2u * pwm_hz);
  frequency_hz_ = timer_clock_hz / (2u * arr_);
  tim1::kPsc.write(0u);
  tim1::kArr.write(arr_);
  tim1::kCr1.write(tim1::kCmsCentre1 | tim1::kArpe);
  // PWM mode 1 with preload on CH1..3 (§17.4.7-8): new duties take effect at the next update.
  tim1::kCcmr1.write(tim1::ccmr_pwm1_preload(0) | tim1::ccmr_pwm1_preload(1));
  tim1::kCcmr2.write(tim1::ccmr_pwm1_preload(0));
  tim1::kCcr1.write(arr_ / 2u);
  tim1::kCcr2.write(arr_ / 2u);
  tim1::kCcr3.write(arr_ / 2u);
  tim1::kCcr4.write(0u);
  tim1::kCcer.write(tim1::ccer_both(1) | tim1::ccer_both(2) | tim1::ccer_both(3));
  // Dead time between each high side and its low side; OSSR/OSSI keep the outputs driven to
  // their idle (off) levels when MOE drops (§17.3.11, Table 83).
  const std::uint64_t ticks =
      (static_cast<std::uint64_t>(dead_time_ns) * timer_clock_hz + 999999999u) / 1000000000u;
  dtg_ = dead_time_code(static_cast<std::uint32_t>(ticks));
  tim1::kBdtr.write(field(dtg_, 0, 8) | tim1::kOssr | tim1::kOssi);
  // The update event is TRGO: it starts the ADCs' injected sequences (§17.4.2 MMS = 010).
  tim1::kCr2.write(tim1::kMmsUpdate);
  // RCR = 1: one update per period. Written before the counter starts, the update falls on
  // the overflow (CNT = ARR), where all low sides conduct (§17.3.3, note on odd RCR in
  // centre-aligned mode).
  tim1::kRcr.write(1u);
  tim1::kEgr.write(tim1::kUg);  // load PSC, ARR, CCRx and the repetition counter
  tim1::kSr.write(0u);
  tim1::kDier.write(tim1::kUie);
}

void Tim1Pwm::start() {
  tim1::kSr.write(0u);
  enable_irq(irq::kTim1UpTim10, 0u);
  tim1::kCr1.set(tim1::kCen);
}

void Tim1Pwm::set_update_handler(UpdateHandler handler, void* context) {
  asm volatile("cpsid i" ::: "memory");
  handler_ = handler;
  context_ = context;
  asm volatile("cpsie i" ::: "memory");
}

void Tim1Pwm::apply(const PwmCommand& command) {
  tim1::kCcr1.write(duty_to_compare(command.duty[0], arr_));
  tim1::kCcr2.write(duty_to_compare(command.duty[1], arr_));
  tim1::kCcr3.write(duty_to_compare(command.duty[2], arr_));
  if (command.bridge_enabled) {
    tim1::kBdtr.set(tim1::kMoe);
  } else {
    tim1::kBdtr.clear(tim1::kMoe);  // all six switches off at once (§17.3.11)
  }
}

void Tim1Pwm::handle_update_interrupt() {
  tim1::kSr.write(~tim1::kUif);  // rc_w0: clear UIF only
  interrupts_ = interrupts_ + 1u;
  if (in_handler_) {
    reentries_ = reentries_ + 1u;
    return;
  }
  in_handler_ = true;
  if (handler_ != nullptr) {
    handler_(context_);
  }
  in_handler_ = false;
}

}  // namespace plantar::hw::stm32f405

extern "C" void plantar_tim1_up_tim10_handler() {
  if (plantar::hw::stm32f405::g_tim1 != nullptr) {
    plantar::hw::stm32f405::g_tim1->handle_update_interrupt();
  }
}
