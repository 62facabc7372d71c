// The host's reading of config/softfoot.toml (host/softfoot/model_config) against the simulator's
// (sim/softfoot_params): the same model, bit for bit, and a calibration posture that is the
// simulator's zero-load posture; bad files name the key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "plantar/sim/softfoot_simulator.hpp"
#include "plantar/softfoot/model_config.hpp"

namespace {

using namespace plantar;
namespace fs = std::filesystem;

std::string repo_config_text() {
  std::ifstream in(sim::default_softfoot_config_path());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path p = fs::path(testing::TempDir()) / name;
  std::ofstream(p) << text;
  return p;
}

std::string load_error(const fs::path& p) {
  try {
    softfoot::load_softfoot_config(p);
  } catch (const softfoot::ModelConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SoftFootModelConfig, HostAndSimulatorBuildTheSameModel) {
  const softfoot::SoftFootConfig host =
      softfoot::load_softfoot_config(sim::default_softfoot_config_path());
  const sim::SoftFootParams simp = sim::load_softfoot_params(sim::default_softfoot_config_path());
  const softfoot::SoftFootModel& a = host.model;
  const softfoot::SoftFootModel& b = simp.model;
  for (int k = 0; k < softfoot::kPinCount; ++k) {
    EXPECT_EQ(a.pins[k].point_m, b.pins[k].point_m);
    EXPECT_EQ(a.pins[k].stiffness_Nm_per_rad, b.pins[k].stiffness_Nm_per_rad);
  }
  for (int k = 0; k < softfoot::kPairCount; ++k) {
    EXPECT_EQ(a.pairs[k].centre_a_m, b.pairs[k].centre_a_m);
    EXPECT_EQ(a.pairs[k].centre_b_m, b.pairs[k].centre_b_m);
    EXPECT_EQ(a.pairs[k].stiffness_Nm_per_rad, b.pairs[k].stiffness_Nm_per_rad);
  }
  for (int k = 0; k < softfoot::kPadCount; ++k) EXPECT_EQ(a.pads[k].centre_m, b.pads[k].centre_m);
  for (int k = 0; k < softfoot::kRoutePointCount; ++k) {
    EXPECT_EQ(a.tendon_route[k].point_m, b.tendon_route[k].point_m);
  }
  for (int k = 0; k < softfoot::kImuCount; ++k) {
    EXPECT_EQ(a.imus[k].body, b.imus[k].body);
    EXPECT_EQ(a.imus[k].mounting_angle_rad, b.imus[k].mounting_angle_rad);
  }
  EXPECT_EQ(a.tendon_stiffness_N_per_m, b.tendon_stiffness_N_per_m);
  EXPECT_EQ(a.load_point_m, b.load_point_m);
}

TEST(SoftFootModelConfig, CalibrationPostureIsTheSimulatorsZeroLoadPosture) {
  const softfoot::SoftFootConfig host =
      softfoot::load_softfoot_config(sim::default_softfoot_config_path());
  const sim::SoftFootSimulator simulator(
      sim::load_softfoot_params(sim::default_softfoot_config_path()));
  const softfoot::BodyAngles truth = simulator.zero_load().angles();
  for (int b = 0; b < softfoot::kBodyCount; ++b) {
    EXPECT_NEAR(host.unloaded_angles_rad[b], truth[b], 0.01 * M_PI / 180)
        << softfoot::kBodyNames[b];
  }
}

TEST(SoftFootModelConfig, BadFilesNameTheKey) {
  std::string text = repo_config_text();
  const auto replace = [](std::string s, const std::string& from, const std::string& to) {
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  EXPECT_NE(load_error(write_temp("missing.toml", replace(text, "phalanx_length_mm", "x_mm")))
                .find("fascia.phalanx_length_mm: is missing"),
            std::string::npos);
  EXPECT_NE(load_error(write_temp("body.toml", replace(text, "\"t1\", \"t2\", \"f1\"",
                                                       "\"t1\", \"t9\", \"f1\"")))
                .find("unknown body 't9'"),
            std::string::npos);
  EXPECT_NE(load_error(write_temp("angles.toml", replace(text, "unloaded_angles_deg = [3.4496,",
                                                         "unloaded_angles_deg = [")))
                .find("estimator.unloaded_angles_deg: must be an array of 12"),
            std::string::npos);
  EXPECT_NE(load_error(write_temp("syntax.toml", text + "\n[[[\n")).find("syntax.toml:"),
            std::string::npos);
  EXPECT_NE(load_error("/nonexistent/softfoot.toml").find("/nonexistent/softfoot.toml"),
            std::string::npos);
}

}  // namespace
