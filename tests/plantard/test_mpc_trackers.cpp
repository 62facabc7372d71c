// plantard's scheduling of the MPCs (walking_mpc.hpp, impact_plan.hpp), against the libraries
// driven directly with inputs built here (a second path to the same numbers) and against
// physics and the seeds' constraints:
//  - WalkingMpcTracker: a plan equals gait::SrbMpc's for the same state and standing knots; at
//    rest on the reference both feet carry half the weight each; one foot in the air carries
//    nothing; at most rate_hz plans; a non-finite state or a non-unit quaternion is kBadInput
//    with finite numbers and leaves the next plan as if it had not happened;
//  - ImpactMpcTracker: a plan equals mpc::ImpactMpc's for the same material and box bounds and
//    satisfies seed 002 eq. 14 (0 <= z <= z_max, terminal z_dot = 0, 0 <= f <= f_max, the
//    velocity and acceleration bounds); plans only in swing, at most rate_hz; a bad ground model
//    is a status with empty sequences, no NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "plantar/plantard/impact_plan.hpp"
#include "plantar/plantard/walking_mpc.hpp"

namespace {

using namespace plantar;
using plantard::BodyInput;
using plantard::ImpactMpcTracker;
using plantard::WalkingMpcTracker;

const gait::GaitFile& gait_file() {
  static const gait::GaitFile f = gait::load_gait_file(PLANTAR_CONFIG_DIR "/gait.toml");
  return f;
}

BodyInput disturbed_body() {
  BodyInput in;
  in.com_m = {0.02, -0.01, 0.88};
  in.orientation = Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitX()) *
                   Eigen::AngleAxisd(-0.02, Eigen::Vector3d::UnitY());
  in.velocity_mps = {0.05, 0.02, -0.01};
  in.omega_rad_s = {0.1, 0.0, -0.05};
  in.time_s = 12.5;
  return in;
}

// The standing knots as WalkingMpcTracker documents them, built independently.
std::vector<gait::MpcKnot> standing_knots_by_hand(const gait::GaitFile& f,
                                                  const Eigen::Vector3d& com_m,
                                                  bool right_in_stance = true) {
  std::vector<gait::MpcKnot> knots(static_cast<std::size_t>(f.mpc.knots));
  for (std::size_t i = 0; i < knots.size(); ++i) {
    gait::MpcKnot& k = knots[i];
    k.dt_s = f.mpc.horizon_s / f.mpc.knots;
    k.feet[0] = {true, Eigen::Vector3d(0, 0.5 * f.gait.step_width_m, 0), Eigen::Vector3d::UnitY()};
    k.feet[1] = {right_in_stance, Eigen::Vector3d(0, -0.5 * f.gait.step_width_m, 0),
                 Eigen::Vector3d::UnitY()};
    k.reference.setZero();
    k.reference(5) = f.robot.com_height_m;  // z of the COM: roll, pitch, yaw, x, y, z, ...
    k.reference(12) = f.robot.gravity_mps2;
    k.com_for_lever_m = i == 0 ? com_m : Eigen::Vector3d(0, 0, f.robot.com_height_m);
  }
  return knots;
}

SrbState<double> state_by_hand(const BodyInput& in, double g) {
  return gait::srb_state(in.com_m, in.orientation.toRotationMatrix(), in.omega_rad_s,
                         in.velocity_mps, g);
}

void expect_finite(const plantard::WalkingPlanOutput& p) {
  for (const auto& w : p.wrench) {
    EXPECT_TRUE(w.force_N.allFinite());
    EXPECT_TRUE(std::isfinite(w.ankle_moment_Nm));
  }
  for (const Eigen::Vector3d& c : p.com_trajectory_m) EXPECT_TRUE(c.allFinite());
  EXPECT_TRUE(p.com_reference_m.allFinite());
  EXPECT_TRUE(std::isfinite(p.solve_time_s));
}

