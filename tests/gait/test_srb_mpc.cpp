// SRB MPC (seed 003 §4.2): the solution respects the friction pyramid, the F_z bounds and the
// ZMP-in-foot bound on every knot (checked on the solution), its prediction is the discrete
// model's, its objective is the cost of the simulated horizon, and failures fall back safely:
// infeasible (tilt bound) and non-finite input hold the last feasible forces, never NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "plantar/gait/controller.hpp"

namespace {

using namespace plantar::gait;
using plantar::LegSide;
using plantar::SrbState;

struct MpcSetup {
  RobotParams robot;
  GaitPlan plan{GaitParams{}, robot};
  ControllerParams params;
  WalkingController controller{plan, params};
};

// The robot exactly on its reference at t (feet where the plan puts them).
RobotMeasurement on_reference(const GaitPlan& plan, double t) {
  RobotMeasurement m;
  m.t_s = t;
  const ComReference r = plan.com(t);
  m.com_m = r.position_m;
  m.com_velocity_mps = r.velocity_mps;
  for (const LegSide side : {LegSide::kLeft, LegSide::kRight}) {
    const auto i = static_cast<std::size_t>(side);
    const Footstep* f = plan.stance(side, t);
    m.contact[i] = f != nullptr;
    if (f != nullptr) {
      m.foot_m[i] = {f->xy_m.x(), f->xy_m.y(), 0.0};
    }
  }
  return m;
}

SrbState<double> state_of(const RobotMeasurement& m, double g) {
  return srb_state(m.com_m, m.rotation, m.omega_world_rad_s, m.com_velocity_mps, g);
}

const std::array<Eigen::Vector3d, 2> kAxes{Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitY()};

void expect_constraints(const MpcSolution& sol, const std::vector<MpcKnot>& knots,
                        const MpcParams& p, const RobotParams& r) {
  ASSERT_EQ(sol.inputs.size(), knots.size());
  const double tol = 1e-6;
  for (std::size_t k = 0; k < knots.size(); ++k) {
    for (std::size_t s = 0; s < 2; ++s) {
      const auto u = sol.inputs[k].segment<4>(4 * static_cast<Eigen::Index>(s));
      if (!knots[k].feet[s].stance) {
        EXPECT_EQ(u.norm(), 0.0);
        continue;
      }
      EXPECT_GE(u(2), p.fz_min_N - tol);
      EXPECT_LE(u(2), p.fz_max_N + tol);
      EXPECT_LE(std::abs(u(0)), p.friction_coefficient * u(2) + tol);
      EXPECT_LE(std::abs(u(1)), p.friction_coefficient * u(2) + tol);
      const double zmp = -u(3) / u(2);  // ahead of the ankle
      EXPECT_GE(zmp, -r.foot_heel_m - tol);
      EXPECT_LE(zmp, r.foot_toe_m + tol);
    }
  }
}

}  // namespace

TEST(SrbMpc, WalkingSolutionRespectsContactConstraintsOnEveryKnot) {
  MpcSetup s;
  for (const double t : {0.3, 1.2, 1.45, 2.73, 6.9}) {
    const RobotMeasurement m = on_reference(s.plan, t);
    const auto knots = s.controller.mpc_knots(m, m.contact, kAxes);
    SrbMpc mpc(s.params.mpc, s.robot);
    const MpcSolution& sol = mpc.solve(state_of(m, s.robot.gravity_mps2), knots);
    ASSERT_EQ(sol.status, MpcStatus::kOptimal) << t;
    expect_constraints(sol, knots, s.params.mpc, s.robot);
  }
}

TEST(SrbMpc, TightFrictionStillRespected) {
  MpcSetup s;
  MpcParams p = s.params.mpc;
  p.friction_coefficient = 0.05;
  p.fz_max_N = 250;  // each foot may carry at most ~64 % of the weight
  const RobotMeasurement m = on_reference(s.plan, 0.6);
  RobotMeasurement pushed = m;
  pushed.com_velocity_mps.y() += 0.3;
  const auto knots = s.controller.mpc_knots(pushed, pushed.contact, kAxes);
  SrbMpc mpc(p, s.robot);
  const MpcSolution& sol = mpc.solve(state_of(pushed, s.robot.gravity_mps2), knots);
  ASSERT_EQ(sol.status, MpcStatus::kOptimal);
  expect_constraints(sol, knots, p, s.robot);
}

