// Serial D-H chains: forward kinematics, geometric Jacobian, and damped least-squares
// (Levenberg-Marquardt) numerical inverse kinematics with a convergence report.
//
// Frames: the base pose maps chain frame 0 into the robot's base frame; the tool pose maps the
// last link frame to the tool point. Jacobian rows 0-2 are the tool point's linear velocity,
// rows 3-5 the angular velocity, both in the base frame.
//
// IK minimises |e|, e = target - current, by steps dq = J^T (J J^T + lambda^2 I)^-1 e (or the
// equal (J^T J + lambda^2 I)^-1 J^T e when there are fewer joints than task rows). lambda > 0
// keeps the system positive definite near singularities; it shrinks after a step that reduced
// |e| and grows after one that did not (the step is then discarded), so the residual never
// increases. An unreachable target ends with converged = false and the closest configuration
// found (the best residual), never a NaN.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "plantar/common/dh.hpp"

namespace plantar {

template <typename T, int N>
class DhChain {
 public:
  using JointVector = Eigen::Matrix<T, N, 1>;
  using Jacobian = Eigen::Matrix<T, 6, N>;

  DhChain(const std::array<DhLink<T>, N>& links, DhConvention convention,
          const Pose3<T>& base = Pose3<T>::Identity(), const Pose3<T>& tool = Pose3<T>::Identity())
      : links_(links), convention_(convention), base_(base), tool_(tool) {}

  const std::array<DhLink<T>, N>& links() const { return links_; }
  DhConvention convention() const { return convention_; }
  const Pose3<T>& base() const { return base_; }
  const Pose3<T>& tool() const { return tool_; }

  Pose3<T> forward(const JointVector& q) const {
    Pose3<T> pose = base_;
    for (int i = 0; i < N; ++i) {
      pose = pose * dh_transform(links_[static_cast<std::size_t>(i)], q(i), convention_);
    }
    return pose * tool_;
  }

  // Tool pose and geometric Jacobian in one pass.
  void forward_and_jacobian(const JointVector& q, Pose3<T>& tool_pose, Jacobian& jac) const {
    std::array<Eigen::Matrix<T, 3, 1>, N> axes;
    std::array<Eigen::Matrix<T, 3, 1>, N> origins;
    Pose3<T> pose = base_;
    for (int i = 0; i < N; ++i) {
      const auto idx = static_cast<std::size_t>(i);
      if (convention_ == DhConvention::kStandard) {  // joint axis z_{i-1}: before the link
        axes[idx] = pose.linear().col(2);
        origins[idx] = pose.translation();
      }
      pose = pose * dh_transform(links_[idx], q(i), convention_);
      if (convention_ == DhConvention::kModified) {  // joint axis z_i: after the link
        axes[idx] = pose.linear().col(2);
        origins[idx] = pose.translation();
      }
    }
    tool_pose = pose * tool_;
    const Eigen::Matrix<T, 3, 1> tip = tool_pose.translation();
    for (int i = 0; i < N; ++i) {
      const auto idx = static_cast<std::size_t>(i);
      if (links_[idx].type == JointType::kRevolute) {
        jac.template block<3, 1>(0, i) = axes[idx].cross(tip - origins[idx]);
        jac.template block<3, 1>(3, i) = axes[idx];
      } else {
        jac.template block<3, 1>(0, i) = axes[idx];
        jac.template block<3, 1>(3, i).setZero();
      }
    }
  }

  Jacobian jacobian(const JointVector& q) const {
    Pose3<T> pose;
    Jacobian jac;
    forward_and_jacobian(q, pose, jac);
    return jac;
  }

