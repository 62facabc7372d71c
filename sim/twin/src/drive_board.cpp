#include "plantar/sim/twin/drive_board.hpp"

#include <algorithm>
#include <cmath>

namespace plantar::sim::twin {
namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr double kSqrt3 = 1.7320508075688772;

// As sim/joint_sensors.cpp's converters (the board's): nearest code over [min, max], saturating;
// single-turn encoder counts.
std::uint16_t adc_counts(double value, int bits, double min_value, double max_value) {
  const double full_scale = std::ldexp(1.0, bits) - 1.0;
  const double code = std::round((value - min_value) / (max_value - min_value) * full_scale);
  return static_cast<std::uint16_t>(std::clamp(code, 0.0, full_scale));
}

std::uint32_t turn_counts(double angle_rad, int bits) {
  const double turns = angle_rad / kTwoPi;
  const auto resolution = static_cast<std::uint32_t>(1u) << bits;
  return static_cast<std::uint32_t>(std::floor((turns - std::floor(turns)) * resolution)) %
         resolution;
}

}  // namespace

// ---- PMSM plant (firmware + SUNDIALS) ----

PmsmDriveBoard::PmsmDriveBoard(const PmsmJointParams& params, double q_rad, std::uint32_t seed)
    : board_(params, PmsmJointState{0, 0, q_rad * params.gear_ratio, 0, params.thermal.ambient_C},
             seed) {
  board_.plant().prescribe_motion(q_rad * params.gear_ratio, 0, 0);
}

void PmsmDriveBoard::prescribe_output_motion(double q_rad, double qd_radps, double qdd_radps2) {
  const double n = board_.plant().params().gear_ratio;
  board_.plant().prescribe_motion(n * q_rad, n * qd_radps, n * qdd_radps2);
}

void PmsmDriveBoard::run_period(const motor_driver::MotorDriver& /*driver*/) {
  board_.run_periods(1);
}

double PmsmDriveBoard::output_torque_Nm() const {
  auto& plant = const_cast<hw::sim::SimMotorBoard&>(board_).plant();
  return plant.params().gear_ratio * plant.electromagnetic_torque_Nm();
}

// ---- ideal current loop ----

IdealCurrentBoard::IdealCurrentBoard(const PmsmJointParams& params,
                                     const motor_driver::MotorDriverConfig& drive, double q_rad)
    : params_(params), drive_(&drive), period_s_(1.0 / params.inverter.pwm_frequency_Hz) {
  theta0_rad_ = q_rad * params.gear_ratio;
}

void IdealCurrentBoard::set_update_handler(UpdateHandler handler, void* context) {
  handler_ = handler;
  handler_context_ = context;
}

std::uint32_t IdealCurrentBoard::frequency_Hz() const {
  return static_cast<std::uint32_t>(std::lround(1.0 / period_s_));
}

std::uint64_t IdealCurrentBoard::now_us() const {
  return static_cast<std::uint64_t>(std::llround(static_cast<double>(periods_) * period_s_ * 1e6));
}

double IdealCurrentBoard::motor_angle_rad(double t_s) const {
  const double tau = t_s - motion_t0_s_;
  return theta0_rad_ + omega0_radps_ * tau + 0.5 * alpha_radps2_ * tau * tau;
}

void IdealCurrentBoard::prescribe_output_motion(double q_rad, double qd_radps, double qdd_radps2) {
  const double n = params_.gear_ratio;
  motion_t0_s_ = static_cast<double>(periods_) * period_s_;
  theta0_rad_ = n * q_rad;
  omega0_radps_ = n * qd_radps;
  alpha_radps2_ = n * qdd_radps2;
}

void IdealCurrentBoard::read(hw::MotorSensorSample& sample) {
  const double t = static_cast<double>(periods_) * period_s_;
  const double theta_e = params_.motor.pole_pairs * motor_angle_rad(t);
  const double alpha = -iq_A_ * std::sin(theta_e);  // i_d = 0
  const double beta = iq_A_ * std::cos(theta_e);
  const double currents[3] = {alpha, -0.5 * alpha + 0.5 * kSqrt3 * beta,
                              -0.5 * alpha - 0.5 * kSqrt3 * beta};
  const SensorParams& s = params_.sensors;
  for (int k = 0; k < 3; ++k) {
    sample.current_counts[k] =
        adc_counts(currents[k], s.current_adc_bits, -s.current_adc_range_A, s.current_adc_range_A);
  }
  sample.bus_voltage_counts =
      adc_counts(params_.inverter.bus_voltage_V, s.bus_adc_bits, 0.0, s.bus_adc_full_scale_V);
  sample.temperature_counts = adc_counts(params_.thermal.ambient_C, s.temperature_adc_bits,
                                         s.temperature_adc_min_C, s.temperature_adc_max_C);
}

bool IdealCurrentBoard::Encoder::read(std::uint32_t& counts) {
  const double t = static_cast<double>(board_.periods_) * board_.period_s_;
  const double theta_m = board_.motor_angle_rad(t);
  counts = motor_side_ ? turn_counts(theta_m, static_cast<int>(bits()))
                       : turn_counts(theta_m / board_.params_.gear_ratio, static_cast<int>(bits()));
  return true;
}

std::uint32_t IdealCurrentBoard::Encoder::bits() const {
  const SensorParams& s = board_.params_.sensors;
  return static_cast<std::uint32_t>(motor_side_ ? s.motor_encoder_bits : s.output_encoder_bits);
}

void IdealCurrentBoard::run_period(const motor_driver::MotorDriver& driver) {
  if (handler_ != nullptr) {
    handler_(handler_context_);  // the ISR: reads this period's sample, writes the shadow
  }
  ++periods_;
  // The current the firmware asked for flows from the next period on (ideal current loop):
  // the joint loop's reference when enabled, the damped stop's in quick stop / after a timeout
  // (motor_driver.cpp damped_stop_iq_A), none with the bridge open.
  const motor_driver::DriverStatus status = driver.status();
  double iq = 0;
  if (shadow_.bridge_enabled) {
    if (status.state == motor_driver::DriveState::kOperationEnabled) {
      iq = driver.last_joint_loop().iq_ref_A;
    } else {
      const double limit = drive_->phase_current_limit_A;
      const double damped = -static_cast<double>(drive_->damped_stop_Nms_per_rad) *
                            status.velocity_rad_s / drive_->output_torque_per_A();
      iq = std::clamp(damped, -limit, limit);
    }
  }
  iq_A_ = iq;
}

double IdealCurrentBoard::output_torque_Nm() const {
  return params_.gear_ratio * params_.motor.torque_constant_Nm_per_A() * iq_A_;
}

}  // namespace plantar::sim::twin
