// The SRB MPC's horizon (srb_mpc.hpp) in its stage-wise form, solved by a Riccati recursion:
//   min sum_i (x_{i+1} - r_{i+1})^T Q (x_{i+1} - r_{i+1}) + u_i^T R u_i,
//   x_{i+1} = A_i x_i + B_i u_i  (u_i: the stance feet's inputs of knot i, 0, 4 or 8 of them),
// backwards V_i(x) = x^T P_i x - 2 p_i^T x with S = Q + P_{i+1}, s = Q r_{i+1} + p_{i+1},
//   G = R + B^T S B, F = B^T S A, h = B^T s,  u_i = G^-1 (h - F x_i),
//   P_i = A^T S A - F^T G^-1 F,  p_i = A^T s - F^T G^-1 h,
// then forwards from x_0. Cost O(N) in the knots (13^3 per knot), against O(N^3) for the
// condensed dense QP. Without active constraints this is the QP's exact minimiser; whether the
// contact constraints hold at it is checked by `feasible` (the same normalised measure and
// tolerance as the dense QP solver, so both accept exactly the same points).
#pragma once

#include <span>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "plantar/common/srb_dynamics.hpp"

namespace plantar::gait {

// B_i: the stance feet's columns only (at most two feet).
using SrbInputMatrix =
    Eigen::Matrix<double, kSrbStates, Eigen::Dynamic, Eigen::ColMajor, kSrbStates, 8>;
using SrbInputs = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 8, 1>;

struct SrbHorizon {
  std::span<const SrbMatrix<double>> a;       // A_i
  std::span<const SrbInputMatrix> b;          // B_i
  std::span<const SrbState<double>> target;   // r_{i+1}
  SrbState<double> q_diag;                    // Q (diagonal)
  double force_weight = 0;                    // R: per foot diag(w_f, w_f, w_f, w_m)
  double moment_weight = 0;
};

class SrbRiccati {
 public:
  // Fills u() (knot i: B_i.cols() inputs) and x() (x_1 .. x_N). Allocation only when the
  // horizon grows.
  void solve(const SrbState<double>& x0, const SrbHorizon& horizon);
  const std::vector<SrbInputs>& u() const { return u_; }
  const std::vector<SrbState<double>>& x() const { return x_; }

 private:
  struct Stage {
    Eigen::LLT<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 8>> g;
    Eigen::Matrix<double, Eigen::Dynamic, kSrbStates, 0, 8, kSrbStates> f;  // F
    SrbInputs h;
  };
  std::vector<Stage> stages_;
  std::vector<SrbInputs> u_;
  std::vector<SrbState<double>> x_;
};

}  // namespace plantar::gait
