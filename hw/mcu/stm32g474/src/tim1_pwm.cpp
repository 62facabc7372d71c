// TIM1 centre-aligned PWM with OC4REF as the ADC trigger (power_stage.hpp; RM0440 §28.3, §28.6).
#include "plantar/hw/stm32g474/power_stage.hpp"

namespace plantar::hw::stm32g474 {

void Tim1Pwm::init(std::uint32_t timer_clock_hz, std::uint32_t pwm_hz, const PwmPins& pins) {
  pins_ = pins;
  set_bridge(false);
  tim1::kCr1.write(0u);
  tim1::kBdtr.write(tim1::kOssr);  // MOE = 0: outputs in their idle state
  arr_ = timer_clock_hz / (2u * pwm_hz);
  frequency_hz_ = timer_clock_hz / (2u * arr_);
  tim1::kPsc.write(0u);
  tim1::kArr.write(arr_);
  tim1::kRcr.write(0u);
  tim1::kCcmr1.write(tim1::oc_mode(tim1::kOcPwm1, 0) | tim1::oc_mode(tim1::kOcPwm1, 1));
  tim1::kCcmr2.write(tim1::oc_mode(tim1::kOcPwm1, 0) | tim1::oc_mode(tim1::kOcPwm2, 1));
  const std::uint32_t half = compare_for_duty(0.5f, arr_);
  tim1::kCcr1.write(half);
  tim1::kCcr2.write(half);
  tim1::kCcr3.write(half);
  tim1::kCcr4.write(arr_ - 1u);  // OC4REF high only at the peak (CNT = ARR)
  tim1::kCcer.write(tim1::cc_enable(1) | tim1::cc_enable(2) | tim1::cc_enable(3));
  tim1::kCr2.modify(tim1::kMmsMask, tim1::kMmsOc4Ref);
  tim1::kCr1.write(tim1::kCms1 | tim1::kArpe);
  tim1::kEgr.write(tim1::kUg);  // load ARR, CCRx and PSC from their preload registers
}

void Tim1Pwm::start() {
  tim1::kCr1.set(tim1::kCen);
}

void Tim1Pwm::set_update_handler(UpdateHandler /*handler*/, void* /*context*/) {}

std::uint32_t Tim1Pwm::compare_for_duty(float duty, std::uint32_t arr) {
  // NaN and out-of-range duties end at the rails (never an undefined conversion).
  const float d = duty > 0.0f ? (duty < 1.0f ? duty : 1.0f) : 0.0f;
  return static_cast<std::uint32_t>(d * static_cast<float>(arr) + 0.5f);
}

void Tim1Pwm::set_bridge(bool on) {
  std::uint32_t pins = 0;  // one BSRR write: the three phases change in the same instant
  for (unsigned pin : pins_.inl) {
    pins |= on ? bit(pin) : bit(pin + 16u);
  }
  gpio::bsrr(pins_.port).write(pins);
  if (on) {
    tim1::kBdtr.set(tim1::kMoe);
  } else {
    tim1::kBdtr.clear(tim1::kMoe);
  }
  bridge_on_ = on;
}

void Tim1Pwm::apply(const PwmCommand& command) {
  const bool on = command.bridge_enabled && !inhibited_;
  tim1::kCcr1.write(compare_for_duty(command.duty[0], arr_));
  tim1::kCcr2.write(compare_for_duty(command.duty[1], arr_));
  tim1::kCcr3.write(compare_for_duty(command.duty[2], arr_));
  if (on != bridge_on_) {
    set_bridge(on);
  }
}

}  // namespace plantar::hw::stm32g474
