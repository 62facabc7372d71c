// Angle wrapping and unwrapping, and a PLL-style angle/velocity tracking observer for encoders.
#pragma once

#include <cmath>
#include <cstdint>

namespace plantar {

namespace angle_constants {
template <typename T>
inline constexpr T kPi = T(3.14159265358979323846);
template <typename T>
inline constexpr T kTwoPi = T(6.283185307179586476925);
}  // namespace angle_constants

// Wrap to (-π, π]. Exact (std::remainder introduces no rounding) and cheap for the common case
// of an angle already in range. A non-finite angle is returned unchanged (NaN stays NaN).
template <typename T>
T wrap_to_pi(T angle_rad) {
  constexpr T pi = angle_constants::kPi<T>;
  if (angle_rad > -pi && angle_rad <= pi) {
    return angle_rad;
  }
  T r = std::remainder(angle_rad, angle_constants::kTwoPi<T>);
  if (r <= -pi) {
    r += angle_constants::kTwoPi<T>;
  }
  return r;
}

// Wrap to [0, 2π).
template <typename T>
T wrap_to_two_pi(T angle_rad) {
  T r = wrap_to_pi(angle_rad);
  if (r < T(0)) {
    r += angle_constants::kTwoPi<T>;
  }
  // r + 2π can round up to exactly 2π for tiny negative r.
  return r >= angle_constants::kTwoPi<T> ? T(0) : r;
}

// Shortest signed difference a - b, in (-π, π].
template <typename T>
T angle_difference_rad(T a_rad, T b_rad) {
  return wrap_to_pi(a_rad - b_rad);
}

// Continuous angle from wrapped readings, kept as whole turns + an in-range remainder so a float
// build does not lose resolution after many turns. Assumes less than half a turn between calls.
template <typename T>
class AngleUnwrapper {
 public:
  void reset(T wrapped_rad = T(0)) {
    last_rad_ = std::isfinite(wrapped_rad) ? wrap_to_pi(wrapped_rad) : T(0);
    turns_ = 0;
  }

  // Returns false (state kept) for a non-finite reading.
  bool update(T wrapped_rad) {
    if (!std::isfinite(wrapped_rad)) {
      return false;
    }
    const T now = wrap_to_pi(wrapped_rad);
    const T step = now - last_rad_;
    if (step > angle_constants::kPi<T>) {
      --turns_;
    }
    if (step < -angle_constants::kPi<T>) {
      ++turns_;
    }
    last_rad_ = now;
    return true;
  }

  std::int32_t turns() const { return turns_; }
  T wrapped_rad() const { return last_rad_; }
  T unwrapped_rad() const {
    return static_cast<T>(turns_) * angle_constants::kTwoPi<T> + last_rad_;
  }

 private:
  T last_rad_{0};
  std::int32_t turns_{0};
};

// Type-2 PLL: predict θ̂ += dt ω̂; e = wrap(θ_meas - θ̂); θ̂ += dt kp e; ω̂ += dt ki e.
// kp = 2 ω_bw, ki = ω_bw² puts both continuous poles at -ω_bw (critically damped); a constant
// velocity is tracked with zero steady-state angle and velocity error. θ̂ is kept in (-π, π].
template <typename T>
struct TrackingObserverSettings {
  T bandwidth_rad_s{T(1000)};
  T sample_period_s{T(1e-4)};
};

template <typename T>
class AngleTrackingObserver {
 public:
  AngleTrackingObserver() { configure(TrackingObserverSettings<T>{}); }

  // Needs ω_bw dt <= 0.5 so the discrete loop stays close to the continuous design (it is
  // stable well beyond that); returns false and keeps the old settings otherwise.
  bool configure(const TrackingObserverSettings<T>& s) {
    const bool ok = std::isfinite(s.bandwidth_rad_s) && std::isfinite(s.sample_period_s) &&
                    s.bandwidth_rad_s > T(0) && s.sample_period_s > T(0) &&
                    s.bandwidth_rad_s * s.sample_period_s <= T(0.5);
    if (!ok) {
      return false;
    }
    dt_s_ = s.sample_period_s;
    kp_ = T(2) * s.bandwidth_rad_s;
    ki_ = s.bandwidth_rad_s * s.bandwidth_rad_s;
    return true;
  }

  void reset(T angle_rad = T(0), T velocity_rad_s = T(0)) {
    angle_rad_ = std::isfinite(angle_rad) ? wrap_to_pi(angle_rad) : T(0);
    velocity_rad_s_ = std::isfinite(velocity_rad_s) ? velocity_rad_s : T(0);
  }

  // Returns false (state kept) for a non-finite measurement.
  bool update(T measured_angle_rad) {
    if (!std::isfinite(measured_angle_rad)) {
      return false;
    }
    const T predicted = angle_rad_ + dt_s_ * velocity_rad_s_;
    const T error = wrap_to_pi(measured_angle_rad - predicted);
    angle_rad_ = wrap_to_pi(predicted + dt_s_ * kp_ * error);
    velocity_rad_s_ += dt_s_ * ki_ * error;
    return true;
  }

  T angle_rad() const { return angle_rad_; }
  T velocity_rad_s() const { return velocity_rad_s_; }
  T kp_per_s() const { return kp_; }
  T ki_per_s2() const { return ki_; }

 private:
  T dt_s_{0};
  T kp_{0};
  T ki_{0};
  T angle_rad_{0};
  T velocity_rad_s_{0};
};

}  // namespace plantar
