// The Goldfarb-Idnani solver against an independent method (the dense interior point of
// qp_reference_ipm.hpp) over MPC-shaped and degenerate problem classes: nearly parallel,
// duplicate and redundant rows, ill-conditioned H, tiny and huge row scales. Every problem is
// feasible by construction (a known x satisfies it), so "infeasible" is always wrong; the
// answer must satisfy KKT from the problem data and be no worse than the reference's feasible
// point. Infeasible problems must come with a Farkas certificate that checks from the data.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <sstream>
#include <string>

#include <plantar/qp/kkt.hpp>
#include <plantar/qp/solver.hpp>

#include "qp_reference_ipm.hpp"
#include "qp_test_problems.hpp"

namespace plantar::qp {
namespace {

using test::Rng;

// A side through x_feasible with some slack (none with probability 1/5).
double slack_of(Rng& rng) { return rng.chance(0.2) ? 0.0 : rng.uniform(0.0, 1.0); }

// Sides lower/upper for row r of p at x (one or both, random).
void set_sides(Rng& rng, Problem& p, Index r, const Vector& x) {
  const double ax = p.A.row(r).dot(x);
  const double norm = p.A.row(r).stableNorm();
  const int type = rng.integer(0, 2);
  p.lower[r] = type != 1 ? ax - norm * slack_of(rng) : -kInf;
  p.upper[r] = type != 0 ? ax + norm * slack_of(rng) : kInf;
}

// Condensed MPC of a 2-axis double integrator over N knots (the shape of the walking MPC):
// inputs are accelerations, rows are predicted positions and velocities with two-sided
// limits, bounds are input limits; H = Gamma^T Q Gamma + R.
test::RandomQp mpc_problem(Rng& rng) {
  const Index knots = rng.integer(5, 15);
  const Index n = 2 * knots;
  const double dt = 0.05;
  test::RandomQp q;
  q.problem = make_problem({n, 0, 4 * knots});
  Problem& p = q.problem;
  RowMatrix gamma = RowMatrix::Zero(4 * knots, n);  // rows: (pos_x, pos_y, vel_x, vel_y) per knot
  for (Index k = 0; k < knots; ++k) {
    for (Index j = 0; j <= k; ++j) {
      for (Index axis = 0; axis < 2; ++axis) {
        gamma(4 * k + axis, 2 * j + axis) = dt * dt * (static_cast<double>(k - j) + 0.5);
        gamma(4 * k + 2 + axis, 2 * j + axis) = dt;
      }
    }
  }
  const Matrix Q = Vector::Constant(4 * knots, rng.uniform(1.0, 1e3)).asDiagonal();
  q.H = gamma.transpose() * Q * gamma + 1e-3 * Matrix::Identity(n, n);
  const Vector reference = 2.0 * rng.normal_vector(4 * knots);
  p.g = -gamma.transpose() * Q * reference;
  q.x_feasible = rng.normal_vector(n);
  p.A = gamma;
  for (Index r = 0; r < p.A.rows(); ++r) set_sides(rng, p, r, q.x_feasible);
  for (Index k = 0; k < n; ++k) {
    p.x_lower[k] = q.x_feasible[k] - slack_of(rng);
    p.x_upper[k] = q.x_feasible[k] + slack_of(rng);
  }
  return q;
}

test::RandomQp base_problem(Rng& rng, double condition) {
  test::RandomQpShape shape = test::random_shape(rng, 4, 25, 10, 60, 0.3);
  shape.condition = condition;
  shape.bounds = rng.chance(0.5);
  shape.tight_probability = 0.2;
  return test::random_feasible_qp(rng, shape);
}

// Appends `extra` rows made by `make_row(rng, p)` with sides through x_feasible.
template <typename MakeRow>
void append_rows(Rng& rng, test::RandomQp& q, Index extra, MakeRow make_row) {
  Problem& p = q.problem;
  const Index m = p.A.rows();
  p.A.conservativeResize(m + extra, p.g.size());
  p.lower.conservativeResize(m + extra);
  p.upper.conservativeResize(m + extra);
  for (Index r = m; r < m + extra; ++r) {
    p.A.row(r) = make_row(m);
    set_sides(rng, p, r, q.x_feasible);
  }
}

test::RandomQp nearly_parallel(Rng& rng) {
  test::RandomQp q = base_problem(rng, 1e3);
  append_rows(rng, q, rng.integer(5, 30), [&](Index m) {
    const Index source = rng.integer(0, static_cast<int>(m) - 1);
    const double size = std::pow(10.0, rng.uniform(-12, -6));
    return Vector(q.problem.A.row(source).transpose() + size * rng.normal_vector(q.problem.g.size()));
  });
  return q;
}

test::RandomQp duplicate_and_redundant(Rng& rng) {
  test::RandomQp q = base_problem(rng, 1e3);
  append_rows(rng, q, rng.integer(5, 30), [&](Index m) {
    const Index a = rng.integer(0, static_cast<int>(m) - 1);
    const Index b = rng.integer(0, static_cast<int>(m) - 1);
    switch (rng.integer(0, 2)) {
      case 0:  // exact duplicate
        return Vector(q.problem.A.row(a).transpose());
      case 1:  // scaled copy, either sign
        return Vector(q.problem.A.row(a).transpose() * rng.uniform(-5.0, 5.0));
      default:  // a combination of two rows
        return Vector(q.problem.A.row(a).transpose() + rng.uniform(0.1, 2.0) *
                                                           q.problem.A.row(b).transpose());
    }
  });
  return q;
}

test::RandomQp ill_conditioned(Rng& rng) { return base_problem(rng, std::pow(10.0, rng.uniform(6, 9))); }

test::RandomQp row_scales(Rng& rng) {
  test::RandomQp q = base_problem(rng, 1e3);
  Problem& p = q.problem;
  for (Index r = 0; r < p.A.rows(); ++r) {
    const double s = std::pow(10.0, rng.chance(0.5) ? rng.uniform(-150, -20) : rng.uniform(20, 150));
    p.A.row(r) *= s;
    p.lower[r] *= s;
    p.upper[r] *= s;
  }
  return q;
}

struct ClassResult {
  int problems = 0;
  int compared_feasible = 0;  // reference point feasible to the solver's tolerance
  double worst_kkt = 0;       // max residual / scale
  int compared_converged = 0; // ... and converged to its tolerance
  double worst_gap = 0;       // |ours - reference| / max(1, |reference|) when converged
};

ClassResult run_class(const std::string& name, std::uint64_t seed, int trials,
                      const std::function<test::RandomQp(Rng&)>& make) {
  Rng rng(seed);
  ClassResult out;
  for (int trial = 0; trial < trials; ++trial) {
    SCOPED_TRACE(name + " trial " + std::to_string(trial));
    const test::RandomQp q = make(rng);
    Solver solver(q.problem.dimensions());
    solver.set_hessian(q.H);
    const SolveReport rep = solver.solve(q.problem);
    ++out.problems;
    EXPECT_EQ(rep.status, Status::kOptimal);
    if (rep.status != Status::kOptimal) continue;
    EXPECT_TRUE(solver.x().allFinite());
    const KktResiduals k = kkt_residuals(q.H, q.problem, solver.x(), solver.y_eq(),
                                         solver.y_ineq(), solver.y_bound());
    const double tol = solver.settings().kkt_tol;
    EXPECT_LE(k.stationarity, tol * k.scale);
    EXPECT_LE(k.dual, tol * k.scale);
    EXPECT_LE(k.complementarity, tol * k.scale);
    EXPECT_LE(rep.max_violation, rep.ignored_degenerate > 0
                                      ? solver.settings().degenerate_violation_tol
                                      : solver.settings().feasibility_tol);
    out.worst_kkt = std::max(
        out.worst_kkt, std::max({k.stationarity, k.dual, k.complementarity}) / k.scale);
    const test::IpmResult ref = test::reference_ipm(q.H, q.problem, 1e-11);
    if (test::max_normalised_violation(q.problem, ref.x) <= solver.settings().feasibility_tol) {
      ++out.compared_feasible;
      const double gap = (rep.objective - ref.objective) / std::max(1.0, std::abs(ref.objective));
      EXPECT_LE(gap, 1e-9);  // ours is optimal: no feasible point is better
      if (ref.converged) {
        ++out.compared_converged;
        EXPECT_LE(std::abs(gap), 1e-7);
        out.worst_gap = std::max(out.worst_gap, std::abs(gap));
      }
    }
  }
  std::ostringstream text;
  text << std::scientific << out.worst_kkt << " gap " << out.worst_gap << " compared "
       << out.compared_feasible << "/" << out.problems << " converged " << out.compared_converged;
  ::testing::Test::RecordProperty(name, text.str());
  std::printf("%-20s worst KKT %.2e, worst |objective gap| %.2e, reference feasible %d/%d, "
              "converged %d\n", name.c_str(), out.worst_kkt, out.worst_gap, out.compared_feasible,
              out.problems, out.compared_converged);
  return out;
}

TEST(QpAgainstInteriorPoint, MpcShaped) {
  const ClassResult r = run_class("mpc_shaped", 11, 80, mpc_problem);
  EXPECT_GE(r.compared_feasible, 60);  // the reference really was compared
}

TEST(QpAgainstInteriorPoint, NearlyParallelRows) {
  const ClassResult r = run_class("nearly_parallel", 12, 80, nearly_parallel);
  EXPECT_GE(r.compared_feasible, 40);
}

TEST(QpAgainstInteriorPoint, DuplicateAndRedundantRows) {
  const ClassResult r = run_class("duplicate_redundant", 13, 80, duplicate_and_redundant);
  EXPECT_GE(r.compared_feasible, 60);
}

TEST(QpAgainstInteriorPoint, IllConditionedHessian) {
  const ClassResult r = run_class("ill_conditioned", 14, 80, ill_conditioned);
  EXPECT_GE(r.compared_feasible, 40);
}

TEST(QpAgainstInteriorPoint, TinyAndHugeRowScales) {
  const ClassResult r = run_class("row_scales", 15, 80, row_scales);
  EXPECT_GE(r.compared_feasible, 60);
}

// ---- infeasible problems: the certificate -------------------------------------------------

// Unit normal and right-hand side of a constraint in the ">=" form of infeasible_set().
void unit_form(const Problem& p, ConstraintId id, Vector& normal, double& b) {
  const Index n = p.g.size();
  normal = Vector::Zero(n);
  switch (id.kind) {
    case ConstraintKind::kEquality: normal = p.A_eq.row(id.index).transpose(); b = p.b_eq[id.index]; break;
    case ConstraintKind::kLower: normal = p.A.row(id.index).transpose(); b = p.lower[id.index]; break;
    case ConstraintKind::kUpper: normal = -p.A.row(id.index).transpose(); b = -p.upper[id.index]; break;
    case ConstraintKind::kBoundLower: normal[id.index] = 1; b = p.x_lower[id.index]; break;
    case ConstraintKind::kBoundUpper: normal[id.index] = -1; b = -p.x_upper[id.index]; break;
  }
  const double norm = normal.stableNorm();
  if (norm > 0) {
    normal /= norm;
    b /= norm;
  }
}

TEST(QpInfeasible, FarkasCertificateChecksFromTheDataOnDegenerateProblems) {
  // k rows with a positive combination summing to 0 and a positive combination of sides, plus
  // nearly parallel and duplicated copies and random rows: no x satisfies them.
  Rng rng(99);
  double worst_combination = 0;
  for (int trial = 0; trial < 200; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Index n = rng.integer(2, 20);
    const Index k = rng.integer(2, 6);
    const Index copies = rng.integer(0, 6);
    const Index extra = rng.integer(0, 30);
    Problem p = make_problem({n, 0, k + copies + extra});
    p.g = rng.normal_vector(n);
    Vector lambda(k);
    Vector sum = Vector::Zero(n);
    for (Index i = 0; i < k; ++i) lambda[i] = rng.uniform(0.5, 2.0);
    for (Index i = 0; i + 1 < k; ++i) {
      p.A.row(i) = rng.normal_vector(n).transpose() * std::pow(10.0, rng.uniform(-3, 3));
      sum += lambda[i] * p.A.row(i).transpose();
    }
    p.A.row(k - 1) = -(sum / lambda[k - 1]).transpose();
    Vector b = rng.normal_vector(k);
    b[0] += (0.1 - lambda.dot(b)) / lambda[0];
    p.lower.head(k) = b;
    for (Index c = 0; c < copies; ++c) {
      const Index src = rng.integer(0, static_cast<int>(k) - 1);
      p.A.row(k + c) = p.A.row(src) + 1e-9 * rng.normal_vector(n).transpose();
      p.lower[k + c] = p.lower[src] - 1e-3;
    }
    p.A.bottomRows(extra) = rng.normal_matrix(extra, n);
    p.upper.tail(extra).setConstant(5.0);
    Solver solver(p.dimensions());
    solver.set_hessian(test::random_spd(rng, n, 100));
    const SolveReport rep = solver.solve(p);
    ASSERT_EQ(rep.status, Status::kInfeasible) << "max violation " << rep.max_violation;
    EXPECT_TRUE(solver.x().allFinite());
    const auto set = solver.infeasible_set();
    const auto w = solver.infeasible_weights();
    ASSERT_GE(set.size(), 1u);
    EXPECT_EQ(set[0], solver.report().blocking);
    Vector combination = Vector::Zero(n);
    double rhs = 0;
    double size = 0;
    for (std::size_t i = 0; i < set.size(); ++i) {
      Vector normal;
      double bi = 0;
      unit_form(p, set[i], normal, bi);
      if (set[i].kind != ConstraintKind::kEquality) {
        EXPECT_GE(w[i], 0.0);
      }
      combination += w[i] * normal;
      rhs += w[i] * bi;
      size += std::abs(w[i]);
    }
    // sum w n = 0 while sum w b > 0: 0 = sum w n^T x >= sum w b > 0 for any feasible x.
    EXPECT_LE(combination.norm(), 1e-8 * size);
    EXPECT_GT(rhs, 1e-8 * size);
    worst_combination = std::max(worst_combination, combination.norm() / size);
  }
  RecordProperty("worst_combination", std::to_string(worst_combination));
}

}  // namespace
}  // namespace plantar::qp
