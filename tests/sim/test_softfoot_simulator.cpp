// SoftFoot quasi-static simulator (sim/softfoot_simulator.hpp): the configuration, the zero-load
// posture, global and per-body balance of every reported force (recomputed here from the forces
// alone), mirror symmetry, the contact set, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "plantar/common/softfoot_model.hpp"
#include "plantar/sim/softfoot_simulator.hpp"

namespace {

using namespace plantar;
using softfoot::Vec2;

constexpr double kLoad_N = 12.0;
constexpr double kFixedTop_m = 0.013;  // heel and metacarpus posts (the experiment's choice)

sim::SoftFootParams default_params() {
  return sim::load_softfoot_params(sim::default_softfoot_config_path());
}

// Heel and metacarpus on posts, a sliding post of height top under fascia phalanx k (1..6).
sim::Terrain experiment_terrain(const softfoot::SoftFootModel& m, int phalanx, double top_m) {
  return {{m.pads[softfoot::kHeelPad].centre_m.x(), 0.015, kFixedTop_m},
          {m.pads[softfoot::kMetacarpusPad].centre_m.x(), 0.015, kFixedTop_m},
          {m.pads[phalanx].centre_m.x(), 0.009, top_m}};
}

sim::Terrain flat_terrain(const softfoot::SoftFootModel& m) {
  return {{m.pads[softfoot::kHeelPad].centre_m.x(), 0.015, kFixedTop_m},
          {m.pads[softfoot::kMetacarpusPad].centre_m.x(), 0.015, kFixedTop_m}};
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string write_temp(const std::string& name, const std::string& text) {
  std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

struct Wrench {
  Vec2 force = Vec2::Zero();
  double moment = 0;  // about the world origin
  void add(const Vec2& at, const Vec2& f) {
    force += f;
    moment += softfoot::cross(at, f);
  }
};

// Every force and torque on every body, rebuilt from the reported forces and the posture.
std::array<Wrench, softfoot::kBodyCount> body_wrenches(const softfoot::SoftFootModel& m,
                                                       const sim::SoftFootEquilibrium& eq) {
  std::array<Wrench, softfoot::kBodyCount> w{};
  const auto& poses = eq.poses;
  // A joint: force on body_b from body_a at `at`, spring torque -τ on b and +τ on a.
  const auto add_joint = [&](int body_a, int body_b, const Vec2& at, const Vec2& force,
                             double tau) {
    w[body_b].add(at, force);
    w[body_a].add(at, -force);
    w[body_b].moment -= tau;
    w[body_a].moment += tau;
  };
  for (int i = 0; i < softfoot::kPinCount; ++i) {
    const auto& pin = m.pins[i];
    add_joint(pin.body_a, pin.body_b, softfoot::world_point(poses[pin.body_b], pin.point_m),
              eq.pin_force_N[i],
              softfoot::pin_spring_torque_Nm(
                  pin, softfoot::relative_angle_rad(poses, pin.body_a, pin.body_b)));
  }
  for (int i = 0; i < softfoot::kPairCount; ++i) {
    const auto& pair = m.pairs[i];
    add_joint(pair.body_a, pair.body_b, softfoot::pair_contact_point(pair, poses),
              eq.pair_force_N[i],
              softfoot::pair_spring_torque_Nm(
                  pair, softfoot::relative_angle_rad(poses, pair.body_a, pair.body_b)));
  }
  const softfoot::TendonGeometry tendon = softfoot::tendon_geometry(m, poses);
  for (int k = 0; k < softfoot::kRoutePointCount; ++k) {
    w[m.tendon_route[k].body].add(tendon.points_m[k], eq.tendon_tension_N * tendon.unit_force[k]);
  }
  for (int k = 0; k < softfoot::kPadCount; ++k) {
    w[m.pads[k].body].add(eq.pads[k].centre_m, Vec2{0.0, eq.pads[k].force_N});
  }
  const Vec2 ankle = softfoot::world_point(poses[m.load_body], m.load_point_m);
  w[m.load_body].add(ankle, Vec2{eq.guide_force_x_N, eq.hold_force_y_N - eq.load_N});
  w[m.load_body].moment +=
      eq.hold_moment_Nm - softfoot::leg_ankle_torque_Nm(m, poses[m.load_body].angle_rad);
  return w;
}

void expect_every_body_balanced(const softfoot::SoftFootModel& m,
                                const sim::SoftFootEquilibrium& eq) {
  const auto w = body_wrenches(m, eq);
  for (int b = 0; b < softfoot::kBodyCount; ++b) {
    EXPECT_LT(w[b].force.norm(), 1e-9) << softfoot::kBodyNames[b];
    EXPECT_LT(std::abs(w[b].moment), 1e-9) << softfoot::kBodyNames[b];
  }
}

double pad_force_sum(const sim::SoftFootEquilibrium& eq) {
  double sum = 0;
  for (const auto& pad : eq.pads) {
    sum += pad.force_N;
  }
  return sum;
}

TEST(SoftFootParams, DerivedGeometryIsTheDocumentedOne) {
  const auto p = default_params();
  const auto& m = p.model;
  const double pad_x_mm[] = {47, 71, 95, 119, 143, 167};
  for (int i = 0; i < softfoot::kFasciaPhalanges; ++i) {
    EXPECT_NEAR(m.pads[softfoot::kFirstFasciaPad + i].centre_m.x(), pad_x_mm[i] * 1e-3, 1e-12);
  }
  EXPECT_NEAR(m.pairs[softfoot::kClosingPair].centre_b_m.x(), 0.184, 1e-12);
  EXPECT_NEAR(m.pads[softfoot::kMetacarpusPad].centre_m.x(), 0.199, 1e-12);
  EXPECT_NEAR(m.pads[softfoot::kToeTipPad].centre_m.x(), 0.258, 1e-12);
  EXPECT_EQ(m.tendon_route.front().body, softfoot::kHeel);
  EXPECT_EQ(m.tendon_route.back().body, softfoot::kToe2);
  // Every pair's design centres are 2R apart along its design direction.
  for (const auto& pair : m.pairs) {
    EXPECT_NEAR((pair.centre_b_m - pair.centre_a_m -
                 2.0 * pair.radius_m * softfoot::direction(pair.design_direction_rad))
                    .norm(),
                0.0, 1e-15);
  }
  EXPECT_EQ(m.imus[12].body, softfoot::kFrontArch);
}

TEST(SoftFootParams, MissingOrUnphysicalKeysAreNamed) {
  const std::string text = read_file(sim::default_softfoot_config_path());
  const std::string missing = write_temp(
      "softfoot_missing.toml", std::regex_replace(text, std::regex("\nphalanx_length_mm = 14.0"),
                                                  "\n", std::regex_constants::format_first_only));
  try {
    sim::load_softfoot_params(missing);
    FAIL() << "no ConfigError";
  } catch (const sim::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("fascia.phalanx_length_mm"), std::string::npos)
        << e.what();
  }
  const std::string negative = write_temp(
      "softfoot_negative.toml",
      std::regex_replace(text, std::regex("stiffness_N_per_m = 1.0e5"), "stiffness_N_per_m = -1"));
  EXPECT_THROW(sim::load_softfoot_params(negative), sim::ConfigError);
  const std::string body = write_temp(
      "softfoot_body.toml", std::regex_replace(text, std::regex("\"f6\", \"h\""), "\"f7\", \"h\""));
  EXPECT_THROW(sim::load_softfoot_params(body), sim::ConfigError);
}

TEST(SoftFootSimulator, WithoutPretensionTheZeroLoadPostureIsTheDesignPosture) {
  auto p = default_params();
  p.zero_load_tendon_tension_N = 0.0;
  const sim::SoftFootSimulator sim(p);
  const auto eq = sim.zero_load();
  for (int b = 0; b < softfoot::kBodyCount; ++b) {
    EXPECT_NEAR(eq.poses[b].x_m, 0.0, 1e-12) << b;
    EXPECT_NEAR(eq.poses[b].y_m, 0.0, 1e-12) << b;
    EXPECT_NEAR(eq.poses[b].angle_rad, 0.0, 1e-12) << b;
  }
  EXPECT_EQ(eq.tendon_tension_N, 0.0);
  for (const auto& f : eq.pin_force_N) {
    EXPECT_LT(f.norm(), 1e-10);
  }
  for (const auto& f : eq.pair_force_N) {
    EXPECT_LT(f.norm(), 1e-10);
  }
}

TEST(SoftFootSimulator, ZeroLoadPostureIsSelfEquilibrated) {
  const auto p = default_params();
  const sim::SoftFootSimulator sim(p);
  const auto eq = sim.zero_load();
  // The pretension holds: the simulator chose the rest length for it.
  EXPECT_NEAR(eq.tendon_tension_N, p.zero_load_tendon_tension_N, 1e-9);
  // No external force is needed to hold the unloaded foot.
  EXPECT_LT(std::abs(eq.hold_force_y_N), 1e-9);
  EXPECT_LT(std::abs(eq.hold_moment_Nm), 1e-9);
  EXPECT_LT(std::abs(eq.guide_force_x_N), 1e-9);
  EXPECT_EQ(pad_force_sum(eq), 0.0);
  expect_every_body_balanced(sim.params().model, eq);
  // The pretension curls the toe down and arches the fascia (front phalanges point down).
  EXPECT_LT(eq.poses[softfoot::kToe2].angle_rad, eq.poses[softfoot::kToe1].angle_rad);
  EXPECT_LT(eq.poses[softfoot::kToe1].angle_rad, 0.0);
  EXPECT_GT(eq.poses[softfoot::kFascia1].angle_rad, 0.0);
  EXPECT_LT(eq.poses[softfoot::kFascia1 + 5].angle_rad, 0.0);
}

TEST(SoftFootSimulator, GlobalAndPerBodyBalanceWithAnObstacle) {
  const auto p = default_params();
  const sim::SoftFootSimulator sim(p);
  const auto& m = sim.params().model;
  for (const int phalanx : {1, 3, 6}) {
    const auto eq = sim.solve(experiment_terrain(m, phalanx, 0.019), kLoad_N);
    EXPECT_NEAR(pad_force_sum(eq), kLoad_N, 1e-9);
    EXPECT_LT(std::abs(eq.guide_force_x_N), 1e-9);
    // Moment of the external forces about the world origin.
    double moment = 0;
    for (const auto& pad : eq.pads) {
      moment += pad.centre_m.x() * pad.force_N;
    }
    const Vec2 ankle = softfoot::world_point(eq.poses[m.load_body], m.load_point_m);
    moment -= ankle.x() * kLoad_N + ankle.y() * eq.guide_force_x_N;
    EXPECT_LT(std::abs(moment), 1e-9);
    expect_every_body_balanced(m, eq);
    EXPECT_LT(eq.max_residual, 1e-9);
  }
}

TEST(SoftFootSimulator, ExperimentContactSetIsHeelPhalanxMetacarpus) {
  const sim::SoftFootSimulator sim(default_params());
  const auto& m = sim.params().model;
  for (const int phalanx : {1, 2, 5}) {
    for (const double top : {0.007, 0.019}) {
      const auto eq = sim.solve(experiment_terrain(m, phalanx, top), kLoad_N);
      for (int k = 0; k < softfoot::kPadCount; ++k) {
        const bool expected =
            k == softfoot::kHeelPad || k == softfoot::kMetacarpusPad || k == phalanx;
        EXPECT_EQ(eq.pads[k].touching, expected) << "phalanx " << phalanx << " pad " << k;
        EXPECT_EQ(eq.pads[k].force_N > 0, expected);
      }
      EXPECT_GT(eq.tendon_tension_N, 0.0);  // taut
    }
  }
}

TEST(SoftFootSimulator, HigherObstacleCarriesMore) {
  const sim::SoftFootSimulator sim(default_params());
  const auto& m = sim.params().model;
  double previous = 0;
  for (const double top : {0.007, 0.011, 0.015, 0.019}) {
    const auto eq = sim.solve(experiment_terrain(m, 3, top), kLoad_N);
    EXPECT_GT(eq.pads[3].force_N, previous);
    previous = eq.pads[3].force_N;
  }
}

// The design is mirror-symmetric about the ankle but for the toe, which only acts through the
// tendon: a flat floor splits the load evenly, and obstacle k mirrors obstacle 7 - k.
TEST(SoftFootSimulator, MirrorSymmetricCasesGiveMirroredForces) {
  const sim::SoftFootSimulator sim(default_params());
  const auto& m = sim.params().model;
  const auto flat = sim.solve(flat_terrain(m), kLoad_N);
  EXPECT_NEAR(flat.pads[softfoot::kHeelPad].force_N, 0.5 * kLoad_N, 1e-7);
  EXPECT_NEAR(flat.pads[softfoot::kMetacarpusPad].force_N, 0.5 * kLoad_N, 1e-7);
  for (const int phalanx : {1, 2, 3}) {
    const auto a = sim.solve(experiment_terrain(m, phalanx, 0.015), kLoad_N);
    const auto b = sim.solve(experiment_terrain(m, 7 - phalanx, 0.015), kLoad_N);
    EXPECT_NEAR(a.pads[softfoot::kHeelPad].force_N, b.pads[softfoot::kMetacarpusPad].force_N, 1e-7);
    EXPECT_NEAR(a.pads[phalanx].force_N, b.pads[7 - phalanx].force_N, 1e-7);
    EXPECT_NEAR(a.tendon_tension_N, b.tendon_tension_N, 1e-6);
    EXPECT_NEAR(a.poses[softfoot::kHeel].angle_rad, -b.poses[softfoot::kMetacarpus].angle_rad,
                1e-8);
  }
}

// The same foot reflected x -> -x on the reflected terrain gives the reflected posture and the
// same pad forces: nothing in the solver prefers a direction.
TEST(SoftFootSimulator, ReflectedFootOnReflectedTerrainIsTheReflection) {
  const auto p = default_params();
  auto q = p;
  q.model = sim::mirrored(p.model);
  const sim::SoftFootSimulator sim_p(p), sim_q(q);
  const auto terrain = experiment_terrain(p.model, 2, 0.011);
  sim::Terrain reflected = terrain;
  for (auto& post : reflected) {
    post.x_m = -post.x_m;
  }
  const auto a = sim_p.solve(terrain, kLoad_N);
  const auto b = sim_q.solve(reflected, kLoad_N);
  for (int k = 0; k < softfoot::kPadCount; ++k) {
    EXPECT_NEAR(a.pads[k].force_N, b.pads[k].force_N, 1e-7) << k;
  }
  for (int body = 0; body < softfoot::kBodyCount; ++body) {
    EXPECT_NEAR(a.poses[body].angle_rad, -b.poses[body].angle_rad, 1e-8) << body;
    EXPECT_NEAR(a.poses[body].y_m, b.poses[body].y_m, 1e-9) << body;
  }
  expect_every_body_balanced(q.model, b);
}

TEST(SoftFootSimulator, EquilibriumIsAStationaryPointOfTheEnergy) {
  // Along a rigid vertical translation the constraints hold; dU/dy = W - Σ pad forces = 0.
  const sim::SoftFootSimulator sim(default_params());
  const auto terrain = experiment_terrain(sim.params().model, 4, 0.015);
  const auto eq = sim.solve(terrain, kLoad_N);
  const double h = 1e-7;
  auto up = eq.poses, down = eq.poses;
  for (int b = 0; b < softfoot::kBodyCount; ++b) {
    up[b].y_m += h;
    down[b].y_m -= h;
  }
  const double slope = (sim.potential_energy_J(up, terrain, kLoad_N) -
                        sim.potential_energy_J(down, terrain, kLoad_N)) /
                       (2 * h);
  EXPECT_NEAR(slope, 0.0, 1e-6);
}

TEST(SoftFootSimulator, BadInputIsRejected) {
  const sim::SoftFootSimulator sim(default_params());
  const auto& m = sim.params().model;
  EXPECT_THROW(sim.solve(flat_terrain(m), 0.0), std::invalid_argument);
  EXPECT_THROW(sim.solve(flat_terrain(m), -1.0), std::invalid_argument);
  EXPECT_THROW(sim.solve(flat_terrain(m), std::nan("")), std::invalid_argument);
  EXPECT_THROW(sim.solve({}, kLoad_N), std::runtime_error);
  EXPECT_THROW(sim.solve({{1.0, 0.01, 0.0}}, kLoad_N), std::runtime_error);  // nowhere near
  // One post under the toe tip alone cannot carry the foot.
  EXPECT_THROW(sim.solve({{m.pads[softfoot::kToeTipPad].centre_m.x(), 0.005, 0.0}}, kLoad_N),
               std::runtime_error);
}

}  // namespace
