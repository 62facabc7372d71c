// Contact-space bounds (seed 002 eq. 9-13) on the Panda: the velocity LP against vertex
// enumeration, every ray-shooting vertex reachable in the full (q_ddot, f, z_ddot) program of
// eq. 11, the inner polygon inside the true set and converging with more half-planes,
// singular and non-finite states reported.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/LU>

#include <plantar/mpc/contact_bounds.hpp>
#include <plantar/qp/lexicographic.hpp>
#include <plantar/qp/solver.hpp>

#include "impact_loop.hpp"
#include "test_rng.hpp"

namespace plantar::mpc {
namespace {

class ContactBoundsTest : public ::testing::Test {
 protected:
  sim::PandaParams params = sim::load_panda_params(sim::default_panda_config_path());
  sim::PandaDynamics model = params.dynamics();
  plantar::test::XorShift64Star rng{777};

  // Random states near the ready pose, moving.
  ArmState random_state() {
    sim::PandaVector q = sim::panda_ready_pose();
    sim::PandaVector qd;
    for (int i = 0; i < 7; ++i) {
      q(i) += rng.uniform(-0.3, 0.3);
      qd(i) = rng.uniform(-0.5, 0.5);
    }
    return test::arm_state(model, q, qd);
  }
};

// The full eq. 11 program over x = [q_ddot (7), f, z_ddot] (no null-space reduction).
qp::Problem full_polygon_program(const ArmState& s, const JointLimits<double, 7>& lim) {
  const Eigen::Vector3d n = s.normal.normalized();
  const Eigen::Vector3d t1 = n.unitOrthogonal();
  const Eigen::Vector3d t2 = n.cross(t1);
  const Eigen::Matrix<double, 1, 7> j1 = n.transpose() * s.J.topRows<3>();
  qp::Problem p = qp::make_problem({9, 6, 7});
  p.A_eq.block<1, 7>(0, 0) = t1.transpose() * s.J.topRows<3>();
  p.A_eq.block<1, 7>(1, 0) = t2.transpose() * s.J.topRows<3>();
  p.A_eq.block<3, 7>(2, 0) = s.J.bottomRows<3>();
  p.b_eq.head<2>() << -t1.dot(s.jdot_qdot.head<3>()), -t2.dot(s.jdot_qdot.head<3>());
  p.b_eq.segment<3>(2) = -s.jdot_qdot.tail<3>();
  p.A_eq.block<1, 7>(5, 0) = j1;  // J_1 q_ddot - z_ddot = -(J_dot q_dot)_1
  p.A_eq(5, 8) = -1.0;
  p.b_eq[5] = -n.dot(s.jdot_qdot.head<3>());
  p.A.block<7, 7>(0, 0) = s.M;  // |M q_ddot + h + J_1^T f| <= tau_max
  p.A.block<7, 1>(0, 7) = j1.transpose();
  p.lower = -lim.tau_max_Nm - s.h;
  p.upper = lim.tau_max_Nm - s.h;
  p.x_lower.head<7>() = -lim.qdd_max_rad_s2;
  p.x_upper.head<7>() = lim.qdd_max_rad_s2;
  p.x_lower[7] = 0.0;
  return p;
}

TEST_F(ContactBoundsTest, VelocityBoundMatchesVertexEnumerationOfTheNullSpaceLp) {
  ContactBoundsComputer computer(params.limits);
  for (int trial = 0; trial < 50; ++trial) {
    const ArmState s = random_state();
    const ContactBoundsResult& r = computer.compute(s);
    ASSERT_EQ(r.status, BoundsStatus::kOk) << trial;
    // Independent: null space by full-pivot LU of J_2..6, then every pair of the 14 lines.
    const Eigen::Vector3d n = s.normal.normalized();
    const Eigen::Vector3d t1 = n.unitOrthogonal();
    const Eigen::Vector3d t2 = n.cross(t1);
    Eigen::Matrix<double, 5, 7> rest;
    rest << t1.transpose() * s.J.topRows<3>(), t2.transpose() * s.J.topRows<3>(),
        s.J.bottomRows<3>();
    const Eigen::MatrixXd kernel = Eigen::FullPivLU<Eigen::MatrixXd>(rest).kernel();
    ASSERT_EQ(kernel.cols(), 2);
    const Eigen::RowVectorXd j1n = n.transpose() * s.J.topRows<3>() * kernel;
    double best = -1e300;
    for (int i = 0; i < 14; ++i) {
      for (int j = i + 1; j < 14; ++j) {
        Eigen::Matrix2d a;
        Eigen::Vector2d b;
        a.row(0) = kernel.row(i % 7);
        a.row(1) = kernel.row(j % 7);
        b << (i < 7 ? 1 : -1) * params.limits.qd_max_rad_s(i % 7),
            (j < 7 ? 1 : -1) * params.limits.qd_max_rad_s(j % 7);
        if (std::abs(a.determinant()) < 1e-12) continue;
        const Eigen::Vector2d alpha = a.inverse() * b;
        const Eigen::VectorXd qd = kernel * alpha;
        if ((qd.cwiseAbs() - params.limits.qd_max_rad_s).maxCoeff() > 1e-9) continue;
        best = std::max(best, j1n.dot(alpha));
      }
    }
    EXPECT_NEAR(r.bounds.zdot_max_mps, best, 1e-9) << trial;
    EXPECT_NEAR(r.bounds.zdot_min_mps, -best, 1e-9) << trial;
    EXPECT_GT(r.bounds.zdot_max_mps, 0.5);  // the Panda moves faster than 0.5 m/s down
  }
}

TEST_F(ContactBoundsTest, EveryVertexIsReachableInTheFullProgramAndInsideItsHalfPlanes) {
  ContactBoundsComputer computer(params.limits);
  for (int trial = 0; trial < 30; ++trial) {
    const ArmState s = random_state();
    const ContactBoundsResult& r = computer.compute(s);
    ASSERT_EQ(r.status, BoundsStatus::kOk) << trial;
    // Six half-planes, or fewer when the polygon has fewer edges (then it is exact).
    EXPECT_LE(r.bounds.P.rows(), 6);
    EXPECT_GE(r.bounds.P.rows(), 3);
    if (r.bounds.P.rows() < 6) {
      EXPECT_LE(r.outer_gap_area, 1e-8) << trial;
    }
    EXPECT_LE(r.lp_solves, 1 + 18);
    qp::Problem full = full_polygon_program(s, params.limits);
    for (int v = 0; v < r.vertices.rows(); ++v) {
      // Pin (f, z_ddot) to the vertex: the rest of eq. 11 must be feasible.
      qp::Problem pinned = full;
      for (int k : {7, 8}) {
        const double value = r.vertices(v, k == 8 ? 0 : 1);
        pinned.x_lower[k] = value - 1e-7;
        pinned.x_upper[k] = value + 1e-7;
      }
      const qp::Solution sol = qp::solve(Eigen::MatrixXd::Identity(9, 9), pinned);
      EXPECT_EQ(sol.report.status, qp::Status::kOptimal) << trial << " vertex " << v;
      const Eigen::Vector2d x = r.vertices.row(v).transpose();
      EXPECT_LE((r.bounds.P * x - r.bounds.p).maxCoeff(), 1e-9) << trial;
    }
  }
}

TEST_F(ContactBoundsTest, InnerPolygonLiesInsideTheTrueSetAndConvergesWithMoreHalfPlanes) {
  const ArmState s = random_state();
  qp::LexicographicSolver lp({9, 6, 7});
  lp.set_hessian(Eigen::MatrixXd::Identity(9, 9));
  const qp::Problem full = full_polygon_program(s, params.limits);
  double previous_gap = 1e300;
  for (const int planes : {6, 12, 24, 48}) {
    ContactBoundsSettings settings;
    settings.half_planes = planes;
    ContactBoundsComputer computer(params.limits, settings);
    const ContactBoundsResult& r = computer.compute(s);
    ASSERT_EQ(r.status, BoundsStatus::kOk);
    EXPECT_TRUE(r.outer_gap_area < previous_gap || r.outer_gap_area <= 1e-8) << planes;
    previous_gap = r.outer_gap_area;
    // Support function of the true set (full program) >= that of the inner polygon, for
    // random directions.
    for (int k = 0; k < 20; ++k) {
      const double angle = rng.uniform(0, 6.283185307179586);
      const Eigen::Vector2d d(std::cos(angle) / 10.0, std::sin(angle) / 100.0);
      Eigen::VectorXd c = Eigen::VectorXd::Zero(9);
      c[8] = -d.x();
      c[7] = -d.y();
      ASSERT_EQ(lp.solve(full, c).status, qp::Status::kOptimal);
      const double truth = d.x() * lp.x()[8] + d.y() * lp.x()[7];
      const double inner = (r.vertices * d).maxCoeff();
      EXPECT_LE(inner, truth + 1e-9);
      if (planes == 48) {
        EXPECT_GT(inner, truth - 0.01 * std::abs(truth) - 1e-3);
      }
    }
  }
}

TEST_F(ContactBoundsTest, SingularAndNonFiniteStatesAreReported) {
  ContactBoundsComputer computer(params.limits);
  ArmState s = random_state();
  ArmState singular = s;
  singular.J.row(4).setZero();  // no angular velocity about y: J_2..6 loses rank
  EXPECT_EQ(computer.compute(singular).status, BoundsStatus::kSingularJacobian);
  ArmState bad = s;
  bad.h(3) = std::nan("");
  EXPECT_EQ(computer.compute(bad).status, BoundsStatus::kNonFinite);
  EXPECT_EQ(computer.compute(s).status, BoundsStatus::kOk);
  EXPECT_TRUE(computer.result().bounds.P.allFinite());
}

TEST_F(ContactBoundsTest, EffectiveMassAtTheReadyPoseIsAFewKilograms) {
  ContactBoundsComputer computer(params.limits);
  const ContactBoundsResult& r =
      computer.compute(test::arm_state(model, sim::panda_ready_pose(), sim::PandaVector::Zero()));
  ASSERT_EQ(r.status, BoundsStatus::kOk);
  EXPECT_GT(r.effective_mass_kg, 1.0);
  EXPECT_LT(r.effective_mass_kg, 10.0);
}

}  // namespace
}  // namespace plantar::mpc
