#include <plantar/qp/lexicographic.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace plantar::qp {

namespace {

Index single_nonzero(const Vector& c) {
  Index found = -1;
  for (Index i = 0; i < c.size(); ++i) {
    if (c[i] != 0.0) {
      if (found >= 0) {
        return -1;
      }
      found = i;
    }
  }
  return found;
}

}  // namespace

LexicographicSolver::LexicographicSolver(const Dimensions& dims,
                                         const LexicographicSettings& settings)
    : dims_(dims),
      settings_(settings),
      qp_({dims.variables, dims.equalities, dims.inequalities + 1}, settings.qp),
      aug_(make_problem({dims.variables, dims.equalities, dims.inequalities + 1})),
      center_(Vector::Zero(dims.variables)),
      step_(Vector::Zero(dims.variables)),
      h_step_(Vector::Zero(dims.variables)),
      lp_x_(Vector::Zero(dims.variables)),
      warm_(static_cast<std::size_t>(dims.variables + 1)) {
  if (!(settings.lp_tol > 0 && settings.face_tol > 0 && settings.step_growth > 1 &&
        settings.max_proximal_steps > 0)) {
    throw InvalidInput(InputError::kNonFinite,
                       "lexicographic settings: need lp_tol, face_tol > 0, step_growth > 1, "
                       "max_proximal_steps > 0");
  }
  primary_set_.ids.resize(static_cast<std::size_t>(dims.variables));
  secondary_set_.ids.resize(static_cast<std::size_t>(dims.variables));
}

void LexicographicSolver::set_hessian(const Matrix& H) {
  qp_.set_hessian(H);
}

void LexicographicSolver::validate(const Problem& p, const Vector& c) const {
  const Dimensions d = p.dimensions();
  const bool bounds_ok =
      (p.x_lower.size() == dims_.variables && p.x_upper.size() == dims_.variables) ||
      (p.x_lower.size() == 0 && p.x_upper.size() == 0);
  const bool rows_ok = (p.A.cols() == dims_.variables || d.inequalities == 0) &&
                       p.lower.size() == d.inequalities && p.upper.size() == d.inequalities &&
                       (p.A_eq.cols() == dims_.variables || d.equalities == 0) &&
                       p.b_eq.size() == d.equalities;
  if (d.variables != dims_.variables || d.equalities != dims_.equalities ||
      d.inequalities != dims_.inequalities || !bounds_ok || !rows_ok ||
      c.size() != dims_.variables) {
    throw InvalidInput(InputError::kDimensionMismatch,
                       "lexicographic problem or cost does not match the solver's dimensions");
  }
  if (!c.allFinite()) {
    throw InvalidInput(InputError::kNonFinite, "primary cost c has a NaN or inf entry");
  }
}

// The user problem into the augmented one; the face row starts empty (zero, infinite sides).
void LexicographicSolver::copy_problem(const Problem& p) {
  const Index mi = dims_.inequalities;
  if (dims_.equalities > 0) {
    aug_.A_eq = p.A_eq;
    aug_.b_eq = p.b_eq;
  }
  if (mi > 0) {
    aug_.A.topRows(mi) = p.A;
    aug_.lower.head(mi) = p.lower;
    aug_.upper.head(mi) = p.upper;
  }
  aug_.A.row(mi).setZero();
  aug_.lower[mi] = -kInf;
  aug_.upper[mi] = kInf;
  if (p.x_lower.size() == dims_.variables) {
    aug_.x_lower = p.x_lower;
    aug_.x_upper = p.x_upper;
  } else {
    aug_.x_lower.setConstant(-kInf);
    aug_.x_upper.setConstant(kInf);
  }
}

// The QP's active set in user indices: the face row is left out.
void LexicographicSolver::save_active_set(ActiveSetBuffer& out) const {
  out.count = 0;
  for (const ConstraintId& id : qp_.active_set()) {
    const bool face_row =
        (id.kind == ConstraintKind::kLower || id.kind == ConstraintKind::kUpper) &&
        id.index == static_cast<std::int32_t>(dims_.inequalities);
    if (!face_row) {
      out.ids[out.count++] = id;
    }
  }
}

