// Seed 003's legs on the floating base (biped.hpp): FK against IK both ways, analytic against
// numerical IK to 1e-6, the geometric Jacobian against finite differences of FK (both legs,
// the right one mirrored), the stance wrench/torque map, and static ZMP = COM projection.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <span>
#include <vector>

#include "plantar/common/biped.hpp"
#include "plantar/common/zmp.hpp"

namespace {

using plantar::BipedLegs;
using plantar::KneeBranch;
using plantar::LegSide;
using V3 = Eigen::Vector3d;
using V4 = Eigen::Vector4d;

constexpr std::array<LegSide, 2> kSides{LegSide::kLeft, LegSide::kRight};

// Random joint angles around the standing pose (theta1 = -90 deg, knee forward).
V4 random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  return {-1.5708 + u(rng), u(rng), 0.9 + u(rng), u(rng)};
}

Eigen::Matrix3d foot_rotation(const BipedLegs<double>& legs, LegSide side, const V4& q) {
  const Eigen::Matrix3d r = legs.leg().chain().forward(q).linear();
  const Eigen::Matrix3d m = Eigen::Vector3d(1, -1, 1).asDiagonal();
  return side == LegSide::kRight ? Eigen::Matrix3d(m * r * m) : r;  // mirror image
}

}  // namespace

TEST(GaitKinematics, ForwardThenAnalyticIkRoundTrip) {
  const BipedLegs<double> legs;
  std::mt19937 rng(3);
  for (const LegSide side : kSides) {
    for (int i = 0; i < 200; ++i) {
      const V4 q = random_pose(rng);
      const V3 p = legs.foot_position(side, q);
      const auto ik = legs.ik(side, p, KneeBranch::kPositive);
      ASSERT_TRUE(ik.ok());
      EXPECT_LT((legs.foot_position(side, ik.q_rad) - p).norm(), 1e-12);
      EXPECT_LT((ik.q_rad.head<3>() - q.head<3>()).norm(), 1e-9);  // same branch, same angles
    }
  }
}

TEST(GaitKinematics, AnalyticAndNumericalIkAgreeOnSeedTarget) {
  const BipedLegs<double> legs;
  for (const LegSide side : kSides) {
    // Seed §2.4: T_des = (0.3, 0, -0.8) m for the left leg; the right leg's mirror image.
    const V3 target = BipedLegs<double>::mirror(side, V3(0.3, 0.0, -0.8));
    const auto analytic = legs.ik(side, target, KneeBranch::kPositive);
    ASSERT_TRUE(analytic.ok());
    plantar::IkOptions<double> opt;
    opt.tolerance = 1e-6;  // seed: epsilon = 1e-6
    const auto numeric = legs.numeric_ik(side, target, V4(-1.57, 0.0, 0.8, -0.8), opt);
    ASSERT_TRUE(numeric.converged);
    EXPECT_LT((legs.foot_position(side, numeric.q) - target).norm(), 1e-6);
    EXPECT_LT((legs.foot_position(side, analytic.q_rad) - target).norm(), 1e-12);
    EXPECT_LT((numeric.q.head<3>() - analytic.q_rad.head<3>()).norm(), 1e-5);
  }
}

TEST(GaitKinematics, JacobianMatchesFiniteDifferences) {
  const BipedLegs<double> legs;
  std::mt19937 rng(5);
  const double h = 1e-6;
  for (const LegSide side : kSides) {
    for (int i = 0; i < 50; ++i) {
      const V4 q = random_pose(rng);
      const auto j = legs.jacobian(side, q);
      for (int k = 0; k < 4; ++k) {
        V4 dq = V4::Zero();
        dq(k) = h;
        const V3 dp =
            (legs.foot_position(side, q + dq) - legs.foot_position(side, q - dq)) / (2 * h);
        EXPECT_LT((j.block<3, 1>(0, k) - dp).norm(), 1e-7);
        // Angular: (dR/dq) R^T = [w]x.
        const Eigen::Matrix3d dr =
            (foot_rotation(legs, side, q + dq) - foot_rotation(legs, side, q - dq)) / (2 * h);
        const Eigen::Matrix3d w = dr * foot_rotation(legs, side, q).transpose();
        EXPECT_LT((j.block<3, 1>(3, k) - V3(w(2, 1), w(0, 2), w(1, 0))).norm(), 1e-7);
      }
    }
  }
}

TEST(GaitKinematics, StanceTorquesAndWrenchAreInverse) {
  const BipedLegs<double> legs;
  std::mt19937 rng(9);
  for (const LegSide side : kSides) {
    for (int i = 0; i < 50; ++i) {
      const V4 q = random_pose(rng);
      plantar::AnkleWrench<double> w;
      w.force_N = V3(20, -15, 200);
      w.ankle_moment_Nm = 4.0;
      const V4 tau = legs.stance_torques(side, q, w);
      // Virtual work: tau . qdot = -(f . v + m_a a . omega) for any qdot.
      const V4 qd(0.3, -0.2, 0.5, 0.1);
      const auto j = legs.jacobian(side, q);
      const double power = w.force_N.dot(j.topRows<3>() * qd) +
                           w.ankle_moment_Nm * legs.ankle_axis(side, q).dot(j.bottomRows<3>() * qd);
      EXPECT_NEAR(tau.dot(qd), -power, 1e-9);
      plantar::AnkleWrench<double> back;
      ASSERT_TRUE(legs.stance_wrench(side, q, tau, back));
      EXPECT_LT((back.force_N - w.force_N).norm(), 1e-8);
      EXPECT_NEAR(back.ankle_moment_Nm, w.ankle_moment_Nm, 1e-8);
    }
  }
}

