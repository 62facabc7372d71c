// Fault-injection scenarios for the motor-driver firmware closed around the simulated joint
// (issue 5, "faults injected in the sim"): shared by tests/motor_driver/test_faults.cpp and the
// experiment tests/experiments/faults.cpp, so both exercise exactly the same conditions.
//
// Time convention: period k starts at t_k = k T (T = 1 / pwm_frequency). The ISR of period k
// samples the sensors at t_k and writes the PwmCommand; the sim board's shadow registers load it
// at t_{k+1}, so the plant's bridge follows a command one period after the ISR that wrote it.
//
// The five conditions and how each is modelled:
//  - phase short: a short across the a and b terminals (between the current sensors and the
//    windings) circulates a current +i_s in phase a and -i_s in phase b (the phase sum stays zero,
//    so only the overcurrent check can see it). Only the short's loop inductance (cable and bus
//    bars, kShortLoopInductance_H = 10 uH assumed) limits it: with the bus across it, i_s rises
//    at V_bus / L_s = 4.8 A/us, so the first sample after the onset already sees it beyond the
//    ADC's range (the ADC saturates at its rails). It is added on the current ADC's input
//    (JointSensorFaults::current_offset_A); the plant's windings, bypassed, do not see it.
//  - encoder disconnect: the motor encoder stops answering (motor_encoder_disconnected).
//  - bus over-voltage: a bus model of the experiment's own (BusModel): a 1 mF DC-link capacitor
//    fed by a 48 V supply through a series diode (it cannot sink current) and the supply's
//    0.2 ohm, and no brake chopper; the bridge's power is the plant's winding power. The joint
//    is lowering at 0.5 rad/s when an external torque starts to drive the load the same way (a
//    load being lowered), ramping to 250 N m in 0.1 s: the controller brakes, the braking power
//    charges the capacitor. (Once the bridge opens the overhauling load falls freely; beyond
//    ~1.8 rad/s the back-EMF would regenerate through the diodes, which the plant does not
//    model: runs stop 2 ms after the detection. A real drive needs a brake chopper here.)
//  - blocked rotor: the rotor locks (plant().set_rotor_locked) and the joint is then commanded to
//    move 2 rad away: the controller saturates at the phase current limit and the I2t protection
//    must trip (default configuration: I2t time constant 2 s, no shortened copy; the winding,
//    60 s thermal time constant, stays far below its fault temperature).
//  - CAN silence: the master's last command starts a point-to-point move (from -0.15 to
//    +0.15 rad, inside the band |q| < 0.2 rad where the Coulomb friction holds the link against
//    gravity), then the bus goes silent: the joint is still moving at the velocity limit when the
//    command timeout fires, and its damped stop must bring it to rest.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "joint_closed_loop.hpp"
#include "plantar/motor_driver/faults.hpp"

namespace plantar::test {

enum class FaultCase : std::uint8_t {
  kPhaseShort,
  kEncoderDisconnect,
  kBusOvervoltage,
  kBlockedRotor,
  kCanSilence,
};

inline const char* fault_case_name(FaultCase c) {
  switch (c) {
    case FaultCase::kPhaseShort:
      return "phase_short";
    case FaultCase::kEncoderDisconnect:
      return "encoder_disconnect";
    case FaultCase::kBusOvervoltage:
      return "bus_overvoltage";
    case FaultCase::kBlockedRotor:
      return "blocked_rotor";
    case FaultCase::kCanSilence:
      return "can_silence";
  }
  return "unknown";
}

// The fault each case must latch.
inline motor_driver::Fault expected_fault(FaultCase c) {
  switch (c) {
    case FaultCase::kPhaseShort:
      return motor_driver::Fault::kOvercurrent;
    case FaultCase::kEncoderDisconnect:
      return motor_driver::Fault::kEncoderFault;
    case FaultCase::kBusOvervoltage:
      return motor_driver::Fault::kOvervoltage;
    case FaultCase::kBlockedRotor:
      return motor_driver::Fault::kI2t;
    case FaultCase::kCanSilence:
      return motor_driver::Fault::kCommandTimeout;
  }
  return motor_driver::Fault::kNone;
}

// DC link: C dV/dt = i_supply - P_bridge / V, i_supply = max(0, (V_supply - V) / R_supply).
struct BusModel {
  double capacitance_F = 1.0e-3;
  double supply_V = 48.0;
  double supply_resistance_ohm = 0.2;  // R C = 200 us: explicit steps of one period are stable
  double voltage_V = 48.0;