// Proximal point iteration for min c^T x (see the header). On success leaves c* in the report
// and the last step's active set in primary_set_.
bool LexicographicSolver::run_primary(LexicographicReport& rep, const Vector& c, bool warm) {
  const double c_norm = qp_.inverse_hessian_norm(c);  // |c|_{H^-1} > 0 (c != 0)
  double t = (1.0 + qp_.inverse_hessian_norm(aug_.g)) / c_norm;
  // Any centre works; a warm start begins at the previous LP solution, typically next to the
  // new optimal face, so that the first step lands on it and the second confirms it.
  if (warm) {
    center_ = lp_x_;
  } else {
    center_.setZero();
  }
  std::size_t start_count = warm ? primary_set_.count : 0;
  const Matrix& H = qp_.hessian();
  bool free_step = false;
  for (int k = 0; k < settings_.max_proximal_steps; ++k) {
    std::copy_n(primary_set_.ids.begin(), start_count, warm_.begin());
    aug_.g.noalias() = -H * center_;
    aug_.g += t * c;
    rep.primary_last = qp_.solve(aug_, {warm_.data(), start_count});
    rep.qp_iterations += rep.primary_last.iterations;
    ++rep.proximal_steps;
    if (rep.primary_last.status != Status::kOptimal) {
      rep.status = rep.primary_last.status;  // infeasible, or the QP's iteration limit
      return false;
    }
    save_active_set(primary_set_);
    start_count = primary_set_.count;
    step_ = qp_.x() - center_;
    h_step_.noalias() = H * step_;
    const double step_h_norm = std::sqrt(std::max(0.0, step_.dot(h_step_)));
    rep.lp_certificate = step_h_norm / (t * c_norm);
    center_ = qp_.x();
    if (rep.lp_certificate <= settings_.lp_tol) {
      rep.primary_optimum = c.dot(center_);
      lp_x_ = center_;
      return true;
    }
    free_step = rep.lp_certificate >= 0.5;
    t *= settings_.step_growth;
  }
  rep.status = free_step ? Status::kUnbounded : Status::kMaxIterations;
  return false;
}

double LexicographicSolver::face_slack(const Vector& c, double optimum) const {
  const double scale =
      std::max({1.0, std::abs(optimum), c.cwiseAbs().maxCoeff() * center_.cwiseAbs().maxCoeff()});
  return settings_.face_tol * scale;
}

// Adds the face constraint c^T x <= c* + delta and solves the secondary objective,
// warm-started from the previous secondary (warm) or from the last proximal step.
// Puts the face constraint c^T x <= limit into the augmented problem (a tightened bound when
// c has one non-zero entry, else the extra row) and returns its id.
ConstraintId LexicographicSolver::set_face(const Problem& p, const Vector& c, double limit) {
  const Index mi = dims_.inequalities;
  const Index j = single_nonzero(c);
  if (j < 0) {
    aug_.A.row(mi) = c.transpose();
    aug_.upper[mi] = limit;
    return {ConstraintKind::kUpper, static_cast<std::int32_t>(mi)};
  }
  const bool has_bounds = p.x_lower.size() == dims_.variables;
  const double bound = limit / c[j];
  if (c[j] > 0) {
    aug_.x_upper[j] = std::min(has_bounds ? p.x_upper[j] : kInf, bound);
    return {ConstraintKind::kBoundUpper, static_cast<std::int32_t>(j)};
  }
  aug_.x_lower[j] = std::max(has_bounds ? p.x_lower[j] : -kInf, bound);
  return {ConstraintKind::kBoundLower, static_cast<std::int32_t>(j)};
}

// Adds the face constraint c^T x <= c* + delta and solves the secondary objective,
// warm-started from the previous secondary (warm) or from the last proximal step. c* carries
// the rounding of the proximal iteration and of the QP tolerances: should the face come out
// empty, delta grows by 1000 (up to three times) and the secondary is solved again.
void LexicographicSolver::run_secondary(LexicographicReport& rep, const Problem& p, const Vector& c,
                                        bool warm, bool with_face) {
  const Index mi = dims_.inequalities;
  const Index j = single_nonzero(c);
  const ActiveSetBuffer& start = warm || !with_face ? secondary_set_ : primary_set_;
  const std::size_t start_count = warm || with_face ? start.count : 0;
  aug_.g = p.g;
  double slack = with_face ? face_slack(c, rep.primary_optimum) : 0.0;
  for (int attempt = 0;; ++attempt) {
    std::copy_n(start.ids.begin(), start_count, warm_.begin());
    std::size_t warm_count = start_count;
    if (with_face) {
      warm_[warm_count++] = set_face(p, c, rep.primary_optimum + slack);
    }
    rep.secondary = qp_.solve(aug_, {warm_.data(), warm_count});
    rep.qp_iterations += rep.secondary.iterations;
    if (!with_face || rep.secondary.status != Status::kInfeasible || attempt == 3) {
      break;
    }
    slack *= 1000.0;
  }
  rep.face_slack = slack;
  rep.status = rep.secondary.status;
  rep.primary_value = c.dot(qp_.x());
  if (with_face) {
    rep.face_multiplier =
        j >= 0 ? std::abs(qp_.y_bound()[j]) / std::abs(c[j]) : std::abs(qp_.y_ineq()[mi]);
  }
  save_active_set(secondary_set_);
}

LexicographicReport LexicographicSolver::run(const Problem& p, const Vector& c, bool warm) {
  validate(p, c);
  copy_problem(p);
  aug_.g = p.g;
  LexicographicReport rep;
  const bool has_primary = c.cwiseAbs().maxCoeff() > 0.0;
  if (has_primary && !run_primary(rep, c, warm)) {
    report_ = rep;
    return rep;
  }
  run_secondary(rep, p, c, warm, has_primary);
  has_previous_ = true;
  report_ = rep;
  return rep;
}

LexicographicReport LexicographicSolver::solve(const Problem& p, const Vector& c) {
  return run(p, c, false);
}

LexicographicReport LexicographicSolver::solve_warm(const Problem& p, const Vector& c) {
  return run(p, c, has_previous_);
}

}  // namespace plantar::qp
