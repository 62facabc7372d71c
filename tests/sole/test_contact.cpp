// Frictional contact: Gauss-Seidel + Alart-Curnier against independent direct solves (mu = 0
// bilateral in the normal, full stick bilateral in all directions, frictionless partial contact
// by an active-set LCP), the laws per contact, all-slip limit, warm start, covariance, errors.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Cholesky>

#include "plantar/common/rotations.hpp"
#include "plantar/sole/contact.hpp"
#include "plantar/sole/errors.hpp"
#include "sole_test_util.hpp"

namespace {

using namespace plantar::sole;
using plantar::sole::test::foam_sole;
using plantar::sole::test::pvc_sole;

Eigen::Matrix3d rpy(double roll, double pitch, double yaw) {
  return plantar::rotation_from_rpy(plantar::RollPitchYaw<double>{roll, pitch, yaw});
}

// References under the free (undeformed) nodes of `reference_pose`, shifted by `shift`.
ContactProblem problem(const ContactSolver& solver, const ContactPose& pose, double mu,
                       const ContactPose& reference_pose, const Eigen::Vector2d& shift) {
  ContactProblem p;
  p.pose = pose;
  p.friction_coefficient = mu;
  for (const auto& x : solver.free_positions()) {
    p.reference_m.emplace_back((reference_pose.origin_m + reference_pose.rotation * x).head<2>() +
                               shift);
  }
  return p;
}

ContactProblem pressed(const ContactSolver& solver, double depth_m, double mu,
                       const Eigen::Matrix3d& r = Eigen::Matrix3d::Identity(),
                       const Eigen::Vector2d& shift = Eigen::Vector2d::Zero()) {
  const ContactPose pose{Eigen::Vector3d(0, 0, -depth_m), r};
  return problem(solver, pose, mu, pose, -shift);
}

// W = H C_S H^T and delta_free, formed explicitly (the solver never forms W).
struct Dense {
  Eigen::MatrixXd w;
  Eigen::VectorXd free_delta;
};

Dense dense(const CondensedSole& sole, const ContactSolver& solver, const ContactProblem& p) {
  const auto n = sole.compliance().rows();
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, n);
  Dense d{Eigen::MatrixXd(), Eigen::VectorXd(n)};
  for (Eigen::Index a = 0; a < n / 3; ++a) {
    h.block<3, 3>(3 * a, 3 * a) = p.pose.rotation;
    const Eigen::Vector3d q(p.reference_m[a].x(), p.reference_m[a].y(), 0);
    d.free_delta.segment<3>(3 * a) =
        p.pose.origin_m + p.pose.rotation * solver.free_positions()[a] - q;
  }
  d.w = h * sole.compliance() * h.transpose();
  return d;
}

std::vector<int> normal_dofs(Eigen::Index contacts) {
  std::vector<int> out;
  out.reserve(static_cast<std::size_t>(contacts));
  for (int a = 0; a < contacts; ++a) {
    out.push_back(3 * a + 2);
  }
  return out;
}

TEST(Contact, FrictionlessFlatPressMatchesBilateralNormalSolve) {
  for (const CondensedSole* sole : {&foam_sole(), &pvc_sole()}) {
    const ContactSolver solver(*sole);
    const double depth = sole == &foam_sole() ? 1.2e-3 : 1e-4;
    const double tilt = depth;  // rad: height differences ~ 0.1 depth, all nodes touch
    const ContactProblem p = pressed(solver, depth, 0.0, rpy(tilt, -2 * tilt, 0.3));
    const Dense d = dense(*sole, solver, p);
    const auto nd = normal_dofs(static_cast<Eigen::Index>(solver.contact_count()));
    const Eigen::MatrixXd w_nn = d.w(nd, nd);
    const Eigen::VectorXd q_n = d.free_delta(nd);
    const Eigen::VectorXd fn = w_nn.ldlt().solve(-q_n);
    ASSERT_GT(fn.minCoeff(), 0) << "every node pushes: the bilateral solve is the answer";
    const ContactSolution s = solver.solve(p, {}, 1e-12);
    Eigen::VectorXd expected = Eigen::VectorXd::Zero(s.force_N.size());
    expected(nd) = fn;
    EXPECT_LT((s.force_N - expected).norm(), 1e-9 * expected.norm());
    const ContactSolution loose = solver.solve(p);  // the default 1e-8
    EXPECT_LE(loose.residual, 1e-8);
    EXPECT_LT((loose.force_N - expected).norm(), 1e-6 * expected.norm());
    for (Eigen::Index i = 2; i < s.delta_m.size(); i += 3) {
      EXPECT_NEAR(s.delta_m(i), 0, 1e-11 * depth);
    }
  }
}

