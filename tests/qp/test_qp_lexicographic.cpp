// Lexicographic QP: primary LP optimum against vertex enumeration, secondary on the optimal
// face against brute force, the exact-penalty property as a second method on larger
// problems, unbounded/infeasible primaries, warm start, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <plantar/qp/lexicographic.hpp>

#include "qp_test_problems.hpp"

namespace plantar::qp {
namespace {

using test::Rng;

// min c^T x over a bounded polyhedron by enumerating its vertices (n-subsets of the tight
// constraints, equalities always tight).
double brute_force_lp(const Problem& p, const Vector& c) {
  const test::OneSided cons = test::one_sided(p);
  const Index n = p.g.size();
  const Index me = p.A_eq.rows();
  const Index m = cons.rhs.size();
  const Index need = n - me;
  double best = kInf;
  std::vector<int> pick(static_cast<std::size_t>(m), 0);
  std::fill(pick.begin(), pick.begin() + need, 1);
  std::sort(pick.begin(), pick.end());
  do {
    Matrix a(n, n);
    Vector b(n);
    a.topRows(me) = p.A_eq;
    b.head(me) = p.b_eq;
    Index row = me;
    for (Index i = 0; i < m; ++i) {
      if (pick[static_cast<std::size_t>(i)]) {
        a.row(row) = cons.normals.col(i).transpose();
        b[row++] = cons.rhs[i];
      }
    }
    const Eigen::FullPivLU<Matrix> lu(a);
    if (lu.rank() < n) continue;
    const Vector v = lu.solve(b);
    if ((cons.normals.transpose() * v - cons.rhs).minCoeff() < -1e-9) continue;
    if (me > 0 && (p.A_eq * v - p.b_eq).cwiseAbs().maxCoeff() > 1e-9) continue;
    best = std::min(best, c.dot(v));
  } while (std::next_permutation(pick.begin(), pick.end()));
  return best;
}

// A boxed random problem (bounded LP) and a primary cost that is, with equal odds, random,
// along a row normal (optimal face = a facet) or along a coordinate (face = a bound).
struct LexCase {
  test::RandomQp qp;
  Vector c;
};

LexCase random_lex_case(Rng& rng, const test::RandomQpShape& shape) {
  LexCase out{test::random_feasible_qp(rng, shape), Vector()};
  Problem& p = out.qp.problem;
  const Index n = shape.n;
  p.x_lower = out.qp.x_feasible.array() - rng.uniform(0.5, 2.0);
  p.x_upper = out.qp.x_feasible.array() + rng.uniform(0.5, 2.0);
  switch (rng.integer(0, 2)) {
    case 0:
      out.c = rng.normal_vector(n);
      break;
    case 1:
      out.c = (rng.chance(0.5) ? 1.0 : -1.0) *
              p.A.row(rng.integer(0, static_cast<int>(shape.inequalities - 1))).transpose();
      break;
    default:
      out.c =
          (rng.chance(0.5) ? 1.0 : -1.0) * Vector::Unit(n, rng.integer(0, static_cast<int>(n - 1)));
      break;
  }
  return out;
}

LexicographicSolver lex_solver_for(const LexCase& lc) {
  LexicographicSolver solver(lc.qp.problem.dimensions());
  solver.set_hessian(lc.qp.H);
  return solver;
}

TEST(QpLexicographic, SmallProblemsAgreeWithVertexAndActiveSetEnumeration) {
  Rng rng(2024);
  double worst_primary = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const test::RandomQpShape shape = test::random_small_shape(rng, 3, 4, 50);
    const LexCase lc = random_lex_case(rng, shape);
    const Problem& p = lc.qp.problem;
    const double c_star = brute_force_lp(p, lc.c);
    ASSERT_TRUE(std::isfinite(c_star)) << trial;

    LexicographicSolver solver = lex_solver_for(lc);
    const LexicographicReport rep = solver.solve(p, lc.c);
    ASSERT_EQ(rep.status, Status::kOptimal) << trial;
    const double scale = 1 + std::abs(c_star);
    EXPECT_NEAR(rep.primary_optimum, c_star, 1e-8 * scale) << trial;
    EXPECT_NEAR(rep.primary_value, c_star, 1e-8 * scale) << trial;
    worst_primary = std::max(worst_primary, std::abs(rep.primary_optimum - c_star) / scale);

    // Secondary reference: the QP with c^T x <= c* appended, by brute force.
    Problem face = make_problem({shape.n, shape.equalities, shape.inequalities + 1});
    face.g = p.g;
    face.A_eq = p.A_eq;
    face.b_eq = p.b_eq;
    face.A.topRows(shape.inequalities) = p.A;
    face.lower.head(shape.inequalities) = p.lower;
    face.upper.head(shape.inequalities) = p.upper;
    face.A.row(shape.inequalities) = lc.c.transpose();
    face.upper[shape.inequalities] = c_star + 1e-12 * scale;
    face.x_lower = p.x_lower;
    face.x_upper = p.x_upper;
    const auto reference = test::brute_force_qp(lc.qp.H, face, 1e-9);
    ASSERT_TRUE(reference.has_value()) << trial;
    EXPECT_NEAR((solver.x() - *reference).norm(), 0, 1e-7 * (1 + reference->norm())) << trial;
  }
  EXPECT_LE(worst_primary, 1e-12);
}

// Exact penalty: with w at least the face multiplier, min w c^T x + 0.5 x^T H x + g^T x has
// the lexicographic solution itself, for every larger w too (a second method).
TEST(QpLexicographic, ExactPenaltyQpsGiveTheSameSolutionOnLargerProblems) {
  Rng rng(77);
  int proximal_steps = 0;
  for (int trial = 0; trial < 200; ++trial) {
    test::RandomQpShape shape = test::random_shape(rng, 5, 30, 10, 120, 0.2);
    const LexCase lc = random_lex_case(rng, shape);
    const Problem& p = lc.qp.problem;
    LexicographicSolver solver = lex_solver_for(lc);
    const LexicographicReport rep = solver.solve(p, lc.c);
    ASSERT_EQ(rep.status, Status::kOptimal) << trial;
    EXPECT_LE(rep.lp_certificate, 1e-10) << trial;
    proximal_steps += rep.proximal_steps;
    for (const double w : {2 * rep.face_multiplier + 1, 10 * (rep.face_multiplier + 1)}) {
      Problem weighted = p;
      weighted.g = p.g + w * lc.c;
      const Solution s = solve(lc.qp.H, weighted);
      ASSERT_EQ(s.report.status, Status::kOptimal) << trial;
      EXPECT_NEAR((s.x - solver.x()).norm(), 0, 1e-6 * (1 + s.x.norm())) << trial << " w " << w;
      EXPECT_LE(lc.c.dot(solver.x()), lc.c.dot(s.x) + 1e-8 * (1 + std::abs(lc.c.dot(s.x))));
    }
  }
  EXPECT_LE(proximal_steps, 200 * 6);  // a handful of proximal steps per solve
}

TEST(QpLexicographic, ZeroPrimaryCostIsThePlainQp) {
  Rng rng(5);
  const test::RandomQp q = test::random_feasible_qp(rng, 10, 40);
  LexicographicSolver lex(q.problem.dimensions());
  lex.set_hessian(q.H);
  const LexicographicReport rep = lex.solve(q.problem, Vector::Zero(10));
  ASSERT_EQ(rep.status, Status::kOptimal);
  EXPECT_EQ(rep.proximal_steps, 0);
  const Solution plain = solve(q.H, q.problem);
  EXPECT_NEAR((lex.x() - plain.x).norm(), 0, 1e-12 * (1 + plain.x.norm()));
}

TEST(QpLexicographic, SecondaryPicksTheClosestPointOfAnOptimalFacet) {
  // max x1 s.t. x1 <= 1, then min |x - (0, 3)|^2 on the face x1 = 1 with x2 <= 2: (1, 2).
  Problem p = make_problem({2, 0, 1});
  p.A << 0, 1;
  p.upper[0] = 2;
  p.x_upper[0] = 1;
  p.g << 0, -3;
  Vector c(2);
  c << -1, 0;
  LexicographicSolver lex({2, 0, 1});
  lex.set_hessian(Matrix::Identity(2, 2));
  const LexicographicReport rep = lex.solve(p, c);
  ASSERT_EQ(rep.status, Status::kOptimal);
  EXPECT_NEAR(rep.primary_optimum, -1, 1e-12);
  EXPECT_NEAR(lex.x()[0], 1, 1e-8);
  EXPECT_NEAR(lex.x()[1], 2, 1e-12);
  // Same with the face along a general row: max x1 + x2 s.t. x1 + x2 <= 1, min |x - (2, 0)|^2.
  Problem q = make_problem({2, 0, 1});
  q.A << 1, 1;
  q.upper[0] = 1;
  q.g << -2, 0;
  Vector d(2);
  d << -1, -1;
  const LexicographicReport rep2 = lex.solve(q, d);
  ASSERT_EQ(rep2.status, Status::kOptimal);
  EXPECT_NEAR(lex.x()[0], 1.5, 1e-8);
  EXPECT_NEAR(lex.x()[1], -0.5, 1e-8);
}

TEST(QpLexicographic, UnboundedAndInfeasiblePrimariesAreReported) {
  Problem p = make_problem({2, 0, 1});
  p.A << 0, 1;
  p.upper[0] = 1;
  p.x_lower.resize(0);
  p.x_upper.resize(0);
  LexicographicSolver lex({2, 0, 1});
  lex.set_hessian(Matrix::Identity(2, 2));
  EXPECT_EQ(lex.solve(p, Vector::Unit(2, 0)).status, Status::kUnbounded);
  p.lower[0] = 2;  // 2 <= x2 <= 1
  EXPECT_EQ(lex.solve(p, Vector::Unit(2, 0)).status, Status::kInfeasible);
}

TEST(QpLexicographic, WarmStartGivesTheSameSolutionWithFewerIterations) {
  Rng rng(31);
  int cold_iterations = 0;
  int warm_iterations = 0;
  int warm_steps = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const LexCase lc = random_lex_case(rng, test::random_shape(rng, 10, 30, 40, 150));
    // The warm solver solved the previous problem; the cold one sees only the new one.
    LexicographicSolver warm_solver = lex_solver_for(lc);
    ASSERT_EQ(warm_solver.solve(lc.qp.problem, lc.c).status, Status::kOptimal);
    Problem next = lc.qp.problem;
    next.g += 0.01 * rng.normal_vector(next.g.size());
    next.upper.array() += 0.001;
    LexicographicSolver cold_solver = lex_solver_for(lc);
    const LexicographicReport cold = cold_solver.solve(next, lc.c);
    ASSERT_EQ(cold.status, Status::kOptimal);
    const LexicographicReport warm = warm_solver.solve_warm(next, lc.c);
    ASSERT_EQ(warm.status, Status::kOptimal);
    EXPECT_NEAR((warm_solver.x() - cold_solver.x()).norm(), 0, 1e-7 * (1 + cold_solver.x().norm()))
        << trial;
    warm_steps += warm.proximal_steps;
    cold_iterations += cold.qp_iterations;
    warm_iterations += warm.qp_iterations;
  }
  EXPECT_LT(warm_iterations * 10, cold_iterations);
  EXPECT_LE(warm_steps, 50 * 3);  // the first step lands on the face, the second confirms
}

