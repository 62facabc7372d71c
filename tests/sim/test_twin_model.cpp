// The twin's robot description against the host's: biped.urdf's kinematics (compiled by MuJoCo)
// equal leg4/biped's D-H chain built from gait.toml's lengths at random joint angles and base
// poses (ankle positions and Jacobians, 1e-9), the sole footprint equals gait.toml/sole.toml,
// the masses and armatures equal gait.toml/joint_m107.toml; bad models are refused by name.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include "plantar/common/biped.hpp"
#include "plantar/sim/toml_reader.hpp"
#include "plantar/sim/twin/twin_plant.hpp"

namespace tw = plantar::sim::twin;
using plantar::BipedLegs;
using plantar::LegSide;

namespace {

std::string config_file(const std::string& name) {
  return std::filesystem::path(tw::default_twin_config_path()).parent_path() / name;
}

class TwinModel : public ::testing::Test {
 protected:
  tw::TwinPlant plant{tw::load_twin_config(tw::default_twin_config_path())};
  BipedLegs<double> legs{tw::load_gait_leg_geometry(config_file("gait.toml"))};
};

TEST_F(TwinModel, AnklePositionsAndJacobiansEqualTheHostsAtRandomAngles) {
  std::mt19937_64 rng(24);
  std::uniform_real_distribution<double> angle(-1.2, 1.2);
  const mjModel* m = plant.model();
  std::vector<double> jacp(3 * static_cast<std::size_t>(m->nv));
  std::vector<double> jacr(3 * static_cast<std::size_t>(m->nv));
  double worst_pos = 0, worst_jac = 0;
  for (int trial = 0; trial < 200; ++trial) {
    tw::JointArray q{};
    for (int i = 0; i < tw::kJoints; ++i) {
      q[static_cast<std::size_t>(i)] =
          tw::kHostOffset_rad[static_cast<std::size_t>(i)] + angle(rng);
    }
    const Eigen::Quaterniond base_q = Eigen::Quaterniond::UnitRandom();
    const Eigen::Vector3d base_p(angle(rng), angle(rng), 1 + angle(rng));
    plant.set_joint_state(q, tw::JointArray{}, tw::BasePose{base_p, base_q});
    const Eigen::Matrix3d r = base_q.toRotationMatrix();
    for (int s = 0; s < 2; ++s) {
      const LegSide side = s == 0 ? LegSide::kLeft : LegSide::kRight;
      Eigen::Vector4d qs;
      for (int k = 0; k < 4; ++k) {
        qs(k) = q[tw::joint_index(s, k)];
      }
      const int body = mj_name2id(m, mjOBJ_BODY,
                                  std::string(tw::kFootLinks[static_cast<std::size_t>(s)]).c_str());
      const Eigen::Vector3d host_ankle =
          plantar::body_to_world(base_p, r, legs.foot_position(side, qs));
      const Eigen::Vector3d twin_ankle =
          Eigen::Vector3d::Map(plant.data()->xpos + tw::mj_index(body, 3));
      worst_pos = std::max(worst_pos, (host_ankle - twin_ankle).norm());
      ASSERT_LT((host_ankle - twin_ankle).norm(), 1e-9) << "trial " << trial << " leg " << s;
      mj_jacBody(m, plant.data(), jacp.data(), jacr.data(), body);
      const Eigen::Matrix<double, 6, 4> host_j = legs.jacobian(side, qs);
      for (int k = 0; k < 4; ++k) {
        const int dof = m->jnt_dofadr[mj_name2id(
            m, mjOBJ_JOINT, std::string(tw::kJointNames[tw::joint_index(s, k)]).c_str())];
        Eigen::Vector3d lin, ang;
        for (int row = 0; row < 3; ++row) {
          lin(row) = jacp[tw::mj_index(row, m->nv, dof)];
          ang(row) = jacr[tw::mj_index(row, m->nv, dof)];
        }
        // Host Jacobian is in the body frame B; MuJoCo's in the world.
        const Eigen::Vector3d host_lin = r * host_j.col(k).head<3>();
        const Eigen::Vector3d host_ang = r * host_j.col(k).tail<3>();
        worst_jac = std::max({worst_jac, (host_lin - lin).norm(), (host_ang - ang).norm()});
        ASSERT_LT((host_lin - lin).norm(), 1e-9) << "trial " << trial << " joint " << 4 * s + k;
        ASSERT_LT((host_ang - ang).norm(), 1e-9) << "trial " << trial << " joint " << 4 * s + k;
      }
    }
  }
  RecordProperty("worst_ankle_error_m", std::to_string(worst_pos));
  RecordProperty("worst_jacobian_error", std::to_string(worst_jac));
}

TEST_F(TwinModel, SoleFootprintEqualsGaitAndSoleConfig) {
  const std::string gait = config_file("gait.toml");
  const toml::table groot = plantar::sim::parse_config_file(gait);
  const plantar::sim::TableReader g(groot, gait);
  const std::string sole = config_file("sole.toml");
  const toml::table sroot = plantar::sim::parse_config_file(sole);
  const auto box = plantar::sim::TableReader(sroot, sole).numbers<3>("mesh.box_size_m");
  const mjModel* m = plant.model();
  for (std::size_t f = 0; f < 2; ++f) {
    const int body = mj_name2id(m, mjOBJ_BODY, std::string(tw::kFootLinks[f]).c_str());
    double min_x = 1, max_x = -1, min_y = 1, max_y = -1, min_z = 1;
    int spheres = 0;
    for (int gi = 0; gi < m->ngeom; ++gi) {
      if (m->geom_bodyid[gi] != body) {
        continue;
      }
      ++spheres;
      const double* p = m->geom_pos + tw::mj_index(gi, 3);
      min_x = std::min(min_x, p[0]);
      max_x = std::max(max_x, p[0]);
      min_y = std::min(min_y, p[1]);
      max_y = std::max(max_y, p[1]);
      min_z = std::min(min_z, p[2] - m->geom_size[tw::mj_index(gi, 3)]);
    }
    EXPECT_EQ(spheres, 4);
    EXPECT_NEAR(-min_x, g.positive("robot.foot_heel_m"), 1e-12);
    EXPECT_NEAR(max_x, g.positive("robot.foot_toe_m"), 1e-12);
    EXPECT_NEAR(max_x - min_x, box[0], 1e-12);
    EXPECT_NEAR(max_y - min_y, box[1], 1e-12);
    EXPECT_NEAR(min_z, 0.0, 1e-12);  // the ankle point lies on the sole, as biped.hpp assumes
  }
}

TEST_F(TwinModel, MassAndArmatureEqualTheirConfigFiles) {
  const std::string gait = config_file("gait.toml");
  const toml::table root = plantar::sim::parse_config_file(gait);
  const plantar::sim::TableReader g(root, gait);
  EXPECT_NEAR(plant.total_mass_kg(), g.positive("robot.mass_kg"), 1e-9);
  const mjModel* m = plant.model();
  for (int i = 0; i < tw::kJoints; ++i) {
    const int dof = m->jnt_dofadr[mj_name2id(
        m, mjOBJ_JOINT, std::string(tw::kJointNames[static_cast<std::size_t>(i)]).c_str())];
    EXPECT_NEAR(m->dof_armature[dof], 1.5e-4 * 36 * 36, 1e-12);  // DESIGN.md §6: J_m N^2
    EXPECT_NEAR(m->dof_armature[dof], g.positive("robot.joint_armature_kgm2"), 1e-3);
    EXPECT_NEAR(m->dof_damping[dof], g.positive("robot.joint_damping_Nms_per_rad"), 1e-12);
  }
  // Legs are real: 3-4 kg each, not massless.
  double leg_kg = 0;
  for (int b = 2; b < m->nbody; ++b) {
    leg_kg += m->body_mass[b];
  }
  EXPECT_GT(leg_kg / 2, 3.0);
  EXPECT_LT(leg_kg / 2, 4.0);
}

TEST_F(TwinModel, ResetStandingPutsBothSolesOnTheGround) {
  plant.reset_standing(0.4);
  const tw::TwinTruth& t = plant.truth();
  for (const auto& f : t.feet) {
    EXPECT_NEAR(f.ankle_world_m.z(), 0.0, 1e-12);
    EXPECT_NEAR(std::abs(f.ankle_world_m.y()), 0.15, 1e-12);  // under the hips: d + l1
    EXPECT_NEAR(f.ankle_world_m.x(), 0.0, 1e-12);
  }
  EXPECT_NEAR(t.q_rad[0], -tw::kHalfPi, 1e-15);
  EXPECT_NEAR(t.q_rad[2], 0.4, 1e-15);
  RecordProperty("standing_com_height_m", std::to_string(t.com_world_m.z()));
}

// ---- bad input ----

std::string write_variant(const std::string& name, const std::string& from, const std::string& to) {
  std::ifstream in(config_file("biped.urdf"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  text.replace(pos, from.size(), to);
  std::string path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream(path) << text;
  return path;
}

void expect_refused(const std::string& path, const std::string& element, const std::string& why) {
  tw::TwinConfig c = tw::load_twin_config(tw::default_twin_config_path());
  c.model_path = path;
  try {
    tw::TwinPlant p(c);
    FAIL() << "accepted " << path;
  } catch (const tw::TwinError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(element), std::string::npos) << msg;
    EXPECT_NE(msg.find(why), std::string::npos) << msg;
  }
}

TEST(TwinModelBadInput, RefusesMalformedAndInconsistentUrdfs) {
  expect_refused(write_variant("twin_bad_xml.urdf", "</robot>", "</robo>"), "MuJoCo URDF compiler",
                 "");
  expect_refused(write_variant("twin_bad_name.urdf", "name=\"l_knee\"", "name=\"l_knee_x\""),
                 "joint 'l_knee_x'", "expected joint 'l_knee'");
  expect_refused(write_variant("twin_bad_limit.urdf", "lower=\"-0.05\" upper=\"2.4\"",
                               "lower=\"2.5\" upper=\"2.4\""),
                 "<limit>", "lower < upper");
  expect_refused(
      write_variant("twin_bad_mass.urdf", "<mass value=\"32.8\"/>", "<mass value=\"30\"/>"),
      "total link mass", "gait.toml");
  expect_refused(write_variant("twin_bad_type.urdf", "name=\"r_knee\" type=\"revolute\"",
                               "name=\"r_knee\" type=\"continuous\""),
                 "joint 'r_knee'", "revolute");
}

TEST(TwinModelBadInput, RefusesBadConfigKeysByFileAndKey) {
  const std::string path = (std::filesystem::temp_directory_path() / "twin_bad.toml").string();
  std::ifstream in(tw::default_twin_config_path());
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("timestep_s = 0.0005"), 19, "timestep_s = -1.0");
  std::ofstream(path) << text;
  try {
    (void)tw::load_twin_config(path);
    FAIL();
  } catch (const tw::TwinError& e) {
    EXPECT_NE(std::string(e.what()).find("sim.timestep_s"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST_F(TwinModel, NonFiniteTorqueStopsTheRunNamingTwinAndTime) {
  plant.step();
  tw::JointArray tau{};
  tau[2] = std::nan("");
  try {
    plant.set_joint_torques_Nm(tau);
    FAIL();
  } catch (const tw::TwinError& e) {
    EXPECT_NE(std::string(e.what()).find("twin at t = "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("l_knee"), std::string::npos) << e.what();
  }
}

// The trunk IMU against closed forms. Dropped with every joint at rest and no contact, the
// robot falls as one rigid body: the accelerometer's specific force is zero, the gyro reads its
// bias; the sample spread is the white-noise density times sqrt(1 / (2 dt)).
TEST_F(TwinModel, TrunkImuInFreeFallReadsZeroForceBiasAndTheConfiguredNoise) {
  plant.mutable_model()->opt.disableflags |= mjDSBL_CONTACT;
  plant.set_joint_state(tw::kHostOffset_rad, {},
                        {Eigen::Vector3d(0, 0, 5), Eigen::Quaterniond::Identity()});
  const tw::TwinConfig& c = plant.config();
  const int n = 2000;
  Eigen::Vector3d gyro_sum = Eigen::Vector3d::Zero(), accel_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_sq = Eigen::Vector3d::Zero(), accel_sq = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    plant.step();
    const tw::ImuSample s = plant.trunk_imu();
    gyro_sum += s.gyro_body_radps;
    accel_sum += s.accel_body_mps2;
    gyro_sq += s.gyro_body_radps.cwiseProduct(s.gyro_body_radps);
    accel_sq += s.accel_body_mps2.cwiseProduct(s.accel_body_mps2);
  }
  const double dt = plant.timestep_s();
  const double gyro_sigma =
      c.imu.gyro_noise_density_dps_per_rtHz * M_PI / 180 * std::sqrt(0.5 / dt);
  const double accel_sigma =
      c.imu.accel_noise_density_ug_per_rtHz * 1e-6 * c.imu.gravity_mps2 * std::sqrt(0.5 / dt);
  const double bias_max = c.imu.gyro_bias_max_dps * M_PI / 180;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d gyro_mean = gyro_sum / n, accel_mean = accel_sum / n;
    EXPECT_NEAR(accel_mean(k), 0.0, 5 * accel_sigma / std::sqrt(n));  // free fall: no force
    EXPECT_LE(std::abs(plant.trunk_gyro_bias_radps()(k)), bias_max);
    EXPECT_NEAR(gyro_mean(k), plant.trunk_gyro_bias_radps()(k), 5 * gyro_sigma / std::sqrt(n));
    const double gyro_sd = std::sqrt(gyro_sq(k) / n - gyro_mean(k) * gyro_mean(k));
    const double accel_sd = std::sqrt(accel_sq(k) / n - accel_mean(k) * accel_mean(k));
    EXPECT_NEAR(gyro_sd, gyro_sigma, 0.1 * gyro_sigma);  // 2000 samples: sd within ~3 %
    EXPECT_NEAR(accel_sd, accel_sigma, 0.1 * accel_sigma);
  }
}

// MuJoCo's fatal errors (mju_error, whose default handler exits the process) become TwinErrors.
TEST_F(TwinModel, MujocoErrorsBecomeTwinErrorsNotExits) {
  EXPECT_THROW(mj_stackAlloc(plant.mutable_data(), 1 << 30), tw::TwinError);  // stack overflow
}

// MuJoCo answers a bad acceleration by resetting the state (a warning only); the twin stops.
TEST_F(TwinModel, DivergingStateStopsTheRunInsteadOfMujocosSilentReset) {
  tw::JointArray tau{};
  tau[2] = 1e300;  // finite, but the acceleration overflows
  plant.set_joint_torques_Nm(tau);
  try {
    for (int k = 0; k < 10; ++k) {
      plant.step();
    }
    FAIL() << "no error";
  } catch (const tw::TwinError& e) {
    EXPECT_NE(std::string(e.what()).find("twin at t = "), std::string::npos) << e.what();
    RecordProperty("message", e.what());
  }
}

}  // namespace
