// D-H chains: link transforms against products of elementary motions, the two conventions
// against each other, FK against closed forms (planar arm, Panda at zero), the geometric
// Jacobian against finite differences, and damped least-squares IK.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Geometry>

#include "plantar/common/kinematics.hpp"
#include "plantar_test.hpp"
#include "test_rng.hpp"

namespace {

using plantar::DhChain;
using plantar::DhConvention;
using plantar::DhLink;
using plantar::JointType;
using Pose = plantar::Pose3<double>;
using V3 = Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

using Rng = plantar::test::XorShift64Star;

Pose rot_x(double a) {
  return Pose(Eigen::AngleAxisd(a, V3::UnitX()));
}
Pose rot_z(double a) {
  return Pose(Eigen::AngleAxisd(a, V3::UnitZ()));
}
Pose trans(double x, double y, double z) {
  return Pose(Eigen::Translation3d(x, y, z));
}

double pose_distance(const Pose& a, const Pose& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

// Franka Panda, Craig (modified) D-H of DESIGN.md §6, flange d = 0.107 as the tool.
DhChain<double, 7> panda() {
  const std::array<DhLink<double>, 7> links{{
      {0.0, 0.0, 0.333, 0.0, JointType::kRevolute},
      {0.0, -kPi / 2, 0.0, 0.0, JointType::kRevolute},
      {0.0, kPi / 2, 0.316, 0.0, JointType::kRevolute},
      {0.0825, kPi / 2, 0.0, 0.0, JointType::kRevolute},
      {-0.0825, -kPi / 2, 0.384, 0.0, JointType::kRevolute},
      {0.0, kPi / 2, 0.0, 0.0, JointType::kRevolute},
      {0.088, kPi / 2, 0.0, 0.0, JointType::kRevolute},
  }};
  return DhChain<double, 7>(links, DhConvention::kModified, Pose::Identity(), trans(0, 0, 0.107));
}

// A mixed chain with a prismatic joint and arbitrary parameters.
std::array<DhLink<double>, 4> random_links(Rng& rng) {
  std::array<DhLink<double>, 4> links;
  for (int i = 0; i < 4; ++i) {
    links[static_cast<std::size_t>(i)] = {rng.uniform(-0.5, 0.5), rng.uniform(-kPi, kPi),
                                          rng.uniform(-0.3, 0.3), rng.uniform(-kPi, kPi),
                                          i == 2 ? JointType::kPrismatic : JointType::kRevolute};
  }
  return links;
}

}  // namespace

PT_TEST(Dh, LinkTransformsAreProductsOfElementaryMotions) {
  Rng rng{1};
  for (int trial = 0; trial < 20; ++trial) {
    const DhLink<double> link{rng.uniform(-1, 1), rng.uniform(-kPi, kPi), rng.uniform(-1, 1),
                              rng.uniform(-kPi, kPi),
                              trial % 3 == 0 ? JointType::kPrismatic : JointType::kRevolute};
    const double q = rng.uniform(-2, 2);
    const bool rev = link.type == JointType::kRevolute;
    const double theta = link.theta_rad + (rev ? q : 0.0);
    const double d = link.d_m + (rev ? 0.0 : q);
    const Pose standard =
        rot_z(theta) * trans(0, 0, d) * trans(link.a_m, 0, 0) * rot_x(link.alpha_rad);
    const Pose modified =
        rot_x(link.alpha_rad) * trans(link.a_m, 0, 0) * rot_z(theta) * trans(0, 0, d);
    PT_EXPECT_NEAR(pose_distance(plantar::dh_transform(link, q, DhConvention::kStandard), standard),
                   0.0, 1e-15);
    PT_EXPECT_NEAR(pose_distance(plantar::dh_transform(link, q, DhConvention::kModified), modified),
                   0.0, 1e-15);
  }
}

PT_TEST(Dh, PlanarArmClosedFormInBothConventions) {
  const double l1 = 0.4;
  const double l2 = 0.5;
  // Standard: a_i on each row. Modified: a_{i-1} shifts down a row, the last length is a tool.
  const DhChain<double, 2> standard(
      {{{l1, 0, 0, 0, JointType::kRevolute}, {l2, 0, 0, 0, JointType::kRevolute}}},
      DhConvention::kStandard);
  const DhChain<double, 2> modified(
      {{{0, 0, 0, 0, JointType::kRevolute}, {l1, 0, 0, 0, JointType::kRevolute}}},
      DhConvention::kModified, Pose::Identity(), trans(l2, 0, 0));
  for (double a : {0.0, 0.3, -1.2}) {
    for (double b : {0.0, 0.7, 2.5}) {
      const V3 expected(l1 * std::cos(a) + l2 * std::cos(a + b),
                        l1 * std::sin(a) + l2 * std::sin(a + b), 0);
      PT_EXPECT_NEAR((standard.forward(Eigen::Vector2d(a, b)).translation() - expected).norm(), 0.0,
                     1e-15);
      PT_EXPECT_NEAR((modified.forward(Eigen::Vector2d(a, b)).translation() - expected).norm(), 0.0,
                     1e-15);
    }
  }
}

PT_TEST(Dh, PandaFlangeAtZeroConfiguration) {
  // Franka's documented zero pose: flange at (0.088, 0, 0.926) m (0.333 + 0.316 + 0.384 - 0.107
  // up, 0.0825 - 0.0825 + 0.088 forward), flange z axis pointing down.
  const Pose flange = panda().forward(Eigen::Matrix<double, 7, 1>::Zero());
  PT_EXPECT_NEAR((flange.translation() - V3(0.088, 0, 0.926)).norm(), 0.0, 1e-15);
  PT_EXPECT_NEAR((flange.linear().col(2) - V3(0, 0, -1)).norm(), 0.0, 1e-15);
}

PT_TEST(Dh, ModifiedChainEqualsShiftedStandardChain) {
  // Rx(alpha_{i-1}) Tx(a_{i-1}) Rz Tz ... regroups as Rx(alpha_0) Tx(a_0) times standard links
  // whose (a_i, alpha_i) come from the next modified row (the last ones zero): same joints,
  // so FK and the geometric Jacobian must agree exactly.
  Rng rng{2};
  for (int trial = 0; trial < 10; ++trial) {
    const auto mod_links = random_links(rng);
    std::array<DhLink<double>, 4> std_links;
    for (int i = 0; i < 4; ++i) {
      const auto& m = mod_links[static_cast<std::size_t>(i)];
      const bool last = i == 3;
      std_links[static_cast<std::size_t>(i)] = {
          last ? 0.0 : mod_links[static_cast<std::size_t>(i) + 1].a_m,
          last ? 0.0 : mod_links[static_cast<std::size_t>(i) + 1].alpha_rad, m.d_m, m.theta_rad,
          m.type};
    }
    const Pose base = rot_x(mod_links[0].alpha_rad) * trans(mod_links[0].a_m, 0, 0);
    const DhChain<double, 4> modified(mod_links, DhConvention::kModified);
    const DhChain<double, 4> standard(std_links, DhConvention::kStandard, base);
    const Eigen::Vector4d q(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-0.2, 0.2),
                            rng.uniform(-2, 2));
    PT_EXPECT_NEAR(pose_distance(modified.forward(q), standard.forward(q)), 0.0, 1e-14);
    PT_EXPECT_NEAR((modified.jacobian(q) - standard.jacobian(q)).cwiseAbs().maxCoeff(), 0.0, 1e-14);
  }
}

