// The motor-driver application: one call per PWM period from the board's ISR
// (on_pwm_period), the joint loop every joint_rate_divider periods, the drive state machine,
// latched faults, the command timeout, and commands/controls from the CAN node.
//
// Time is counted in PWM periods; the driver has no clock of its own, so the same code runs
// unchanged on the MCU, against the simulated plant and in QEMU replays.
#pragma once

#include <cstdint>

#include "plantar/hw/motor_io.hpp"
#include "plantar/motor_driver/config.hpp"
#include "plantar/motor_driver/current_loop.hpp"
#include "plantar/motor_driver/encoder_calibration.hpp"
#include "plantar/motor_driver/fault_monitor.hpp"
#include "plantar/motor_driver/joint_loop.hpp"
#include "plantar/motor_driver/measurements.hpp"
#include "plantar/motor_driver/state_machine.hpp"

namespace plantar::motor_driver {

enum class CommandResult : std::uint8_t {
  kAccepted = 0,
  kClamped = 1,             // accepted, outside limits: clamped (and flagged)
  kRejectedNotEnabled = 2,  // the drive is not in operation enabled
  kRejectedNotFinite = 3,
  // 4 is CommandOutcome::kRejectedUnsupportedMode (parameters.hpp)
  kRejectedNegativeGain = 5,  // impedance kp or kd < 0: a negative stiffness is never clamped
};

// Per-field count of command values clamped to the drive's limits (position and impedance
// commands; diagnostics 0x2400.8..12).
struct CommandClampCounters {
  std::uint32_t position = 0;   // to [position_min_rad, position_max_rad]
  std::uint32_t velocity = 0;   // to +-velocity_max_rad_s
  std::uint32_t torque_ff = 0;  // to +-phase_current_limit_A * K_t * N
  std::uint32_t kp = 0;         // to kImpedanceKpMax_Nm_per_rad
  std::uint32_t kd = 0;         // to kImpedanceKdMax_Nms_per_rad
};

struct DriverStatus {
  DriveState state;
  FaultBits latched_faults;
  Fault first_fault;
  float position_rad;
  float velocity_rad_s;
  float torque_Nm;  // commanded output torque
  float iq_A;       // measured q-axis current
  float bus_V;
  float winding_C;
  std::uint64_t periods;  // PWM periods since start
};

class MotorDriver {
 public:
  explicit MotorDriver(const MotorDriverConfig& config);

  // The ISR body: measurements in, duties out.
  hw::PwmCommand on_pwm_period(const hw::MotorSensorSample& sample);

  // Position mode (U-K or PID) towards the reference.
  CommandResult command(const JointReference& reference);
  // Impedance mode (impedance.hpp). Both refuse every field if one is not finite, clamp each
  // field to its limit (counted per field) and restart the command timeout.
  CommandResult command_impedance(const ImpedanceReference& reference);
  const CommandClampCounters& clamp_counters() const { return clamps_; }
  ControlResult control(NodeControl control);
  void select_controller(JointController controller) { joint_loop_.select(controller); }
  // Rebuilds the current and joint loops and the encoder offset from the configuration after a
  // parameter change. Only with the power stage off (returns false otherwise: nothing changes).
  bool reconfigure();
  // Starts the encoder offset calibration (encoder_calibration.hpp): only from switch-on
  // disabled or ready to switch on with no fault. The drive powers the bridge while it runs and
  // returns to where it was; a failure latches Fault::kCalibrationFailed.
  ControlResult start_encoder_calibration();
  const EncoderCalibration& encoder_calibration() const { return calibration_; }
  bool power_stage_enabled() const {
    return state_.power_stage_enabled() || calibration_.running();
  }
  // The board reports that the previous period's ISR overran its deadline.
  void report_deadline_overrun();

  DriverStatus status() const;
  const Measurements& measurements() const { return measurements_; }
  const CurrentLoopOutput& last_current_loop() const { return last_current_; }
  const JointLoopOutput& last_joint_loop() const { return last_joint_; }
  const JointLoop& joint_loop() const { return joint_loop_; }
  MeasurementProcessor& measurement_processor() { return measurement_; }
  const MotorDriverConfig& config() const { return *config_; }

 private:
  void latch(FaultBits faults, Fault first);
  float damped_stop_iq_A() const;
  void run_joint_loop(float current_limit_A);
  hw::PwmCommand coast() const;
  hw::PwmCommand run_calibration(const hw::MotorSensorSample& sample);
  hw::PwmCommand drive_currents(float electrical_angle_rad, float electrical_speed_rad_s,
                                float id_ref_A, float iq_ref_A);

  const MotorDriverConfig* config_;
  MeasurementProcessor measurement_;
  CurrentLoop current_loop_;
  JointLoop joint_loop_;
  FaultMonitor fault_monitor_;
  DriveStateMachine state_;
  EncoderCalibration calibration_;
  Measurements measurements_{};
  CurrentLoopOutput last_current_{};
  JointLoopOutput last_joint_{};
  CommandClampCounters clamps_{};
  FaultBits latched_{0};
  FaultBits active_{0};
  Fault first_fault_{Fault::kNone};
  std::uint64_t periods_{0};
  std::uint64_t last_command_period_{0};
  bool overrun_reported_{false};
};

}  // namespace plantar::motor_driver
