// FEM: element stiffness, patch test, condensation (eq. 6) against independent solves, bonded
// compression bounds, volumetric locking of tet4 vs tet10 near nu = 0.5, material errors.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "plantar/sole/errors.hpp"
#include "plantar/sole/fem.hpp"
#include "plantar/sole/mesh.hpp"
#include "sole_test_util.hpp"
#include "test_rng.hpp"

namespace {

using namespace plantar::sole;
using plantar::sole::test::bonded_compression_stiffness;
using plantar::sole::test::boundary_nodes;
using plantar::sole::test::dof;
using plantar::sole::test::prescribe;

const IsotropicMaterial kFoam{0.24e6, 0.31};
const IsotropicMaterial kPvc{7e6, 0.48};
constexpr double kArea_m2 = 0.20 * 0.10;
constexpr double kThickness_m = 0.02;

// Box mesh with its interior nodes moved randomly by up to 20 % of the cell size: no element
// lines up with the axes, so the patch test is not passed by symmetry.
TetMesh distorted_box(int cx, int cy, int cz) {
  TetMesh m = make_box_mesh({0.2, 0.1, 0.02, cx, cy, cz});
  const auto boundary = boundary_nodes(m);
  plantar::test::XorShift64Star rng{7};
  const Eigen::Vector3d cell(0.2 / cx, 0.1 / cy, 0.02 / cz);
  for (std::size_t n = 0; n < m.nodes_m.size(); ++n) {
    if (!std::binary_search(boundary.begin(), boundary.end(), static_cast<int>(n))) {
      for (int c = 0; c < 3; ++c) {
        m.nodes_m[n](c) += 0.2 * cell(c) * rng.uniform(-1, 1);
      }
    }
  }
  validate(m);
  return m;
}

TEST(Element, RigidMotionsCostNoEnergyAndStiffnessIsSymmetricPsd) {
  for (const TetMesh& m : {distorted_box(3, 2, 2), to_quadratic(distorted_box(3, 2, 2))}) {
    const auto d = elasticity_matrix(kPvc);
    for (std::size_t e = 0; e < m.element_count(); e += 7) {
      const Eigen::MatrixXd k = element_stiffness(m, e, d);
      const int n = m.element_nodes();
      EXPECT_LT((k - k.transpose()).norm(), 1e-12 * k.norm());
      Eigen::MatrixXd rigid(3 * static_cast<Eigen::Index>(n), 6);
      for (int a = 0; a < n; ++a) {
        const Eigen::Vector3d x = m.nodes_m[m.element(e)[a]];
        const auto i = 3 * static_cast<Eigen::Index>(a);
        rigid.block<3, 3>(i, 0).setIdentity();
        for (int r = 0; r < 3; ++r) {
          rigid.block<3, 1>(i, 3 + r) = Eigen::Vector3d::Unit(r).cross(x);
        }
      }
      EXPECT_LT((k * rigid).norm(), 1e-12 * k.norm() * rigid.norm());
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(k);
      const auto& lambda = eig.eigenvalues();
      EXPECT_GT(lambda(0), -1e-10 * lambda.maxCoeff());
      EXPECT_GT(lambda(6), 1e-6 * lambda.maxCoeff()) << "exactly 6 zero-energy modes";
    }
  }
}

// Uniform uniaxial compression u = (nu e x, nu e y, -e z) imposed on the boundary of a
// distorted mesh: the interior must follow the linear field, the top must need exactly
// sigma_zz A = -E e A and the side faces nothing (linear fields are in the FE space).
TEST(PatchTest, UniformCompressionIsExactToRoundOff) {
  for (const bool quadratic : {false, true}) {
    const TetMesh m = quadratic ? to_quadratic(distorted_box(6, 3, 3)) : distorted_box(6, 3, 3);
    for (const auto& mat : {kFoam, kPvc}) {
      const double e = 0.01;
      const auto field = [&](const Eigen::Vector3d& p) {
        return Eigen::Vector3d(mat.poisson_ratio * e * p.x(), mat.poisson_ratio * e * p.y(),
                               -e * p.z());
      };
      const auto s = prescribe(assemble_stiffness(m, mat), m, boundary_nodes(m), field);
      double worst = 0;
      for (std::size_t n = 0; n < m.nodes_m.size(); ++n) {
        worst = std::max(worst, (s.displacement_m.segment<3>(dof(n)) - field(m.nodes_m[n])).norm());
      }
      EXPECT_LT(worst, 1e-13) << "max |u - u_exact| [m] with |u| ~ 2e-4";
      double top_force = 0, side_force = 0;
      for (std::size_t n = 0; n < m.nodes_m.size(); ++n) {
        const double z = m.nodes_m[n].z();
        if (std::abs(z - kThickness_m) < 1e-12) {
          top_force += s.reaction_N(dof(n, 2));
        }
        if (z > 1e-12 && z < kThickness_m - 1e-12) {
          side_force = std::max(side_force, s.reaction_N.segment<3>(dof(n)).norm());
        }
      }
      const double expected = -mat.young_modulus_Pa * e * kArea_m2;
      EXPECT_NEAR(top_force, expected, 1e-10 * std::abs(expected));
      EXPECT_LT(side_force, 1e-10 * std::abs(expected));
    }
  }
}

TEST(Condensation, SurfaceStiffnessColumnsMatchPrescribedSolves) {
  // K_S(:, j) = the forces at the contact dofs when contact dof j moves by 1 and the others
  // are held: a direct solve on the whole mesh, independent of the Schur-complement code.
  const TetMesh m = distorted_box(4, 2, 2);
  const CondensedSole sole = CondensedSole::compute(m, kFoam);
  const SparseMatrix k = assemble_stiffness(m, kFoam);
  std::vector<int> held = m.top_nodes;
  held.insert(held.end(), sole.contact_nodes().begin(), sole.contact_nodes().end());
  const Eigen::Index ns = sole.compliance().rows();
  for (Eigen::Index j = 0; j < ns; j += 5) {
    const int node = sole.contact_nodes()[static_cast<std::size_t>(j / 3)];
    const auto s = prescribe(k, m, held, [&](const Eigen::Vector3d& p) {
      return (p - m.nodes_m[node]).norm() < 1e-12 ? Eigen::Vector3d::Unit(j % 3).eval()
                                                  : Eigen::Vector3d::Zero().eval();
    });
    for (Eigen::Index i = 0; i < ns; ++i) {
      const int ni = sole.contact_nodes()[static_cast<std::size_t>(i / 3)];
      EXPECT_NEAR(sole.surface_stiffness()(i, j), s.reaction_N(dof(ni, static_cast<int>(i % 3))),
                  1e-9 * sole.surface_stiffness().diagonal().maxCoeff());
    }
  }
  const Eigen::MatrixXd identity = sole.compliance() * sole.surface_stiffness();
  EXPECT_LT((identity - Eigen::MatrixXd::Identity(ns, ns)).norm(), 1e-9);
}

TEST(Condensation, RecoveredFieldIsInEquilibrium) {
  // U_I = -K_II^-1 K_IS U_S: the whole field must need no force inside, the applied forces at
  // the contact nodes (plus their tied midpoints for tet10), and nothing on the free sides.
  for (const bool quadratic : {false, true}) {
    const TetMesh m = quadratic ? to_quadratic(distorted_box(4, 2, 2)) : distorted_box(4, 2, 2);
    const CondensedSole sole = CondensedSole::compute(m, kPvc);
    plantar::test::XorShift64Star rng{3};
    Eigen::VectorXd f(sole.compliance().rows());
    for (Eigen::Index i = 0; i < f.size(); ++i) {
      f(i) = rng.uniform(-10, 10);
    }
    const auto u = sole.displacements(f);
    Eigen::VectorXd flat(3 * static_cast<Eigen::Index>(u.size()));
    for (std::size_t n = 0; n < u.size(); ++n) {
      flat.segment<3>(dof(n)) = u[n];
    }
    const Eigen::VectorXd r = assemble_stiffness(m, kPvc) * flat;
    for (const int n : m.top_nodes) {
      EXPECT_EQ(u[n].norm(), 0.0);
    }
    std::vector<bool> loaded(m.nodes_m.size(), false);
    for (const int n : m.top_nodes) {
      loaded[n] = true;
    }
    for (const int n : m.bottom_nodes) {
      loaded[n] = true;
    }
    double inside = 0;
    for (std::size_t n = 0; n < m.nodes_m.size(); ++n) {
      if (!loaded[n]) {
        inside = std::max(inside, r.segment<3>(dof(n)).norm());
      }
    }
    EXPECT_LT(inside, 1e-8 * f.norm());
    Eigen::Vector3d applied = Eigen::Vector3d::Zero(), carried = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < sole.contact_count(); ++k) {
      applied += f.segment<3>(dof(k));
    }
    for (const int n : m.bottom_nodes) {
      carried += r.segment<3>(dof(n));
    }
    EXPECT_LT((applied - carried).norm(), 1e-9 * f.norm());
    if (!quadratic) {
      for (std::size_t k = 0; k < sole.contact_count(); ++k) {
        EXPECT_LT((r.segment<3>(dof(sole.contact_nodes()[k])) - f.segment<3>(dof(k))).norm(),
                  1e-9 * f.norm());
      }
    }
    for (const auto& mid : bottom_midpoints(m)) {
      EXPECT_LT((u[mid.node] - 0.5 * (u[mid.corners[0]] + u[mid.corners[1]])).norm(), 1e-18);
    }
  }
}

