#include "plantar/sim/softfoot_imu.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "plantar/common/madgwick.hpp"

namespace plantar::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

Quaterniond about(const Eigen::Vector3d& axis, double angle_rad) {
  return Quaterniond::from_axis_angle(axis, angle_rad);
}

// Rounds to the sensor's LSB and clips to its 16-bit range.
double quantise(double value, double lsb_per_unit) {
  const double counts = std::clamp(std::round(value * lsb_per_unit), -32768.0, 32767.0);
  return counts / lsb_per_unit;
}

double q15(double v) {
  return std::clamp(std::round(v * 32768.0), -32768.0, 32767.0) / 32768.0;
}

}  // namespace

Quaterniond quantise_q15(const Quaterniond& q) {
  const double s = q.w < 0 ? -1.0 : 1.0;
  return {q15(s * q.w), q15(s * q.x), q15(s * q.y), q15(s * q.z)};
}

SoftFootImuSimulator::SoftFootImuSimulator(const SoftFootParams& params, std::uint64_t seed,
                                           double heading_rad)
    : params_(params), heading_rad_(heading_rad), rng_(seed) {
  const double mount = params_.imu.mounting_error_max_deg * kDeg;
  const double bias = params_.imu.gyro_bias_max_deg_s * kDeg;
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (SoftFootImuDevice& d : devices_) {
    d.mounting_error = about(Eigen::Vector3d::UnitZ(), mount * unit(rng_)) *
                       about(Eigen::Vector3d::UnitY(), mount * unit(rng_)) *
                       about(Eigen::Vector3d::UnitX(), mount * unit(rng_));
    d.gyro_bias_rad_s = bias * Eigen::Vector3d{unit(rng_), unit(rng_), unit(rng_)};
  }
}

Quaterniond SoftFootImuSimulator::true_orientation(const softfoot::BodyAngles& angles,
                                                   int imu) const {
  const softfoot::ImuMount& mount = params_.model.imus[imu];
  return softfoot::imu_orientation(angles[mount.body] + mount.mounting_angle_rad, heading_rad_) *
         devices_[imu].mounting_error;
}

// At rest the accelerometer reads the specific force R^T (0, 0, g) and the gyro its bias; white
// noise of the given densities over the noise bandwidth; 16-bit quantisation (±2 g, ±2000 °/s).
SoftFootImuSimulator::Sample SoftFootImuSimulator::sample_at_rest(const Quaterniond& orientation,
                                                                  int imu) {
  return sample(orientation, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), imu);
}

SoftFootImuSimulator::Sample SoftFootImuSimulator::sample(const Quaterniond& orientation,
                                                          const Eigen::Vector3d& omega_rad_s,
                                                          const Eigen::Vector3d& accel_world_m_s2,
                                                          int imu) {
  const SoftFootImuParams& p = params_.imu;
  const double g = p.gravity_m_s2;
  const double sigma_a = p.accel_noise_ug_per_sqrtHz * 1e-6 * g * std::sqrt(p.noise_bandwidth_Hz);
  const double sigma_w = p.gyro_noise_deg_s_per_sqrtHz * kDeg * std::sqrt(p.noise_bandwidth_Hz);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector3d specific_force =
      orientation.conjugate().rotate(Eigen::Vector3d{0, 0, g} + accel_world_m_s2);
  Sample s;
  for (int i = 0; i < 3; ++i) {
    const double a = specific_force[i] + sigma_a * normal(rng_);
    s.accel_m_s2[i] = quantise(a / g, p.accel_lsb_per_g) * g;
    const double w = omega_rad_s[i] + devices_[imu].gyro_bias_rad_s[i] + sigma_w * normal(rng_);
    s.gyro_rad_s[i] = quantise(w / kDeg, p.gyro_lsb_per_deg_s) * kDeg;
  }
  return s;
}

void SoftFootImuSimulator::start_up(const softfoot::BodyAngles& angles) {
  const int n = static_cast<int>(
      std::lround(params_.imu.gyro_bias_calibration_s * params_.imu.sample_rate_Hz));
  for (int imu = 0; imu < softfoot::kImuCount; ++imu) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    const Quaterniond q = true_orientation(angles, imu);
    for (int k = 0; k < n; ++k) {
      sum += sample_at_rest(q, imu).gyro_rad_s;
    }
    devices_[imu].board_bias_estimate_rad_s =
        n > 0 ? Eigen::Vector3d(sum / n) : Eigen::Vector3d::Zero();
  }
}

softfoot::ImuFrame SoftFootImuSimulator::measure(const softfoot::BodyAngles& angles,
                                                 double time_s) {
  const SoftFootImuParams& p = params_.imu;
  MadgwickSettings<float> settings;
  settings.beta = static_cast<float>(p.madgwick_beta);
  settings.sample_rate_Hz = static_cast<float>(p.sample_rate_Hz);
  const int n = std::max(1, static_cast<int>(std::lround(p.settle_time_s * p.sample_rate_Hz)));
  softfoot::ImuFrame frame;
  frame.time_s = time_s;
  for (int imu = 0; imu < softfoot::kImuCount; ++imu) {
    const Quaterniond q = true_orientation(angles, imu);
    Madgwickf filter(settings);
    for (int k = 0; k < n; ++k) {
      const Sample s = sample_at_rest(q, imu);
      const Eigen::Vector3f accel = s.accel_m_s2.cast<float>();
      if (k == 0) {
        filter.initialise_from_accel(accel);
      }
      filter.update_imu((s.gyro_rad_s - devices_[imu].board_bias_estimate_rad_s).cast<float>(),
                        accel);
    }
    frame.orientation[imu] = quantise_q15(filter.quaternion().cast<double>());
    frame.valid[imu] = filter.status().initialised;
  }
  return frame;
}

