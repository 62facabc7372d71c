// FootContactTracker's stored mounting calibration (issue 26): a tracker that calibrated on the
// unloaded foot saves it; a restarted tracker given the file estimates at once, without the
// unloaded foot, and its estimates equal the first tracker's; a missing or bad file leaves the
// restarted tracker waiting, with the reason.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "plantar/plantard/foot_contact.hpp"
#include "plantar/sim/softfoot_imu.hpp"
#include "plantar/sim/softfoot_simulator.hpp"
#include "plantar/softfoot/imu_frame_can.hpp"

namespace {

using namespace plantar;
using plantard::FootContactTracker;
using plantard::FootPhase;

std::optional<softfoot::SoftFootEstimate> feed(FootContactTracker& t, const softfoot::ImuFrame& f,
                                               std::uint8_t counter, double time_s) {
  softfoot::ImuQuatMessages m = softfoot::imu_messages_from_frame(f);
  m.a.alive_counter = m.b.alive_counter = m.c.alive_counter = counter;
  t.on_message(m.a, time_s);
  t.on_message(m.b, time_s);
  return t.on_message(m.c, time_s);
}

TEST(FootCalibrationFile, ARestartEstimatesAtOnceWithTheStoredCalibration) {
  const auto params = sim::load_softfoot_params(sim::default_softfoot_config_path());
  const auto config = softfoot::load_softfoot_config(sim::default_softfoot_config_path());
  const sim::SoftFootSimulator simulator(params);
  const plantard::SoftFootSchedule schedule{{}, 100, 0.5, 1.0, {}};
  const std::string path =
      (std::filesystem::temp_directory_path() / "plantar_foot_calibration_file.toml").string();
  std::filesystem::remove(path);

  sim::SoftFootImuSimulator imus(params, 3, 0.2);
  const softfoot::BodyAngles unloaded = simulator.zero_load().angles();
  imus.start_up(unloaded);
  const softfoot::ImuFrame rest = imus.measure(unloaded, 0);
  FootContactTracker first(config, schedule);
  EXPECT_FALSE(first.use_calibration_file(path));  // nothing stored yet
  double t = 0;
  std::uint8_t counter = 0;
  for (; first.phase() != FootPhase::kEstimating && t < 3; t += 0.002) {
    feed(first, rest, counter = static_cast<std::uint8_t>((counter + 1) & 0xF), t);
  }
  ASSERT_EQ(first.phase(), FootPhase::kEstimating);
  ASSERT_TRUE(std::filesystem::exists(path)) << first.calibration_note();

  FootContactTracker restarted(config, schedule);
  ASSERT_TRUE(restarted.use_calibration_file(path)) << restarted.calibration_note();
  EXPECT_EQ(restarted.phase(), FootPhase::kEstimating);  // no unloaded foot needed
  const sim::Terrain terrain = {
      {params.model.pads[softfoot::kHeelPad].centre_m.x(), 0.015, 0.013},
      {params.model.pads[softfoot::kMetacarpusPad].centre_m.x(), 0.015, 0.013},
      {params.model.pads[softfoot::kFirstFasciaPad + 2].centre_m.x(), 0.009, 0.015}};
  const softfoot::ImuFrame loaded = imus.measure(simulator.solve(terrain, 12.0).angles(), 10);
  const auto a = feed(first, loaded, 1, 10.0), b = feed(restarted, loaded, 1, 10.0);
  ASSERT_TRUE(a && b && a->valid && b->valid);
  EXPECT_EQ(a->forces.contact_N, b->forces.contact_N);

  std::ofstream(path) << "format = \"something else\"\n";
  FootContactTracker third(config, schedule);
  EXPECT_FALSE(third.use_calibration_file(path));
  EXPECT_EQ(third.phase(), FootPhase::kWaiting);
  EXPECT_NE(third.calibration_note().find("'format'"), std::string::npos)
      << third.calibration_note();
}

}  // namespace