PT_TEST(Dh, GeometricJacobianMatchesFiniteDifferences) {
  Rng rng{3};
  const double h = 1e-6;
  for (DhConvention conv : {DhConvention::kStandard, DhConvention::kModified}) {
    const DhChain<double, 4> chain(random_links(rng), conv, rot_z(0.3) * trans(0.1, 0, 0.2),
                                   trans(0.05, -0.02, 0.1));
    const Eigen::Vector4d q(0.3, -0.8, 0.1, 1.2);
    const Eigen::Matrix<double, 6, 4> jac = chain.jacobian(q);
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector4d dq = Eigen::Vector4d::Unit(i) * h;
      const Pose plus = chain.forward(q + dq);
      const Pose minus = chain.forward(q - dq);
      const V3 v = (plus.translation() - minus.translation()) / (2 * h);
      const Eigen::AngleAxisd dr(plus.linear() * minus.linear().transpose());
      const V3 w = dr.angle() * dr.axis() / (2 * h);
      PT_EXPECT_NEAR((jac.col(i).head<3>() - v).norm(), 0.0, 1e-8);
      PT_EXPECT_NEAR((jac.col(i).tail<3>() - w).norm(), 0.0, 1e-8);
    }
  }
}

PT_TEST(Ik, PandaPoseFromPerturbedGuess) {
  const auto arm = panda();
  Rng rng{4};
  const int trials = plantar::test::kOnMcu ? 3 : 20;
  for (int t = 0; t < trials; ++t) {
    Eigen::Matrix<double, 7, 1> q_true;
    for (int i = 0; i < 7; ++i) {
      q_true(i) = rng.uniform(-1.5, 1.5);
    }
    q_true(3) = rng.uniform(-2.5, -0.5);  // elbow bent, away from the stretched singularity
    const Pose target = arm.forward(q_true);
    Eigen::Matrix<double, 7, 1> q0 = q_true;
    for (int i = 0; i < 7; ++i) {
      q0(i) += rng.uniform(-0.3, 0.3);
    }
    const auto r = plantar::solve_ik_pose(arm, target, q0);
    PT_EXPECT_TRUE(r.converged);
    PT_EXPECT_TRUE(r.status == plantar::IkStatus::kConverged);
    PT_EXPECT_LE(r.residual, 1e-10);
    const Pose reached = arm.forward(r.q);
    PT_EXPECT_NEAR((reached.translation() - target.translation()).norm(), 0.0, 1e-10);
    PT_EXPECT_NEAR((reached.linear() - target.linear()).norm(), 0.0, 1e-8);
  }
}

