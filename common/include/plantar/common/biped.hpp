// Two of seed 003's 4-DOF legs on a floating base (seed §2.2): the right leg is the left leg
// (leg4.hpp) mirrored in the body's x-z plane, the foot in the world is r_B + R_B r^B, the COM
// projection of a set of point masses (seed §3.1), and the static map between a stance foot's
// ground wrench and the joint torques (tau = -J^T w, seed §4.2 "tau = J^T u" with u the force the
// leg exerts on the ground, -w).
//
// Frames: body B at the COM, x forward, y left, z up. Mirror M = diag(1, -1, 1): the right foot
// is M p_left(q) with the same joint angles (so the right hip roll turns the other way), its
// linear Jacobian M J_lin and, angular velocity being a pseudo-vector, its angular Jacobian
// -M J_ang. The foot point is the ankle point, taken to lie on the sole (zero foot height).
//
// A stance foot is a line contact along its x axis (seed §2.3, "model 3": no moment about the
// foot's x axis), so the ground wrench at the ankle has the force f (3) and a moment only about
// the ankle axis a (the foot's y axis): w = (f, m_a a). The four joint torques and these four
// numbers are related by the 4x4 map tau = -[J_lin^T f + J_ang^T a m_a]. Fixed-size, no heap.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>

#include <Eigen/Core>
#include <Eigen/LU>

#include "plantar/common/leg4.hpp"

namespace plantar {

enum class LegSide : std::uint8_t { kLeft = 0, kRight = 1 };

inline constexpr int leg_index(LegSide s) {
  return static_cast<int>(s);
}
inline constexpr LegSide other_leg(LegSide s) {
  return s == LegSide::kLeft ? LegSide::kRight : LegSide::kLeft;
}

// The stance wrench of one foot: ground on foot, at the ankle point.
template <typename T>
struct AnkleWrench {
  Eigen::Matrix<T, 3, 1> force_N = Eigen::Matrix<T, 3, 1>::Zero();
  T ankle_moment_Nm{0};  // about the ankle axis (foot y axis)
};

template <typename T>
class BipedLegs {
 public:
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  using Vec4 = Eigen::Matrix<T, 4, 1>;
  using Jacobian = Eigen::Matrix<T, 6, 4>;

  explicit BipedLegs(const Leg4Geometry<T>& g = Leg4Geometry<T>{}) : leg_(g) {}
  const Leg4<T>& leg() const { return leg_; }

  // Ankle point in the body frame.
  Vec3 foot_position(LegSide side, const Vec4& q) const {
    return mirror(side, leg_.foot_position(q));
  }

  // Rows 0-2: ankle-point linear velocity, rows 3-5: foot angular velocity, body frame.
  Jacobian jacobian(LegSide side, const Vec4& q) const {
    Jacobian j = leg_.chain().jacobian(q);
    if (side == LegSide::kRight) {
      j.row(1) *= T(-1);
      j.row(3) *= T(-1);
      j.row(5) *= T(-1);
    }
    return j;
  }

  // Ankle (foot y) axis in the body frame: the axis of joint 4, unit length, signed so that its
  // body y component is >= 0 (on level ground the foot's ZMP then lies -m_a / f_z ahead of the
  // ankle).
  Vec3 ankle_axis(LegSide side, const Vec4& q) const { return axis_of(jacobian(side, q)); }

  // Analytic IK of a body-frame ankle target (closest solution and kUnreachable when out of
  // reach, see Leg4::analytic_ik).
  Leg4AnalyticIk<T> ik(LegSide side, const Vec3& target_body_m, KneeBranch knee) const {
    return leg_.analytic_ik(mirror(side, target_body_m), knee);
  }

  IkResult<T, 4> numeric_ik(LegSide side, const Vec3& target_body_m, const Vec4& q0,
                            const IkOptions<T>& opt = IkOptions<T>{}) const {
    return leg_.numeric_ik(mirror(side, target_body_m), q0, opt);
  }

