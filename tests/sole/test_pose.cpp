// Foot pose Newton (eq. 17-20): targets reached to 1e-6, ankle, rigid limit, physical signs,
// deformed mesh, and bad input: typed errors with the state untouched.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "plantar/sole/errors.hpp"
#include "plantar/sole/pose.hpp"
#include "sole_test_util.hpp"

namespace {

using namespace plantar::sole;
using plantar::sole::test::foam_sole;
using plantar::sole::test::pvc_sole;

constexpr double kWeight_N = 39.0 * 9.81;  // HRP-4 class robot on one foot
const Eigen::Vector3d kAnkle(0.0, 0.0, 0.09);

Eigen::Vector2d rotate(double yaw, const Eigen::Vector2d& v) {
  return Eigen::Rotation2Dd(yaw) * v;
}

// A heel-to-toe stance sample: load ramps in and out, ZMP from 6 cm behind to 6 cm ahead of
// the sole centre, fore-aft force -10 % .. +10 % of the load; foot at `at` with yaw `yaw`.
StanceTarget stance_sample(double s, const Eigen::Vector2d& at, double yaw) {
  const double load = kWeight_N * std::min(1.0, 0.05 + 4 * std::min(s, 1 - s));
  StanceTarget t;
  const Eigen::Vector2d fore_aft =
      rotate(yaw, Eigen::Vector2d(0.1 * (2 * s - 1) * load, 0.01 * load));
  t.force_N = Eigen::Vector3d(fore_aft.x(), fore_aft.y(), load);
  t.zmp_m = at + rotate(yaw, Eigen::Vector2d(-0.06 + 0.12 * s, 0.005));
  return t;
}

// The errors recomputed from the contact forces and positions (not from the solution's sums).
void expect_target_reached(const PoseSolution& p, const StanceTarget& t) {
  const auto& f = p.contact.force_N;
  const auto& x = p.contact.position_m;
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  double torque = 0;
  for (Eigen::Index i = 0; i < f.size(); i += 3) {
    total += f.segment<3>(i);
    moment += x.segment<2>(i) * f(i + 2);
    torque += (x(i) - t.zmp_m.x()) * f(i + 1) - (x(i + 1) - t.zmp_m.y()) * f(i);
    if (f(i + 2) > 0) {
      EXPECT_NEAR(x(i + 2), 0.0, 1e-9) << "a loaded node is on the ground (to the tolerance)";
    }
  }
  EXPECT_LE((total - t.force_N).norm(), 1e-6 * t.force_N.norm());
  EXPECT_LE((moment / total.z() - t.zmp_m).norm(), 1e-6);
  EXPECT_LE(std::abs(torque), 1e-6);
  EXPECT_LE(p.contact.residual, 1e-8);
  const Eigen::Vector3d ankle = p.pose.origin_m + p.pose.rotation() * kAnkle;
  EXPECT_LT((p.ankle_position_m - ankle).norm(), 1e-15);
}

TEST(Pose, NewtonReachesForceZmpAndZeroTorqueThroughAStance) {
  for (const auto* sole : {&foam_sole(), &pvc_sole()}) {
    PoseEstimator est(*sole, sole == &foam_sole() ? 0.8 : 0.6, kAnkle);
    const Eigen::Vector2d at(0.3, -0.1);
    const double yaw = 0.15;
    est.begin_stance(at, yaw);
    int solves = 0, steps = 0;
    for (int k = 0; k <= 40; ++k) {
      const StanceTarget t = stance_sample(k / 40.0, at, yaw);
      const PoseSolution& p = est.step(t);
      expect_target_reached(p, t);
      if (k > 0) {
        solves += p.contact_solves;
        ++steps;
      }
    }
    EXPECT_LT(static_cast<double>(solves) / steps, 12.0) << "warm steps stay cheap";
  }
}

TEST(Pose, HeelZmpLiftsTheToeAndToeZmpTheHeel) {
  PoseEstimator est(foam_sole(), 0.8, kAnkle);
  est.begin_stance(Eigen::Vector2d::Zero(), 0.0);
  StanceTarget t{Eigen::Vector3d(0, 0, 200), Eigen::Vector2d(-0.06, 0)};
  const PoseSolution heel = est.step(t);
  EXPECT_LT(heel.pose.orientation.pitch_rad, -1e-3) << "toe up is a negative pitch about +y";
  std::size_t open_toe = 0;
  for (std::size_t a = 0; a < est.contact_solver().contact_count(); ++a) {
    if (est.contact_solver().free_positions()[a].x() > 0.05 &&
        heel.contact.state[a] == ContactState::kOpen) {
      ++open_toe;
    }
  }
  EXPECT_GT(open_toe, 0u);
  for (int k = 1; k <= 24; ++k) {  // roll over to the toe
    t.zmp_m.x() = -0.06 + 0.005 * k;
    est.step(t);
  }
  EXPECT_GT(est.last()->pose.orientation.pitch_rad, 1e-3);
}

TEST(Pose, CentredLoadSinksTheFootByTheBondedCompression) {
  PoseEstimator est(foam_sole(), 0.8, kAnkle);
  est.begin_stance(Eigen::Vector2d(0.1, 0.2), 0.3);
  const PoseSolution& p = est.step({Eigen::Vector3d(0, 0, kWeight_N), Eigen::Vector2d(0.1, 0.2)});
  double bonded = 0;  // N per metre of uniform lift of every contact node
  const auto& k = foam_sole().surface_stiffness();
  for (Eigen::Index i = 2; i < k.rows(); i += 3) {
    for (Eigen::Index j = 2; j < k.cols(); j += 3) {
      bonded += k(i, j);
    }
  }
  EXPECT_NEAR(-p.pose.origin_m.z(), kWeight_N / bonded, 0.01 * kWeight_N / bonded);
  EXPECT_LT(std::abs(p.pose.orientation.roll_rad) + std::abs(p.pose.orientation.pitch_rad), 1e-3);
  EXPECT_NEAR(p.contact_area_m2, 0.2 * 0.1, 1e-12) << "the whole sole touches";
}

TEST(Pose, AStiffSoleBehavesLikeARigidOne) {
  const CondensedSole steel = CondensedSole::compute(make_box_mesh({0.2, 0.1, 0.02, 6, 3, 2}),
                                                     IsotropicMaterial{2e11, 0.3});
  PoseEstimator est(steel, 0.8, kAnkle);
  est.begin_stance(Eigen::Vector2d(1.0, 0.5), -0.4);
  const PoseSolution& p = est.step({Eigen::Vector3d(10, 0, kWeight_N), Eigen::Vector2d(1.0, 0.5)});
  EXPECT_LT((p.ankle_position_m - est.rigid_ankle_position_m()).norm(), 1e-6);
  EXPECT_LT(p.max_compression_m, 1e-6);
}

TEST(Pose, DeformedMeshKeepsTheTopGluedAndTheLoadedBottomOnTheGround) {
  PoseEstimator est(foam_sole(), 0.8, kAnkle);
  est.begin_stance(Eigen::Vector2d::Zero(), 0.2);
  est.step({Eigen::Vector3d(0, 0, kWeight_N), Eigen::Vector2d(0.02, 0.0)});
  const auto x = est.deformed_mesh();
  const PoseSolution& p = *est.last();
  const auto& mesh = foam_sole().mesh();
  ASSERT_EQ(x.size(), mesh.nodes_m.size());
  for (const int n : mesh.top_nodes) {
    EXPECT_LT((x[n] - (p.pose.origin_m + p.pose.rotation() * mesh.nodes_m[n])).norm(), 1e-15);
  }
  for (std::size_t a = 0; a < foam_sole().contact_count(); ++a) {
    const auto node = static_cast<std::size_t>(foam_sole().contact_nodes()[a]);
    EXPECT_LT((x[node] - p.contact.position_m.segment<3>(3 * a)).norm(), 1e-12);
  }
}

// ---- bad input -------------------------------------------------------------------------------

PoseErrorKind kind_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const PoseError& e) {
    return e.kind();
  }
  ADD_FAILURE() << "no PoseError";
  return PoseErrorKind::kInvalidTarget;
}