 private:
  std::array<DhLink<T>, N> links_;
  DhConvention convention_;
  Pose3<T> base_;
  Pose3<T> tool_;
};

// ---- inverse kinematics ----------------------------------------------------------------

template <typename T>
constexpr T default_ik_tolerance() {
  return std::numeric_limits<T>::digits > 24 ? T(1e-10) : T(1e-5);
}

template <typename T>
struct IkOptions {
  int max_iterations{200};
  T tolerance{default_ik_tolerance<T>()};  // residual norm to accept [m; pose: m + weighted rad]
  T initial_damping{T(1e-2)};              // lambda, same units as the Jacobian entries
  T min_damping{T(1e-6)};                  // floor: keeps J J^T + lambda^2 I well conditioned
  T max_damping{T(1e4)};                   // above this no step helps: stalled
  T max_step_rad{T(0.5)};                  // largest joint change per iteration [rad or m]
  T orientation_weight_m_per_rad{T(0.1)};  // pose IK: 1 rad of error counts as this many m
  int stall_iterations{20};                // this many accepted steps in a row ...
  T min_relative_improvement{T(1e-9)};     // ... each improving |e| by less: stalled
};

enum class IkStatus : std::uint8_t {
  kConverged,
  kMaxIterations,   // iteration budget spent: closest configuration returned
  kStalled,         // no step reduces the residual (unreachable or a local minimum)
  kNonFiniteInput,  // NaN/inf target, initial guess or options: q0 (or zero) returned
};

template <typename T, int N>
struct IkResult {
  Eigen::Matrix<T, N, 1> q;
  bool converged{false};
  int iterations{0};
  T residual{std::numeric_limits<T>::infinity()};  // |e| at q
  T damping{0};                                    // lambda at the end
  IkStatus status{IkStatus::kNonFiniteInput};
};

namespace detail {

// Solves the damped step for task Jacobian J (M x N) and error e (M).
template <typename T, int M, int N>
Eigen::Matrix<T, N, 1> damped_step(const Eigen::Matrix<T, M, N>& jac,
                                   const Eigen::Matrix<T, M, 1>& err, T damping) {
  const T l2 = damping * damping;
  if constexpr (N < M) {
    const Eigen::Matrix<T, N, N> a =
        jac.transpose() * jac + l2 * Eigen::Matrix<T, N, N>::Identity();
    return Eigen::LDLT<Eigen::Matrix<T, N, N>>(a).solve(jac.transpose() * err);
  } else {
    const Eigen::Matrix<T, M, M> a =
        jac * jac.transpose() + l2 * Eigen::Matrix<T, M, M>::Identity();
    return jac.transpose() * Eigen::LDLT<Eigen::Matrix<T, M, M>>(a).solve(err);
  }
}

template <typename T, int N>
bool options_finite(const IkOptions<T>& o) {
  return std::isfinite(o.tolerance) && std::isfinite(o.initial_damping) &&
         std::isfinite(o.min_damping) && std::isfinite(o.max_damping) &&
         std::isfinite(o.max_step_rad) && std::isfinite(o.orientation_weight_m_per_rad) &&
         std::isfinite(o.min_relative_improvement) && o.min_damping > T(0) &&
         o.max_step_rad > T(0) && o.max_iterations >= 0;
}

// Levenberg-Marquardt loop. task(q, err, jac) fills the M-dimensional error and its Jacobian.
template <typename T, int N, int M, typename Task>
IkResult<T, N> damped_least_squares(const Eigen::Matrix<T, N, 1>& q0, const IkOptions<T>& opt,
                                    Task&& task) {
  using Jm = Eigen::Matrix<T, M, N>;
  using Em = Eigen::Matrix<T, M, 1>;
  IkResult<T, N> out;
  out.q = q0;
  Em err;
  Jm jac;
  task(out.q, err, jac);
  out.residual = err.norm();
  T damping = opt.initial_damping > opt.min_damping ? opt.initial_damping : opt.min_damping;
  int slow_steps = 0;
  out.status = IkStatus::kMaxIterations;
  while (out.residual > opt.tolerance && out.iterations < opt.max_iterations) {
    ++out.iterations;
    Eigen::Matrix<T, N, 1> dq = damped_step<T, M, N>(jac, err, damping);
    const T largest = dq.cwiseAbs().maxCoeff();
    if (!std::isfinite(largest)) {
      damping *= T(10);
    } else {
      if (largest > opt.max_step_rad) {
        dq *= opt.max_step_rad / largest;
      }
      const Eigen::Matrix<T, N, 1> q_try = out.q + dq;
      Em err_try;
      Jm jac_try;
      task(q_try, err_try, jac_try);
      const T r_try = err_try.norm();
      if (r_try < out.residual) {
        slow_steps = (out.residual - r_try) < opt.min_relative_improvement * out.residual
                         ? slow_steps + 1
                         : 0;
        out.q = q_try;
        err = err_try;
        jac = jac_try;
        out.residual = r_try;
        damping = damping / T(3) > opt.min_damping ? damping / T(3) : opt.min_damping;
        if (slow_steps >= opt.stall_iterations) {
          out.status = IkStatus::kStalled;
          break;
        }
        continue;
      }
      damping *= T(4);
    }
    if (damping > opt.max_damping) {
      out.status = IkStatus::kStalled;
      break;
    }
  }
  out.damping = damping;
  out.converged = out.residual <= opt.tolerance;
  if (out.converged) {
    out.status = IkStatus::kConverged;
  }
  return out;
}

template <typename T, int N>
IkResult<T, N> non_finite_result(const Eigen::Matrix<T, N, 1>& q0) {
  IkResult<T, N> out;
  out.q = q0.allFinite() ? q0 : Eigen::Matrix<T, N, 1>::Zero();
  out.status = IkStatus::kNonFiniteInput;
  return out;
}

}  // namespace detail

// Position-only IK of the tool point. T and N are deduced from the chain only, so Eigen
// expressions (e.g. Zero()) can be passed for the target and the initial guess.
template <typename T, int N>
IkResult<T, N> solve_ik_position(const DhChain<T, N>& chain,
                                 const std::type_identity_t<Eigen::Matrix<T, 3, 1>>& target_m,
                                 const typename DhChain<T, N>::JointVector& q0,
                                 const std::type_identity_t<IkOptions<T>>& opt = IkOptions<T>{}) {
  if (!target_m.allFinite() || !q0.allFinite() || !detail::options_finite<T, N>(opt)) {
    return detail::non_finite_result<T, N>(q0);
  }
  auto task = [&](const Eigen::Matrix<T, N, 1>& q, Eigen::Matrix<T, 3, 1>& err,
                  Eigen::Matrix<T, 3, N>& jac) {
    Pose3<T> pose;
    Eigen::Matrix<T, 6, N> full;
    chain.forward_and_jacobian(q, pose, full);
    err = target_m - pose.translation();
    jac = full.template topRows<3>();
  };
  return detail::damped_least_squares<T, N, 3>(q0, opt, task);
}

// Full pose IK: position error [m] and orientation error log(R_target R^T) [rad] weighted by
// orientation_weight_m_per_rad.
template <typename T, int N>
IkResult<T, N> solve_ik_pose(const DhChain<T, N>& chain,
                             const std::type_identity_t<Pose3<T>>& target,
                             const typename DhChain<T, N>::JointVector& q0,
                             const std::type_identity_t<IkOptions<T>>& opt = IkOptions<T>{}) {
  if (!target.matrix().allFinite() || !q0.allFinite() || !detail::options_finite<T, N>(opt)) {
    return detail::non_finite_result<T, N>(q0);
  }
  const T w = opt.orientation_weight_m_per_rad;
  auto task = [&](const Eigen::Matrix<T, N, 1>& q, Eigen::Matrix<T, 6, 1>& err,
                  Eigen::Matrix<T, 6, N>& jac) {
    Pose3<T> pose;
    chain.forward_and_jacobian(q, pose, jac);
    const Eigen::AngleAxis<T> rot_err(target.linear() * pose.linear().transpose());
    err.template head<3>() = target.translation() - pose.translation();
    err.template tail<3>() = w * rot_err.angle() * rot_err.axis();
    jac.template bottomRows<3>() *= w;
  };
  return detail::damped_least_squares<T, N, 6>(q0, opt, task);
}

}  // namespace plantar