TEST(Condensation, CholmodAndEigenAgreeAndComplianceIsSpd) {
  const TetMesh m = make_box_mesh({});
  const CondensedSole a = CondensedSole::compute(m, kPvc, SparseSolverKind::kEigenSimplicial);
  ASSERT_EQ(a.contact_count(), 13u * 8u);
  const Eigen::MatrixXd& c = a.compliance();
  EXPECT_LT((c - c.transpose()).norm(), 1e-14 * c.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(c).eigenvalues()(0), 0.0);
  if (!cholmod_available()) {
    GTEST_SKIP() << "built without CHOLMOD";
  }
  const CondensedSole b = CondensedSole::compute(m, kPvc, SparseSolverKind::kCholmod);
  EXPECT_LT((a.compliance() - b.compliance()).norm(), 1e-10 * a.compliance().norm());
  EXPECT_EQ(a.key(), b.key());
}

// Bonded compression of the block (top glued, bottom on a rigid plate without slip) is bounded
// by the lubricated case E A / T (fewer constraints) and the confined case M A / T (the
// uniaxial-strain field is admissible); both are linear fields, exact in the FE space, so the
// bounds hold for every mesh. The condensed K_S must give the same force as the full solve.
TEST(BondedCompression, LiesBetweenLubricatedAndConfinedBounds) {
  const TetMesh lin = make_box_mesh({});
  for (const TetMesh& m : {lin, to_quadratic(lin)}) {
    for (const auto& mat : {kFoam, kPvc}) {
      const double k = bonded_compression_stiffness(m, mat);
      const double lubricated = mat.young_modulus_Pa * kArea_m2 / kThickness_m;
      const double confined = confined_modulus_Pa(mat) * kArea_m2 / kThickness_m;
      EXPECT_GT(k, lubricated);
      EXPECT_LT(k, confined);
      const CondensedSole sole = CondensedSole::compute(m, mat);
      Eigen::VectorXd lift = Eigen::VectorXd::Zero(sole.compliance().rows());
      for (Eigen::Index i = 2; i < lift.size(); i += 3) {
        lift(i) = 1.0;
      }
      EXPECT_NEAR(lift.dot(sole.surface_stiffness() * lift), k, 1e-8 * k);
    }
  }
}

