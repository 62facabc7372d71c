// The walking body under the controller (integration): standing torques from the static wrench
// hold the SUNDIALS body still; the MPC walks config/gait.toml's 12 steps with pitch and roll
// within the seed's +-3 deg; an unreachable swing target is clamped with a typed status.
#include <gtest/gtest.h>

#include <cmath>

#include "gait_config.hpp"
#include "walking_loop.hpp"

namespace {

using namespace plantar;

}  // namespace

TEST(WalkingBody, StaticTorquesHoldTheBodyStill) {
  const test::GaitConfig c = test::load_gait_config();
  const gait::GaitPlan plan(c.gait, c.robot);
  sim::WalkingBodyPlant plant(c.body, test::initial_state(plan), test::initial_feet(plan));
  const BipedLegs<double> legs(c.robot.leg);
  std::array<Eigen::Vector4d, 2> tau;
  for (const LegSide side : {LegSide::kLeft, LegSide::kRight}) {
    AnkleWrench<double> w;  // half the weight each, straight up (COM midway over the feet)
    w.force_N = Eigen::Vector3d(0, 0, 0.5 * c.robot.mass_kg * c.robot.gravity_mps2);
    tau[static_cast<std::size_t>(side)] = legs.stance_torques(side, plant.q(side), w);
  }
  plant.set_torques(tau);
  for (int k = 0; k < 200; ++k) {
    plant.advance(1e-3);
  }
  const sim::WalkingBodyState s = plant.state();
  EXPECT_LT((s.com_m - test::initial_state(plan).com_m).norm(), 1e-6);
  EXPECT_LT(s.com_velocity_mps.norm(), 1e-5);
  const sim::FootContactReport r = plant.contact_report(LegSide::kLeft);
  EXPECT_NEAR(r.wrench_world.force_N.z(), 0.5 * c.robot.mass_kg * c.robot.gravity_mps2, 1e-6);
  EXPECT_FALSE(r.slipped || r.tipped || r.unloaded || r.singular);
}

TEST(WalkingBody, MpcWalksTwelveStepsWithinThreeDegrees) {
  const test::GaitConfig c = test::load_gait_config();
  const test::WalkRun run = test::run_walk(c, gait::StanceMode::kMpc, test::Push{});
  EXPECT_FALSE(run.fallen);
  EXPECT_EQ(run.touchdowns.size(), static_cast<std::size_t>(c.gait.steps));
  EXPECT_LT(run.roll_max_deg, 3.0);
  EXPECT_LT(run.pitch_max_deg, 3.0);
  EXPECT_NEAR(run.speed_mps,
              c.gait.step_length_m / (c.gait.single_support_s + c.gait.double_support_s), 0.02);
  EXPECT_EQ(run.fallbacks, 0);
  // Touch-downs land near the planned footsteps.
  const gait::GaitPlan plan(c.gait, c.robot);
  for (std::size_t k = 0; k < run.touchdowns.size(); ++k) {
    const auto& planned = plan.footsteps()[k + 2];
    EXPECT_EQ(run.touchdowns[k].side, planned.side);
    EXPECT_LT((run.touchdowns[k].position_m.head<2>() - planned.xy_m).norm(), 0.02) << k;
  }
}

TEST(WalkingController, UnreachableSwingTargetIsClampedWithStatus) {
  test::GaitConfig c = test::load_gait_config();
  c.gait.step_length_m = 1.5;  // a step no leg reaches
  const gait::GaitPlan plan(c.gait, c.robot);
  gait::WalkingController controller(plan, c.controller);
  sim::WalkingBodyPlant plant(c.body, test::initial_state(plan), test::initial_feet(plan));
  bool seen = false;
  while (plant.time_s() < plan.walk_start_s() + 0.3) {
    const gait::ControlCommand cmd = controller.step(test::measure(plant));
    for (const LegSide side : {LegSide::kLeft, LegSide::kRight}) {
      if (cmd.lift[static_cast<std::size_t>(side)]) {
        plant.lift(side);
      }
    }
    ASSERT_TRUE(cmd.tau_Nm[0].allFinite() && cmd.tau_Nm[1].allFinite());
    seen = seen ||
           cmd.swing_ik[static_cast<std::size_t>(LegSide::kRight)] == Leg4IkStatus::kUnreachable;
    plant.set_torques(cmd.tau_Nm);
    plant.advance(c.control_period_s);
  }
  EXPECT_TRUE(seen);
}
