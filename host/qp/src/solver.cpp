#include <plantar/qp/solver.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "solver_detail.hpp"

namespace plantar::qp {

using namespace detail;

// ---- factor updates -----------------------------------------------------------------------

double Solver::step_directions() {
  const Index n = dims_.variables;
  const Index q = active_count_;
  if (q < n) {
    z_.noalias() = J_.rightCols(n - q) * d_.tail(n - q);
  } else {
    z_.setZero();
  }
  r_.head(q) = d_.head(q);
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r_.head(q));
  return d_.tail(n - q).squaredNorm();
}

// Rotates d_ = J^T n so that only its first q + 1 entries are non-zero (rotations among the
// columns q.. of J, which are orthogonal to the active normals), then appends it to R.
void Solver::append_to_factor(ConstraintId id, double multiplier) {
  const Index n = dims_.variables;
  const Index q = active_count_;
  for (Index j = n - 1; j > q; --j) {
    if (d_[j] == 0.0) {
      continue;
    }
    const Givens g = make_givens(d_[j - 1], d_[j]);
    d_[j - 1] = g.h;
    d_[j] = 0.0;
    rotate_columns(J_, j - 1, j, g);
  }
  R_.col(q).head(q + 1) = d_.head(q + 1);
  active_[static_cast<std::size_t>(q)] = id;
  u_[q] = multiplier;
  ++active_count_;
  mark(id, true);
}

// Removes the active constraint at `position`: its column leaves R, the columns after it move
// left (R becomes upper Hessenberg there) and rotations of row pairs restore the triangle; the
// same rotations act on the columns of J.
void Solver::drop_from_factor(Index position) {
  const Index q = active_count_;
  mark(active_[static_cast<std::size_t>(position)], false);
  for (Index k = position; k + 1 < q; ++k) {
    R_.col(k).head(k + 2) = R_.col(k + 1).head(k + 2);
    active_[static_cast<std::size_t>(k)] = active_[static_cast<std::size_t>(k + 1)];
    u_[k] = u_[k + 1];
  }
  for (Index k = position; k + 1 < q; ++k) {
    const double below = R_(k + 1, k);
    if (below == 0.0) {
      continue;
    }
    const Givens g = make_givens(R_(k, k), below);
    R_(k, k) = g.h;
    R_(k + 1, k) = 0.0;
    for (Index m = k + 1; m + 1 < q; ++m) {
      const double a = R_(k, m);
      const double b = R_(k + 1, m);
      R_(k, m) = g.c * a + g.s * b;
      R_(k + 1, m) = g.c * b - g.s * a;
    }
    rotate_columns(J_, k, k + 1, g);
  }
  --active_count_;
}

// ---- phases of a solve --------------------------------------------------------------------

void Solver::start_cold(const Problem& p) {
  J_ = J0_;
  active_count_ = 0;
  equality_count_ = 0;
  std::fill(row_flags_.begin(), row_flags_.end(), std::uint8_t{0});
  std::fill(bound_flags_.begin(), bound_flags_.end(), std::uint8_t{0});
  // Unconstrained minimum x = -H^-1 g = -J0 J0^T g.
  tmp_.noalias() = J0_.transpose() * p.g;
  x_.noalias() = -J0_ * tmp_;
}

// Equalities enter first (full steps, multipliers of either sign) and are never dropped. A
// dependent equality is redundant if x already satisfies it, otherwise it contradicts the
// others.
bool Solver::add_equalities(const Problem& p) {
  for (Index i = 0; i < dims_.equalities; ++i) {
    const ConstraintId id{ConstraintKind::kEquality, static_cast<std::int32_t>(i)};
    compute_d(p, id);
    const double d2sq = step_directions();
    const double res = residual(p, id);
    const double dep = settings_.dependency_tol;
    if (d2sq <= dep * dep * d_.squaredNorm()) {
      if (std::abs(res) <= settings_.feasibility_tol) {
        continue;
      }
      if (std::abs(res) <= settings_.degenerate_violation_tol) {
        ++report_.ignored_degenerate;
        continue;
      }
      record_conflict(id);
      return false;
    }
    const double t = -res / d2sq;
    x_ += t * z_;
    u_.head(active_count_) -= t * r_.head(active_count_);
    append_to_factor(id, t);
    ++equality_count_;
    ++report_.additions;
    ++report_.iterations;
  }
  return true;
}