// Quarter of the block (x, y >= 0, symmetry planes) with fine quadratic elements: the reference
// for the locking test (a different, much finer discretisation of the same problem).
double reference_bonded_stiffness(const IsotropicMaterial& mat, int cx, int cy, int cz) {
  TetMesh m = to_quadratic(make_box_mesh({0.1, 0.05, 0.02, cx, cy, cz}));
  for (auto& p : m.nodes_m) {
    p += Eigen::Vector3d(0.05, 0.025, 0);
  }
  const SparseMatrix k = assemble_stiffness(m, mat);
  std::vector<int> dofs;
  std::vector<double> values;
  for (std::size_t n = 0; n < m.nodes_m.size(); ++n) {
    const Eigen::Vector3d& p = m.nodes_m[n];
    const bool top = std::abs(p.z() - kThickness_m) < 1e-12, bottom = std::abs(p.z()) < 1e-12;
    for (int c = 0; c < 3; ++c) {
      const bool mirror =
          (c == 0 && std::abs(p.x()) < 1e-12) || (c == 1 && std::abs(p.y()) < 1e-12);
      if (top || bottom || mirror) {
        dofs.push_back(3 * static_cast<int>(n) + c);
        values.push_back(bottom && c == 2 ? 1e-4 : 0.0);
      }
    }
  }
  const auto s = solve_with_prescribed(
      k, dofs,
      Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size())));
  double force = 0;
  for (std::size_t n = 0; n < m.nodes_m.size(); ++n) {
    if (std::abs(m.nodes_m[n].z()) < 1e-12) {
      force += s.reaction_N(3 * static_cast<Eigen::Index>(n) + 2);
    }
  }
  return 4 * force / 1e-4;
}

