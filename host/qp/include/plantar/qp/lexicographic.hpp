// Lexicographic QP (seed 002 §IV-A): a primary linear objective, then a secondary quadratic
// objective on the primary's optimal face:
//
//   c* = min { c^T x : x feasible }                                   (primary, an LP)
//   x  = argmin { 0.5 x^T H x + g^T x : x feasible, c^T x <= c* + delta }   (secondary)
//
// The primary LP is solved with the same Goldfarb-Idnani solver and the same Hessian factor,
// by the proximal point method in the H metric:
//   x_{k+1} = argmin { c^T x + (1 / 2 t_k) |x - x_k|_H^2 : x feasible },  t_{k+1} = growth t_k,
// each step a QP with Hessian H and linear term t_k c - H x_k, warm-started from the previous
// step. For a polyhedral feasible set the iteration reaches the optimal face after finitely
// many steps and then stays (x_{k+1} = x_k). Stopping rule: the step's KKT conditions say that
// x_{k+1} minimises exactly the LP with cost c + H (x_{k+1} - x_k) / t_k; the iteration stops
// when that perturbation is below lp_tol relative to c (|dx|_H <= lp_tol t_k |c|_{H^-1}).
// If instead the steps keep the length of a free step (|dx|_H >= t_k |c|_{H^-1} / 2) until
// max_proximal_steps, the LP is reported unbounded.
//
// The secondary then keeps the face by one extra constraint c^T x <= c* + delta, with
// delta = face_tol max(1, |c*|, |c|_inf |x|_inf): a bound when c has one non-zero entry (the
// MPC's "maximise z_dot_1"), otherwise an extra row. c* carries rounding errors (of the
// proximal steps, and x_K meets the constraints only to the QP's feasibility tolerance): if
// the face comes out empty, delta grows by 1000 up to three times (the report says which). Its multiplier is the weight from which on
// the weighted QP min w c^T x + 0.5 x^T H x + g^T x has the same solution (exact penalty).
#pragma once

#include <span>

#include <plantar/qp/solver.hpp>

namespace plantar::qp {

struct LexicographicSettings {
  Settings qp;
  double lp_tol = 1e-10;      // relative perturbation of c accepted as LP optimality
  double face_tol = 1e-12;    // relative slack delta of the face constraint
  double step_growth = 10.0;  // t_{k+1} / t_k
  int max_proximal_steps = 30;
};

struct LexicographicReport {
  Status status = Status::kMaxIterations;  // of the whole solve
  SolveReport primary_last;                // the last proximal step
  SolveReport secondary;
  int proximal_steps = 0;
  int qp_iterations = 0;       // active-set changes over every QP solved
  double primary_optimum = 0;  // c* from the proximal iteration
  double primary_value = 0;    // c^T x at the returned x
  double lp_certificate = 0;   // final |dx|_H / (t |c|_{H^-1}): relative perturbation of c
  double face_multiplier = 0;  // multiplier of the face constraint in the secondary
  double face_slack = 0;       // delta used (grown when the face came out empty by rounding)
};

class LexicographicSolver {
 public:
  explicit LexicographicSolver(const Dimensions& dims,
                               const LexicographicSettings& settings = LexicographicSettings{});

  // Hessian of the secondary objective (also the metric of the proximal steps).
  void set_hessian(const Matrix& H);

  // c: primary cost (n); c = 0 makes this the plain QP. Throws InvalidInput on bad input (as
  // Solver::solve), leaving the previous solution and warm-start data in place.
  LexicographicReport solve(const Problem& problem, const Vector& c);
  // Warm start from the previous solve (receding horizon): the proximal iteration starts at the
  // previous LP solution with its active set, the secondary from the previous secondary's
  // active set. The same as solve() when there is no previous solve.
  LexicographicReport solve_warm(const Problem& problem, const Vector& c);

  const Vector& x() const { return qp_.x(); }
  // Multipliers of the secondary problem (the face constraint's is in the report).
  const Vector& y_eq() const { return qp_.y_eq(); }
  auto y_ineq() const { return qp_.y_ineq().head(dims_.inequalities); }
  const Vector& y_bound() const { return qp_.y_bound(); }
  // Active set of the secondary, in the user problem's indices (the face row left out).
  std::span<const ConstraintId> active_set() const { return secondary_set_.view(); }
  const LexicographicReport& report() const { return report_; }

 private:
  // Active set kept between solves (fixed capacity, no allocation).
  struct ActiveSetBuffer {
    std::vector<ConstraintId> ids;
    std::size_t count = 0;
    std::span<const ConstraintId> view() const { return {ids.data(), count}; }
  };

  LexicographicReport run(const Problem& p, const Vector& c, bool warm);
  void validate(const Problem& p, const Vector& c) const;
  void copy_problem(const Problem& p);
  bool run_primary(LexicographicReport& rep, const Vector& c, bool warm);
  void run_secondary(LexicographicReport& rep, const Problem& p, const Vector& c, bool warm,
                     bool with_face);
  ConstraintId set_face(const Problem& p, const Vector& c, double limit);
  void save_active_set(ActiveSetBuffer& out) const;
  double face_slack(const Vector& c, double optimum) const;

  Dimensions dims_;
  LexicographicSettings settings_;
  Solver qp_;                       // on the augmented problem: the user rows plus the face row
  Problem aug_;                     // preallocated copy of the user problem with one more row
  Vector center_, step_, h_step_;   // proximal centre x_k, x_{k+1} - x_k, H (x_{k+1} - x_k)
  Vector lp_x_;                     // last LP solution: the centre of a warm start
  ActiveSetBuffer primary_set_;     // active set of the last proximal step
  ActiveSetBuffer secondary_set_;   // active set of the last secondary (face row left out)
  std::vector<ConstraintId> warm_;  // warm start of one QP (+ the face constraint)
  bool has_previous_ = false;
  LexicographicReport report_;
};

}  // namespace plantar::qp