TEST(Contact, FullStickMatchesBilateralSolveInAllDirections) {
  for (const CondensedSole* sole : {&foam_sole(), &pvc_sole()}) {
    const ContactSolver solver(*sole);
    const double depth = sole == &foam_sole() ? 1.2e-3 : 1e-4;
    const double tilt = depth;
    const ContactProblem p = pressed(solver, depth, 100.0, rpy(tilt, 2 * tilt, -0.2),
                                     Eigen::Vector2d(0.1, -0.05) * depth);
    const Dense d = dense(*sole, solver, p);
    const Eigen::VectorXd expected = d.w.ldlt().solve(-d.free_delta);
    for (Eigen::Index i = 0; i < expected.size(); i += 3) {
      ASSERT_GT(expected(i + 2), 0);
      ASSERT_LT(expected.segment<2>(i).norm(), 100.0 * expected(i + 2)) << "inside the cone";
    }
    const ContactSolution s = solver.solve(p, {}, 1e-12);
    EXPECT_LT((s.force_N - expected).norm(), 1e-9 * expected.norm());
    for (const auto state : s.state) {
      EXPECT_EQ(state, ContactState::kStick);
    }
    EXPECT_LT(s.delta_m.cwiseAbs().maxCoeff(), 1e-11 * depth);
  }
}

// Frictionless contact of a tilted sole: a linear complementarity problem on W_nn, solved here
// by an active-set iteration (add penetrating nodes, drop pulling ones, bilateral solve).
Eigen::VectorXd active_set_lcp(const Eigen::MatrixXd& w, const Eigen::VectorXd& q) {
  const auto n = q.size();
  std::vector<bool> active(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    active[i] = q(i) < 0;
  }
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
  for (int iteration = 0; iteration < 200; ++iteration) {
    std::vector<int> idx;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (active[i]) {
        idx.push_back(static_cast<int>(i));
      }
    }
    f.setZero();
    const Eigen::MatrixXd w_a = w(idx, idx);
    const Eigen::VectorXd q_a = q(idx);
    const Eigen::VectorXd f_a = w_a.ldlt().solve(-q_a);
    f(idx) = f_a;
    const Eigen::VectorXd gap = q + w * f;
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const bool want = active[i] ? f(i) >= 0 : gap(i) < -1e-15;
      changed = changed || want != active[i];
      active[i] = want;
    }
    if (!changed) {
      return f;
    }
  }
  ADD_FAILURE() << "active-set LCP did not settle";
  return f;
}

TEST(Contact, FrictionlessTiltedSoleMatchesActiveSetLcp) {
  const ContactSolver solver(foam_sole());
  const ContactProblem p = pressed(solver, 1e-3, 0.0, rpy(0.004, -0.015, 0.1));
  const Dense d = dense(foam_sole(), solver, p);
  const auto nd = normal_dofs(static_cast<Eigen::Index>(solver.contact_count()));
  const Eigen::VectorXd fn = active_set_lcp(d.w(nd, nd), d.free_delta(nd).eval());
  const ContactSolution s = solver.solve(p, {}, 1e-12);
  int open = 0;
  for (std::size_t a = 0; a < solver.contact_count(); ++a) {
    EXPECT_NEAR(s.force_N(3 * a + 2), fn(a), 1e-9 * fn.norm());
    EXPECT_EQ(s.state[a] == ContactState::kOpen, fn(a) == 0) << a;
    open += s.state[a] == ContactState::kOpen ? 1 : 0;
  }
  EXPECT_GT(open, 10) << "the toe lifts off";
  EXPECT_LT(open, 90) << "the heel is pressed";
}

