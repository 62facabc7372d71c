// Dense convex quadratic programs, the data the solvers in plantar/qp share:
//
//   minimise    0.5 x^T H x + g^T x
//   subject to  A_eq x  = b_eq                 (equalities)
//               lower  <= A x <= upper         (general two-sided rows; +-inf: no such side)
//               x_lower <= x  <= x_upper       (bounds, handled as bounds: no dot products)
//
// H is symmetric positive definite; it is given to the solver separately (Solver::set_hessian)
// so that a constant Hessian is factorised once and reused across solves.
//
// Multiplier convention (the one OSQP uses): at a solution
//   H x + g + A_eq^T y_eq + A^T y_ineq + y_bound = 0,
// with y_ineq[r] < 0 when the lower side of row r is active, > 0 when the upper side is, and 0
// when neither is (likewise y_bound). Equality multipliers have either sign.
#pragma once

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace plantar::qp {

using Index = Eigen::Index;
using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
// Constraint rows are read one at a time (dot products with x and with the factor): row-major.
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct Dimensions {
  Index variables = 0;     // n
  Index equalities = 0;    // rows of A_eq
  Index inequalities = 0;  // rows of A (two-sided)
};

struct Problem {
  Vector g;                 // n
  RowMatrix A_eq;           // equalities x n
  Vector b_eq;              // equalities
  RowMatrix A;              // inequalities x n
  Vector lower, upper;      // inequalities; -inf / +inf for a missing side
  Vector x_lower, x_upper;  // n each (-inf / +inf: unbounded), or both empty: no bounds

  Dimensions dimensions() const { return {g.size(), A_eq.rows(), A.rows()}; }
};

// A problem of the given size with g = 0, zero rows, and every side and bound infinite.
Problem make_problem(const Dimensions& dims);

// One side of one constraint. Indices are rows of A_eq / A, or variables for bounds.
enum class ConstraintKind : std::uint8_t {
  kEquality,    // A_eq[index] x = b_eq[index]
  kLower,       // A[index] x >= lower[index]
  kUpper,       // A[index] x <= upper[index]
  kBoundLower,  // x[index] >= x_lower[index]
  kBoundUpper,  // x[index] <= x_upper[index]
};

struct ConstraintId {
  ConstraintKind kind = ConstraintKind::kEquality;
  std::int32_t index = 0;
  friend bool operator==(const ConstraintId&, const ConstraintId&) = default;
};

const char* to_string(ConstraintKind kind);

enum class Status : std::uint8_t {
  kOptimal,        // KKT conditions hold to the tolerances
  kInfeasible,     // no x satisfies the constraints (a dual ray proves it)
  kMaxIterations,  // iteration limit hit: x is the last dual-feasible iterate, not a solution
  kUnbounded,      // lexicographic primary objective unbounded below on the feasible set
};

const char* to_string(Status status);

// Bad input is an exception (the solver's state is left as it was); an infeasible problem is a
// Status, because it is a legitimate answer.
enum class InputError : std::uint8_t {
  kDimensionMismatch,
  kNonFinite,            // NaN or inf where a finite number is required
  kNotSymmetric,         // H differs from H^T beyond rounding
  kNotPositiveDefinite,  // Cholesky failed or its pivots span more than 1/epsilon
  kBadSide,              // lower = +inf or upper = -inf
  kBadWarmStart,         // an active-set entry names no constraint of the problem
  kNoHessian,            // solve() before set_hessian()
};

const char* to_string(InputError error);

class InvalidInput : public std::invalid_argument {
 public:
  InvalidInput(InputError error, const std::string& message)
      : std::invalid_argument(std::string("qp: ") + to_string(error) + ": " + message),
        error_(error) {}
  InputError error() const noexcept { return error_; }

 private:
  InputError error_;
};

struct Settings {
  // A constraint counts as violated when its signed distance to the boundary (in units of x:
  // residual / row norm) is below -feasibility_tol.
  double feasibility_tol = 1e-10;
  // A constraint normal n is taken as dependent on the active ones when the part of J^T n
  // outside their span is below dependency_tol * |J^T n| (J J^T = H^-1).
  // 1e-8: unit normals built from rows of scales 1e-2 .. 1e3 lose ~1e-11 to cancellation, and
  // the H^-1 metric (cond 1e2 .. 1e7) amplifies it; 1e-10 admitted exactly dependent rows.
  double dependency_tol = 1e-8;
  // A violated constraint dependent on the active ones is taken as satisfied when violated by
  // at most this (units of x); max_violation reports it. Larger violations: infeasible.
  double degenerate_violation_tol = 1e-7;
  // Limit on active-set changes (additions + drops); 0: 50 + 5 (n + 2 m_ineq + 2 n_bounds).
  int max_iterations = 0;
  // Symmetry check of H: |H - H^T| <= symmetry_tol * max |H|.
  double symmetry_tol = 1e-12;
  // An optimal answer satisfies stationarity, dual feasibility and complementarity to
  // kkt_tol * KktResiduals::scale (kkt.hpp); tests/qp holds every answer to it.
  double kkt_tol = 1e-9;
};

// What one solve did.
struct SolveReport {
  Status status = Status::kMaxIterations;
  int iterations = 0;           // active-set changes: additions + drops (+ warm-start drops)
  int additions = 0;            // constraints added by full steps (equalities included)
  int drops = 0;                // constraints dropped by partial steps
  int active_constraints = 0;   // size of the final active set (equalities included)
  int warm_start_accepted = 0;  // warm-start constraints taken into the initial active set
  int warm_start_dropped = 0;   // of those, dropped for a negative multiplier before iterating
  int settle_drops = 0;         // dropped when x and u were derived afresh from the active set
  int ignored_degenerate = 0;   // dependent constraints violated by <= degenerate_violation_tol
  double objective = 0;         // 0.5 x^T H x + g^T x at the returned x
  double max_violation = 0;     // largest normalised constraint violation at the returned x
  ConstraintId blocking{};      // for kInfeasible: the constraint that could not be added
};

}  // namespace plantar::qp