  // bridge_power_W: power drawn by the bridge (into the windings), negative when regenerating.
  void advance(double bridge_power_W, double dt_s) {
    const double supply_A = std::max(0.0, (supply_V - voltage_V) / supply_resistance_ohm);
    voltage_V += dt_s / capacitance_F * (supply_A - bridge_power_W / voltage_V);
  }
};

struct FaultSample {
  double t_s;           // start of the period (ISR sampling instant)
  double q_rad;         // plant's true output angle
  double qdot_rad_s;    // plant's true output velocity
  double iq_A;          // plant's true q-axis current
  double ia_meas_A;     // phase a as the ADC measures it (short current included)
  double bus_V;         // true bus voltage
  double winding_C;     // plant winding temperature
  bool bridge_command;  // PwmCommand::bridge_enabled written by this period's ISR
  motor_driver::FaultBits latched;
  motor_driver::DriveState state;
};

class FaultRig {
 public:
  static constexpr double kPi = 3.14159265358979323846;
  // Scenario parameters (see the file comment).
  static constexpr double kBackDriveTorque_Nm = -250.0;  // bus over-voltage: aids the motion
  static constexpr double kBackDriveRamp_s = 0.1;
  static constexpr double kLoweringSpeed_rad_s = 0.5;
  static constexpr double kShortLoopInductance_H = 10e-6;
  static constexpr double kBlockedTarget_rad = 2.0;
  static constexpr double kSilenceStart_rad = -0.15;  // gravity 20 sin(0.15) < Coulomb 4 N m
  static constexpr double kSilenceTarget_rad = 0.15;

  explicit FaultRig(FaultCase c,
                    const motor_driver::MotorDriverConfig& config = motor_driver::kDefaultConfig)
      : case_(c), params_(ClosedLoop::default_plant()), loop_(config, params_, initial_state(c)) {}

  ClosedLoop& loop() { return loop_; }
  motor_driver::MotorDriver& driver() { return loop_.driver; }
  const motor_driver::MotorDriverConfig& config() const { return loop_.config_copy; }
  FaultCase fault_case() const { return case_; }
  double period_s() const { return loop_.board.period_s(); }
  const BusModel& bus() const { return bus_; }
  bool injected() const { return injected_; }
  double inject_time_s() const { return inject_t_; }
  double last_command_time_s() const { return last_command_t_; }
  const FaultSample& last() const { return last_; }

  // Short-circuit current rise rate of the phase-short model.
  double short_rise_A_per_s() const {
    return params_.inverter.bus_voltage_V / kShortLoopInductance_H;
  }

  // Sensors settle, the drive is enabled and runs its pre-fault motion for settle_s.
  void start(double settle_s) {
    for (int k = 0; k < 20; ++k) {
      step();
    }
    if (driver().control(motor_driver::NodeControl::kEnable) !=
        motor_driver::ControlResult::kAccepted) {
      throw std::runtime_error("the drive refused to enable");
    }
    enable_t_ = loop_.board.time_s();
    enable_q_ = loop_.board.plant().output_angle_rad();
    run(settle_s);
    if (driver().status().latched_faults != 0u) {
      throw std::runtime_error(std::string("a fault latched before the injection: ") +
                               motor_driver::fault_name(driver().status().first_fault));
    }
  }

  // The fault condition starts at the next period's start.
  void inject() {
    injected_ = true;
    inject_t_ = loop_.board.time_s();
    auto& plant = loop_.board.plant();
    switch (case_) {
      case FaultCase::kPhaseShort:
        break;  // ramps in step()
      case FaultCase::kEncoderDisconnect:
        loop_.board.sensors().faults().motor_encoder_disconnected = true;
        break;
      case FaultCase::kBusOvervoltage:
        break;  // ramps in step()
      case FaultCase::kBlockedRotor:
        plant.set_rotor_locked(true);
        break;
      case FaultCase::kCanSilence:
        // The last command (the move), then silence.
        driver().command({static_cast<float>(kSilenceTarget_rad), 0.0f, 0.0f});
        last_command_t_ = inject_t_;
        commanding_ = false;
        break;
    }
  }

