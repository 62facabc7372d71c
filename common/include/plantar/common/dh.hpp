// Denavit-Hartenberg link transforms, standard and modified (Craig) conventions.
//
// Standard (distal):   A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i); joint i moves about/along
//                      z_{i-1}, the axis of the frame *before* the link transform.
// Modified (proximal): A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i); joint i moves
//                      about/along z_i, the axis of the frame *after* it. A DhLink then stores
//                      a_{i-1}, alpha_{i-1} in a_m, alpha_rad (the row of a Craig table).
// Revolute joints add q to theta, prismatic joints add q to d.
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace plantar {

enum class DhConvention : std::uint8_t { kStandard, kModified };
enum class JointType : std::uint8_t { kRevolute, kPrismatic };

template <typename T>
struct DhLink {
  T a_m{0};
  T alpha_rad{0};
  T d_m{0};        // offset added to q for a prismatic joint
  T theta_rad{0};  // offset added to q for a revolute joint
  JointType type{JointType::kRevolute};
};

template <typename T>
using Pose3 = Eigen::Transform<T, 3, Eigen::Isometry>;

template <typename T>
Pose3<T> dh_transform(const DhLink<T>& link, T q, DhConvention convention) {
  const bool revolute = link.type == JointType::kRevolute;
  const T theta = revolute ? link.theta_rad + q : link.theta_rad;
  const T d = revolute ? link.d_m : link.d_m + q;
  const T ct = std::cos(theta);
  const T st = std::sin(theta);
  const T ca = std::cos(link.alpha_rad);
  const T sa = std::sin(link.alpha_rad);
  const T a = link.a_m;
  Eigen::Matrix<T, 4, 4> m;
  if (convention == DhConvention::kStandard) {
    m << ct, -st * ca, st * sa, a * ct,  //
        st, ct * ca, -ct * sa, a * st,   //
        T(0), sa, ca, d,                 //
        T(0), T(0), T(0), T(1);
  } else {
    m << ct, -st, T(0), a,               //
        st * ca, ct * ca, -sa, -d * sa,  //
        st * sa, ct * sa, ca, d * ca,    //
        T(0), T(0), T(0), T(1);
  }
  return Pose3<T>(m);
}

}  // namespace plantar
