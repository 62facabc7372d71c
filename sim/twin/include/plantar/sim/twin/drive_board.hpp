// One joint's board as the twin runs it: the motor-driver firmware's peripherals (PWM timer,
// ADC, encoders, clock) over an electrical model whose mechanical side is MuJoCo's.
//
// Two fidelities (sim/twin/README.md, "Coupling"):
//   - PmsmDriveBoard: hw/sim's SimMotorBoard, the SUNDIALS PMSM plant (dq windings, averaged
//     inverter, thermal) and its sensor models (ADC noise, quantisation), the rotor motion
//     prescribed from MuJoCo (PmsmJointPlant::prescribe_motion); the firmware's current loop
//     closes on the plant's currents.
//   - IdealCurrentBoard: no electrical plant: the q-axis current equals the firmware's
//     reference from the next PWM period on (the shadow-register delay), d-axis current zero;
//     sensors are exact (no ADC noise), encoders quantised as on the board. The firmware's
//     measurement processing, joint loop, state machine and CAN node run unchanged.
// Both report the output torque N K_t i_q of the present period (the torque the gear hands
// the link).
#pragma once

#include <cstdint>
#include <memory>

#include "plantar/hw/motor_io.hpp"
#include "plantar/hw/sim/sim_motor_board.hpp"
#include "plantar/motor_driver/config.hpp"
#include "plantar/motor_driver/motor_driver.hpp"
#include "plantar/sim/pmsm_joint_params.hpp"

namespace plantar::sim::twin {

class DriveBoard {
 public:
  virtual ~DriveBoard() = default;
  virtual hw::PwmTimer& pwm() = 0;
  virtual hw::MotorAdc& adc() = 0;
  virtual hw::AbsoluteEncoder& motor_encoder() = 0;
  virtual hw::AbsoluteEncoder& output_encoder() = 0;
  virtual const hw::Clock& clock() const = 0;
  // Output-side motion over the next periods: angle, velocity, (constant) acceleration.
  virtual void prescribe_output_motion(double q_rad, double qd_radps, double qdd_radps2) = 0;
  // One PWM period: the update interrupt (the firmware's ISR), then the period's physics.
  // `driver` is the firmware the ISR ran (the ideal board reads its current reference).
  virtual void run_period(const motor_driver::MotorDriver& driver) = 0;
  virtual double output_torque_Nm() const = 0;
};

class PmsmDriveBoard final : public DriveBoard {
 public:
  PmsmDriveBoard(const PmsmJointParams& params, double q_rad, std::uint32_t seed);
  hw::PwmTimer& pwm() override { return board_; }
  hw::MotorAdc& adc() override { return board_; }
  hw::AbsoluteEncoder& motor_encoder() override { return board_.motor_encoder(); }
  hw::AbsoluteEncoder& output_encoder() override { return board_.output_encoder(); }
  const hw::Clock& clock() const override { return board_; }
  void prescribe_output_motion(double q_rad, double qd_radps, double qdd_radps2) override;
  void run_period(const motor_driver::MotorDriver& driver) override;
  double output_torque_Nm() const override;
  hw::sim::SimMotorBoard& board() { return board_; }

 private:
  hw::sim::SimMotorBoard board_;
};

class IdealCurrentBoard final : public DriveBoard, hw::PwmTimer, hw::MotorAdc, hw::Clock {
 public:
  IdealCurrentBoard(const PmsmJointParams& params, const motor_driver::MotorDriverConfig& drive,
                    double q_rad);
  hw::PwmTimer& pwm() override { return *this; }
  hw::MotorAdc& adc() override { return *this; }
  hw::AbsoluteEncoder& motor_encoder() override { return motor_encoder_; }
  hw::AbsoluteEncoder& output_encoder() override { return output_encoder_; }
  const hw::Clock& clock() const override { return *this; }
  void prescribe_output_motion(double q_rad, double qd_radps, double qdd_radps2) override;
  void run_period(const motor_driver::MotorDriver& driver) override;
  double output_torque_Nm() const override;

  // PwmTimer, MotorAdc, Clock
  void set_update_handler(UpdateHandler handler, void* context) override;
  void apply(const hw::PwmCommand& command) override { shadow_ = command; }
  std::uint32_t frequency_Hz() const override;
  void read(hw::MotorSensorSample& sample) override;
  std::uint64_t now_us() const override;

 private:
  class Encoder final : public hw::AbsoluteEncoder {
   public:
    Encoder(const IdealCurrentBoard& board, bool motor_side)
        : board_(board), motor_side_(motor_side) {}
    bool read(std::uint32_t& counts) override;
    std::uint32_t bits() const override;

   private:
    const IdealCurrentBoard& board_;
    bool motor_side_;
  };
  double motor_angle_rad(double t_s) const;

  PmsmJointParams params_;
  const motor_driver::MotorDriverConfig* drive_;
  Encoder motor_encoder_{*this, true};
  Encoder output_encoder_{*this, false};
  UpdateHandler handler_ = nullptr;
  void* handler_context_ = nullptr;
  long periods_ = 0;
  double period_s_;
  // Rotor motion since motion_t0_s_ (motor side).
  double motion_t0_s_ = 0, theta0_rad_ = 0, omega0_radps_ = 0, alpha_radps2_ = 0;
  double iq_A_ = 0;  // this period's q-axis current
  hw::PwmCommand shadow_{{0.5f, 0.5f, 0.5f}, false};
};

}  // namespace plantar::sim::twin
