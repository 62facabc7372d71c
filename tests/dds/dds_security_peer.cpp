// The other participant of test_dds_security: a separate process (one DDS domain per process
// and configuration), configured entirely by its environment (CYCLONEDDS_URI, and for the
// secure configuration PLANTAR_DDS_SECURITY_DIR / PLANTAR_DDS_IDENTITY). For SECONDS it reads
// rt/plantar/joint_states and writes rt/plantar/joint_command every 10 ms, then prints
//   participant ok|refused  writer ok|refused  received N  written M
// (refused: the DDS call failed, e.g. permissions deny publishing). Exit 0 unless the
// arguments are wrong.
//   dds_security_peer DOMAIN SECONDS
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

#include "plantar/dds/dds.hpp"
#include "plantar_types.h"
#include "ros2_types.h"

namespace dds = plantar::dds;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s DOMAIN SECONDS\n", argv[0]);
    return 2;
  }
  const auto domain = static_cast<dds_domainid_t>(std::atoi(argv[1]));
  const double seconds = std::atof(argv[2]);
  std::unique_ptr<dds::Participant> participant;
  try {
    participant = std::make_unique<dds::Participant>(domain);
  } catch (const dds::DdsError& e) {
    std::printf("participant refused  writer refused  received 0  written 0\n%s\n", e.what());
    return 0;
  }
  dds::Reader<sensor_msgs_msg_dds__JointState_> states(
      *participant, &sensor_msgs_msg_dds__JointState__desc, "rt/plantar/joint_states",
      dds::QosProfile::kStream);
  std::unique_ptr<dds::Writer<plantar_msg_JointCommand>> commands;
  try {
    commands = std::make_unique<dds::Writer<plantar_msg_JointCommand>>(
        *participant, &plantar_msg_JointCommand_desc, "rt/plantar/joint_command",
        dds::QosProfile::kCommand);
  } catch (const dds::DdsError&) {
    commands.reset();  // permissions deny publishing: reported below
  }
  char joint[] = "left_knee";
  char* names[] = {joint};
  double position[] = {0.25};
  plantar_msg_JointCommand c{};
  c.name._buffer = names;
  c.name._length = c.name._maximum = 1;
  c.position_rad._buffer = position;
  c.position_rad._length = c.position_rad._maximum = 1;
  long received = 0;
  long written = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    received +=
        states.take([](const sensor_msgs_msg_dds__JointState_&, const dds_sample_info_t&) {});
    if (commands) {
      commands->write(c);
      ++written;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::printf("participant ok  writer %s  received %ld  written %ld\n", commands ? "ok" : "refused",
              received, written);
  return 0;
}