TEST(WalkingMpcTracker, PlansWhatTheMpcComputesDirectly) {
  const gait::GaitFile& f = gait_file();
  WalkingMpcTracker tracker(f, 50);
  const BodyInput in = disturbed_body();
  tracker.set_body(in);
  const auto plan = tracker.step(0.0);
  ASSERT_TRUE(plan);
  gait::SrbMpc direct(f.mpc, f.robot);
  const gait::MpcSolution& d =
      direct.solve(state_by_hand(in, f.robot.gravity_mps2), standing_knots_by_hand(f, in.com_m));
  ASSERT_EQ(d.status, gait::MpcStatus::kOptimal);
  EXPECT_EQ(plan->status, d.status);
  for (std::size_t s = 0; s < 2; ++s) {
    EXPECT_EQ(plan->wrench[s].force_N, d.wrench[s].force_N) << s;
    EXPECT_EQ(plan->wrench[s].ankle_moment_Nm, d.wrench[s].ankle_moment_Nm) << s;
  }
  ASSERT_EQ(plan->com_trajectory_m.size(), d.predicted.size());
  ASSERT_EQ(static_cast<int>(d.predicted.size()), f.mpc.knots);
  for (std::size_t i = 0; i < d.predicted.size(); ++i) {
    EXPECT_EQ(plan->com_trajectory_m[i], d.predicted[i].segment<3>(3)) << i;
  }
  EXPECT_EQ(plan->com_reference_m, Eigen::Vector3d(0, 0, f.robot.com_height_m));
  EXPECT_DOUBLE_EQ(plan->knot_dt_s, f.mpc.horizon_s / f.mpc.knots);
  EXPECT_DOUBLE_EQ(plan->time_s, 12.5);
  EXPECT_EQ(plan->qp_iterations, d.report.iterations);
  expect_finite(*plan);
}

// At rest on the reference nothing needs correcting: the feet carry m g between them, half each
// (the posture is symmetric), and no horizontal force. Tolerances: the force and moment weights
// (1e-5 per N^2) pull the solution off the exact static balance by well under 1 %, and let the
// predicted COM sag a little over the 1 s horizon (1.3 mm with 20 knots; 5 mm allowed, a 1 % force
// deficit alone would sag it 50 mm in 1 s).
// gait.toml's 20 knots and plantard.toml's 10.
class AtRest : public ::testing::TestWithParam<int> {};

TEST_P(AtRest, OnTheReferenceEachFootCarriesHalfTheWeight) {
  gait::GaitFile f = gait_file();
  f.mpc.knots = GetParam();
  WalkingMpcTracker tracker(f, 50);
  BodyInput in;
  in.com_m = {0, 0, f.robot.com_height_m};
  tracker.set_body(in);
  const auto plan = tracker.step(0.0);
  ASSERT_TRUE(plan);
  ASSERT_EQ(plan->status, gait::MpcStatus::kOptimal);
  ASSERT_EQ(static_cast<int>(plan->com_trajectory_m.size()), GetParam());
  const double weight_N = f.robot.mass_kg * f.robot.gravity_mps2;
  EXPECT_NEAR(plan->wrench[0].force_N.z() + plan->wrench[1].force_N.z(), weight_N, 0.01 * weight_N);
  EXPECT_NEAR(plan->wrench[0].force_N.z(), plan->wrench[1].force_N.z(), 0.01 * weight_N);
  for (const auto& w : plan->wrench) {
    EXPECT_NEAR(w.force_N.x(), 0, 0.01 * weight_N);
    EXPECT_NEAR(w.force_N.y(), 0, 0.01 * weight_N);
  }
  for (const Eigen::Vector3d& c : plan->com_trajectory_m) {
    EXPECT_NEAR((c - in.com_m).norm(), 0, 5e-3);
  }
}
INSTANTIATE_TEST_SUITE_P(WalkingMpcTracker, AtRest, ::testing::Values(20, 10));

TEST(WalkingMpcTracker, AFootInTheAirCarriesNothing) {
  const gait::GaitFile& f = gait_file();
  WalkingMpcTracker tracker(f, 50);
  tracker.set_stance(LegSide::kRight, false);
  const BodyInput in = disturbed_body();
  tracker.set_body(in);
  const auto plan = tracker.step(0.0);
  ASSERT_TRUE(plan);
  EXPECT_FALSE(plan->stance[1]);
  gait::SrbMpc direct(f.mpc, f.robot);
  const gait::MpcSolution& d = direct.solve(state_by_hand(in, f.robot.gravity_mps2),
                                            standing_knots_by_hand(f, in.com_m, false));
  EXPECT_EQ(plan->status, d.status);
  EXPECT_EQ(plan->wrench[0].force_N, d.wrench[0].force_N);
  EXPECT_EQ(plan->wrench[1].force_N, Eigen::Vector3d::Zero());
  EXPECT_EQ(plan->wrench[1].ankle_moment_Nm, 0.0);
  EXPECT_GT(plan->wrench[0].force_N.z(), f.mpc.fz_min_N);
}

