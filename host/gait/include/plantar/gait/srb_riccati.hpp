// The SRB MPC's horizon (srb_mpc.hpp) in its stage-wise form, solved by a Riccati recursion:
//   min sum_i (x_{i+1} - r_{i+1})^T Q (x_{i+1} - r_{i+1}) + u_i^T R u_i,
//   x_{i+1} = A_i x_i + B_i u_i  (u_i: the stance feet's inputs of knot i, 0, 4 or 8 of them),
// backwards V_i(x) = x^T P_i x - 2 p_i^T x with S = Q + P_{i+1}, s = Q r_{i+1} + p_{i+1},
//   G = R + B^T S B, F = B^T S A, h = B^T s,  u_i = G^-1 (h - F x_i),
//   P_i = A^T S A - F^T G^-1 F,  p_i = A^T s - F^T G^-1 h,
// then forwards from x_0. Cost O(N) in the knots (13^3 per knot), against O(N^3) for the
// condensed dense QP. With a guessed active set (held as equalities) it gives the minimiser
// on that face and the multipliers; srb_mpc.cpp accepts it when KKT holds (primal feasible,
// multipliers of the right sign), which makes it the QP's unique optimum.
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

// Active constraints of one stage held as equalities n^T u = b (n: a column of normals over
// the stage's stacked stance inputs).
struct StageActive {
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 16> normals;  // nu x na
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 16, 1> rhs;
};

class SrbRiccati {
 public:
  // Fills u() (knot i: B_i.cols() inputs) and x() (x_1 .. x_N): the minimiser with the given
  // active constraints held as equalities (none: `active` empty), by the recursion above on
  // u_i = u_p + Z v_i (N^T u_p = b, N^T Z = 0; affine dynamics x_{i+1} = A x + B u_p + B Z v).
  // multipliers()[i]: lambda with (stage i's input gradient) = N lambda; for one-sided
  // constraints n^T u >= b held active, lambda >= 0 is the optimality condition. False when
  // a stage's active normals are dependent or more than its inputs.
  bool solve(const SrbState<double>& x0, const SrbHorizon& horizon,
             std::span<const StageActive> active = {});
  const std::vector<SrbInputs>& u() const { return u_; }
  const std::vector<SrbState<double>>& x() const { return x_; }
  const std::vector<Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 16, 1>>& multipliers() const {
    return multipliers_;
  }

 private:
  struct Stage {
    SrbMatrix<double> s_mat;
    SrbState<double> s_vec, c;
    Eigen::Index nv = 0;
    SrbInputs u_p, r_diag, h;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 8> z;
    SrbInputMatrix bz;
    Eigen::LLT<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 8>> g;
    Eigen::Matrix<double, Eigen::Dynamic, kSrbStates, 0, 8, kSrbStates> f;
  };
  std::vector<Stage> stages_;
  std::vector<SrbInputs> u_;
  std::vector<SrbState<double>> x_;
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 16, 1>> multipliers_;
};

}  // namespace plantar::gait
