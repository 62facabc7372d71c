// can-utils interop inside vcan: frames typed by hand for cansend are decoded by the project;
// frames the project sends are captured by candump -l and decoded back from the log. Also bad
// input from the wire (typed + counted), receive filters and error frames -> bus state.
#include <dirent.h>
#include <unistd.h>

#include <cmath>
#include <cstring>

#include <plantar/can/candump_log.hpp>
#include <plantar/can/messages.hpp>
#include <plantar/can/socketcan.hpp>

#include "vcan_util.hpp"

namespace plantar::vcan {
namespace {

using namespace plantar::can;

struct Capture {
  std::vector<TimedFrame> frames;
};

// Runs the loop until `count` frames arrived on `capture` or `timeout_ms` passed.
void collect(CanEventLoop& loop, Capture& capture, std::size_t count, int timeout_ms = 2000) {
  const std::int64_t deadline = monotonic_ns() + std::int64_t{timeout_ms} * 1'000'000;
  while (capture.frames.size() < count && monotonic_ns() < deadline)
    loop.run_once(std::chrono::milliseconds(5));
}

void cansend(const std::string& interface, const std::string& frame) {
  VCAN_CHECK_EQ(run({"cansend", interface, frame}), 0);
}

void cansend_to_project(CanEventLoop& loop, Capture& c0, Capture& c1) {
  // MotorFeedback node 5 worked out by hand in tests/can/test_codec.cpp.
  cansend("vcan0", "105#6D431027183C3220");
  collect(loop, c0, 1);
  VCAN_CHECK_EQ(c0.frames.size(), 1U);
  if (!c0.frames.empty()) {
    MotorFeedback fb;
    VCAN_CHECK(decode(c0.frames[0].frame, fb).ok());
    VCAN_CHECK_EQ(c0.frames[0].frame.id, 0x105U);
    VCAN_CHECK(fb.state == State::kOperationEnabled);
    VCAN_CHECK_EQ(fb.alive_counter, 3);
    VCAN_CHECK_NEAR(fb.position_rad, 1.0, 1e-4);
    VCAN_CHECK_NEAR(fb.velocity_rad_s, -2.0, 1e-3);
    VCAN_CHECK_NEAR(fb.torque_Nm, 10.0, 1e-3);
    VCAN_CHECK(fb.fault_overtemp && !fb.fault_overcurrent);
    VCAN_CHECK(c0.frames[0].timestamp_ns > 0);  // SO_TIMESTAMPNS
  }
  // ImuQuatA of IMU board 33 (id 0x140 | 33), CAN FD with BRS, bytes placed by hand:
  // counter 7; imu0 qw = 0x4000 (0.5), qx = 0xC000 (-0.5), qy = 0x2000 (0.25), qz = 0.
  std::array<std::uint8_t, 48> payload{};
  payload[1] = 0x07;
  payload[3] = 0x40;
  payload[5] = 0xC0;
  payload[7] = 0x20;
  payload[0] = e2e_crc(0x161, payload.data(), payload.size());
  cansend("vcan1", "161##1" + hex(payload.data(), payload.size()));
  collect(loop, c1, 1);
  VCAN_CHECK_EQ(c1.frames.size(), 1U);
  if (!c1.frames.empty()) {
    const TimedFrame& f = c1.frames[0];
    VCAN_CHECK(f.frame.fd && f.frame.bit_rate_switch);
    ImuQuatA q;
    VCAN_CHECK(decode(f.frame, q).ok());
    VCAN_CHECK_NEAR(q.imu0_qw, 0.5, 1e-6);
    VCAN_CHECK_NEAR(q.imu0_qx, -0.5, 1e-6);
    VCAN_CHECK_NEAR(q.imu0_qy, 0.25, 1e-6);
    VCAN_CHECK_NEAR(q.imu0_qz, 0.0, 1e-6);
    VCAN_CHECK(q.imu0_status == ImuStatus::kOk);
  }
  c0.frames.clear();
  c1.frames.clear();
}

std::string find_candump_log(const std::string& dir) {
  DIR* d = ::opendir(dir.c_str());
  std::string found;
  if (d == nullptr) return found;
  while (dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.rfind("candump-", 0) == 0) found = dir + "/" + name;
  }
  ::closedir(d);
  return found;
}

void project_to_candump(SocketCanBus& bus0, SocketCanBus& bus1) {
  char dir_template[] = "/tmp/plantar_candump.XXXXXX";
  const std::string dir = ::mkdtemp(dir_template);
  const pid_t candump = spawn({"candump", "-l", "-n", "3", "vcan0", "vcan1"}, dir);
  sleep_ms(500);  // candump has bound its sockets by then

  MotorCommand cmd;
  cmd.alive_counter = 11;
  cmd.mode = Mode::kImpedance;
  cmd.position_rad = -0.7854F;
  cmd.velocity_rad_s = 3.5F;
  cmd.torque_ff_Nm = -120.0F;
  JointCommandGroup group;
  group.alive_counter = 2;
  group.mode = Mode::kPosition;
  group.j0_position_rad = 1.2F;
  group.j5_position_rad = -2.5F;
  group.j3_velocity_rad_s = -7.5F;
  group.j4_torque_ff_Nm = 99.8F;
  ImuRaw raw;
  raw.first_imu = 5;
  raw.slot0_accel_z_mps2 = 9.81F;
  raw.slot4_gyro_x_rad_s = -1.25F;
  Frame f0, f1, f2;
  VCAN_CHECK(encode(cmd, f0, 3).ok());
  VCAN_CHECK(encode(group, f1, 1).ok());
  VCAN_CHECK(encode(raw, f2, 34).ok());
  VCAN_CHECK(bus0.send(f0) == SendResult::kSent);
  VCAN_CHECK(bus1.send(f1) == SendResult::kSent);
  VCAN_CHECK(bus1.send(f2) == SendResult::kSent);
  VCAN_CHECK_EQ(wait_exit(candump), 0);

  const std::string path = find_candump_log(dir);
  VCAN_CHECK(!path.empty());
  const LogReadResult log = read_log_file(path);
  for (const LogParseError& e : log.errors) std::printf("log error: %s\n", e.message.c_str());
  VCAN_CHECK(log.errors.empty());
  VCAN_CHECK_EQ(log.records.size(), 3U);
  int matched = 0;
  for (const LogRecord& r : log.records) {
    std::printf("candump -l: %s\n", format_log_line(r).c_str());
    decode_any(r.frame.frame, [&](const auto& m, std::uint8_t node) {
      using M = std::decay_t<decltype(m)>;
      if constexpr (std::is_same_v<M, MotorCommand>) {
        VCAN_CHECK(r.interface_name == "vcan0" && node == 3 && !r.frame.frame.fd);
        VCAN_CHECK(m.mode == Mode::kImpedance);
        VCAN_CHECK_EQ(m.alive_counter, 11);
        VCAN_CHECK_NEAR(m.position_rad, -0.7854, 0.5e-4);
        VCAN_CHECK_NEAR(m.velocity_rad_s, 3.5, 0.5e-3);
        VCAN_CHECK_NEAR(m.torque_ff_Nm, -120.0, 0.01);
        ++matched;
      } else if constexpr (std::is_same_v<M, JointCommandGroup>) {
        VCAN_CHECK(r.interface_name == "vcan1" && node == 1 && r.frame.frame.fd &&
                   r.frame.frame.bit_rate_switch);
        VCAN_CHECK_NEAR(m.j0_position_rad, 1.2, 0.5e-4);
        VCAN_CHECK_NEAR(m.j5_position_rad, -2.5, 0.5e-4);
        VCAN_CHECK_NEAR(m.j3_velocity_rad_s, -7.5, 0.005);
        VCAN_CHECK_NEAR(m.j4_torque_ff_Nm, 99.8, 0.1);
        ++matched;
      } else if constexpr (std::is_same_v<M, ImuRaw>) {
        VCAN_CHECK(node == 34 && r.frame.frame.length == 64);
        VCAN_CHECK_EQ(m.first_imu, 5);
        VCAN_CHECK_NEAR(m.slot0_accel_z_mps2, 9.81, 0.0006);
        VCAN_CHECK_NEAR(m.slot4_gyro_x_rad_s, -1.25, 0.0006);
        ++matched;
      }
    });
  }
  VCAN_CHECK_EQ(matched, 3);
  std::remove(path.c_str());
  ::rmdir(dir.c_str());
}

void bad_input_from_the_wire(CanEventLoop& loop, Capture& c0) {
  std::array<std::uint8_t, 3> control{0x00, 0x00, 0x00};  // NodeControl command 0: outside [1|6]
  control[0] = e2e_crc(0x002, control.data(), control.size());
  cansend("vcan0", "105#6D43");                       // wrong DLC
  cansend("vcan0", "2C5#00");                         // unknown id (function code 11)
  cansend("vcan0", "002#" + hex(control.data(), 3));  // out of range, valid CRC
  cansend("vcan0", "105#6D431027183C3221");           // CRC error (last byte changed)
  collect(loop, c0, 4);
  DecodeCounters counters;
  for (const TimedFrame& f : c0.frames)
    counters.count(decode_any(f.frame, [](const auto&, std::uint8_t) {}));
  VCAN_CHECK_EQ(counters[Error::kWrongLength], 1U);
  VCAN_CHECK_EQ(counters[Error::kUnknownId], 1U);
  VCAN_CHECK_EQ(counters[Error::kOutOfRange], 1U);
  VCAN_CHECK_EQ(counters[Error::kCrcError], 1U);
  c0.frames.clear();
}

void receive_filters() {
  SocketCanOptions options;
  options.filters = {{0x100, 0x7C0}};  // MotorFeedback of any node only
  SocketCanBus filtered("vcan0", options);
  VCAN_CHECK(!filtered.open());
  Capture c;
  filtered.on_frame([&](const TimedFrame& f) { c.frames.push_back(f); });
  CanEventLoop loop;
  VCAN_CHECK(!loop.add(filtered));
  cansend("vcan0", "245#00");
  cansend("vcan0", "10A#00");
  cansend("vcan0", "3C1#00");
  collect(loop, c, 2, 500);
  VCAN_CHECK_EQ(c.frames.size(), 1U);
  if (!c.frames.empty()) VCAN_CHECK_EQ(c.frames[0].frame.id, 0x10AU);
}

void error_frames_set_bus_state() {
  // A raw socket cannot receive a controller's error frames on vcan, but error frames sent on
  // vcan loop back to error-frame subscribers like a controller's would.
  SocketCanBus bus("vcan0");
  VCAN_CHECK(!bus.open());
  std::vector<BusState> states;
  bus.on_bus_state([&](BusState s, const ErrorFrameInfo&) { states.push_back(s); });
  CanEventLoop loop;
  VCAN_CHECK(!loop.add(bus));
  cansend("vcan0", "20000004#0020000000000000");  // controller: TX error passive
  cansend("vcan0", "20000040#0000000000000000");  // bus off
  cansend("vcan0", "20000100#0000000000000000");  // restarted
  const std::int64_t deadline = monotonic_ns() + 1'000'000'000;
  while (states.size() < 3 && monotonic_ns() < deadline)
    loop.run_once(std::chrono::milliseconds(5));
  VCAN_CHECK_EQ(states.size(), 3U);
  if (states.size() == 3) {
    VCAN_CHECK(states[0] == BusState::kErrorPassive);
    VCAN_CHECK(states[1] == BusState::kBusOff);
    VCAN_CHECK(states[2] == BusState::kErrorActive);
  }
  VCAN_CHECK_EQ(bus.stats().rx_error_frames, 3U);
}

}  // namespace
}  // namespace plantar::vcan

int main() {
  using namespace plantar::vcan;
  plantar::can::SocketCanBus bus0("vcan0");
  plantar::can::SocketCanBus bus1("vcan1");
  if (bus0.open() || bus1.open()) {
    std::printf("cannot open vcan0/vcan1\n");
    return 2;
  }
  VCAN_CHECK_EQ(bus1.mtu(), 72);
  Capture c0, c1;
  bus0.on_frame([&](const plantar::can::TimedFrame& f) { c0.frames.push_back(f); });
  bus1.on_frame([&](const plantar::can::TimedFrame& f) { c1.frames.push_back(f); });
  plantar::can::CanEventLoop loop;
  VCAN_CHECK(!loop.add(bus0));
  VCAN_CHECK(!loop.add(bus1));
  cansend_to_project(loop, c0, c1);
  project_to_candump(bus0, bus1);
  collect(loop, c0, 100, 50);  // drain our own sends' echoes (none: own messages are off)
  c0.frames.clear();
  bad_input_from_the_wire(loop, c0);
  receive_filters();
  error_frames_set_bus_state();
  return finish("vcan_interop");
}
