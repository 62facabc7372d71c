// Goldfarb-Idnani solver (solver.hpp): construction, the Hessian's factor, validation of a
// problem and the geometry of its constraints. The iterations are in solver.cpp.
#include <plantar/qp/solver.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <string>

#include "solver_detail.hpp"

namespace plantar::qp {

using namespace detail;

Solver::Solver(const Dimensions& dims, const Settings& settings)
    : dims_(dims), settings_(settings) {
  require(dims.variables > 0 && dims.equalities >= 0 && dims.inequalities >= 0,
          InputError::kDimensionMismatch, [&] {
            return "need n > 0 and non-negative constraint counts, got n = " +
                   std::to_string(dims.variables);
          });
  require(settings.feasibility_tol > 0 && settings.dependency_tol > 0 &&
              settings.max_iterations >= 0 && settings.symmetry_tol >= 0,
          InputError::kNonFinite, [&] { return "settings: tolerances must be positive"; });
  const Index n = dims.variables;
  H_.setZero(n, n);
  llt_.compute(Matrix::Identity(n, n));  // sizes its storage
  L_.setZero(n, n);
  J0_.setZero(n, n);
  J_.setZero(n, n);
  R_.setZero(n, n);
  x_.setZero(n);
  u_.setZero(n);
  d_.setZero(n);
  z_.setZero(n);
  r_.setZero(n);
  tmp_.setZero(n);
  row_.setZero(n);
  x_before_.setZero(n);
  ax_.setZero(dims.inequalities);
  slack_lower_.setZero(dims.inequalities);
  slack_upper_.setZero(dims.inequalities);
  inv_norm_.setZero(dims.inequalities);
  inv_norm_eq_.setZero(dims.equalities);
  y_eq_.setZero(dims.equalities);
  y_ineq_.setZero(dims.inequalities);
  y_bound_.setZero(n);
  active_.resize(static_cast<std::size_t>(n));
  conflict_.resize(static_cast<std::size_t>(n + 1));
  conflict_weight_.setZero(n + 1);
  row_flags_.assign(static_cast<std::size_t>(dims.inequalities), 0);
  bound_flags_.assign(static_cast<std::size_t>(n), 0);
}

// ---- Hessian ------------------------------------------------------------------------------

void Solver::set_hessian(const Matrix& H) {
  const Index n = dims_.variables;
  require(H.rows() == n && H.cols() == n, InputError::kDimensionMismatch, [&] {
    return "H is " + size_text(H.rows(), H.cols()) + ", expected " + size_text(n, n);
  });
  require(all_finite(H), InputError::kNonFinite, [&] { return "H has a NaN or inf entry"; });
  const double scale = H.cwiseAbs().maxCoeff();
  double asymmetry = 0;
  for (Index j = 0; j < n; ++j) {
    for (Index i = j + 1; i < n; ++i) {
      asymmetry = std::max(asymmetry, std::abs(H(i, j) - H(j, i)));
    }
  }
  require(asymmetry <= settings_.symmetry_tol * scale, InputError::kNotSymmetric, [&] {
    return "max |H - H^T| = " + std::to_string(asymmetry) +
           " against max |H| = " + std::to_string(scale);
  });

  // Cholesky (Eigen's blocked LLT, from the lower triangle) into llt_, so that a failure
  // leaves the previous factor (L_, J0_) untouched.
  llt_.compute(H);
  require(llt_.info() == Eigen::Success, InputError::kNotPositiveDefinite,
          [&] { return "Cholesky factorisation failed: H is not positive definite"; });
  const auto pivots = llt_.matrixLLT().diagonal();
  const double min_pivot = pivots.minCoeff();
  const double max_pivot = pivots.maxCoeff();
  require(min_pivot > 0 && std::isfinite(max_pivot), InputError::kNotPositiveDefinite,
          [&] { return "Cholesky pivot " + std::to_string(min_pivot); });
  // cond(H) >= (max pivot / min pivot)^2: past 1/(1000 eps) the factor is noise.
  const double pivot_ratio_sq = (min_pivot / max_pivot) * (min_pivot / max_pivot);
  require(pivot_ratio_sq >= 1000 * std::numeric_limits<double>::epsilon(),
          InputError::kNotPositiveDefinite, [&] {
            return "Cholesky pivots span a factor " + std::to_string(max_pivot / min_pivot) +
                   ": H is numerically singular";
          });
  // J0 = L^-T: L X = I by a blocked triangular solve into J_ (scratch), then transposed.
  J_.setIdentity();
  llt_.matrixL().solveInPlace(J_);
  H_ = H;
  L_ = llt_.matrixL();
  J0_ = J_.transpose();
  has_hessian_ = true;
}

double Solver::inverse_hessian_norm(const Vector& v) {
  require(has_hessian_, InputError::kNoHessian, [] { return "no Hessian factor yet"; });
  require(v.size() == dims_.variables, InputError::kDimensionMismatch,
          [&] { return "vector of " + std::to_string(v.size()) + " entries"; });
  tmp_.noalias() = J0_.transpose() * v;
  return tmp_.norm();
}

// ---- validation ---------------------------------------------------------------------------

void Solver::validate(const Problem& p, std::span<const ConstraintId> warm) {
  require(has_hessian_, InputError::kNoHessian,
          [&] { return "call set_hessian() before solve()"; });
  const Index n = dims_.variables;
  const Index me = dims_.equalities;
  const Index mi = dims_.inequalities;
  require(p.g.size() == n, InputError::kDimensionMismatch, [&] {
    return "g has " + std::to_string(p.g.size()) + " entries, expected " + std::to_string(n);
  });
  require(p.A_eq.rows() == me && (p.A_eq.cols() == n || me == 0) && p.b_eq.size() == me,
          InputError::kDimensionMismatch, [&] {
            return "A_eq is " + size_text(p.A_eq.rows(), p.A_eq.cols()) + " with b_eq of " +
                   std::to_string(p.b_eq.size()) + ", expected " + size_text(me, n);
          });
  require(p.A.rows() == mi && (p.A.cols() == n || mi == 0) && p.lower.size() == mi &&
              p.upper.size() == mi,
          InputError::kDimensionMismatch, [&] {
            return "A is " + size_text(p.A.rows(), p.A.cols()) + " with lower/upper of " +
                   std::to_string(p.lower.size()) + "/" + std::to_string(p.upper.size()) +
                   ", expected " + size_text(mi, n);
          });
  const bool bounds = p.x_lower.size() == n && p.x_upper.size() == n;
  require(bounds || (p.x_lower.size() == 0 && p.x_upper.size() == 0),
          InputError::kDimensionMismatch,
          [&] { return "x_lower/x_upper must both have n entries or none"; });
  // The row norms (needed anyway to normalise the rows) are finite exactly when the rows are.
  if (mi > 0) {
    row_norms(p.A, inv_norm_);
  }
  require(all_finite(p.g) && all_finite(p.A_eq) && all_finite(p.b_eq) && all_finite(inv_norm_),
          InputError::kNonFinite, [&] { return "g, A_eq, b_eq or A has a NaN or inf entry"; });
  require(sides_valid(p.lower, p.upper), InputError::kBadSide,
          [&] { return "lower/upper: NaN, lower = +inf or upper = -inf"; });
  require(sides_valid(p.x_lower, p.x_upper), InputError::kBadSide,
          [&] { return "x_lower/x_upper: NaN, lower = +inf or upper = -inf"; });
  validate_warm_start(p, warm);
}

void Solver::validate_warm_start(const Problem& p, std::span<const ConstraintId> warm) const {
  for (const ConstraintId& id : warm) {
    Index limit = 0;
    switch (id.kind) {
      case ConstraintKind::kEquality:
        limit = dims_.equalities;
        break;
      case ConstraintKind::kLower:
      case ConstraintKind::kUpper:
        limit = dims_.inequalities;
        break;
      case ConstraintKind::kBoundLower:
      case ConstraintKind::kBoundUpper:
        limit = p.x_lower.size();
        break;
    }
    require(id.index >= 0 && id.index < limit, InputError::kBadWarmStart, [&] {
      return std::string(to_string(id.kind)) + " constraint " + std::to_string(id.index) +
             " does not exist";
    });
  }
}

// Rows of A with zero norm constrain nothing, or make the problem infeasible. Turns the row
// norms into their inverses: the solver works on unit normals, so that rows of any scale
// (1e-160 or 1e+100) are alike. A row whose inverse norm overflows (norm below ~1e-308)
// counts as a zero row.
bool Solver::zero_rows_feasible(const Problem& p) {
  for (Index r = 0; r < dims_.inequalities; ++r) {
    double norm = inv_norm_[r];  // validate() left the row norms here
    if (!std::isfinite(1.0 / norm)) {
      norm = 0.0;
    }
    inv_norm_[r] = norm > 0 ? 1.0 / norm : 0.0;
    if (norm == 0 &&
        (p.lower[r] > settings_.feasibility_tol || p.upper[r] < -settings_.feasibility_tol)) {
      report_.blocking = {p.lower[r] > 0 ? ConstraintKind::kLower : ConstraintKind::kUpper,
                          static_cast<std::int32_t>(r)};
      conflict_[0] = report_.blocking;
      conflict_weight_[0] = 1.0;
      conflict_count_ = 1;
      return false;
    }
  }
  for (Index r = 0; r < dims_.equalities; ++r) {
    const double norm = p.A_eq.row(r).stableNorm();
    inv_norm_eq_[r] = norm > 0 && std::isfinite(1.0 / norm) ? 1.0 / norm : 1.0;
  }
  return true;
}

// ---- constraint geometry (internal form n^T x >= b, n of unit length for rows) -------------

void Solver::compute_d(const Problem& p, ConstraintId id) {
  const Index i = id.index;
  switch (id.kind) {
    case ConstraintKind::kEquality:
      row_ = p.A_eq.row(i).transpose() * inv_norm_eq_[i];
      d_.noalias() = J_.transpose() * row_;
      return;
    case ConstraintKind::kLower:
      row_ = p.A.row(i).transpose() * inv_norm_[i];
      d_.noalias() = J_.transpose() * row_;
      return;
    case ConstraintKind::kUpper:
      row_ = p.A.row(i).transpose() * -inv_norm_[i];
      d_.noalias() = J_.transpose() * row_;
      return;
    case ConstraintKind::kBoundLower:
      d_ = J_.row(i).transpose();
      return;
    case ConstraintKind::kBoundUpper:
      d_ = -J_.row(i).transpose();
      return;
  }
}

double Solver::normal_dot(const Problem& p, ConstraintId id, const Vector& v) const {
  const Index i = id.index;
  switch (id.kind) {
    case ConstraintKind::kEquality:
      return p.A_eq.row(i).dot(v) * inv_norm_eq_[i];
    case ConstraintKind::kLower:
      return p.A.row(i).dot(v) * inv_norm_[i];
    case ConstraintKind::kUpper:
      return -p.A.row(i).dot(v) * inv_norm_[i];
    case ConstraintKind::kBoundLower:
      return v[i];
    case ConstraintKind::kBoundUpper:
      return -v[i];
  }
  return 0;
}

double Solver::rhs(const Problem& p, ConstraintId id) const {
  const Index i = id.index;
  switch (id.kind) {
    case ConstraintKind::kEquality:
      return p.b_eq[i] * inv_norm_eq_[i];
    case ConstraintKind::kLower:
      return p.lower[i] * inv_norm_[i];
    case ConstraintKind::kUpper:
      return -p.upper[i] * inv_norm_[i];
    case ConstraintKind::kBoundLower:
      return p.x_lower[i];
    case ConstraintKind::kBoundUpper:
      return -p.x_upper[i];
  }
  return 0;
}

double Solver::inverse_row_norm(ConstraintId id) const {
  switch (id.kind) {
    case ConstraintKind::kEquality:
      return inv_norm_eq_[id.index];
    case ConstraintKind::kLower:
    case ConstraintKind::kUpper:
      return inv_norm_[id.index];
    case ConstraintKind::kBoundLower:
    case ConstraintKind::kBoundUpper:
      return 1.0;
  }
  return 1.0;
}

void Solver::mark(ConstraintId id, bool active) {
  const auto i = static_cast<std::size_t>(id.index);
  auto set = [active](std::uint8_t& flags, std::uint8_t bit) {
    flags =
        active ? static_cast<std::uint8_t>(flags | bit) : static_cast<std::uint8_t>(flags & ~bit);
  };
  switch (id.kind) {
    case ConstraintKind::kEquality:
      return;
    case ConstraintKind::kLower:
      return set(row_flags_[i], kLowerFlag);
    case ConstraintKind::kUpper:
      return set(row_flags_[i], kUpperFlag);
    case ConstraintKind::kBoundLower:
      return set(bound_flags_[i], kLowerFlag);
    case ConstraintKind::kBoundUpper:
      return set(bound_flags_[i], kUpperFlag);
  }
}

// A violated constraint numerically dependent on the active ones (its normal in their span to
// dependency_tol) and violated by at most degenerate_violation_tol is taken as satisfied: two
// nearly parallel rows whose sides disagree by 1e-9 would otherwise be met in an intersection
// conditioned like 1/angle (multipliers of 1e10 and more), or be declared infeasible.
void Solver::ignore(ConstraintId id) {
  const auto i = static_cast<std::size_t>(id.index);
  const bool lower = id.kind == ConstraintKind::kLower || id.kind == ConstraintKind::kBoundLower;
  const std::uint8_t bit = lower ? kLowerIgnored : kUpperIgnored;
  switch (id.kind) {
    case ConstraintKind::kEquality:
      return;
    case ConstraintKind::kLower:
    case ConstraintKind::kUpper:
      row_flags_[i] = static_cast<std::uint8_t>(row_flags_[i] | bit);
      break;
    case ConstraintKind::kBoundLower:
    case ConstraintKind::kBoundUpper:
      bound_flags_[i] = static_cast<std::uint8_t>(bound_flags_[i] | bit);
      break;
  }
  ++report_.ignored_degenerate;
}

}  // namespace plantar::qp
