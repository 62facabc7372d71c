// Frictional contact of the sole with flat ground (seed 000 §III-A, eq. 7-16).
//
// World frame: the ground is the plane z = 0, normal n = +z, tangential plane (x, y). The sole
// frame is placed by the foot pose: P = O_l + R (^lP^free + U). Per contact node alpha (the
// condensed sole's contact nodes), with F_alpha the force of the ground on the sole (world):
//   delta_alpha = O_l + R ^lP^free_alpha - Q_alpha + sum_beta W_alpha,beta F_beta      (eq. 15)
//   W = H C_S H^T, H = diag(R, ..., R)                                                  (eq. 12)
// where Q_alpha = (Q_t,alpha, 0) is the tangential reference point of the node (its previous
// position, eq. 14, or eq. 21 at first contact). delta_n is the gap, delta_t the slip.
//   Signorini (eq. 8):  0 <= F_n  ⟂  delta_n >= 0
//   Coulomb (eq. 9-10): |F_t| <= mu F_n; |F_t| < mu F_n => delta_t = 0 (stick);
//                       otherwise F_t = -mu F_n delta_t / |delta_t| (slip).
//
// Solver, in two stages:
//  1. Active set (mu > 0): guess each contact open or stuck (from the warm start), solve the
//     resulting linear problem exactly and keep it if it satisfies the laws; else correct the
//     guess and retry (a few times). With K_S = C_S^-1 the stuck block needs no factorisation:
//     (C_KK)^-1 = K_KK - K_KO K_OO^-1 K_OK (K stuck, O open), two products with K_S and a solve
//     with the open block. A warm control step whose contacts keep their states ends here.
//  2. Otherwise projected Gauss-Seidel over the contacts, warm-started (from stage 1's forces
//     if it ran); each contact's local problem (the 3x3 block W_alpha,alpha) is solved exactly:
//     open if the free gap is >= 0, else stick if the sticking force is inside the cone, else
//     slip by a damped Alart-Curnier generalised Newton. Convergence: the natural-map residual
//   r_alpha = F_alpha - Pi_alpha(F_alpha - rho_alpha delta_alpha),
//   Pi = (projection of the tangential part onto the disk of radius mu F_n, max(0, normal)),
// rho_alpha = 3 / trace W_alpha,alpha, relative: |r| / |F| <= tolerance (|r| = 0 exactly solves
// the laws above). The solver works in the sole frame (u = C_S f, f = R^T F) so that W is never
// formed.
#pragma once

#include <cstdint>
#include <mutex>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "plantar/sole/fem.hpp"

namespace plantar::sole {

struct ContactOptions {
  double relative_tolerance = 1e-8;  // natural-map residual / |F|
  int max_sweeps = 5000;
  int max_local_iterations = 50;  // Alart-Curnier Newton steps per contact and sweep
  int active_set_iterations = 4;  // stage 1 guesses (0: Gauss-Seidel only)
};

enum class ContactState : std::uint8_t { kOpen, kStick, kSlip };

const char* to_string(ContactState state);

struct ContactPose {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();      // O_l, world
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // R: sole -> world
};

struct ContactProblem {
  ContactPose pose;
  std::vector<Eigen::Vector2d> reference_m;  // Q_t per contact node, world (x, y)
  double friction_coefficient = 0;           // mu >= 0
};

struct ContactSolution {
  Eigen::VectorXd force_N;     // F, 3 per contact (x, y, z), world
  Eigen::VectorXd delta_m;     // delta (slip x, y; gap z), world
  Eigen::VectorXd position_m;  // P = deformed contact node positions, world
  std::vector<ContactState> state;
  double residual = 0;  // natural map, relative
  int sweeps = 0;
  int active_set_solves = 0;  // stage 1 linear solves
  bool direct = false;        // stage 1 gave the answer (no sweep)
  int local_failures = 0;     // local Newton solves that hit max_local_iterations
};

namespace detail {

// Stage 1's factorisation of K_S restricted to the open contacts, kept while the open set stays
// the same (it does across the Newton iterations of a pose step and mostly across steps).
// Thread-safe; a copy starts empty.
class OpenBlockFactor {
 public:
  OpenBlockFactor() = default;
  OpenBlockFactor(const OpenBlockFactor&) {}
  OpenBlockFactor& operator=(const OpenBlockFactor&) { return *this; }

  // x = K(open, open)^-1 rhs; false if that block is not positive definite.
  bool solve(const Eigen::MatrixXd& k, const std::vector<int>& open, const Eigen::VectorXd& rhs,
             Eigen::VectorXd& x);

 private:
  std::mutex mutex_;
  std::vector<int> open_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  bool valid_ = false;
};

}  // namespace detail

class ContactSolver {
 public:
  ContactSolver(const CondensedSole& sole, ContactOptions options = {});

  std::size_t contact_count() const { return free_positions_.size(); }
  // ^lP^free of the contact nodes (sole frame).
  const std::vector<Eigen::Vector3d>& free_positions() const { return free_positions_; }
  const ContactOptions& options() const { return options_; }

  // Solves from the forces `warm_start_N` (3 per contact, world; empty = from zero) to
  // `tolerance` (<= 0: the options' one). Throws ContactError for non-finite or inconsistent
  // input, mu < 0, or no convergence within max_sweeps (the message gives the residual).
  ContactSolution solve(const ContactProblem& problem, const Eigen::VectorXd& warm_start_N = {},
                        double tolerance = 0) const;

  // The natural-map residual (relative) of forces F for a problem: 0 for an exact solution.
  double residual(const ContactProblem& problem, const Eigen::VectorXd& force_N) const;

 private:
  CondensedSole sole_;  // a shared handle: C_S and K_S
  mutable detail::OpenBlockFactor open_block_;
  std::vector<Eigen::Vector3d> free_positions_;
  ContactOptions options_;
};

}  // namespace plantar::sole
