// Linear inverted pendulum (LIPM) of seed 003 §3.2: closed form, orbital energy, and the
// foot-placement (support-exchange) formula.
//
// With constant COM height z_c and the support point at the origin, each horizontal axis obeys
// x_ddot = (g / z_c) x, so with T_c = sqrt(z_c / g):
//   x(t) = x0 cosh(t/T_c) + T_c v0 sinh(t/T_c),   v(t) = (x0/T_c) sinh(t/T_c) + v0 cosh(t/T_c).
// The orbital energy E = v^2/2 - g x^2 / (2 z_c) [m^2/s^2] is conserved. Exchanging support to a
// foot s ahead when the COM is at x_f (relative to the old foot) keeps v and gives
//   E2 - E1 = g/(2 z_c) (x_f^2 - (x_f - s)^2)  =>  x_f = z_c/(g s) (E2 - E1) + s/2.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace plantar {

template <typename T>
struct LipmAxisState {
  T position_m{0};  // COM relative to the support point
  T velocity_mps{0};
};

template <typename T>
struct FootPlacement {
  T exchange_position_m{0};  // x_f: COM position (old-foot frame) at which to switch support
  bool valid{false};         // false for a zero/non-finite step or energies
};

template <typename T>
class Lipm {
 public:
  static constexpr T kStandardGravity_mps2 = T(9.80665);

  explicit Lipm(T com_height_m, T gravity_mps2 = kStandardGravity_mps2)
      : com_height_m_(com_height_m), gravity_mps2_(gravity_mps2) {
    valid_ = std::isfinite(com_height_m) && std::isfinite(gravity_mps2) && com_height_m > T(0) &&
             gravity_mps2 > T(0);
    time_constant_s_ = valid_ ? std::sqrt(com_height_m / gravity_mps2) : T(0);
  }

  bool valid() const { return valid_; }
  T com_height_m() const { return com_height_m_; }
  T gravity_mps2() const { return gravity_mps2_; }
  T time_constant_s() const { return time_constant_s_; }

  // State after t_s (any sign: negative runs the closed form backwards). Returns the input
  // unchanged and false through ok for an invalid model or non-finite inputs.
  LipmAxisState<T> propagate(const LipmAxisState<T>& s0, T t_s, bool* ok = nullptr) const {
    const bool good = valid_ && std::isfinite(t_s) && std::isfinite(s0.position_m) &&
                      std::isfinite(s0.velocity_mps);
    if (ok != nullptr) {
      *ok = good;
    }
    if (!good) {
      return s0;
    }
    const T tau = t_s / time_constant_s_;
    const T ch = std::cosh(tau);
    const T sh = std::sinh(tau);
    return {s0.position_m * ch + time_constant_s_ * s0.velocity_mps * sh,
            s0.position_m / time_constant_s_ * sh + s0.velocity_mps * ch};
  }

  // 3-D LIPM: the two horizontal axes evolve independently with the same T_c.
  void propagate(const Eigen::Matrix<T, 2, 1>& p0_m, const Eigen::Matrix<T, 2, 1>& v0_mps, T t_s,
                 Eigen::Matrix<T, 2, 1>& p_m, Eigen::Matrix<T, 2, 1>& v_mps,
                 bool* ok = nullptr) const {
    bool ok_x = false;
    bool ok_y = false;
    const LipmAxisState<T> x = propagate({p0_m.x(), v0_mps.x()}, t_s, &ok_x);
    const LipmAxisState<T> y = propagate({p0_m.y(), v0_mps.y()}, t_s, &ok_y);
    p_m << x.position_m, y.position_m;
    v_mps << x.velocity_mps, y.velocity_mps;
    if (ok != nullptr) {
      *ok = ok_x && ok_y;
    }
  }

  // E = v^2/2 - g x^2/(2 z_c) [m^2/s^2]; E > 0: the COM passes over the support point.
  T orbital_energy(const LipmAxisState<T>& s) const {
    return T(0.5) * s.velocity_mps * s.velocity_mps -
           gravity_mps2_ / (T(2) * com_height_m_) * s.position_m * s.position_m;
  }

  // Seed 003: x_f = z_c/(g s) (E2 - E1) + s/2 for a step of length s and energies E1 (before)
  // and E2 (after the support exchange).
  FootPlacement<T> exchange_position(T step_length_m, T energy_before, T energy_after) const {
    FootPlacement<T> out;
    if (!valid_ || !std::isfinite(step_length_m) || !std::isfinite(energy_before) ||
        !std::isfinite(energy_after) || step_length_m == T(0)) {
      return out;
    }
    const T xf = com_height_m_ / (gravity_mps2_ * step_length_m) * (energy_after - energy_before) +
                 T(0.5) * step_length_m;
    out.exchange_position_m = xf;
    out.valid = std::isfinite(xf);
    return out;
  }

 private:
  T com_height_m_;
  T gravity_mps2_;
  T time_constant_s_{0};
  bool valid_{false};
};

}  // namespace plantar
