// Seed 003's 4-DOF leg (hip roll, hip pitch, knee pitch, ankle pitch): its D-H chain, the
// closed-form foot position of §2.1, analytic IK, and numerical IK on the chain.
//
// Seed D-H table (modified convention, rows alpha_{i-1}, a_{i-1}, theta_i, d_i):
//   0->1: 90 deg, d, -90 deg + theta1, 0      2->3: 0, l2, theta3, 0
//   1->2: -90 deg, 0, theta2, l1              3->4: 0, l3, theta4, 0   (ankle: foot frame)
// and the foot position in the body frame B (seed §2.1):
//   p_x = -l2 s2 - l3 s23
//   p_y = d - l1 s1 + l2 c1 c2 + l3 c1 c23
//   p_z = l1 c1 - h + l2 s1 c2 + l3 s1 c23.
// The seed does not print T^B_0; multiplying the table out gives frame-0 coordinates
// (d + s1 R + c1 l1, X, s1 l1 - c1 R) with R = l2 c2 + l3 c23, X = l2 s2 + l3 s23, so the
// closed form holds exactly with T^B_0 = [[0,-1,0 | 0], [0,0,-1 | d], [1,0,0 | -d-h]] (a proper
// rotation, checked by the tests at random angles). Note the seed's angles put the leg along
// +y at theta = 0: standing straight is theta1 = -90 deg. The seed's printed Jacobian (§2.3)
// has sign slips; the chain's geometric Jacobian is used instead. Left leg as in the seed.
// The ankle keeps the sole parallel to the ground: theta4 = -theta2 - theta3.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "plantar/common/dh.hpp"
#include "plantar/common/kinematics.hpp"

namespace plantar {

template <typename T>
struct Leg4Geometry {       // DESIGN.md §6
  T hip_height_m{T(0.15)};  // h
  T hip_width_m{T(0.1)};    // d
  T l1_m{T(0.05)};
  T l2_m{T(0.4)};
  T l3_m{T(0.5)};
};

enum class KneeBranch : std::uint8_t { kPositive, kNegative };  // sign of theta3

enum class Leg4IkStatus : std::uint8_t {
  kOk,
  kUnreachable,     // clamped: the returned angles reach the closest foot position found
  kNonFiniteInput,  // angles are zero
};

template <typename T>
struct Leg4AnalyticIk {
  Eigen::Matrix<T, 4, 1> q_rad = Eigen::Matrix<T, 4, 1>::Zero();
  Leg4IkStatus status{Leg4IkStatus::kNonFiniteInput};
  bool ok() const { return status == Leg4IkStatus::kOk; }
};

template <typename T>
class Leg4 {
 public:
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  using Vec4 = Eigen::Matrix<T, 4, 1>;

  explicit Leg4(const Leg4Geometry<T>& g = Leg4Geometry<T>{}) : g_(g), chain_(make_chain(g)) {}

  const Leg4Geometry<T>& geometry() const { return g_; }
  const DhChain<T, 4>& chain() const { return chain_; }

  // Seed §2.1 closed form (foot = ankle point, independent of theta4).
  Vec3 foot_position_closed_form(const Vec4& q) const {
    const T s1 = std::sin(q(0));
    const T c1 = std::cos(q(0));
    const T reach = g_.l2_m * std::cos(q(1)) + g_.l3_m * std::cos(q(1) + q(2));
    const T forward = g_.l2_m * std::sin(q(1)) + g_.l3_m * std::sin(q(1) + q(2));
    return {-forward, g_.hip_width_m - g_.l1_m * s1 + c1 * reach,
            g_.l1_m * c1 - g_.hip_height_m + s1 * reach};
  }

  Vec3 foot_position(const Vec4& q) const { return chain_.forward(q).translation(); }

