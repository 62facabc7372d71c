// Goldfarb-Idnani dual active-set solver for the dense convex QP of problem.hpp.
//
// The method (D. Goldfarb, A. Idnani, "A numerically stable dual method for solving strictly
// convex quadratic programs", Math. Programming 27, 1983; the algorithm of quadprog and
// eiquadprog) starts at the unconstrained minimum -H^-1 g, which is dual feasible, and adds
// violated constraints one at a time, keeping x the minimiser over the active set with
// non-negative multipliers. It keeps J = L^-T Q and an upper-triangular R with J^T N = [R; 0]
// (H = L L^T, N the active normals), updated by Givens rotations on every addition and drop.
// When a violated constraint cannot be added because every way of making room for it fails,
// the problem is infeasible.
//
// Reuse and warm start:
//  * set_hessian() factorises H once (Cholesky L and the inverse factor L^-T); every solve
//    copies the inverse factor, so a constant H costs nothing per solve.
//  * solve(problem, warm) starts from a previous active set: its constraints enter the factor
//    directly, x and the multipliers are recomputed from it, and constraints with negative
//    multipliers are dropped before iterating. The result is the same optimum.
//  * All workspace is sized in the constructor: solve() does not allocate.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Cholesky>

#include <plantar/qp/problem.hpp>

namespace plantar::qp {

class Solver {
 public:
  explicit Solver(const Dimensions& dims, const Settings& settings = Settings{});

  // Factorises H (n x n, symmetric positive definite). Throws InvalidInput; on throw the
  // previous factor (if any) is kept.
  void set_hessian(const Matrix& H);
  bool has_hessian() const { return has_hessian_; }

  // Solves from the unconstrained minimum (cold) or from a warm-start active set. Throws
  // InvalidInput on bad input, leaving the previous solution in place.
  SolveReport solve(const Problem& problem);
  SolveReport solve(const Problem& problem, std::span<const ConstraintId> warm_start);

  // Solution of the last solve that returned (meaningful for Status::kOptimal).
  const Vector& x() const { return x_; }
  const Vector& y_eq() const { return y_eq_; }
  const Vector& y_ineq() const { return y_ineq_; }
  const Vector& y_bound() const { return y_bound_; }
  // Active set of the last solve (equalities first), usable as the next warm start.
  std::span<const ConstraintId> active_set() const {
    return {active_.data(), static_cast<std::size_t>(active_count_)};
  }
  const SolveReport& report() const { return report_; }

  // For Status::kInfeasible: the set of constraints that cannot hold together (the blocking
  // one first) and Farkas weights w, >= 0 on every inequality side, such that with each
  // constraint written n_i^T x >= b_i with a unit normal (row / |row|, upper sides and
  // bound_upper negated), sum w_i n_i = 0 and sum w_i b_i > 0. Empty after other statuses.
  std::span<const ConstraintId> infeasible_set() const {
    return {conflict_.data(), static_cast<std::size_t>(conflict_count_)};
  }
  std::span<const double> infeasible_weights() const {
    return {conflict_weight_.data(), static_cast<std::size_t>(conflict_count_)};
  }

  // sqrt(v^T H^-1 v) from the stored factor (no allocation).
  double inverse_hessian_norm(const Vector& v);

  const Dimensions& dimensions() const { return dims_; }
  const Settings& settings() const { return settings_; }
  const Matrix& hessian() const { return H_; }

 private:
  enum class AddResult { kAdded, kInfeasible, kIterationLimit };

  void validate(const Problem& p, std::span<const ConstraintId> warm);
  void validate_warm_start(const Problem& p, std::span<const ConstraintId> warm) const;
  bool zero_rows_feasible(const Problem& p);
  void start_cold(const Problem& p);
  bool add_equalities(const Problem& p);
  void start_warm(const Problem& p, std::span<const ConstraintId> warm);
  void recompute_primal_dual(const Problem& p);
  int settle_active_set(const Problem& p);
  AddResult add_violated(const Problem& p, ConstraintId id);
  void record_conflict(ConstraintId id);
  bool most_violated(const Problem& p, ConstraintId& id);

  // Constraint geometry in the internal ">=" form n^T x >= b.
  void compute_d(const Problem& p, ConstraintId id);  // d = J^T n
  double normal_dot(const Problem& p, ConstraintId id, const Vector& v) const;
  double rhs(const Problem& p, ConstraintId id) const;
  double inverse_row_norm(ConstraintId id) const;
  double residual(const Problem& p, ConstraintId id) const {  // n^T x - b
    return normal_dot(p, id, x_) - rhs(p, id);
  }

  // Factor updates (J, R, active_, u_) for the constraint whose d = J^T n is in d_.
  void append_to_factor(ConstraintId id, double multiplier);
  void drop_from_factor(Index position);
  double step_directions();  // z_ = J2 d2, r_ = R^-1 d1; returns |d2|^2
  void mark(ConstraintId id, bool active);
  void ignore(ConstraintId id);
  bool is_equality_position(Index position) const { return position < equality_count_; }

  void finish(const Problem& p, Status status);
  double objective(const Problem& p);
  double max_violation(const Problem& p, bool ax_current);
  int iteration_limit() const;

  Dimensions dims_;
  Settings settings_;
  bool has_hessian_ = false;
  Matrix H_;   // the Hessian (objective value, KKT checks)
  Eigen::LLT<Matrix> llt_;
  Matrix L_;   // Cholesky factor, H = L L^T
  Matrix J0_;  // L^-T, the factor of H^-1 = J0 J0^T

  // Per-solve workspace (sized in the constructor).
  Matrix J_, R_;
  Vector x_, u_, d_, z_, r_, tmp_, row_, x_before_, ax_, slack_lower_, slack_upper_, inv_norm_, inv_norm_eq_;
  Vector y_eq_, y_ineq_, y_bound_;
  std::vector<ConstraintId> active_;
  std::vector<std::uint8_t> row_flags_, bound_flags_;  // bit 0: lower side active, bit 1: upper
  std::vector<ConstraintId> conflict_;
  Vector conflict_weight_;
  Index conflict_count_ = 0;
  Index active_count_ = 0;
  Index equality_count_ = 0;  // active equalities: the first positions of active_
  bool has_bounds_ = false;
  SolveReport report_;
};

// One-shot convenience: factorise H and solve cold.
struct Solution {
  SolveReport report;
  Vector x, y_eq, y_ineq, y_bound;
  std::vector<ConstraintId> active_set;
};
Solution solve(const Matrix& H, const Problem& problem, const Settings& settings = Settings{});

}  // namespace plantar::qp