TEST(WalkingMpcTracker, AtMostRateHzPlansOnePerNewState) {
  WalkingMpcTracker tracker(gait_file(), 50);
  EXPECT_FALSE(tracker.step(0.0));  // no state yet
  int plans = 0;
  for (int ms = 0; ms < 1000; ++ms) {  // a 1 kHz state stream and daemon tick
    BodyInput in = disturbed_body();
    in.time_s = 1e-3 * ms;
    tracker.set_body(in);
    if (tracker.step(1e-3 * ms)) ++plans;
  }
  EXPECT_EQ(plans, 50);
  EXPECT_TRUE(tracker.step(10.0));   // the newest state (t = 0.999 s) was still waiting
  EXPECT_FALSE(tracker.step(20.0));  // and is planned for now
}

TEST(WalkingMpcTracker, BadInputIsAStatusWithFiniteNumbersAndLeavesTheNextPlanAlone) {
  const gait::GaitFile& f = gait_file();
  WalkingMpcTracker tracker(f, 50);
  gait::SrbMpc direct(f.mpc, f.robot);
  BodyInput good = disturbed_body();
  tracker.set_body(good);
  ASSERT_EQ(tracker.step(0.0)->status, gait::MpcStatus::kOptimal);
  const gait::MpcSolution first = direct.solve(state_by_hand(good, f.robot.gravity_mps2),
                                               standing_knots_by_hand(f, good.com_m));

  BodyInput nan_com = good;
  nan_com.com_m.x() = std::nan("");
  BodyInput zero_quaternion = good;
  zero_quaternion.orientation.coeffs().setZero();
  BodyInput stretched = good;
  stretched.orientation.coeffs() *= 1.05;
  double t = 0;
  for (const BodyInput& bad : {nan_com, zero_quaternion, stretched}) {
    t += 0.02;
    tracker.set_body(bad);
    const auto plan = tracker.step(t);
    ASSERT_TRUE(plan);
    EXPECT_EQ(plan->status, gait::MpcStatus::kBadInput);
    EXPECT_TRUE(plan->com_trajectory_m.empty());
    expect_finite(*plan);
    // The fallback holds the last feasible forces.
    EXPECT_EQ(plan->wrench[0].force_N, first.wrench[0].force_N);
    EXPECT_EQ(plan->wrench[1].force_N, first.wrench[1].force_N);
  }
  good.com_m.y() += 0.01;
  tracker.set_body(good);
  const auto next = tracker.step(t + 0.02);
  ASSERT_TRUE(next);
  const gait::MpcSolution& d = direct.solve(state_by_hand(good, f.robot.gravity_mps2),
                                            standing_knots_by_hand(f, good.com_m));
  EXPECT_EQ(next->status, gait::MpcStatus::kOptimal);
  EXPECT_EQ(next->wrench[0].force_N, d.wrench[0].force_N);
  EXPECT_EQ(next->wrench[1].force_N, d.wrench[1].force_N);
}

// The schedule of config/plantard.toml [impact_mpc].
plantard::ImpactMpcSchedule impact_schedule() {
  plantard::ImpactMpcSchedule s;
  s.rate_hz = 20;
  s.mpc.horizon_steps = 20;
  s.mpc.dt_s = 0.025;
  s.mpc.desired_force_N = 100;
  s.mpc.force_scale_N = 100;
  s.material = {20000.0, 400.0, 4.0};
  s.max_penetration_m = 0.01;
  s.max_velocity_mps = 1.0;
  s.max_deceleration_mps2 = 20.0;
  s.max_force_N = 400.0;
  return s;
}