// Signorini and Coulomb checked one contact at a time on a problem with all three states.
TEST(Contact, LawsHoldAtEveryContact) {
  const ContactSolver solver(foam_sole());
  const double mu = 0.5;
  const ContactPose pose{Eigen::Vector3d(0.0, 0.0, -1e-3), rpy(0.0, -0.02, 0.0)};
  const ContactPose before{Eigen::Vector3d(-1.5e-4, 0.0, -1e-3), rpy(0.0, -0.02, 0.0)};
  const ContactProblem p = problem(solver, pose, mu, before, Eigen::Vector2d::Zero());
  const ContactSolution s = solver.solve(p, {}, 1e-12);
  EXPECT_LE(solver.residual(p, s.force_N), 1e-12);
  std::array<int, 3> count{};
  const double f_scale = s.force_N.cwiseAbs().maxCoeff();
  for (std::size_t a = 0; a < solver.contact_count(); ++a) {
    const auto i = 3 * static_cast<Eigen::Index>(a);
    const Eigen::Vector3d f = s.force_N.segment<3>(i);
    const Eigen::Vector3d delta = s.delta_m.segment<3>(i);
    ++count[static_cast<int>(s.state[a])];
    EXPECT_GE(f.z(), 0);
    EXPECT_GE(delta.z(), -1e-14);
    EXPECT_LE(f.head<2>().norm(), mu * f.z() * (1 + 1e-9) + 1e-12 * f_scale);
    if (s.state[a] == ContactState::kOpen) {
      EXPECT_EQ(f.norm(), 0.0);
      EXPECT_GT(delta.z(), 0.0);
    } else {
      EXPECT_NEAR(delta.z(), 0.0, 1e-14);
    }
    if (s.state[a] == ContactState::kStick) {
      EXPECT_LT(delta.head<2>().norm(), 1e-13);  // m, with |delta_free| ~ 1e-3
    }
    if (s.state[a] == ContactState::kSlip) {
      const Eigen::Vector2d t = delta.head<2>();
      EXPECT_GT(t.norm(), 0.0);
      // F_t = -mu F_n t / |t|
      EXPECT_LT((f.head<2>() + mu * f.z() * t / t.norm()).norm(), 1e-8 * f.z() + 1e-12 * f_scale);
    }
  }
  EXPECT_GT(count[0], 0) << "open";
  EXPECT_GT(count[1], 0) << "stick";
  EXPECT_GT(count[2], 0) << "slip";
}

// A foot dragged far from its reference points slides everywhere: each contact sits on the edge
// of its cone, against its own slip; the slip is the drag plus the elastic displacement
// (~0.1 mm), so with a 1 m drag every force points along -x to ~1e-4.
TEST(Contact, LargeDragMakesEveryContactSlipAtTheConeEdge) {
  const ContactSolver solver(foam_sole());
  const double mu = 0.3;
  const ContactSolution s = solver.solve(
      pressed(solver, 1e-3, mu, Eigen::Matrix3d::Identity(), Eigen::Vector2d(1.0, 0)), {}, 1e-12);
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (std::size_t a = 0; a < solver.contact_count(); ++a) {
    EXPECT_EQ(s.state[a], ContactState::kSlip);
    const auto i = 3 * static_cast<Eigen::Index>(a);
    const Eigen::Vector3d f = s.force_N.segment<3>(i);
    const Eigen::Vector2d slip = s.delta_m.segment<2>(i);
    EXPECT_LT((f.head<2>() + mu * f.z() * slip.normalized()).norm(), 1e-9 * f.z());
    EXPECT_NEAR(f.x(), -mu * f.z(), 1e-4 * f.z()) << "opposes the +x drag";
    total += f;
  }
  EXPECT_NEAR(-total.x(), mu * total.z(), 1e-4 * total.z());
}

TEST(Contact, WarmStartFromTheSolutionNeedsNoWorkAndHelpsNearby) {
  const ContactSolver gauss_seidel(foam_sole(), ContactOptions{1e-8, 5000, 50, 0});
  const ContactSolver solver(foam_sole());
  ContactProblem p = pressed(solver, 1.2e-3, 0.8, rpy(0.0, -0.005, 0.0), Eigen::Vector2d(1e-4, 0));
  const ContactSolution cold = gauss_seidel.solve(p);
  EXPECT_GT(cold.sweeps, 0);
  EXPECT_EQ(gauss_seidel.solve(p, cold.force_N).sweeps, 0);
  const ContactSolution again = solver.solve(p, cold.force_N);
  EXPECT_EQ(again.sweeps + again.active_set_solves, 0);
  p.pose.origin_m += Eigen::Vector3d(2e-6, 0, -1e-5);
  const ContactSolution warm = gauss_seidel.solve(p, cold.force_N);
  const ContactSolution fresh = gauss_seidel.solve(p);
  EXPECT_LT(warm.sweeps, fresh.sweeps);
  EXPECT_LT((warm.force_N - fresh.force_N).norm(), 1e-6 * fresh.force_N.norm());
  const ContactSolution direct = solver.solve(p, cold.force_N);
  EXPECT_TRUE(direct.direct);
  EXPECT_EQ(direct.active_set_solves, 1) << "same states: one linear solve";
  EXPECT_LT((direct.force_N - fresh.force_N).norm(), 1e-6 * fresh.force_N.norm());
}