// x and multipliers of the current active set taken as equalities. With x = J y:
//   y1 = R^-T b_A, y2 = -J2^T g,  u = R^-1 (y1 + J1^T g).
void Solver::recompute_primal_dual(const Problem& p) {
  const Index n = dims_.variables;
  const Index q = active_count_;
  tmp_.noalias() = J_.transpose() * p.g;
  for (Index i = 0; i < q; ++i) {
    r_[i] = rhs(p, active_[static_cast<std::size_t>(i)]);
  }
  R_.topLeftCorner(q, q).transpose().triangularView<Eigen::Lower>().solveInPlace(r_.head(q));
  x_.setZero();
  if (q > 0) {
    x_.noalias() = J_.leftCols(q) * r_.head(q);
  }
  if (q < n) {
    x_.noalias() -= J_.rightCols(n - q) * tmp_.tail(n - q);
  }
  u_.head(q) = r_.head(q) + tmp_.head(q);
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(u_.head(q));
}

// The warm-start constraints enter the factor without steps (dependent ones are skipped);
// then the most negative inequality multiplier is dropped until all are non-negative, which
// leaves x the minimiser over a dual-feasible active set: a valid start for the dual method.
void Solver::start_warm(const Problem& p, std::span<const ConstraintId> warm) {
  const Index n = dims_.variables;
  const double dep = settings_.dependency_tol;
  for (const ConstraintId& id : warm) {
    if (active_count_ == n) {
      break;
    }
    if (id.kind == ConstraintKind::kEquality || !std::isfinite(rhs(p, id))) {
      continue;  // equalities are in already; an infinite side constrains nothing
    }
    const auto i = static_cast<std::size_t>(id.index);
    const bool is_row = id.kind == ConstraintKind::kLower || id.kind == ConstraintKind::kUpper;
    const std::uint8_t flags = is_row ? row_flags_[i] : bound_flags_[i];
    if (flags != 0 || (is_row && inv_norm_[id.index] == 0.0)) {
      continue;  // this constraint or its other side is active already, or the row is zero
    }
    compute_d(p, id);
    const double d2sq = d_.tail(n - active_count_).squaredNorm();
    if (d2sq <= dep * dep * d_.squaredNorm()) {
      continue;
    }
    append_to_factor(id, 0.0);
    ++report_.warm_start_accepted;
  }
  report_.warm_start_dropped = settle_active_set(p);
}

// Recomputes x and the multipliers from the active set, dropping the most negative inequality
// multiplier until none is left. Returns the number dropped.
int Solver::settle_active_set(const Problem& p) {
  int dropped = 0;
  for (;;) {
    recompute_primal_dual(p);
    Index worst = -1;
    double worst_u = 0.0;
    for (Index k = equality_count_; k < active_count_; ++k) {
      if (u_[k] < worst_u) {
        worst_u = u_[k];
        worst = k;
      }
    }
    if (worst < 0) {
      return dropped;
    }
    drop_from_factor(worst);
    ++dropped;
    ++report_.iterations;
  }
}

// `id` cannot be added: its unit normal is sum_k r_k n_k over the active constraints, with
// r_k <= 0 on every inequality, while the active ones hold with equality and `id` is violated.
// Weights 1 and -r_k give the Farkas combination of infeasible_set().
void Solver::record_conflict(ConstraintId id) {
  report_.blocking = id;
  conflict_[0] = id;
  conflict_weight_[0] = 1.0;
  conflict_count_ = 1;
  for (Index k = 0; k < active_count_; ++k) {
    if (r_[k] != 0.0) {
      conflict_[static_cast<std::size_t>(conflict_count_)] = active_[static_cast<std::size_t>(k)];
      conflict_weight_[conflict_count_] = -r_[k];
      ++conflict_count_;
    }
  }
}

