// The Panda contact plant's mismatch options (issue 26) against closed forms: the static
// equilibrium of a 50 N push under the Hunt-Crossley and stiffening laws and through a massive
// face on its skin; the force sensor's delay line; range checks that name the field.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "plantar/sim/panda_contact_plant.hpp"

namespace plantar::sim {
namespace {

constexpr double kAlpha = 800, kBeta = 20, kPush_N = 50;

class ContactMismatchTest : public ::testing::Test {
 protected:
  PandaParams params = load_panda_params(default_panda_config_path());
  PandaDynamics model = params.dynamics();

  SoftObjectParams object_below_tool(const ContactMismatch& m) const {
    SoftObjectParams o;
    o.stiffness_N_per_m = kAlpha;
    o.damping_Ns_per_m = kBeta;
    o.surface_point_m =
        model.chain().forward(panda_ready_pose()).translation() - Eigen::Vector3d(0, 0, 0.01);
    o.mismatch = m;
    return o;
  }

  // Gravity compensation + J^T (0, 0, -50 N) + joint damping, for `seconds`; the force each step.
  std::vector<double> push(PandaContactPlant& plant, double seconds) const {
    std::vector<double> forces;
    for (int k = 0; k < static_cast<int>(seconds * 1e3); ++k) {
      Pose3<double> pose;
      PandaDynamics::Jacobian jac;
      model.chain().forward_and_jacobian(plant.q(), pose, jac);
      const Eigen::Matrix<double, 6, 1> wrench =
          (Eigen::Matrix<double, 6, 1>() << 0, 0, -kPush_N, 0, 0, 0).finished();
      plant.set_torques(model.gravity_torques(plant.q()) + jac.transpose() * wrench -
                        5.0 * plant.qd());
      plant.advance(1e-3);
      forces.push_back(plant.contact_force_N());
    }
    return forces;
  }
};

TEST_F(ContactMismatchTest, HuntCrossleySettlesWhereItsPowerLawCarriesThePush) {
  ContactMismatch m;
  m.law = ContactLaw::kHuntCrossley;
  m.exponent = 1.5;
  m.reference_penetration_m = 0.05;
  PandaContactPlant plant(params, object_below_tool(m), panda_ready_pose(), PandaVector::Zero());
  push(plant, 4.0);
  // alpha z_r (z / z_r)^n = F  =>  z = z_r (F / (alpha z_r))^(1/n)
  const double z = 0.05 * std::pow(kPush_N / (kAlpha * 0.05), 1 / 1.5);
  EXPECT_NEAR(plant.contact_force_N(), kPush_N, 0.05);
  EXPECT_NEAR(plant.penetration_m(), z, 1e-4);
}

TEST_F(ContactMismatchTest, StiffeningFoamSettlesOnItsCubicLaw) {
  ContactMismatch m;
  m.law = ContactLaw::kStiffening;
  m.stiffening_length_m = 0.05;
  PandaContactPlant plant(params, object_below_tool(m), panda_ready_pose(), PandaVector::Zero());
  push(plant, 4.0);
  // alpha z (1 + (z/z_s)^2) = F, by bisection (monotonic in z).
  double lo = 0, hi = kPush_N / kAlpha;
  for (int i = 0; i < 100; ++i) {
    const double z = 0.5 * (lo + hi);
    (kAlpha * z * (1 + std::pow(z / 0.05, 2)) > kPush_N ? hi : lo) = z;
  }
  EXPECT_NEAR(plant.contact_force_N(), kPush_N, 0.05);
  EXPECT_NEAR(plant.penetration_m(), lo, 1e-4);
  EXPECT_LT(lo, kPush_N / kAlpha - 1e-3);  // really stiffer than the KV law
}

TEST_F(ContactMismatchTest, MassiveFaceCompressesMaterialAndSkinInSeries) {
  ContactMismatch m;
  m.object_mass_kg = 0.1;
  m.skin_stiffness_N_per_m = 2e4;
  PandaContactPlant plant(params, object_below_tool(m), panda_ready_pose(), PandaVector::Zero());
  push(plant, 4.0);
  EXPECT_NEAR(plant.contact_force_N(), kPush_N, 0.05);
  EXPECT_NEAR(plant.object_face_displacement_m(), kPush_N / kAlpha, 1e-4);
  EXPECT_NEAR(plant.penetration_m(), kPush_N / kAlpha + kPush_N / 2e4, 1e-4);
}

TEST_F(ContactMismatchTest, SensorReadsTheForceOfTheDelayAgo) {
  ContactMismatch m;
  m.force_sensor_delay_s = 0.003;
  PandaContactPlant plant(params, object_below_tool(m), panda_ready_pose(), PandaVector::Zero());
  std::vector<double> truth;
  for (int k = 0; k < 300; ++k) {
    const std::vector<double> f = push(plant, 1e-3);
    truth.push_back(f.front());
    if (k >= 3) {
      ASSERT_EQ(plant.sensed_force_N(), truth[static_cast<std::size_t>(k - 3)]) << k;
    } else {
      ASSERT_EQ(plant.sensed_force_N(), 0.0) << k;  // before the start: the object is untouched
    }
  }
  EXPECT_GT(truth.back(), 10.0);  // it really was pressing
}

TEST_F(ContactMismatchTest, BadValuesNameTheirField) {
  const auto message = [&](auto mutate) {
    ContactMismatch m;
    mutate(m);
    try {
      PandaContactPlant plant(params, object_below_tool(m), panda_ready_pose(),
                              PandaVector::Zero());
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message([](ContactMismatch& m) { m.exponent = 0.5; }).find("mismatch.exponent"),
            std::string::npos);
  EXPECT_NE(message([](ContactMismatch& m) { m.object_mass_kg = -1; }).find("object_mass_kg"),
            std::string::npos);
  EXPECT_NE(message([](ContactMismatch& m) { m.force_sensor_delay_s = NAN; })
                .find("force_sensor_delay_s"),
            std::string::npos);
  EXPECT_NE(message([](ContactMismatch& m) { m.skin_damping_ratio = 3; }).find("skin_damping_ratio"),
            std::string::npos);
}

}  // namespace
}  // namespace plantar::sim
