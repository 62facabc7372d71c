// CAN codec: encode + decode of one message per iteration (host). The firmware figure comes from
// the same constexpr code on the MCU.
#include <benchmark/benchmark.h>
#include <plantar/can/messages.hpp>

namespace {

using namespace plantar::can;

template <typename Msg>
void BM_EncodeDecode(benchmark::State& state, Msg message, std::uint8_t node_id) {
  Frame frame;
  Msg back{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(message);
    const Status e = encode(message, frame, node_id);
    const Status d = decode(frame, back);
    benchmark::DoNotOptimize(back);
    if (!e.ok() || !d.ok()) state.SkipWithError("codec error");
  }
  state.SetItemsProcessed(state.iterations());
}

MotorFeedback feedback() {
  MotorFeedback m;
  m.alive_counter = 3;
  m.state = State::kOperationEnabled;
  m.position_rad = 1.234F;
  m.velocity_rad_s = -2.5F;
  m.torque_Nm = 42.0F;
  return m;
}

JointCommandGroup group() {
  JointCommandGroup m;
  m.mode = Mode::kPosition;
  m.j0_position_rad = 0.5F;
  m.j3_velocity_rad_s = 1.5F;
  m.j5_torque_ff_Nm = -30.0F;
  return m;
}

ImuQuatA quaternions() {
  ImuQuatA m;
  m.imu0_qw = 0.7071F;
  m.imu4_qz = -0.7071F;
  return m;
}

BENCHMARK_CAPTURE(BM_EncodeDecode, MotorFeedback_8B, feedback(), 5);
BENCHMARK_CAPTURE(BM_EncodeDecode, JointCommandGroup_32B_FD, group(), 1);
BENCHMARK_CAPTURE(BM_EncodeDecode, ImuQuatA_48B_FD, quaternions(), 33);

}  // namespace