  // tau = -J^T w with w = (f, m_a a) in the body frame.
  Vec4 stance_torques(LegSide side, const Vec4& q, const AnkleWrench<T>& w_body) const {
    return -(wrench_map(side, q).transpose() *
             (Eigen::Matrix<T, 4, 1>() << w_body.force_N, w_body.ankle_moment_Nm).finished());
  }

  // Inverse of stance_torques. Returns false (w unchanged) when the map is singular (the knee
  // fully stretched or folded) or the input is not finite.
  bool stance_wrench(LegSide side, const Vec4& q, const Vec4& tau_Nm,
                     AnkleWrench<T>& w_body) const {
    if (!q.allFinite() || !tau_Nm.allFinite()) {
      return false;
    }
    const Eigen::Matrix<T, 4, 4> a = wrench_map(side, q).transpose();
    const Eigen::FullPivLU<Eigen::Matrix<T, 4, 4>> lu(a);
    if (lu.rank() < 4 || lu.rcond() < T(1e-6)) {
      return false;
    }
    const Vec4 x = lu.solve(-tau_Nm);
    if (!x.allFinite()) {
      return false;
    }
    w_body.force_N = x.template head<3>();
    w_body.ankle_moment_Nm = x(3);
    return true;
  }

  static Vec3 mirror(LegSide side, const Vec3& p) {
    return side == LegSide::kRight ? Vec3(p.x(), -p.y(), p.z()) : p;
  }

 private:
  // Columns: J_lin^T rows mapped to (f, m_a): 4x4 matrix W with tau = -W^T (f, m_a).
  Eigen::Matrix<T, 4, 4> wrench_map(LegSide side, const Vec4& q) const {
    const Jacobian j = jacobian(side, q);
    const Vec3 axis = axis_of(j);
    Eigen::Matrix<T, 4, 4> w;
    w.template topRows<3>() = j.template topRows<3>();
    w.template bottomRows<1>() = axis.transpose() * j.template bottomRows<3>();
    return w;
  }

  static Vec3 axis_of(const Jacobian& j) {
    const Vec3 a = j.col(3).template tail<3>();
    return a.y() < T(0) ? Vec3(-a) : a;
  }

  Leg4<T> leg_;
};

// Floating base (seed §2.2): r^W = r_B^W + R_B^W r^B.
template <typename T>
Eigen::Matrix<T, 3, 1> body_to_world(const Eigen::Matrix<T, 3, 1>& base_m,
                                     const Eigen::Matrix<T, 3, 3>& rotation,
                                     const Eigen::Matrix<T, 3, 1>& r_body_m) {
  return base_m + rotation * r_body_m;
}

template <typename T>
struct ComProjection {
  Eigen::Matrix<T, 2, 1> xy_m = Eigen::Matrix<T, 2, 1>::Zero();
  T total_mass_kg{0};
  bool valid{false};  // false: sizes differ, a mass < 0, non-finite input or zero total mass
};

// Seed §3.1: X_COG = sum m_i g x_i / sum m_i g (same for y).
template <typename T>
ComProjection<T> com_projection(const std::span<const T>& masses_kg,
                                const std::span<const Eigen::Matrix<T, 3, 1>>& positions_m) {
  ComProjection<T> out;
  if (masses_kg.size() != positions_m.size()) {
    return out;
  }
  Eigen::Matrix<T, 2, 1> moment = Eigen::Matrix<T, 2, 1>::Zero();
  for (std::size_t i = 0; i < masses_kg.size(); ++i) {
    if (!std::isfinite(masses_kg[i]) || masses_kg[i] < T(0) || !positions_m[i].allFinite()) {
      return out;
    }
    moment += masses_kg[i] * positions_m[i].template head<2>();
    out.total_mass_kg += masses_kg[i];
  }
  if (!(out.total_mass_kg > T(0))) {
    return out;
  }
  out.xy_m = moment / out.total_mass_kg;
  out.valid = true;
  return out;
}

}  // namespace plantar