PT_TEST(Ik, StartsAtSingularConfiguration) {
  // q = 0 stretches the Panda upright (a singular configuration); damping still moves it.
  const auto arm = panda();
  const V3 target(0.4, 0.2, 0.5);
  const auto r = plantar::solve_ik_position(arm, target, Eigen::Matrix<double, 7, 1>::Zero());
  PT_EXPECT_TRUE(r.converged);
  PT_EXPECT_NEAR((arm.forward(r.q).translation() - target).norm(), 0.0, 1e-10);
}

PT_TEST(Ik, UnreachableTargetReturnsClosestConfiguration) {
  // 3 m away: beyond the summed link lengths (< 1.3 m), so no configuration reaches it. The
  // closest reachable points lie toward the target: residual >= |target - shoulder| - reach.
  const auto arm = panda();
  const V3 target(3.0, 0.0, 0.333);
  const Eigen::Matrix<double, 7, 1> q0 =
      (Eigen::Matrix<double, 7, 1>() << 0, 0.3, 0, -1.0, 0, 1.0, 0).finished();
  const double start = (arm.forward(q0).translation() - target).norm();
  const auto r = plantar::solve_ik_position(arm, target, q0);
  PT_EXPECT_FALSE(r.converged);
  PT_EXPECT_TRUE(r.status == plantar::IkStatus::kStalled ||
                 r.status == plantar::IkStatus::kMaxIterations);
  PT_EXPECT_TRUE(r.q.allFinite());
  PT_EXPECT_LT(r.residual, start);
  const double shoulder_reach = 0.316 + 0.384 + 0.0825 + 0.0825 + 0.088 + 0.107;  // upper bound
  PT_EXPECT_GE(r.residual, 3.0 - shoulder_reach);
  PT_EXPECT_NEAR(r.residual, (arm.forward(r.q).translation() - target).norm(), 1e-12);
}

PT_TEST(Ik, NonFiniteInputIsFlagged) {
  const auto arm = panda();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix<double, 7, 1> q0 = Eigen::Matrix<double, 7, 1>::Constant(0.1);
  const auto r = plantar::solve_ik_position(arm, V3(nan, 0, 0.5), q0);
  PT_EXPECT_FALSE(r.converged);
  PT_EXPECT_TRUE(r.status == plantar::IkStatus::kNonFiniteInput);
  PT_EXPECT_TRUE(r.q == q0);
  Eigen::Matrix<double, 7, 1> bad_q0 = q0;
  bad_q0(2) = std::numeric_limits<double>::infinity();
  const auto r2 = plantar::solve_ik_position(arm, V3(0.4, 0, 0.5), bad_q0);
  PT_EXPECT_TRUE(r2.status == plantar::IkStatus::kNonFiniteInput);
  PT_EXPECT_TRUE(r2.q.allFinite());
  Pose bad_pose = Pose::Identity();
  bad_pose.translation().x() = nan;
  PT_EXPECT_TRUE(plantar::solve_ik_pose(arm, bad_pose, q0).status ==
                 plantar::IkStatus::kNonFiniteInput);
}