  // Removes the condition (the short isolated, the encoder back, the bus discharged and the
  // load released, the rotor free, commands back).
  void clear() {
    cleared_ = true;
    auto& faults = loop_.board.sensors().faults();
    faults = {};
    auto& plant = loop_.board.plant();
    plant.set_external_torque(0.0);
    plant.set_rotor_locked(false);
    bus_.voltage_V = bus_.supply_V;
    commanding_ = true;
  }

  // One PWM period.
  void step() {
    auto& board = loop_.board;
    auto& plant = board.plant();
    const double t = board.time_s();
    if (case_ == FaultCase::kPhaseShort && injected_ && !cleared_) {
      const double i_s = short_rise_A_per_s() * (t - inject_t_);
      auto& faults = board.sensors().faults();
      faults.current_offset_A[0] = i_s;
      faults.current_offset_A[1] = -i_s;
    }
    if (case_ == FaultCase::kBusOvervoltage) {
      if (injected_ && !cleared_) {
        plant.set_external_torque(kBackDriveTorque_Nm *
                                  std::min(1.0, (t - inject_t_) / kBackDriveRamp_s));
      }
      board.set_bus_voltage(bus_.voltage_V);
    }
    const double bus_now = case_ == FaultCase::kBusOvervoltage
                               ? bus_.voltage_V
                               : plant.params().inverter.bus_voltage_V;
    if (commanding_ && driver().status().state == motor_driver::DriveState::kOperationEnabled &&
        periods_ % config().joint_rate_divider == 0) {
      driver().command(reference(t));
      last_command_t_ = t;
    }
    const double e_in = plant.energy().electrical_in_J;
    board.run_periods(1);
    ++periods_;
    if (case_ == FaultCase::kBusOvervoltage) {
      bus_.advance((plant.energy().electrical_in_J - e_in) / board.period_s(), board.period_s());
    }
    const auto status = driver().status();
    const auto& readings = board.readings();
    last_ = {
        t,
        plant.output_angle_rad(),
        plant.output_velocity_rad_s(),
        plant.state().i_q_A,
        motor_driver::adc_to_value(readings.current_counts[0], config().current_adc_bits,
                                   -config().current_adc_range_A, config().current_adc_range_A),
        bus_now,
        plant.state().winding_C,
        loop_.app.last_command().bridge_enabled,
        status.latched_faults,
        status.state};
  }

  void run(double duration_s) {
    const auto n = static_cast<long>(std::lround(duration_s / period_s()));
    for (long k = 0; k < n; ++k) {
      step();
    }
  }

 private:
  static sim::PmsmJointState initial_state(FaultCase c) {
    sim::PmsmJointState s;
    if (c == FaultCase::kCanSilence) {
      s.theta_motor_rad = kSilenceStart_rad * ClosedLoop::default_plant().gear_ratio;
    }
    return s;
  }

  motor_driver::JointReference reference(double t) const {
    const double since = t - enable_t_;  // the lowering ramp's time
    switch (case_) {
      case FaultCase::kBusOvervoltage:
        return {static_cast<float>(enable_q_ - kLoweringSpeed_rad_s * since),
                static_cast<float>(-kLoweringSpeed_rad_s), 0.0f};
      case FaultCase::kBlockedRotor:
        return {static_cast<float>(injected_ ? kBlockedTarget_rad : enable_q_), 0.0f, 0.0f};
      case FaultCase::kCanSilence:
        return {static_cast<float>(cleared_ ? kSilenceTarget_rad : enable_q_), 0.0f, 0.0f};
      case FaultCase::kPhaseShort:
      case FaultCase::kEncoderDisconnect:
        break;
    }
    return {static_cast<float>(enable_q_), 0.0f, 0.0f};
  }

  FaultCase case_;
  sim::PmsmJointParams params_;
  ClosedLoop loop_;
  BusModel bus_;
  long periods_ = 0;
  bool commanding_ = true;
  bool injected_ = false;
  bool cleared_ = false;
  double inject_t_ = 0;
  double enable_t_ = 0;
  double enable_q_ = 0;
  double last_command_t_ = 0;
  FaultSample last_{};
};

}  // namespace plantar::test