bool Solver::most_violated(const Problem& p, ConstraintId& id) {
  double best = -settings_.feasibility_tol;
  bool found = false;
  const auto consider = [&](double s, ConstraintKind kind, Index index) {
    if (s < best) {
      best = s;
      id = {kind, static_cast<std::int32_t>(index)};
      found = true;
    }
  };
  // Normalised slacks of both sides in two vector passes. An infinite side gives +inf (never
  // violated); a zero row (inverse norm 0) gives 0 or NaN (never below -tol).
  if (dims_.inequalities > 0) {
    slack_lower_ = (ax_ - p.lower).cwiseProduct(inv_norm_);
    slack_upper_ = (p.upper - ax_).cwiseProduct(inv_norm_);
  }
  for (Index r = 0; r < dims_.inequalities; ++r) {
    // The other side of an active one is checked too: it is violated when lower > upper.
    const std::uint8_t flags = row_flags_[static_cast<std::size_t>(r)];
    if (slack_lower_[r] < best && !(flags & (kLowerFlag | kLowerIgnored))) {
      consider(slack_lower_[r], ConstraintKind::kLower, r);
    }
    if (slack_upper_[r] < best && !(flags & (kUpperFlag | kUpperIgnored))) {
      consider(slack_upper_[r], ConstraintKind::kUpper, r);
    }
  }
  if (has_bounds_) {
    for (Index k = 0; k < dims_.variables; ++k) {
      const std::uint8_t flags = bound_flags_[static_cast<std::size_t>(k)];
      if (!(flags & (kLowerFlag | kLowerIgnored))) {
        consider(x_[k] - p.x_lower[k], ConstraintKind::kBoundLower, k);
      }
      if (!(flags & (kUpperFlag | kUpperIgnored))) {
        consider(p.x_upper[k] - x_[k], ConstraintKind::kBoundUpper, k);
      }
    }
  }
  return found;
}

// One Goldfarb-Idnani major iteration: make the violated constraint `id` active. Each pass
// computes the primal direction z (in the null space of the active normals) and the dual
// direction r; the step is the smaller of the full step t2 (which satisfies `id`) and the
// partial step t1 (the first active multiplier to reach zero, whose constraint is dropped).
Solver::AddResult Solver::add_violated(const Problem& p, ConstraintId id) {
  const double dep = settings_.dependency_tol;
  const int limit = iteration_limit();
  double u_new = 0.0;  // multiplier of `id`, growing along the dual steps
  for (;;) {
    if (report_.iterations >= limit) {
      return AddResult::kIterationLimit;
    }
    compute_d(p, id);
    const double d2sq = step_directions();
    const bool primal_step = d2sq > dep * dep * d_.squaredNorm();
    const double t2 = primal_step ? -residual(p, id) / d2sq : kInf;
    if (!primal_step && -residual(p, id) <= settings_.degenerate_violation_tol) {
      ignore(id);
      if (u_new > 0.0) {
        report_.settle_drops += settle_active_set(p);  // undo the dual steps taken for `id`
      }
      return AddResult::kAdded;
    }

    const Index q = active_count_;
    double r_max = 0.0;
    for (Index k = equality_count_; k < q; ++k) {
      r_max = std::max(r_max, r_[k]);
    }
    const double r_floor = 1e-14 * r_max;  // rounding noise in r is not a blocking direction
    double t1 = kInf;
    Index blocking = -1;
    for (Index k = equality_count_; k < q; ++k) {
      if (r_[k] > r_floor) {
        const double ratio = u_[k] / r_[k];
        if (ratio < t1) {
          t1 = ratio;
          blocking = k;
        }
      }
    }
    const double t = std::min(t1, t2);
    if (t == kInf) {
      record_conflict(id);
      return AddResult::kInfeasible;
    }
    if (primal_step) {
      x_ += t * z_;
    }
    u_.head(q) -= t * r_.head(q);
    u_new += t;
    ++report_.iterations;
    if (t2 <= t1) {
      append_to_factor(id, u_new);
      ++report_.additions;
      return AddResult::kAdded;
    }
    drop_from_factor(blocking);
    ++report_.drops;
  }
}

// ---- solve --------------------------------------------------------------------------------

int Solver::iteration_limit() const {
  if (settings_.max_iterations > 0) {
    return settings_.max_iterations;
  }
  const Index n = dims_.variables;
  return static_cast<int>(50 + 5 * (n + 2 * dims_.inequalities + 2 * n));
}

SolveReport Solver::solve(const Problem& problem) {
  return solve(problem, {});
}