TEST(SrbMpc, PredictionAndObjectiveMatchTheDiscreteModel) {
  MpcSetup s;
  const RobotMeasurement m = on_reference(s.plan, 2.2);
  RobotMeasurement off = m;
  off.com_m.y() += 0.01;
  const auto knots = s.controller.mpc_knots(off, off.contact, kAxes);
  SrbMpc mpc(s.params.mpc, s.robot);
  const SrbState<double> x0 = state_of(off, s.robot.gravity_mps2);
  const MpcSolution& sol = mpc.solve(x0, knots);
  ASSERT_EQ(sol.status, MpcStatus::kOptimal);
  // Simulate the horizon with the solution's inputs, model rebuilt from srb_dynamics.hpp.
  const auto a_c = plantar::srb_continuous_a(x0(2));
  const auto inv_iw = plantar::srb_inverse_world_inertia(mpc.body(), x0(2));
  SrbState<double> x = x0;
  SrbState<double> q;
  q << s.params.mpc.state_weights, 0.0;
  double cost = 0, free_cost = 0;
  SrbState<double> xf = x0;
  for (std::size_t k = 0; k < knots.size(); ++k) {
    SrbState<double> dx = SrbState<double>::Zero();
    for (std::size_t f = 0; f < 2; ++f) {
      if (!knots[k].feet[f].stance) {
        continue;
      }
      const auto b = plantar::srb_discrete_b(
          a_c,
          plantar::srb_continuous_b(
              mpc.body(), inv_iw,
              Eigen::Vector3d(knots[k].feet[f].position_m - knots[k].com_for_lever_m),
              knots[k].feet[f].ankle_axis_world),
          knots[k].dt_s);
      const auto u = sol.inputs[k].segment<4>(4 * static_cast<Eigen::Index>(f));
      dx += b * u;
      cost += s.params.mpc.force_weight_per_N2 * u.head<3>().squaredNorm() +
              s.params.mpc.moment_weight_per_N2m2 * u(3) * u(3);
    }
    const auto a_d = plantar::srb_discrete_a(a_c, knots[k].dt_s);
    x = a_d * x + dx;
    xf = a_d * xf;
    EXPECT_LT((x - sol.predicted[k]).norm(), 1e-9 * (1 + x.norm()));
    const SrbState<double> e = x - knots[k].reference;
    const SrbState<double> ef = xf - knots[k].reference;
    cost += e.dot(q.cwiseProduct(e));
    free_cost += ef.dot(q.cwiseProduct(ef));
  }
  EXPECT_NEAR(sol.report.objective + free_cost, cost, 1e-6 * (1 + cost));
}

TEST(SrbMpc, InfeasibleHoldsLastFeasibleForcesWithStatus) {
  MpcSetup s;
  MpcParams p = s.params.mpc;
  p.tilt_limit_deg = 1.0;
  SrbMpc mpc(p, s.robot);
  const RobotMeasurement m = on_reference(s.plan, 0.5);
  const auto knots = s.controller.mpc_knots(m, m.contact, kAxes);
  const MpcSolution& good = mpc.solve(state_of(m, s.robot.gravity_mps2), knots);
  ASSERT_EQ(good.status, MpcStatus::kOptimal);
  const auto held = good.wrench;
  // Rolled 20 deg and rolling further at 20 rad/s: stopping within 1 deg after 50 ms needs
  // ~4000 N m, the feet give at most ~1000 N m (F_z <= 1000 N on 0.15 m, mu F_z on 0.9 m).
  SrbState<double> tilted = state_of(m, s.robot.gravity_mps2);
  tilted(0) = 20.0 * 3.14159265358979 / 180.0;
  tilted(6) = 20.0;
  const MpcSolution& bad = mpc.solve(tilted, knots);
  EXPECT_EQ(bad.status, MpcStatus::kInfeasible);
  EXPECT_TRUE(is_fallback(bad.status));
  for (std::size_t f = 0; f < 2; ++f) {
    EXPECT_EQ(bad.wrench[f].force_N, held[f].force_N);
    EXPECT_EQ(bad.wrench[f].ankle_moment_Nm, held[f].ankle_moment_Nm);
  }
}

TEST(SrbMpc, NonFiniteInputHoldsLastForcesNeverNan) {
  MpcSetup s;
  SrbMpc mpc(s.params.mpc, s.robot);
  const RobotMeasurement m = on_reference(s.plan, 0.5);
  const auto knots = s.controller.mpc_knots(m, m.contact, kAxes);
  const auto held = mpc.solve(state_of(m, s.robot.gravity_mps2), knots).wrench;
  SrbState<double> x = state_of(m, s.robot.gravity_mps2);
  x(4) = NAN;
  const MpcSolution& sol = mpc.solve(x, knots);
  EXPECT_EQ(sol.status, MpcStatus::kBadInput);
  EXPECT_TRUE(sol.wrench[0].force_N.allFinite() && sol.wrench[1].force_N.allFinite());
  EXPECT_EQ(sol.wrench[0].force_N, held[0].force_N);
  // And the controller with a NaN measurement: fallback status, finite (zero) torques.
  RobotMeasurement nan = m;
  nan.com_m.x() = NAN;
  const ControlCommand cmd = s.controller.step(nan);
  EXPECT_EQ(cmd.mpc_status, MpcStatus::kBadInput);
  EXPECT_TRUE(cmd.tau_Nm[0].allFinite() && cmd.tau_Nm[1].allFinite());
}

