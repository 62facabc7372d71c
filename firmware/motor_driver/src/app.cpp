#include "plantar/motor_driver/app.hpp"

namespace plantar::motor_driver {

MotorDriverApp::MotorDriverApp(const MotorDriverConfig& config, const MotorBoardPeripherals& board)
    : board_(board), driver_(config) {
  board_.pwm.set_update_handler(&MotorDriverApp::update_trampoline, this);
}

void MotorDriverApp::update_trampoline(void* self) {
  static_cast<MotorDriverApp*>(self)->on_pwm_update();
}

void MotorDriverApp::on_pwm_update() {
  board_.adc.read(sample_);
  sample_.motor_encoder_valid = board_.motor_encoder.read(sample_.motor_encoder_counts);
  sample_.output_encoder_valid = board_.output_encoder.read(sample_.output_encoder_counts);
  command_ = driver_.on_pwm_period(sample_);
  board_.pwm.apply(command_);
}

}  // namespace plantar::motor_driver
