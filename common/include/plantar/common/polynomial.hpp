// Fifth-order polynomial interpolation between two boundary states (position, velocity,
// acceleration), as seed 000 uses for the swing ankle between take-off and landing.
//
// The polynomial is stored in normalised time u = t / T in [0, 1] with boundary velocities and
// accelerations scaled by T and T^2, so no T^5 appears (keeps float accurate for long segments).
// With D = p1 - p0, V = v T, A = a T^2, solving the six boundary conditions gives
//   c0 = p0, c1 = V0, c2 = A0/2,
//   c3 = (20 D - (8 V1 + 12 V0) - (3 A0 - A1)) / 2,
//   c4 = (-30 D + (14 V1 + 16 V0) + (3 A0 - 2 A1)) / 2,
//   c5 = (12 D - 6 (V1 + V0) + (A1 - A0)) / 2.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "plantar/common/bezier.hpp"  // TrajectorySample

namespace plantar {

template <typename T, int Dim>
struct BoundaryState {
  Eigen::Matrix<T, Dim, 1> position_m;
  Eigen::Matrix<T, Dim, 1> velocity_mps;
  Eigen::Matrix<T, Dim, 1> acceleration_mps2;
};

template <typename T, int Dim>
class QuinticSegment {
 public:
  using Vec = Eigen::Matrix<T, Dim, 1>;

  QuinticSegment() : coeffs_(Eigen::Matrix<T, Dim, 6>::Zero()) {}

  // Returns false (keeping the previous segment) for a non-positive or non-finite duration or
  // non-finite boundary values.
  bool configure(const BoundaryState<T, Dim>& start, const BoundaryState<T, Dim>& end,
                 T duration_s) {
    if (!std::isfinite(duration_s) || !(duration_s > T(0)) || !finite(start) || !finite(end)) {
      return false;
    }
    const T t = duration_s;
    const Vec d = end.position_m - start.position_m;
    const Vec v0 = start.velocity_mps * t;
    const Vec v1 = end.velocity_mps * t;
    const Vec a0 = start.acceleration_mps2 * (t * t);
    const Vec a1 = end.acceleration_mps2 * (t * t);
    coeffs_.col(0) = start.position_m;
    coeffs_.col(1) = v0;
    coeffs_.col(2) = T(0.5) * a0;
    coeffs_.col(3) = T(0.5) * (T(20) * d - (T(8) * v1 + T(12) * v0) - (T(3) * a0 - a1));
    coeffs_.col(4) = T(0.5) * (T(-30) * d + (T(14) * v1 + T(16) * v0) + (T(3) * a0 - T(2) * a1));
    coeffs_.col(5) = T(0.5) * (T(12) * d - T(6) * (v1 + v0) + (a1 - a0));
    duration_s_ = t;
    valid_ = true;
    return true;
  }

  bool valid() const { return valid_; }
  T duration_s() const { return duration_s_; }
  // Coefficients of u^k, u = t / duration.
  const Eigen::Matrix<T, Dim, 6>& normalized_coefficients() const { return coeffs_; }

  // State at t_s, clamped to [0, duration]: before the start it is the start state, after the
  // end the end state (with its velocity and acceleration, as the polynomial ends there).
  TrajectorySample<T, Dim> sample(T t_s) const {
    TrajectorySample<T, Dim> out{coeffs_.col(0), Vec::Zero(), Vec::Zero(), false};
    if (!valid_ || !std::isfinite(t_s)) {
      return out;
    }
    T u = t_s / duration_s_;
    u = u < T(0) ? T(0) : (u > T(1) ? T(1) : u);
    // Horner for p, p', p'' in u.
    Vec p = coeffs_.col(5);
    Vec dp = T(5) * coeffs_.col(5);
    Vec ddp = T(20) * coeffs_.col(5);
    for (int k = 4; k >= 0; --k) {
      p = p * u + coeffs_.col(k);
      if (k >= 1) {
        dp = dp * u + static_cast<T>(k) * coeffs_.col(k);
      }
      if (k >= 2) {
        ddp = ddp * u + static_cast<T>(k * (k - 1)) * coeffs_.col(k);
      }
    }
    const T inv_t = T(1) / duration_s_;
    out.position_m = p;
    out.velocity_mps = dp * inv_t;
    out.acceleration_mps2 = ddp * (inv_t * inv_t);
    out.valid = true;
    return out;
  }

 private:
  static bool finite(const BoundaryState<T, Dim>& s) {
    return s.position_m.allFinite() && s.velocity_mps.allFinite() &&
           s.acceleration_mps2.allFinite();
  }

  Eigen::Matrix<T, Dim, 6> coeffs_;
  T duration_s_{1};
  bool valid_{false};
};

}  // namespace plantar