// Displacement elements over-estimate the stiffness of this displacement-driven problem, so
// every reference is an upper bound of the exact value and "tet4 / reference" under-states the
// locking. (The bonded edges are singular: the converged value is approached slowly, as
// h^0.7: quarter tet10 at 8x4x3, 16x8x6, 24x12x9 cells give 3.976, 3.914, 3.889 E A / T at
// nu = 0.48, extrapolating to ~3.82.)
TEST(Locking, LinearTetsLockNearIncompressibilityQuadraticTetsDoNot) {
  const TetMesh lin = make_box_mesh({});
  const TetMesh quad = to_quadratic(lin);
  double previous_locking = 1.0;
  for (const double nu : {0.31, 0.48, 0.49}) {
    const IsotropicMaterial mat{7e6, nu};
    const double reference = reference_bonded_stiffness(mat, 16, 8, 6);
    EXPECT_LT(reference, reference_bonded_stiffness(mat, 8, 4, 3)) << "refining softens";
    const double tet4 = bonded_compression_stiffness(lin, mat) / reference;
    const double tet10 = bonded_compression_stiffness(quad, mat) / reference;
    const double locking = tet4 / tet10;  // same mesh, same nodes on the surfaces
    std::printf("nu %.2f: bonded stiffness / fine reference: tet4 %.3f, tet10 %.4f\n", nu, tet4,
                tet10);
    EXPECT_GT(locking, previous_locking) << "locking grows towards nu = 0.5";
    EXPECT_GT(tet10, 1.0) << "the coarser quadratic mesh is stiffer than the finer one";
    EXPECT_LT(tet10, 1.03) << "quadratic elements: close to the fine quadratic reference";
    if (nu >= 0.48) {
      EXPECT_GT(tet4, 1.15) << "linear tets lock";
      EXPECT_GT(tet4 - 1, 5 * (tet10 - 1));
    }
    previous_locking = locking;
  }
}

TEST(BadInput, MaterialAndMesh) {
  const TetMesh m = make_box_mesh({0.2, 0.1, 0.02, 4, 2, 2});
  for (const IsotropicMaterial bad :
       {IsotropicMaterial{7e6, 0.5}, IsotropicMaterial{7e6, 0.6}, IsotropicMaterial{0.0, 0.3},
        IsotropicMaterial{-1.0, 0.3}, IsotropicMaterial{std::nan(""), 0.3},
        IsotropicMaterial{7e6, -1.0}}) {
    EXPECT_THROW(CondensedSole::compute(m, bad), MaterialError);
  }
  TetMesh inverted = m;
  std::swap(inverted.connectivity[2], inverted.connectivity[3]);
  EXPECT_THROW(CondensedSole::compute(inverted, kFoam), MeshError);
  TetMesh one_glued_node = m;  // the sole can turn about that node: K_S singular
  one_glued_node.top_nodes = {one_glued_node.top_nodes.front()};
  EXPECT_THROW(CondensedSole::compute(one_glued_node, kFoam), FactorizationError);
}

}  // namespace