TEST(ImpactMpcTracker, PlansWhatTheMpcComputesDirectlyWithinTheSeedsConstraints) {
  const plantard::ImpactMpcSchedule s = impact_schedule();
  ImpactMpcTracker tracker(s);
  tracker.set_swing(true);
  const auto plan = tracker.step(0.0);
  ASSERT_TRUE(plan);
  mpc::ContactBounds b;  // |z_ddot| <= a, 0 <= f <= f_max, |z_dot| <= v, 0 <= z <= z_max
  b.z_min_m = 0;
  b.z_max_m = s.max_penetration_m;
  b.zdot_min_mps = -s.max_velocity_mps;
  b.zdot_max_mps = s.max_velocity_mps;
  b.P = Eigen::Matrix<double, 4, 2>({{1, 0}, {-1, 0}, {0, -1}, {0, 1}});
  b.p = Eigen::Vector4d(s.max_deceleration_mps2, s.max_deceleration_mps2, 0, s.max_force_N);
  mpc::ImpactMpc direct(s.mpc);
  const mpc::MpcPlan& d = direct.plan(s.material, b);
  ASSERT_EQ(d.status, mpc::MpcStatus::kOk);
  EXPECT_EQ(plan->status, mpc::MpcStatus::kOk);
  EXPECT_EQ(plan->pre_impact_velocity_mps, d.pre_impact_velocity_mps);
  EXPECT_EQ(plan->z_m, d.z_m);
  EXPECT_EQ(plan->zdot_mps, d.zdot_mps);
  EXPECT_EQ(plan->zddot_mps2, d.zddot_mps2);
  EXPECT_EQ(plan->force_N, d.force_N);

  const int h = s.mpc.horizon_steps;
  ASSERT_EQ(plan->z_m.size(), h + 1);
  ASSERT_EQ(plan->force_N.size(), h);
  EXPECT_GT(plan->pre_impact_velocity_mps, 0.0);
  EXPECT_LE(plan->pre_impact_velocity_mps, s.max_velocity_mps + 1e-9);
  EXPECT_EQ(plan->z_m[0], 0.0);               // contact in the next step
  EXPECT_NEAR(plan->zdot_mps[h], 0.0, 1e-9);  // terminal: at rest in the ground
  const double tol = 1e-9;
  for (int i = 0; i <= h; ++i) {
    EXPECT_GE(plan->z_m[i], -tol) << i;
    EXPECT_LE(plan->z_m[i], s.max_penetration_m + tol) << i;
    EXPECT_LE(std::abs(plan->zdot_mps[i]), s.max_velocity_mps + tol) << i;
  }
  for (int i = 0; i < h; ++i) {
    EXPECT_GE(plan->force_N[i], -tol) << i;
    EXPECT_LE(plan->force_N[i], s.max_force_N + tol) << i;
    EXPECT_LE(std::abs(plan->zddot_mps2[i]), s.max_deceleration_mps2 + tol) << i;
    // The force is the Kelvin-Voigt ground's at the planned state (an independent formula).
    EXPECT_NEAR(plan->force_N[i],
                s.material.stiffness_N_per_m * plan->z_m[i] +
                    s.material.damping_Ns_per_m * plan->zdot_mps[i],
                1e-6)
        << i;
  }
}

TEST(ImpactMpcTracker, PlansOnlyInSwingAtMostRateHz) {
  ImpactMpcTracker tracker(impact_schedule());
  int plans = 0;
  for (int ms = 0; ms < 1000; ++ms) {
    if (tracker.step(1e-3 * ms)) ++plans;
  }
  EXPECT_EQ(plans, 0);  // in stance (never referenced)
  tracker.set_swing(true);
  for (int ms = 1000; ms < 2000; ++ms) {
    if (tracker.step(1e-3 * ms)) ++plans;
  }
  EXPECT_EQ(plans, 20);
  tracker.set_swing(false);
  EXPECT_FALSE(tracker.step(5.0));
}

TEST(ImpactMpcTracker, ABadGroundModelIsAStatusWithoutNumbers) {
  plantard::ImpactMpcSchedule s = impact_schedule();
  s.material.effective_mass_kg = std::nan("");
  ImpactMpcTracker tracker(s);
  tracker.set_swing(true);
  for (const double t : {0.0, 0.05}) {
    const auto plan = tracker.step(t);
    ASSERT_TRUE(plan);
    EXPECT_EQ(plan->status, mpc::MpcStatus::kBadModel);
    EXPECT_EQ(plan->pre_impact_velocity_mps, 0.0);
    EXPECT_EQ(plan->z_m.size(), 0);
    EXPECT_EQ(plan->force_N.size(), 0);
  }
}

}  // namespace
