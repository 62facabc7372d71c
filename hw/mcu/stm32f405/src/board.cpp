#include "plantar/hw/stm32f405/board.hpp"

namespace plantar::hw::stm32f405 {

BoardStatus MotorBoard::init(const MotorBoardSettings& settings) {
  BoardStatus status{};
  status.watchdog_reset = Iwdg::caused_last_reset();
  status.clock = configure_clock_tree();
  install_vector_table();
  const ClockFrequencies& f = status.clock.frequencies;
  pwm.init(f.tim_apb2_hz, settings.pwm_hz, settings.dead_time_ns);
  adc.init();
  motor_encoder.init();
  output_encoder.init();
  status.can = can.init(f.pclk1_hz, settings.can_bit_rate);
  clock.init(f.tim_apb1_hz);
  return status;
}

bool MotorBoard::sample(MotorSensorSample& sample) {
  motor_encoder.start_transfer();  // both SPI frames run while the ADCs finish
  output_encoder.start_transfer();
  adc.read(sample);
  sample.motor_encoder_valid = motor_encoder.read(sample.motor_encoder_counts);
  sample.output_encoder_valid = output_encoder.read(sample.output_encoder_counts);
  return adc.last_read_complete();
}

}  // namespace plantar::hw::stm32f405
