// Board bring-up (board.hpp): the order keeps the bridge off until every check has passed.
#include <initializer_list>

#include "plantar/hw/stm32g474/board.hpp"

namespace plantar::hw::stm32g474 {

void MotorBoard::init_pins() {
  rcc::kAhb2Enr.set(rcc::kGpioAEn | rcc::kGpioBEn | rcc::kGpioCEn | rcc::kAdc12En);
  rcc::kApb1Enr1.set(rcc::kSpi2En | rcc::kSpi3En | rcc::kFdcanEn);
  rcc::kApb2Enr.set(rcc::kTim1En | rcc::kSpi1En);
  rcc::kCcipr.modify(rcc::kFdcanSelMask | rcc::kAdc12SelMask,
                     rcc::kFdcanSelPclk1 | rcc::kAdc12SelSys);
  for (unsigned pin : {6u, 7u, 8u, 9u}) gpio_output(gpio::Port::kC, pin, false);  // INLx, ENABLE
  for (unsigned pin : {8u, 9u, 10u}) gpio_alternate(gpio::Port::kA, pin, 6u);     // TIM1 CH1-3
  for (unsigned pin : {0u, 1u, 2u, 3u, 6u}) gpio_analog(gpio::Port::kA, pin);
  gpio_input_pull_up(gpio::Port::kB, 11u);  // nFAULT (open drain)
  gpio_output(gpio::Port::kB, 12u, true);   // SPI2 CS
  for (unsigned pin : {13u, 14u, 15u}) gpio_alternate(gpio::Port::kB, pin, 5u);  // SPI2
  gpio_output(gpio::Port::kA, 4u, true);                                         // SPI1 CS
  gpio_alternate(gpio::Port::kA, 5u, 5u);
  gpio_alternate(gpio::Port::kB, 4u, 5u);
  gpio_alternate(gpio::Port::kB, 5u, 5u);
  gpio_output(gpio::Port::kA, 15u, true);                                        // SPI3 CS
  for (unsigned pin : {10u, 11u, 12u}) gpio_alternate(gpio::Port::kC, pin, 6u);  // SPI3
  gpio_alternate(gpio::Port::kA, 11u, 9u);                                       // FDCAN1 RX
  gpio_alternate(gpio::Port::kA, 12u, 9u);                                       // FDCAN1 TX
}

void MotorBoard::latch(BoardFault fault) {
  pwm.inhibit();
  pwm.apply(PwmCommand{{0.5f, 0.5f, 0.5f}, false});
  if (fault_ == BoardFault::kNone) {
    fault_ = fault;
  }
}

BoardStatus MotorBoard::init(const MotorBoardSettings& s) {
  BoardStatus st{};
  st.clock = configure_clock_tree();
  install_vector_table();
  init_pins();
  pwm.init(st.clock.sysclk_hz, s.pwm_hz);  // stopped, bridge off
  st.gate_driver = gate_driver.init();
  if (st.gate_driver.fault != BoardFault::kNone) {
    latch(st.gate_driver.fault);
  }
  const BoardFault adc_fault = adc.init();
  if (adc_fault != BoardFault::kNone) {
    latch(adc_fault);
  }
  motor_encoder.init();
  output_encoder.init();
  pwm.start();  // the ADC trigger runs; MOE stays off
  if (adc_fault == BoardFault::kNone) {
    st.offsets = calibrate_current_offsets(adc, s.calibration);
    if (st.offsets.fault == BoardFault::kNone) {
      adc.set_offsets(st.offsets.offsets);
    } else {
      latch(st.offsets.fault);
    }
  }
  clock.init(st.clock.sysclk_hz);
  sysclk_hz_ = st.clock.sysclk_hz;
  motor_encoder.start_transfer();
  output_encoder.start_transfer();
  st.fault = fault_;
  return st;
}

FdcanInitResult MotorBoard::start_can(FdcanSettings settings) {
  // FDCAN kernel clock: PCLK1 (CCIPR, init_pins) through CKDIV, whose reset value divides by 1
  // (RM0440 §44.4.35; writable only in FDCAN1's INIT + CCE, so it is left at reset).
  settings.kernel_clock_hz = sysclk_hz_;
  return can.init(settings);
}

bool MotorBoard::sample(MotorSensorSample& s) {
  adc.read(s);
  s.motor_encoder_valid = motor_encoder.read(s.motor_encoder_counts);
  s.output_encoder_valid = output_encoder.read(s.output_encoder_counts);
  motor_encoder.start_transfer();
  output_encoder.start_transfer();
  return adc.last_read_complete();
}

}  // namespace plantar::hw::stm32g474
