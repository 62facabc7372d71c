// Panda + soft-object plant (CVODE with root finding): energy conservation of the free arm,
// the work ledger under torques and in contact, a gravity-compensated hold, the static
// Kelvin-Voigt equilibrium, contact events at the right time.
#include <gtest/gtest.h>

#include <cmath>

#include "plantar/sim/panda_contact_plant.hpp"

namespace plantar::sim {
namespace {

PandaVector ready_pose() { return panda_ready_pose(); }

class PandaPlantTest : public ::testing::Test {
 protected:
  PandaParams params = load_panda_params(default_panda_config_path());
  SoftObjectParams far_object() const {
    SoftObjectParams o;
    o.stiffness_N_per_m = 800;
    o.damping_Ns_per_m = 20;
    o.surface_point_m = Eigen::Vector3d(0, 0, -10);  // never reached
    return o;
  }
  static double total(const ArmEnergy& e) { return e.kinetic_J + e.potential_J; }
};

TEST_F(PandaPlantTest, FreeArmConservesEnergy) {
  PandaVector qd0;
  qd0 << 0.5, -0.3, 0.8, 0.2, -1.0, 0.4, 1.5;
  PandaContactPlant plant(params, far_object(), ready_pose(), qd0);
  const double e0 = total(plant.energy());
  double swing = 0;
  for (int k = 0; k < 2000; ++k) {  // 2 s falling and swinging with zero torque
    plant.advance(1e-3);
    swing = std::max(swing, (plant.q() - ready_pose()).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(swing, 0.5);  // it really moved
  EXPECT_NEAR(total(plant.energy()), e0, 1e-5 * (1 + std::abs(e0)));
  EXPECT_TRUE(plant.events().empty());
}

TEST_F(PandaPlantTest, EnergyChangeEqualsActuatorWork) {
  PandaContactPlant plant(params, far_object(), ready_pose(), PandaVector::Zero());
  const double e0 = total(plant.energy());
  for (int k = 0; k < 1000; ++k) {
    PandaVector tau = plant.model().gravity_torques(plant.q());
    tau(0) += 5.0 * std::sin(0.01 * k);  // piecewise-constant torques, changing every step
    tau(3) += 3.0;
    plant.set_torques(tau);
    plant.advance(1e-3);
  }
  const ArmEnergy e = plant.energy();
  EXPECT_GT(std::abs(e.actuator_work_J), 1.0);
  EXPECT_NEAR(total(e) - e0, e.actuator_work_J, 1e-5 * (1 + std::abs(e.actuator_work_J)));
}

TEST_F(PandaPlantTest, GravityCompensationHoldsThePose) {
  PandaContactPlant plant(params, far_object(), ready_pose(), PandaVector::Zero());
  plant.set_torques(plant.model().gravity_torques(ready_pose()));
  plant.advance(1.0);
  EXPECT_LE((plant.q() - ready_pose()).cwiseAbs().maxCoeff(), 1e-7);
}

// Pushing down with 50 N (gravity compensation + J^T F + joint damping): the object settles
// at f = 50 N, z = 50 / alpha; touching is an event; the work ledger balances in contact.
TEST_F(PandaPlantTest, PushingSettlesAtTheKelvinVoigtEquilibrium) {
  const PandaDynamics model = params.dynamics();
  const Eigen::Vector3d tool0 = model.chain().forward(ready_pose()).translation();
  SoftObjectParams object = far_object();
  object.surface_point_m = tool0 - Eigen::Vector3d(0, 0, 0.01);  // 1 cm below the tool
  PandaContactPlant plant(params, object, ready_pose(), PandaVector::Zero());
  const double e0 = total(plant.energy());
  const double push_N = 50;
  double touch_time = -1;
  for (int k = 0; k < 4000; ++k) {
    Pose3<double> pose;
    PandaDynamics::Jacobian jac;
    model.chain().forward_and_jacobian(plant.q(), pose, jac);
    const Eigen::Matrix<double, 6, 1> wrench =
        (Eigen::Matrix<double, 6, 1>() << 0, 0, -push_N, 0, 0, 0).finished();
    const PandaVector tau =
        model.gravity_torques(plant.q()) + jac.transpose() * wrench - 5.0 * plant.qd();
    plant.set_torques(tau);
    plant.advance(1e-3);
    if (touch_time < 0 && !plant.events().empty()) touch_time = plant.events().front().time_s;
  }
  ASSERT_FALSE(plant.events().empty());
  EXPECT_EQ(plant.events().front().kind, ContactEventKind::kTouch);
  EXPECT_GT(touch_time, 0.0);
  EXPECT_LT(touch_time, 0.2);
  EXPECT_NEAR(plant.contact_force_N(), push_N, 0.05);
  EXPECT_NEAR(plant.penetration_m(), push_N / 800.0, 1e-4);
  const ArmEnergy e = plant.energy();
  EXPECT_GT(e.material_work_J, 0.5 * 0.5 * 800 * std::pow(push_N / 800.0, 2));
  EXPECT_NEAR(total(e) - e0, e.actuator_work_J - e.material_work_J, 1e-5);
}

TEST_F(PandaPlantTest, TouchEventIsLocatedWhereTheToolReachesTheSurface) {
  // A gravity-compensated arm whose tool starts moving straight down at 0.2 m/s, 2 mm above
  // the surface: over those 10 ms the tool velocity barely changes (only the Coriolis terms
  // act), so the root finder must report the touch at t = 2 mm / 0.2 m/s = 10 ms.
  const PandaDynamics model = params.dynamics();
  PandaDynamics::Jacobian jac;
  Pose3<double> pose;
  model.chain().forward_and_jacobian(ready_pose(), pose, jac);
  // q_dot that moves the tool straight down at 0.2 m/s (least norm).
  const Eigen::Matrix<double, 6, 1> twist =
      (Eigen::Matrix<double, 6, 1>() << 0, 0, -0.2, 0, 0, 0).finished();
  const PandaVector qd0 = jac.completeOrthogonalDecomposition().solve(twist);
  SoftObjectParams object = far_object();
  object.surface_point_m = pose.translation() - Eigen::Vector3d(0, 0, 0.002);
  PandaContactPlant plant(params, object, ready_pose(), qd0);
  plant.set_torques(model.gravity_torques(ready_pose()));
  plant.advance(0.02);
  ASSERT_FALSE(plant.events().empty());
  EXPECT_NEAR(plant.events().front().time_s, 0.002 / 0.2, 2e-4);
}

TEST_F(PandaPlantTest, NonFiniteTorqueIsRejected) {
  PandaContactPlant plant(params, far_object(), ready_pose(), PandaVector::Zero());
  PandaVector tau = PandaVector::Zero();
  tau(2) = std::nan("");
  EXPECT_THROW(plant.set_torques(tau), std::invalid_argument);
  EXPECT_TRUE(plant.torques().allFinite());
}

}  // namespace
}  // namespace plantar::sim