softfoot::ImuFrame SoftFootImuSimulator::measure_touchdown(const softfoot::BodyAngles& before,
                                                           const softfoot::BodyAngles& after,
                                                           double time_s,
                                                           const SoftFootTouchdown& td) {
  const std::pair<double, const char*> fields[] = {
      {td.transition_s, "transition_s"},
      {td.ringing_amplitude_rad, "ringing_amplitude_rad"},
      {td.ringing_frequency_Hz, "ringing_frequency_Hz"},
      {td.ringing_decay_s, "ringing_decay_s"},
      {td.vertical_accel_peak_m_s2, "vertical_accel_peak_m_s2"},
      {td.measure_after_s, "measure_after_s"}};
  for (const auto& [value, name] : fields) {
    if (!(value >= 0) || !std::isfinite(value)) {
      throw std::invalid_argument(std::string("SoftFootImuSimulator: SoftFootTouchdown.") + name +
                                  " must be finite and >= 0");
    }
  }
  const SoftFootImuParams& p = params_.imu;
  const double dt = 1.0 / p.sample_rate_Hz;
  // Each body's angle over the touchdown, t >= 0 from its start.
  const auto posture = [&](double t) {
    const double x = td.transition_s > 0 ? std::clamp(t / td.transition_s, 0.0, 1.0) : 1.0;
    const double blend = x * x * (3 - 2 * x);
    const double envelope =
        t <= 0 ? 0.0 : td.ringing_amplitude_rad * std::exp(-t / std::max(td.ringing_decay_s, 1e-6));
    softfoot::BodyAngles a{};
    for (int b = 0; b < softfoot::kBodyCount; ++b) {
      // Each body rings with its own phase: the bodies move against each other, not as one.
      const double phase = 2 * kPi * b / static_cast<double>(softfoot::kBodyCount);
      a[b] = before[b] + blend * (after[b] - before[b]) +
             envelope * (std::sin(2 * kPi * td.ringing_frequency_Hz * t + phase) - std::sin(phase));
    }
    return a;
  };
  MadgwickSettings<float> settings;
  settings.beta = static_cast<float>(p.madgwick_beta);
  settings.sample_rate_Hz = static_cast<float>(p.sample_rate_Hz);
  const int rest = std::max(1, static_cast<int>(std::lround(p.settle_time_s * p.sample_rate_Hz)));
  const int moving = static_cast<int>(std::lround(td.measure_after_s * p.sample_rate_Hz));
  softfoot::ImuFrame frame;
  frame.time_s = time_s;
  for (int imu = 0; imu < softfoot::kImuCount; ++imu) {
    Madgwickf filter(settings);
    const Eigen::Vector3d bias = devices_[imu].board_bias_estimate_rad_s;
    const auto feed = [&](const Sample& s) {
      filter.update_imu((s.gyro_rad_s - bias).cast<float>(), s.accel_m_s2.cast<float>());
    };
    const Quaterniond q0 = true_orientation(before, imu);
    for (int k = 0; k < rest; ++k) {
      const Sample s = sample_at_rest(q0, imu);
      if (k == 0) filter.initialise_from_accel(s.accel_m_s2.cast<float>());
      feed(s);
    }
    for (int k = 0; k < moving; ++k) {
      const double t = k * dt;
      const Quaterniond qa = true_orientation(posture(t), imu);
      const Quaterniond qb = true_orientation(posture(t + dt), imu);
      // Body rate from the step's rotation: q_b = q_a (1, omega dt / 2) to first order.
      const Eigen::Vector3d omega = 2.0 / dt * (qa.conjugate() * qb).vec();
      const double decay = std::exp(-t / std::max(td.ringing_decay_s, 1e-6));
      const Eigen::Vector3d accel{0, 0,
                                  td.vertical_accel_peak_m_s2 * decay *
                                      std::cos(2 * kPi * td.ringing_frequency_Hz * t)};
      feed(sample(qb, omega, accel, imu));
    }
    frame.orientation[imu] = quantise_q15(filter.quaternion().cast<double>());
    frame.valid[imu] = filter.status().initialised;
  }
  return frame;
}

softfoot::ImuFrame SoftFootImuSimulator::ideal_frame(const softfoot::SoftFootModel& model,
                                                     const softfoot::BodyAngles& angles,
                                                     double heading_rad, double time_s) {
  softfoot::ImuFrame frame;
  frame.time_s = time_s;
  for (int imu = 0; imu < softfoot::kImuCount; ++imu) {
    const softfoot::ImuMount& mount = model.imus[imu];
    frame.orientation[imu] =
        softfoot::imu_orientation(angles[mount.body] + mount.mounting_angle_rad, heading_rad);
    frame.valid[imu] = true;
  }
  return frame;
}

}  // namespace plantar::sim
