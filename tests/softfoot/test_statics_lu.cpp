// StaticsLu (host/softfoot/statics.hpp): the zero-skipping LU agrees with Eigen's dense LU on the
// statics' sparsity pattern and on dense matrices, its transposed solve too, and Hager's condition
// estimate is within the usual factor of the exact 1-norm condition number.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/LU>

#include "plantar/softfoot/statics.hpp"

namespace {

using plantar::softfoot::StaticsLu;
using plantar::softfoot::StaticsMatrix;
using plantar::softfoot::StaticsVector;

StaticsMatrix random_matrix(std::mt19937_64& rng, double density) {
  std::uniform_real_distribution<double> value(-1.0, 1.0), keep(0.0, 1.0);
  StaticsMatrix a;
  for (int i = 0; i < a.rows(); ++i) {
    for (int j = 0; j < a.cols(); ++j) {
      a(i, j) = (i == j || keep(rng) < density) ? value(rng) : 0.0;
    }
  }
  return a;
}

double exact_rcond(const StaticsMatrix& a) {
  const StaticsMatrix inv = a.inverse();
  return 1.0 /
         (a.cwiseAbs().colwise().sum().maxCoeff() * inv.cwiseAbs().colwise().sum().maxCoeff());
}

TEST(StaticsLu, AgreesWithADenseLu) {
  std::mt19937_64 rng(3);
  for (const double density : {0.08, 0.3, 1.0}) {
    for (int trial = 0; trial < 20; ++trial) {
      const StaticsMatrix a = random_matrix(rng, density);
      const StaticsVector b = StaticsVector::Random();
      StaticsLu lu;
      ASSERT_TRUE(lu.factor(a));
      const Eigen::PartialPivLU<StaticsMatrix> ref(a);
      const double scale = ref.solve(b).norm();
      EXPECT_LT((lu.solve(b) - ref.solve(b)).norm(), 1e-9 * scale);
      EXPECT_LT((a.transpose() * lu.solve_transposed(b) - b).norm(), 1e-9 * b.norm() / lu.rcond());
      // Hager's estimate never exceeds the true ||A⁻¹||₁ and is rarely more than ~3x below it.
      const double exact = exact_rcond(a);
      EXPECT_GE(lu.rcond(), exact * (1 - 1e-9));
      EXPECT_LT(lu.rcond(), 10 * exact);
    }
  }
}

TEST(StaticsLu, SingularMatrixIsReported) {
  StaticsMatrix a = StaticsMatrix::Identity();
  a(7, 7) = 0.0;
  StaticsLu lu;
  EXPECT_FALSE(lu.factor(a));
  EXPECT_EQ(lu.rcond(), 0.0);
  // Nearly singular: factorisable, tiny rcond.
  a(7, 7) = 1e-14;
  EXPECT_TRUE(lu.factor(a));
  EXPECT_LT(lu.rcond(), 1e-13);
  a(7, 7) = std::nan("");
  EXPECT_FALSE(lu.factor(a));
}

}  // namespace
