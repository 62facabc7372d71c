// Impact controller (seed 002 Alg. 1): contact tracking, the task QP, fallbacks with typed
// status (singular Jacobian, non-finite sensors), and the closed loop on the simulated Panda:
// a fast impact within every joint limit, settling at the desired force.
#include <gtest/gtest.h>

#include <cmath>

#include "impact_loop.hpp"

namespace plantar::mpc {
namespace {

using sim::PandaVector;

class ImpactControllerTest : public ::testing::Test {
 protected:
  sim::PandaParams params = sim::load_panda_params(sim::default_panda_config_path());
  sim::PandaDynamics model = params.dynamics();

  ImpactControllerConfig config() const {
    ImpactControllerConfig c;
    c.prior_stiffness_N_per_m = 1000;
    c.prior_damping_Ns_per_m = 25;
    c.online_learning = false;
    c.bounds.z_max_m = 0.09;
    c.gains.posture_weight = 1e-4;
    c.plan_at_rest = true;
    return c;
  }

  // One task-QP cycle at rest in the ready pose, holding it, with a velocity along n.
  TaskCommand task_at_ready_pose(double normal_velocity_mps, ArmState& state) {
    TaskSpaceController task(params.limits, config().gains, 1e-3);
    const PandaVector q = sim::panda_ready_pose();
    state = test::arm_state(model, q, PandaVector::Zero());
    TaskReference ref;
    ref.hold = model.chain().forward(q);
    ref.posture = q;
    ref.normal_velocity_mps = normal_velocity_mps;
    return task.compute(state, ref.hold, q, PandaVector::Zero(), 0.0, ref);
  }
};

TEST(ContactTracker, DetectsAtTheThresholdAndMeasuresFromTheContactPoint) {
  ContactTracker t(2.0);
  const Eigen::Vector3d n(0, 0, -1);
  EXPECT_FALSE(t.update({0, 0, 0.10}, n, 0.5, 1.9));
  EXPECT_FALSE(t.in_contact());
  EXPECT_TRUE(t.update({0, 0, 0.09}, n, 0.5, 2.1));  // detected: z = 0 here
  EXPECT_NEAR(t.state()(0), 0.0, 1e-15);
  EXPECT_FALSE(t.update({0, 0, 0.07}, n, 0.4, 30.0));
  EXPECT_NEAR(t.state()(0), 0.02, 1e-15);  // 2 cm below the contact point
  EXPECT_NEAR(t.state()(1), 0.4, 1e-15);
  t.update({0, 0, 0.085}, n, -0.2, 0.5);  // force gone but still below: in contact
  EXPECT_TRUE(t.in_contact());
  t.update({0, 0, 0.095}, n, -0.2, 0.5);  // above the contact point: released
  EXPECT_FALSE(t.in_contact());
}

TEST_F(ImpactControllerTest, TaskQpHoldsTheArmAtRestWithGravityTorques) {
  ArmState s;
  const TaskCommand cmd = task_at_ready_pose(0.0, s);
  EXPECT_FALSE(cmd.saturated);
  EXPECT_LE(cmd.qdd.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LE((cmd.tau - model.gravity_torques(sim::panda_ready_pose())).cwiseAbs().maxCoeff(), 1e-8);
}

TEST_F(ImpactControllerTest, TaskQpMovesOnlyAlongTheNormalAndKeepsTheLimits) {
  ArmState s;
  const TaskCommand cmd = task_at_ready_pose(5.0, s);  // far beyond what the limits allow
  const Vector6 a = s.J * cmd.qdd + s.jdot_qdot;
  EXPECT_GT(-a(2), 1.0);                               // accelerates down, along n
  EXPECT_LE(a.head<2>().cwiseAbs().maxCoeff(), 1e-9);  // not across it
  EXPECT_LE(a.tail<3>().cwiseAbs().maxCoeff(), 1e-9);  // nor in orientation
  EXPECT_LE(cmd.qdd.cwiseAbs().cwiseQuotient(params.limits.qdd_max_rad_s2).maxCoeff(), 0.98 + 1e-9);
  EXPECT_LE(cmd.tau.cwiseAbs().cwiseQuotient(params.limits.tau_max_Nm).maxCoeff(), 0.98 + 1e-9);
}

TEST_F(ImpactControllerTest, ApproachTracksThePlannedPreImpactVelocity) {
  const PandaVector q = sim::panda_ready_pose();
  ImpactController c(model, params.limits, config(), q, model.chain().forward(q));
  const ControllerOutput& out = c.step(q, PandaVector::Zero(), 0.0);
  EXPECT_EQ(out.status, ControllerStatus::kOk);
  EXPECT_EQ(out.phase, ControlPhase::kApproach);
  EXPECT_EQ(out.mpc_status, MpcStatus::kOk);
  EXPECT_GT(out.velocity_bound_mps, 0.1);
  EXPECT_DOUBLE_EQ(out.velocity_reference_mps, c.mpc().last_plan().pre_impact_velocity_mps);
}

TEST_F(ImpactControllerTest, ContactSwitchesToTheAdmittanceLaw) {
  const PandaVector q = sim::panda_ready_pose();
  ImpactControllerConfig cfg = config();
  ImpactController c(model, params.limits, cfg, q, model.chain().forward(q));
  const ControllerOutput& out = c.step(q, PandaVector::Zero(), 10.0);
  EXPECT_TRUE(out.contact_detected_now);
  EXPECT_EQ(out.phase, ControlPhase::kContact);
  EXPECT_NEAR(out.velocity_reference_mps, (60.0 - 10.0) / cfg.admittance_damping_Ns_per_m, 1e-12);
}

TEST_F(ImpactControllerTest, SingularJacobianFallsBackToDecelerating) {
  // q = 0: the arm stretched straight up, J_2..6 loses rank.
  ImpactController c(model, params.limits, config(), PandaVector::Zero(),
                     model.chain().forward(PandaVector::Zero()));
  PandaVector qd = PandaVector::Zero();
  qd(1) = -0.5;  // moving: the tool has a velocity along n
  const ControllerOutput& out = c.step(PandaVector::Zero(), qd, 0.0);
  EXPECT_EQ(out.status, ControllerStatus::kFallback);
  EXPECT_EQ(out.bounds_status, BoundsStatus::kSingularJacobian);
  EXPECT_LE(out.velocity_reference_mps, std::max(0.0, out.normal_velocity_mps));
  EXPECT_TRUE(out.tau.allFinite());
}

TEST_F(ImpactControllerTest, NonFiniteSensorDataIsReportedAndTheTorquesHeld) {
  const PandaVector q = sim::panda_ready_pose();
  ImpactController c(model, params.limits, config(), q, model.chain().forward(q));
  const PandaVector tau = c.step(q, PandaVector::Zero(), 0.0).tau;
  PandaVector bad_q = q;
  bad_q(3) = std::nan("");
  EXPECT_EQ(c.step(bad_q, PandaVector::Zero(), 0.0).status, ControllerStatus::kBadSensor);
  EXPECT_EQ(c.output().tau, tau);
  EXPECT_EQ(c.step(q, PandaVector::Zero(), std::nan("")).status, ControllerStatus::kBadSensor);
  EXPECT_EQ(c.step_with_velocity(q, PandaVector::Zero(), 0.0, std::nan("")).status,
            ControllerStatus::kBadSensor);
  EXPECT_EQ(c.output().tau, tau);
  EXPECT_EQ(c.step(q, PandaVector::Zero(), 0.0).status, ControllerStatus::kOk);  // recovers
}

// The whole Alg. 1 on the simulated arm: 0.46 m above the soft dice, as in the experiment.
TEST_F(ImpactControllerTest, ClosedLoopImpactsFastWithinEveryLimitAndSettlesAtTheForce) {
  const Eigen::Vector3d start(0.55, 0.0, 0.70);
  const test::SoftObject dice{1000.0, 25.0, start - Eigen::Vector3d(0, 0, 0.46), 0.5, 7};
  test::ImpactLoop loop(params, dice, config(), test::pose_at(model, start));
  double impact_velocity = -1;
  double max_penetration = 0;
  for (int k = 0; k < 2500; ++k) {
    const std::size_t events = loop.plant().events().size();
    const ControllerOutput& out = loop.cycle();
    ASSERT_NE(out.status, ControllerStatus::kFallback) << k;
    if (impact_velocity < 0 && loop.plant().events().size() > events) {
      impact_velocity = out.normal_velocity_mps;
    }
    max_penetration = std::max(max_penetration, loop.plant().penetration_m());
  }
  EXPECT_GT(impact_velocity, 0.6);  // the baseline in the experiment touches at 0.05 m/s
  EXPECT_LE(loop.max_limit_ratio(), 1.0);
  EXPECT_LE(max_penetration, 0.09);
  EXPECT_NEAR(loop.plant().contact_force_N(), 60.0, 2.0);
}

}  // namespace
}  // namespace plantar::mpc