// Stage 1 (active set) and stage 2 (Gauss-Seidel alone) reach the same forces, with and
// without sliding contacts.
TEST(Contact, ActiveSetAndGaussSeidelAgree) {
  const ContactSolver gauss_seidel(foam_sole(), ContactOptions{1e-8, 5000, 50, 0});
  const ContactSolver solver(foam_sole());
  int direct = 0, fallback = 0;
  for (const double mu : {0.2, 0.8, 5.0}) {
    for (const double pitch : {0.0, -0.012, 0.02}) {
      const ContactPose pose{Eigen::Vector3d(0, 0, -1e-3), rpy(0.003, pitch, 0.1)};
      const ContactPose before{Eigen::Vector3d(-1e-4, 5e-5, -1e-3), rpy(0.003, pitch, 0.1)};
      const ContactProblem p = problem(solver, pose, mu, before, Eigen::Vector2d::Zero());
      const ContactSolution a = solver.solve(p, {}, 1e-12);
      const ContactSolution b = gauss_seidel.solve(p, {}, 1e-12);
      EXPECT_LT((a.force_N - b.force_N).norm(), 1e-9 * b.force_N.norm()) << mu << " " << pitch;
      EXPECT_EQ(a.state, b.state);
      (a.direct ? direct : fallback) += 1;
    }
  }
  EXPECT_GT(direct, 0);
  EXPECT_GT(fallback, 0);
}

TEST(Contact, ForcesTurnWithTheFoot) {
  const ContactSolver solver(foam_sole());
  const ContactProblem a =
      pressed(solver, 1e-3, 0.5, rpy(0.0, -0.01, 0.0), Eigen::Vector2d(2e-4, 1e-4));
  const Eigen::Matrix3d yaw = rpy(0.0, 0.0, 0.7);
  ContactProblem b = a;
  b.pose.origin_m = yaw * a.pose.origin_m;
  b.pose.rotation = yaw * a.pose.rotation;
  for (auto& q : b.reference_m) {
    q = yaw.topLeftCorner<2, 2>() * q;
  }
  const ContactSolution sa = solver.solve(a, {}, 1e-12);
  const ContactSolution sb = solver.solve(b, {}, 1e-12);
  for (std::size_t k = 0; k < solver.contact_count(); ++k) {
    EXPECT_LT((sb.force_N.segment<3>(3 * k) - yaw * sa.force_N.segment<3>(3 * k)).norm(),
              1e-9 * sa.force_N.norm());
    EXPECT_EQ(sa.state[k], sb.state[k]);
  }
}

TEST(Contact, NoTouchNoForce) {
  const ContactSolver solver(foam_sole());
  const ContactSolution s = solver.solve(pressed(solver, -1e-3, 0.5));
  EXPECT_EQ(s.force_N.norm(), 0.0);
  EXPECT_EQ(s.sweeps, 0);
  for (const auto state : s.state) {
    EXPECT_EQ(state, ContactState::kOpen);
  }
}

TEST(Contact, BadInputIsAContactError) {
  const ContactSolver solver(foam_sole());
  ContactProblem p = pressed(solver, 1e-3, 0.5);
  ContactProblem nan = p;
  nan.pose.origin_m.x() = std::nan("");
  EXPECT_THROW(solver.solve(nan), ContactError);
  ContactProblem negative = p;
  negative.friction_coefficient = -0.1;
  EXPECT_THROW(solver.solve(negative), ContactError);
  ContactProblem few = p;
  few.reference_m.pop_back();
  EXPECT_THROW(solver.solve(few), ContactError);
  ContactProblem skew = p;
  skew.pose.rotation(0, 1) = 0.1;
  EXPECT_THROW(solver.solve(skew), ContactError);
  EXPECT_THROW(solver.solve(p, Eigen::VectorXd::Zero(5)), ContactError);
  const ContactSolver one_sweep(foam_sole(), ContactOptions{1e-8, 1, 50});
  try {
    one_sweep.solve(p);
    ADD_FAILURE() << "one sweep cannot reach 1e-8";
  } catch (const ContactError& e) {
    EXPECT_NE(std::string(e.what()).find("no convergence"), std::string::npos) << e.what();
  }
}

}  // namespace
