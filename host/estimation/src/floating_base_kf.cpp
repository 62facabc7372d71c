#include "plantar/estimation/floating_base_kf.hpp"

#include <cmath>

#include <Eigen/Cholesky>

#include "plantar/common/rotations.hpp"

namespace plantar::estimation {
namespace {

constexpr int kMeasurements = 14;  // 2 x (3 position + 3 velocity + 1 height)
constexpr double kDefaultDt_s = 1e-3;

int pos(int i) { return 0 + i; }
int vel(int i) { return 3 + i; }
int foot(int leg, int i) { return 6 + 3 * leg + i; }

bool finite(const FloatingBaseInput& in) {
  return std::isfinite(in.t_s) && in.gyro_body_rad_s.allFinite() && in.accel_body_mps2.allFinite() &&
         in.q_rad[0].allFinite() && in.q_rad[1].allFinite() && in.qd_rad_s[0].allFinite() &&
         in.qd_rad_s[1].allFinite();
}

LegSide side_of(int leg) { return leg == 0 ? LegSide::kLeft : LegSide::kRight; }

}  // namespace

FloatingBaseKf::FloatingBaseKf(const FloatingBaseKfParams& params)
    : params_(params), legs_(params.leg) {
  MadgwickSettings<double> s;
  s.beta = params.madgwick_beta;
  s.sample_rate_Hz = 1.0 / kDefaultDt_s;
  attitude_.configure(s);
}

bool FloatingBaseKf::initialise(const FloatingBaseInput& in, const Eigen::Vector2d& xy_m) {
  if (!finite(in) || !xy_m.allFinite() || !attitude_.initialise_from_accel(in.accel_body_mps2)) {
    ++counters_.refused_inputs;
    return false;
  }
  rotation_ = rotation_matrix(attitude_.quaternion());
  x_.setZero();
  double mean_foot_z = 0;
  for (int leg = 0; leg < 2; ++leg) {
    const Eigen::Vector3d r = rotation_ * legs_.foot_position(side_of(leg), in.q_rad[leg]);
    x_.segment<3>(foot(leg, 0)) = r;
    mean_foot_z += r.z() / 2;
  }
  // Trunk above the feet's mean height (ground z = 0), centred at xy_m.
  const Eigen::Vector2d feet_xy =
      (x_.segment<2>(foot(0, 0)) + x_.segment<2>(foot(1, 0))) / 2;
  x_.segment<3>(pos(0)) = Eigen::Vector3d(xy_m.x() - feet_xy.x(), xy_m.y() - feet_xy.y(), -mean_foot_z);
  for (int leg = 0; leg < 2; ++leg) {
    x_.segment<3>(foot(leg, 0)) += x_.segment<3>(pos(0));
  }
  p_.setZero();
  p_.diagonal().setConstant(1e-4);
  p_.diagonal().segment<3>(vel(0)).setConstant(1e-2);
  t_s_ = in.t_s;
  t_start_s_ = in.t_s;
  initialised_ = true;
  calibrating_ = params_.gyro_bias_calibration_s > 0;
  gyro_sum_.setZero();
  accel_sum_.setZero();
  calibration_samples_ = 0;
  gyro_bias_.setZero();
  linear_accel_world_.setZero();
  publish(in.t_s, rotation_ * in.gyro_body_rad_s);
  return true;
}

// At rest (calibration): attitude from the mean accelerometer reading, the gyro's mean is its
// bias. After: Madgwick on the bias-corrected gyro.
bool FloatingBaseKf::update_attitude(const FloatingBaseInput& in, double dt_s, Eigen::Vector3d& gyro) {
  if (calibrating_) {
    const double since_s = in.t_s - t_start_s_;
    if (since_s < params_.gyro_bias_settle_s) {  // settling: follow the accelerometer quickly
      MadgwickSettings<double> s = attitude_.settings();
      s.beta = params_.settle_madgwick_beta;
      s.sample_rate_Hz = 1.0 / dt_s;
      attitude_.configure(s);
      return attitude_.update_imu(in.gyro_body_rad_s, in.accel_body_mps2);
    }
    gyro_sum_ += in.gyro_body_rad_s;
    accel_sum_ += in.accel_body_mps2;
    ++calibration_samples_;
    gyro_bias_ = gyro_sum_ / static_cast<double>(calibration_samples_);
    gyro = Eigen::Vector3d::Zero();
    if (!attitude_.initialise_from_accel(accel_sum_)) return false;
    calibrating_ = since_s < params_.gyro_bias_settle_s + params_.gyro_bias_calibration_s;
    if (!calibrating_) {
      MadgwickSettings<double> s = attitude_.settings();
      s.beta = params_.madgwick_beta;
      attitude_.configure(s);
    }
    return true;
  }
  gyro = in.gyro_body_rad_s - gyro_bias_;
  if (std::abs(dt_s * attitude_.settings().sample_rate_Hz - 1.0) > 1e-6) {
    MadgwickSettings<double> s = attitude_.settings();  // the filter integrates over 1 / rate
    s.sample_rate_Hz = 1.0 / dt_s;
    attitude_.configure(s);
  }
  const Eigen::Vector3d gravity_body =
      in.accel_body_mps2 - rotation_.transpose() * linear_accel_world_;
  return attitude_.update_imu(gyro, gravity_body);
}

bool FloatingBaseKf::update(const FloatingBaseInput& in) {
  if (!initialised_ || !finite(in) || in.t_s < t_s_) {
    ++counters_.refused_inputs;
    return false;
  }
  const double dt_s = in.t_s > t_s_ ? in.t_s - t_s_ : kDefaultDt_s;
  Eigen::Vector3d gyro = in.gyro_body_rad_s;
  if (!update_attitude(in, dt_s, gyro)) {
    ++counters_.refused_inputs;
    return false;
  }
  rotation_ = rotation_matrix(attitude_.quaternion());
  const Eigen::Vector3d omega_world = rotation_ * gyro;
  const Eigen::Vector3d accel_world =
      rotation_ * in.accel_body_mps2 + Eigen::Vector3d(0, 0, -params_.gravity_mps2);
  const StateVec x_saved = x_;
  const StateMat p_saved = p_;
  predict(dt_s, accel_world, in.contact);
  if (!correct(in, omega_world)) {
    x_ = x_saved;
    p_ = p_saved;
    ++counters_.covariance_resets;
  }
  if (params_.linear_accel_filter_s > 0 && !calibrating_) {
    const Eigen::Vector3d a = (x_.segment<3>(vel(0)) - x_saved.segment<3>(vel(0))) / dt_s;
    const double alpha = dt_s / (params_.linear_accel_filter_s + dt_s);
    linear_accel_world_ += alpha * (a - linear_accel_world_);
  }
  t_s_ = in.t_s;
  ++counters_.updates;
  publish(in.t_s, omega_world);
  return true;
}

void FloatingBaseKf::predict(double dt_s, const Eigen::Vector3d& a, const std::array<bool, 2>& contact) {
  x_.segment<3>(pos(0)) += x_.segment<3>(vel(0)) * dt_s + 0.5 * a * dt_s * dt_s;
  x_.segment<3>(vel(0)) += a * dt_s;
  // F = I + dt on the p-v block: P <- F P F^T + Q, written out on the blocks it touches.
  StateMat f = StateMat::Identity();
  f.block<3, 3>(pos(0), vel(0)).diagonal().setConstant(dt_s);
  p_ = f * p_ * f.transpose();
  auto add_noise = [&](int first, double sigma_per_sqrt_hz) {
    p_.diagonal().segment<3>(first).array() += sigma_per_sqrt_hz * sigma_per_sqrt_hz * dt_s;
  };
  add_noise(pos(0), params_.base_position_noise_m);
  add_noise(vel(0), params_.accel_noise_mps2);
  for (int leg = 0; leg < 2; ++leg) {
    add_noise(foot(leg, 0), contact[leg] ? params_.stance_foot_noise_m : params_.swing_foot_noise_m);
  }
}

bool FloatingBaseKf::correct(const FloatingBaseInput& in, const Eigen::Vector3d& omega_world) {
  Eigen::Matrix<double, kMeasurements, kStates> h = Eigen::Matrix<double, kMeasurements, kStates>::Zero();
  Eigen::Matrix<double, kMeasurements, 1> y, y_hat;
  Eigen::Matrix<double, kMeasurements, 1> noise;
  for (int leg = 0; leg < 2; ++leg) {
    const LegSide side = side_of(leg);
    const Eigen::Vector3d r_body = legs_.foot_position(side, in.q_rad[leg]);
    const Eigen::Vector3d r_world = rotation_ * r_body;
    const Eigen::Vector3d v_rel_world =
        rotation_ * (legs_.jacobian(side, in.q_rad[leg]).topRows<3>() * in.qd_rad_s[leg]) +
        omega_world.cross(r_world);
    const double scale = in.contact[leg] ? 1.0 : params_.swing_measurement_noise_scale;
    const int row = 7 * leg;
    // p_i - p = R r
    h.block<3, 3>(row, pos(0)) = -Eigen::Matrix3d::Identity();
    h.block<3, 3>(row, foot(leg, 0)) = Eigen::Matrix3d::Identity();
    y.segment<3>(row) = r_world;
    noise.segment<3>(row).setConstant(params_.kinematics_noise_m);
    // -v = v_rel (stance: the foot does not move)
    h.block<3, 3>(row + 3, vel(0)) = -Eigen::Matrix3d::Identity();
    y.segment<3>(row + 3) = v_rel_world;
    noise.segment<3>(row + 3).setConstant(params_.foot_velocity_noise_mps * scale);
    // p_i,z = 0
    h(row + 6, foot(leg, 2)) = 1.0;
    y(row + 6) = 0.0;
    noise(row + 6) = params_.foot_height_noise_m * scale;
  }
  y_hat = h * x_;
  const Eigen::Matrix<double, kMeasurements, kMeasurements> s =
      h * p_ * h.transpose() +
      Eigen::Matrix<double, kMeasurements, 1>(noise.array().square()).asDiagonal().toDenseMatrix();
  const Eigen::LLT<Eigen::Matrix<double, kMeasurements, kMeasurements>> llt(s);
  if (llt.info() != Eigen::Success) {
    return false;
  }
  // K = P H^T S^-1
  const Eigen::Matrix<double, kStates, kMeasurements> k =
      llt.solve(h * p_).transpose();
  const StateVec x_new = x_ + k * (y - y_hat);
  // Joseph form keeps P symmetric positive semi-definite under rounding.
  const StateMat i_kh = StateMat::Identity() - k * h;
  const Eigen::Matrix<double, kMeasurements, 1> r_diag = noise.array().square();
  StateMat p_new = i_kh * p_ * i_kh.transpose() + k * r_diag.asDiagonal() * k.transpose();
  p_new = 0.5 * (p_new + p_new.transpose()).eval();
  if (!x_new.allFinite() || !p_new.allFinite()) {
    return false;
  }
  x_ = x_new;
  p_ = p_new;
  return true;
}

void FloatingBaseKf::publish(double t_s, const Eigen::Vector3d& omega_world) {
  estimate_.t_s = t_s;
  estimate_.rotation = rotation_;
  estimate_.position_m = x_.segment<3>(pos(0));
  estimate_.velocity_mps = x_.segment<3>(vel(0));
  estimate_.omega_world_rad_s = omega_world;
  for (int leg = 0; leg < 2; ++leg) {
    estimate_.foot_m[leg] = x_.segment<3>(foot(leg, 0));
  }
  estimate_.position_sigma_m = p_.diagonal().segment<3>(pos(0)).cwiseSqrt();
  estimate_.velocity_sigma_mps = p_.diagonal().segment<3>(vel(0)).cwiseSqrt();
  estimate_.gyro_bias_rad_s = gyro_bias_;
  estimate_.calibrating = calibrating_;
  estimate_.valid = initialised_ && x_.allFinite();
}

}  // namespace plantar::estimation