SolveReport Solver::solve(const Problem& p, std::span<const ConstraintId> warm_start) {
  validate(p, warm_start);
  report_ = SolveReport{};
  conflict_count_ = 0;
  has_bounds_ = p.x_lower.size() == dims_.variables;
  start_cold(p);
  if (!zero_rows_feasible(p) || !add_equalities(p)) {
    finish(p, Status::kInfeasible);
    return report_;
  }
  if (!warm_start.empty()) {
    start_warm(p, warm_start);
  }
  bool settled = false;
  for (;;) {
    if (dims_.inequalities > 0) {
      ax_.noalias() = p.A * x_;
    }
    ConstraintId id;
    if (!most_violated(p, id)) {
      if (settled) {
        finish(p, Status::kOptimal);
        return report_;
      }
      // Hundreds of rank-one updates let x and u drift from the active set's exact minimiser
      // (stationarity residuals of 1e2 were seen on walking-MPC problems): derive them afresh
      // from the factor, and check again unless x moved by less than a tenth of the
      // feasibility tolerance (unit normals: no slack moved by more than |dx|).
      x_before_ = x_;
      const int dropped = settle_active_set(p);
      report_.settle_drops += dropped;
      settled = true;
      if (dropped == 0 && (x_ - x_before_).norm() < 0.1 * settings_.feasibility_tol) {
        finish(p, Status::kOptimal);
        return report_;
      }
      if (report_.iterations >= iteration_limit()) {
        finish(p, Status::kMaxIterations);
        return report_;
      }
      continue;
    }
    settled = false;
    switch (add_violated(p, id)) {
      case AddResult::kAdded:
        break;
      case AddResult::kInfeasible:
        finish(p, Status::kInfeasible);
        return report_;
      case AddResult::kIterationLimit:
        finish(p, Status::kMaxIterations);
        return report_;
    }
  }
}

double Solver::objective(const Problem& p) {
  tmp_.noalias() = H_ * x_;
  return 0.5 * x_.dot(tmp_) + p.g.dot(x_);
}

double Solver::max_violation(const Problem& p, bool ax_current) {
  double worst = 0.0;
  for (Index r = 0; r < dims_.equalities; ++r) {
    worst = std::max(worst, std::abs(p.A_eq.row(r).dot(x_) - p.b_eq[r]) * inv_norm_eq_[r]);
  }
  if (dims_.inequalities > 0 && !ax_current) {
    ax_.noalias() = p.A * x_;
  }
  for (Index r = 0; r < dims_.inequalities; ++r) {
    const double scale = inv_norm_[r] > 0 ? inv_norm_[r] : 1.0;
    worst = std::max(worst, (p.lower[r] - ax_[r]) * scale);
    worst = std::max(worst, (ax_[r] - p.upper[r]) * scale);
  }
  if (has_bounds_) {
    worst = std::max(worst, (p.x_lower - x_).maxCoeff());
    worst = std::max(worst, (x_ - p.x_upper).maxCoeff());
  }
  return worst;
}

void Solver::finish(const Problem& p, Status status) {
  // Optimal: x has not moved since the last violation scan computed A x.
  const bool ax_current = status == Status::kOptimal;
  y_eq_.setZero();
  y_ineq_.setZero();
  y_bound_.setZero();
  for (Index k = 0; k < active_count_; ++k) {
    const ConstraintId id = active_[static_cast<std::size_t>(k)];
    const double u = u_[k] * inverse_row_norm(id);  // back to the units of the rows as given
    switch (id.kind) {
      case ConstraintKind::kEquality:
        y_eq_[id.index] = -u;
        break;
      case ConstraintKind::kLower:
        y_ineq_[id.index] -= u;
        break;
      case ConstraintKind::kUpper:
        y_ineq_[id.index] += u;
        break;
      case ConstraintKind::kBoundLower:
        y_bound_[id.index] -= u;
        break;
      case ConstraintKind::kBoundUpper:
        y_bound_[id.index] += u;
        break;
    }
  }
  report_.status = status;
  report_.active_constraints = static_cast<int>(active_count_);
  report_.objective = objective(p);
  report_.max_violation = max_violation(p, ax_current);
}

Solution solve(const Matrix& H, const Problem& problem, const Settings& settings) {
  Solver solver(problem.dimensions(), settings);
  solver.set_hessian(H);
  Solution s;
  s.report = solver.solve(problem);
  s.x = solver.x();
  s.y_eq = solver.y_eq();
  s.y_ineq = solver.y_ineq();
  s.y_bound = solver.y_bound();
  s.active_set.assign(solver.active_set().begin(), solver.active_set().end());
  return s;
}

}  // namespace plantar::qp