TEST(PoseBadInput, TypedErrorsLeaveTheStateUntouched) {
  const StanceTarget a{Eigen::Vector3d(5, 0, 300), Eigen::Vector2d(-0.02, 0)};
  const StanceTarget b{Eigen::Vector3d(8, 0, 320), Eigen::Vector2d(-0.015, 0)};
  PoseEstimator reference(foam_sole(), 0.8, kAnkle);
  reference.begin_stance(Eigen::Vector2d::Zero(), 0.0);
  reference.step(a);
  const PoseSolution expected = reference.step(b);

  PoseEstimator est(foam_sole(), 0.8, kAnkle);
  EXPECT_EQ(kind_of([&] { est.step(a); }), PoseErrorKind::kInvalidTarget) << "not in stance";
  est.begin_stance(Eigen::Vector2d::Zero(), 0.0);
  est.step(a);
  const PoseSolution before = *est.last();
  const std::vector<std::pair<StanceTarget, PoseErrorKind>> bad{
      {{Eigen::Vector3d(0, 0, std::nan("")), a.zmp_m}, PoseErrorKind::kInvalidTarget},
      {{Eigen::Vector3d(0, 0, 0), a.zmp_m}, PoseErrorKind::kInvalidTarget},
      {{Eigen::Vector3d(0, 0, -10), a.zmp_m}, PoseErrorKind::kInvalidTarget},
      {{Eigen::Vector3d(250, 0, 300), a.zmp_m}, PoseErrorKind::kForceBeyondCapacity},
      {{Eigen::Vector3d(0, 0, 1e5), a.zmp_m}, PoseErrorKind::kForceBeyondCapacity},
      {{a.force_N, Eigen::Vector2d(0.12, 0)}, PoseErrorKind::kZmpOutsideSole},
      {{a.force_N, Eigen::Vector2d(0, 0.0499)}, PoseErrorKind::kZmpOutsideSole},
      {{Eigen::Vector3d(0, 0, 3000), Eigen::Vector2d(-0.09, 0.0)},
       PoseErrorKind::kForceBeyondCapacity},
  };
  for (const auto& item : bad) {
    EXPECT_EQ(kind_of([&] { est.step(item.first); }), item.second);
    EXPECT_EQ(est.last()->pose.origin_m, before.pose.origin_m);
    EXPECT_EQ(est.last()->contact.force_N, before.contact.force_N);
  }
  const PoseSolution& after = est.step(b);
  EXPECT_EQ(after.pose.origin_m, expected.pose.origin_m) << "bit for bit as without the errors";
  EXPECT_EQ(after.contact.force_N, expected.contact.force_N);
}

TEST(PoseBadInput, NonConvergenceIsReported) {
  PoseOptions options;
  options.max_iterations = 1;
  PoseEstimator est(foam_sole(), 0.8, kAnkle, options);
  est.begin_stance(Eigen::Vector2d::Zero(), 0.0);
  EXPECT_EQ(kind_of([&] {
              est.step({Eigen::Vector3d(0, 0, 300), Eigen::Vector2d(-0.07, 0.02)});
            }),
            PoseErrorKind::kNotConverged);
  EXPECT_FALSE(est.last().has_value());
  EXPECT_THROW(PoseEstimator(foam_sole(), -0.1, kAnkle), PoseError);
}

}  // namespace