TEST(SrbMpc, StandingCarriesTheWeight) {
  MpcSetup s;
  const RobotMeasurement m = on_reference(s.plan, 0.0);
  const auto knots = s.controller.mpc_knots(m, m.contact, kAxes);
  SrbMpc mpc(s.params.mpc, s.robot);
  const MpcSolution& sol = mpc.solve(state_of(m, s.robot.gravity_mps2), knots);
  ASSERT_EQ(sol.status, MpcStatus::kOptimal);
  const double fz = sol.wrench[0].force_N.z() + sol.wrench[1].force_N.z();
  EXPECT_NEAR(fz, s.robot.mass_kg * s.robot.gravity_mps2, 0.05 * s.robot.mass_kg * 9.81);
}

TEST(SrbMpc, BadParametersThrow) {
  MpcParams p;
  p.fz_min_N = 100;
  p.fz_max_N = 50;
  EXPECT_THROW(SrbMpc(p, RobotParams{}), GaitError);
}

// The Riccati recursion (srb_riccati.hpp) against the condensed dense QP along a walk: states
// on and off the plan (COM offsets and velocity errors growing to where contact constraints
// bind), each solver warm-started along the sequence as in the controller. Same optimum to
// 1e-8 of the forces, whichever path answered.
TEST(SrbMpcRiccati, EqualsTheDenseQpAlongAWalk) {
  MpcSetup s;
  SrbMpc dense(s.params.mpc, s.robot, MpcSolver::kDense);
  SrbMpc riccati(s.params.mpc, s.robot, MpcSolver::kRiccati);
  int by_riccati = 0, by_qp = 0, by_guess = 0;
  double worst = 0;
  for (int i = 0; i < 400; ++i) {
    const double t = 0.02 * i;
    RobotMeasurement m = on_reference(s.plan, t);
    const double size = (i % 4) * 0.02;  // 0 .. 6 cm, 0 .. 0.3 m/s off the plan
    m.com_m.y() += size * std::sin(0.7 * i);
    m.com_m.x() += size * std::cos(1.3 * i);
    m.com_velocity_mps.x() += 5 * size * std::sin(0.3 * i);
    const auto knots = s.controller.mpc_knots(m, m.contact, kAxes);
    const SrbState<double> x0 = state_of(m, s.robot.gravity_mps2);
    const MpcSolution& d = dense.solve(x0, knots);
    const MpcSolution& r = riccati.solve(x0, knots);
    ASSERT_EQ(d.status, r.status) << t;
    if (d.status != MpcStatus::kOptimal) {
      continue;
    }
    (r.riccati ? by_riccati : by_qp) += 1;
    ASSERT_EQ(d.inputs.size(), r.inputs.size());
    for (std::size_t k = 0; k < d.inputs.size(); ++k) {
      const double scale = std::max(1.0, d.inputs[k].cwiseAbs().maxCoeff());
      const double diff = (d.inputs[k] - r.inputs[k]).cwiseAbs().maxCoeff() / scale;
      worst = std::max(worst, diff);
      EXPECT_LE(diff, 1e-8) << "t " << t << " knot " << k;
    }
    EXPECT_NEAR(d.report.objective, r.report.objective,
                1e-8 * std::max(1.0, std::abs(d.report.objective)));
    // The same problem again: the previous active set is the right guess, so the recursion
    // answers on that face, with the dense QP's optimum.
    const MpcSolution& again = riccati.solve(x0, knots);
    ASSERT_EQ(again.status, MpcStatus::kOptimal);
    EXPECT_TRUE(again.riccati) << t;
    by_guess += again.riccati && again.report.active_constraints > 0 ? 1 : 0;
    for (std::size_t k = 0; k < d.inputs.size(); ++k) {
      const double scale = std::max(1.0, d.inputs[k].cwiseAbs().maxCoeff());
      EXPECT_LE((d.inputs[k] - again.inputs[k]).cwiseAbs().maxCoeff() / scale, 1e-8) << t;
    }
  }
  // Both paths were exercised.
  EXPECT_GT(by_riccati, 50);
  EXPECT_GT(by_qp, 20);
  EXPECT_GT(by_guess, 20);  // answered with constraints active
  RecordProperty("by_riccati", by_riccati);
  RecordProperty("by_qp", by_qp);
  RecordProperty("worst_relative_difference", std::to_string(worst));
  std::printf("riccati answered %d, the QP %d; on a guessed face %d; worst difference %.2e\n",
              by_riccati, by_qp, by_guess, worst);
}