// Regression: an acceleration-force LP of the Panda (contact_bounds.cpp, eq. 11 in the null
// space; variables [a1, a2, f], f scaled 100x the others). The proximal steps' c* came out
// ~1e-12 below the true optimum, so the first face c^T x <= c* + delta was empty; the solver
// must widen delta and still return the optimum.
TEST(QpLexicographic, FaceEmptiedByRoundingIsWidenedNotReportedInfeasible) {
  const double rows[14][5] = {
      {0.079196640763729079, 0.66888496439858591, 0, -14.699999999558488, 14.700000000441511},
      {0.63760540111591057, -0.075493109568191941, 0, -7.3500952706945366, 7.3499047293054627},
      {-0.079278884907404645, -0.66957958821979358, 0, -9.80000000053791, 9.7999999994620914},
      {-0.11499681782873888, 0.013615736871650805, 0, -12.250152658128812, 12.249847341871188},
      {0.029180062548781915, 0.24645117346509141, 0, -14.70000000201421, 14.699999997985788},
      {0.75260221894322188, -0.089108846451900009, 0, -19.599942612565727, 19.600057387434276},
      {-0.020402422602472031, -0.17231632000414882, 0, -19.599999999076772, 19.600000000923231},
      {0.00037789759001261394, 0.08755652628498288, 0, -85.259997322052811, 85.260002677947199},
      {1.1098865253929948, -0.1332298318950334, 0.54999999960545209, -55.37891519497235,
       115.14108480502766},
      {-0.0068289317317492774, 0.044524850862788977, 1.0924415899602562e-11, -85.473143535907326,
       85.046856464092684},
      {-0.49538189489889217, 0.062029659649570829, -0.39583705110889361, -101.50820164673232,
       69.011798353267693},
      {-0.011807854618115647, 0.0024237580227650249, 3.0922983134494683e-15, -12.163023597117249,
       11.356976402882751},
      {-0.056971520311934642, 0.0067291347905889375, -0.087999999769618309, -13.453685885422777,
       10.066314114577223},
      {-2.383614789921995e-12, 2.8222227072688399e-13, -3.6382009146175998e-28, -11.76000000007086,
       11.759999999929139}};
  Problem p = make_problem({3, 0, 14});
  for (int r = 0; r < 14; ++r) {
    p.A.row(r) << rows[r][0], rows[r][1], rows[r][2];
    p.lower[r] = rows[r][3];
    p.upper[r] = rows[r][4];
  }
  p.x_lower[2] = 0.0;
  Vector c(3);
  c << -0.028576584625749833, 0.0033834958594184598, 0.0050000000000000044;
  // The QP's tolerances as they were when this case was found: since then a barely violated
  // dependent row is taken as satisfied (Settings::degenerate_violation_tol), which keeps this
  // face from coming out empty; the widening path is what this test exercises.
  LexicographicSettings found_with;
  found_with.qp.dependency_tol = 1e-10;
  found_with.qp.degenerate_violation_tol = 1e-300;
  LexicographicSolver lex({3, 0, 14}, found_with);
  lex.set_hessian(Eigen::Vector3d(1.0, 1.0, 0.01).asDiagonal().toDenseMatrix());
  // As ray shooting did: first the ray (0, 1) (maximum force), then this one, warm.
  ASSERT_EQ(lex.solve(p, Eigen::Vector3d(0, 0, -0.01)).status, Status::kOptimal);
  const LexicographicReport rep = lex.solve_warm(p, c);
  ASSERT_EQ(rep.status, Status::kOptimal);
  EXPECT_GE(rep.face_slack, 1e-9);  // widened at least once (from 1e-12)
  EXPECT_LE(rep.primary_value, rep.primary_optimum + rep.face_slack + 1e-12);
  // The second method: the exact-penalty QP with a large weight has the same primary value.
  Problem weighted = p;
  weighted.g = 1e4 * c;
  const Solution s = solve(Eigen::Vector3d(1.0, 1.0, 0.01).asDiagonal().toDenseMatrix(), weighted);
  ASSERT_EQ(s.report.status, Status::kOptimal);
  EXPECT_NEAR(c.dot(s.x), rep.primary_value, 1e-7);
}

TEST(QpLexicographic, BadCostIsATypedError) {
  LexicographicSolver lex({2, 0, 0});
  lex.set_hessian(Matrix::Identity(2, 2));
  const Problem p = make_problem({2, 0, 0});
  try {
    lex.solve(p, Vector::Zero(3));
    ADD_FAILURE() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.error(), InputError::kDimensionMismatch);
  }
  Vector c(2);
  c << 1, std::nan("");
  try {
    lex.solve(p, c);
    ADD_FAILURE() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.error(), InputError::kNonFinite);
  }
}

}  // namespace
}  // namespace plantar::qp
