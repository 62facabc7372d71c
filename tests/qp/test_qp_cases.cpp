// Regression cases from the independent oracle check (tests/qp/cases/README.md): problems on
// which the solver once answered wrongly (false infeasibility, KKT residuals of 1e-3 on nearly
// parallel rows, NaN from underflowing Givens rotations). Each is solved cold and from its
// recorded warm start; the answer must be optimal, satisfy KKT to the solver's tolerance
// (checked from the problem data by kkt_residuals) and match an interior-point reference.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <plantar/qp/kkt.hpp>
#include <plantar/qp/solver.hpp>

#include "qp_case_file.hpp"
#include "qp_reference_ipm.hpp"

namespace plantar::qp {
namespace {

std::string case_path(const std::string& name) {
  return std::string(PLANTAR_QP_CASES_DIR) + "/" + name + ".qp";
}

class QpCaseTest : public ::testing::TestWithParam<std::string> {};

void expect_solved(const test::QpCase& c, Solver& solver, const SolveReport& rep,
                   const char* start) {
  SCOPED_TRACE(c.name + std::string(" ") + start);
  ASSERT_EQ(rep.status, Status::kOptimal) << "blocking " << to_string(rep.blocking.kind) << ":"
                                          << rep.blocking.index;
  ASSERT_TRUE(solver.x().allFinite());
  const KktResiduals k = kkt_residuals(c.H, c.problem, solver.x(), solver.y_eq(),
                                       solver.y_ineq(), solver.y_bound());
  const double tol = solver.settings().kkt_tol;
  const double scale = k.scale;
  EXPECT_LE(k.stationarity, tol * scale);
  EXPECT_LE(k.dual, tol * scale);
  EXPECT_LE(k.complementarity, tol * scale);
  // Primal feasibility in units of x (rows normalised): rows of any scale are judged alike.
  EXPECT_LE(rep.max_violation, rep.ignored_degenerate > 0
                                      ? solver.settings().degenerate_violation_tol
                                      : solver.settings().feasibility_tol);
  // The interior-point reference: when its point is feasible to the solver's tolerance, ours
  // may not be worse; when it converged, the two optima agree.
  const test::IpmResult ref = test::reference_ipm(c.H, c.problem);
  const double slack = 1e-9 * std::max(1.0, std::abs(ref.objective));
  if (test::max_normalised_violation(c.problem, ref.x) <= solver.settings().feasibility_tol) {
    EXPECT_LE(rep.objective, ref.objective + slack);
  }
  if (ref.converged) {
    EXPECT_NEAR(rep.objective, ref.objective, slack);
  }
  // Where ours took barely violated dependent rows as satisfied, the reference's point (which
  // satisfies them no better) must have the same objective.
  const double ref_violation = test::max_normalised_violation(c.problem, ref.x);
  if (rep.ignored_degenerate > 0) {
    ASSERT_LE(ref_violation, solver.settings().degenerate_violation_tol);
    EXPECT_NEAR(rep.objective, ref.objective, 1e-9 * std::max(1.0, std::abs(ref.objective)));
  }
}

TEST_P(QpCaseTest, SolvedColdAndWarmToTheKktTolerance) {
  const test::QpCase c = test::read_qp_case(case_path(GetParam()));
  ASSERT_TRUE(c.expect_feasible);
  Solver solver(c.problem.dimensions());
  solver.set_hessian(c.H);
  expect_solved(c, solver, solver.solve(c.problem), "cold");
  if (!c.warm.empty()) {
    expect_solved(c, solver, solver.solve(c.problem, c.warm), "recorded warm start");
  }
  // Warm from its own optimal active set: the same optimum.
  const std::vector<ConstraintId> own(solver.active_set().begin(), solver.active_set().end());
  expect_solved(c, solver, solver.solve(c.problem, own), "own warm start");
}

INSTANTIATE_TEST_SUITE_P(OracleCases, QpCaseTest,
                         ::testing::Values("walk_10", "walk_27", "walk_36", "walk_54",
                                           "r21_parallel_50", "r21_parallel_117", "tiny_givens",
                                           "tiny_denormal_row"),
                         [](const auto& info) { return info.param; });

TEST(QpCaseFile, MalformedFilesAreRejectedWithTheFileAndKey) {
  try {
    test::read_qp_case(case_path("no_such_case"));
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_case.qp"), std::string::npos);
  }
}

}  // namespace
}  // namespace plantar::qp