  // Geometric IK (seed §2.1: YOZ plane for theta1, XOZ plane for theta2, theta3). An
  // unreachable target is first moved to the closest reachable point (see
  // closest_reachable), so the angles returned with kUnreachable are the closest solution.
  Leg4AnalyticIk<T> analytic_ik(const Vec3& target_m, KneeBranch knee) const {
    Leg4AnalyticIk<T> out;
    if (!target_m.allFinite()) {
      return out;
    }
    // Target relative to the hip point (0, d, -h): x forward, (y, z) in the roll plane.
    Vec3 rel(target_m.x(), target_m.y() - g_.hip_width_m, target_m.z() + g_.hip_height_m);
    const bool reachable = closest_reachable(rel);
    // Hip roll: (y, z) is (R, l1) rotated by theta1.
    T reach_sq = rel.y() * rel.y() + rel.z() * rel.z() - g_.l1_m * g_.l1_m;
    reach_sq = reach_sq > T(0) ? reach_sq : T(0);  // rounding only, after the projection
    const T reach = std::sqrt(reach_sq);
    const T theta1 = std::atan2(rel.z(), rel.y()) - std::atan2(g_.l1_m, reach);
    // Hip and knee pitch: planar two-link arm reaching (R, X) with X = -x.
    const T forward = -rel.x();
    T c3 = (reach_sq + forward * forward - g_.l2_m * g_.l2_m - g_.l3_m * g_.l3_m) /
           (T(2) * g_.l2_m * g_.l3_m);
    c3 = c3 > T(1) ? T(1) : (c3 < T(-1) ? T(-1) : c3);
    const T sign = knee == KneeBranch::kPositive ? T(1) : T(-1);
    const T theta3 = sign * std::acos(c3);
    const T theta2 = std::atan2(forward, reach) -
                     std::atan2(g_.l3_m * std::sin(theta3), g_.l2_m + g_.l3_m * std::cos(theta3));
    out.q_rad << wrap(theta1), theta2, theta3, -theta2 - theta3;
    out.status = reachable ? Leg4IkStatus::kOk : Leg4IkStatus::kUnreachable;
    return out;
  }

  // Damped least-squares IK of the foot position on the D-H chain, then the sole-parallel
  // ankle theta4 = -theta2 - theta3 (theta4 does not move the ankle point).
  IkResult<T, 4> numeric_ik(const Vec3& target_m, const Vec4& q0,
                            const IkOptions<T>& opt = IkOptions<T>{}) const {
    IkResult<T, 4> r = solve_ik_position(chain_, target_m, q0, opt);
    r.q(3) = -r.q(1) - r.q(2);
    return r;
  }

 private:
  // The foot reaches (x, rho) with rho = |(y, z)| = sqrt(R^2 + l1^2) and |l2 - l3| <=
  // sqrt(x^2 + R^2) <= l2 + l3: a spherical shell about the hip point with radii
  // sqrt((l2 -+ l3)^2 + l1^2), minus the cylinder rho < l1 around the roll axis. Moves rel to
  // the nearest such point (radially onto the shell, then out of the cylinder; the latter
  // only matters within l1 of the roll axis) and returns whether it was reachable.
  bool closest_reachable(Vec3& rel) const {
    const T l1_sq = g_.l1_m * g_.l1_m;
    const T outer = std::sqrt((g_.l2_m + g_.l3_m) * (g_.l2_m + g_.l3_m) + l1_sq);
    const T inner = std::sqrt((g_.l2_m - g_.l3_m) * (g_.l2_m - g_.l3_m) + l1_sq);
    bool reachable = true;
    const T r = rel.norm();
    if (r > outer || r < inner) {
      const Vec3 dir = r > T(0) ? Vec3(rel / r) : Vec3(T(0), T(0), T(-1));
      rel = dir * (r > outer ? outer : inner);
      reachable = false;
    }
    const T rho = std::sqrt(rel.y() * rel.y() + rel.z() * rel.z());
    if (rho < g_.l1_m) {
      const T cy = rho > T(0) ? rel.y() / rho : T(0);
      const T cz = rho > T(0) ? rel.z() / rho : T(-1);
      rel.y() = cy * g_.l1_m;
      rel.z() = cz * g_.l1_m;
      reachable = false;
    }
    return reachable;
  }

  static T wrap(T a) { return std::atan2(std::sin(a), std::cos(a)); }  // to [-pi, pi]

  static DhChain<T, 4> make_chain(const Leg4Geometry<T>& g) {
    const T half_pi = T(1.57079632679489661923);
    const std::array<DhLink<T>, 4> links{{
        {g.hip_width_m, half_pi, T(0), -half_pi, JointType::kRevolute},
        {T(0), -half_pi, g.l1_m, T(0), JointType::kRevolute},
        {g.l2_m, T(0), T(0), T(0), JointType::kRevolute},
        {g.l3_m, T(0), T(0), T(0), JointType::kRevolute},
    }};
    Eigen::Matrix<T, 4, 4> base;
    base << T(0), T(-1), T(0), T(0),                        //
        T(0), T(0), T(-1), g.hip_width_m,                   //
        T(1), T(0), T(0), -g.hip_width_m - g.hip_height_m,  //
        T(0), T(0), T(0), T(1);
    return DhChain<T, 4>(links, DhConvention::kModified, Pose3<T>(base));
  }

  Leg4Geometry<T> g_;
  DhChain<T, 4> chain_;
};

}  // namespace plantar
