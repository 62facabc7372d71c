// The board-agnostic motor-driver application: wires a MotorDriver to the board's peripherals
// through the hw/ interfaces. The PWM timer's update interrupt (at the PWM centre, after the
// ADC's synchronous conversion) runs on_pwm_update: read ADC and encoders, run the driver,
// write the duties. The same code runs on the MCU and against the sim port.
#pragma once

#include "plantar/hw/motor_io.hpp"
#include "plantar/motor_driver/motor_driver.hpp"

namespace plantar::motor_driver {

struct MotorBoardPeripherals {
  hw::PwmTimer& pwm;
  hw::MotorAdc& adc;
  hw::AbsoluteEncoder& motor_encoder;
  hw::AbsoluteEncoder& output_encoder;
};

class MotorDriverApp {
 public:
  MotorDriverApp(const MotorDriverConfig& config, const MotorBoardPeripherals& board);

  // The ISR body (also callable directly).
  void on_pwm_update();

  MotorDriver& driver() { return driver_; }
  const hw::MotorSensorSample& last_sample() const { return sample_; }
  const hw::PwmCommand& last_command() const { return command_; }

 private:
  static void update_trampoline(void* self);

  MotorBoardPeripherals board_;
  MotorDriver driver_;
  hw::MotorSensorSample sample_{};
  hw::PwmCommand command_{{0.5f, 0.5f, 0.5f}, false};
};

}  // namespace plantar::motor_driver