TEST(GaitKinematics, StretchedLegHasNoWrenchAndNonFiniteIsRejected) {
  const BipedLegs<double> legs;
  plantar::AnkleWrench<double> w;
  w.force_N = V3(1, 2, 3);
  EXPECT_FALSE(legs.stance_wrench(LegSide::kLeft, V4(-1.5708, 0, 0, 0), V4(1, 1, 1, 1), w));
  EXPECT_FALSE(legs.stance_wrench(LegSide::kLeft, V4(NAN, 0, 1, 0), V4(1, 1, 1, 1), w));
  EXPECT_EQ(w.force_N, V3(1, 2, 3));  // untouched
  const auto far = legs.ik(LegSide::kRight, V3(0.0, -0.1, -2.0), KneeBranch::kPositive);
  EXPECT_EQ(far.status, plantar::Leg4IkStatus::kUnreachable);
  EXPECT_TRUE(far.q_rad.allFinite());
  EXPECT_EQ(legs.ik(LegSide::kLeft, V3(NAN, 0, -0.8), KneeBranch::kPositive).status,
            plantar::Leg4IkStatus::kNonFiniteInput);
}

TEST(GaitKinematics, FloatingBaseFootInWorld) {
  const BipedLegs<double> legs;
  const V4 q(-1.5, 0.1, 0.8, -0.9);
  const V3 base(1.0, 0.2, 0.9);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.3, V3::UnitZ()).toRotationMatrix() *
                            Eigen::AngleAxisd(0.05, V3::UnitX()).toRotationMatrix();
  const V3 p = plantar::body_to_world<double>(base, r, legs.foot_position(LegSide::kLeft, q));
  // Same point through a homogeneous transform of the whole chain.
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = base;
  EXPECT_LT((p - (t * legs.leg().chain().forward(q)).translation()).norm(), 1e-12);
}

// Static standing: the ground's forces at the soles' corners carry the weight with zero moment
// about the COM; their ZMP is the COM projection (seed §3.1).
TEST(GaitKinematics, StaticZmpEqualsComProjection) {
  // Trunk and four leg lumps (a static posture), COM projection by seed §3.1.
  const std::array<double, 5> masses{30.0, 2.5, 2.5, 2.5, 2.5};
  const std::array<V3, 5> points{V3(0.03, 0.02, 0.9), V3(0.05, 0.12, 0.6), V3(0.0, 0.15, 0.2),
                                 V3(0.02, -0.13, 0.6), V3(-0.01, -0.15, 0.2)};
  const auto com =
      plantar::com_projection<double>(std::span<const double>(masses), std::span<const V3>(points));
  ASSERT_TRUE(com.valid);
  // Corners of two 0.2 x 0.1 m soles; solve for the minimum-norm vertical forces that balance
  // gravity (force and moment about the origin) — an independent statics computation.
  std::vector<V3> corners;
  for (const double y : {0.15, -0.15}) {
    for (const double x : {-0.08, 0.12}) {
      for (const double dy : {-0.05, 0.05}) {
        corners.emplace_back(x, y + dy, 0.0);
      }
    }
  }
  const double weight = com.total_mass_kg * 9.81;
  Eigen::MatrixXd a(3, static_cast<Eigen::Index>(corners.size()));
  for (std::size_t i = 0; i < corners.size(); ++i) {
    a.col(static_cast<Eigen::Index>(i)) << 1.0, corners[i].y(), -corners[i].x();
  }
  Eigen::Vector3d rhs(weight, 0.0, 0.0);
  for (std::size_t i = 0; i < masses.size(); ++i) {  // moments of gravity about x and y
    rhs(1) += masses[i] * 9.81 * points[i].y();
    rhs(2) -= masses[i] * 9.81 * points[i].x();
  }
  const Eigen::VectorXd fz = a.transpose() * (a * a.transpose()).ldlt().solve(rhs);
  ASSERT_GT(fz.minCoeff(), 0.0);
  std::vector<V3> forces;
  for (Eigen::Index i = 0; i < fz.size(); ++i) {
    forces.emplace_back(0.0, 0.0, fz(i));
  }
  const auto zmp = plantar::zmp_from_point_forces<double>(std::span<const V3>(corners),
                                                          std::span<const V3>(forces));
  ASSERT_TRUE(zmp.ok());
  EXPECT_NEAR(zmp.zmp_m.x(), com.xy_m.x(), 1e-12);
  EXPECT_NEAR(zmp.zmp_m.y(), com.xy_m.y(), 1e-12);
  EXPECT_NEAR(zmp.total_force_N, weight, 1e-9);
}
