// Compile-time checks of the generated codec: it is constexpr end to end, so a round trip and
// a CRC failure can be proven by the compiler (host and arm-none-eabi builds).
#include <plantar/can/bus_layout.hpp>
#include <plantar/can/bus_load.hpp>
#include <plantar/can/crc8.hpp>
#include <plantar/can/e2e.hpp>
#include <plantar/can/frame.hpp>
#include <plantar/can/message_lookup.hpp>
#include <plantar/can/messages.hpp>

namespace plantar::can {
namespace {

constexpr std::array<std::uint8_t, 9> kCheckInput{'1', '2', '3', '4', '5', '6', '7', '8', '9'};
static_assert(crc8_j1850(kCheckInput.data(), kCheckInput.size()) == 0x4B,
              "CRC-8 SAE J1850 check value");
static_assert(find_message(MotorStatus::kInfo.base_id)->name == "MotorStatus",
              "find_message: by base id");
static_assert(find_message(0x7C0U) == nullptr, "find_message: an id no message has");

constexpr bool feedback_round_trips() {
  MotorFeedback sent{};
  sent.alive_counter = 9;
  sent.state = State::kOperationEnabled;
  sent.position_rad = -1.5F;
  sent.torque_Nm = 12.5F;
  Frame frame{};
  if (!encode(sent, frame, 5).ok()) return false;
  MotorFeedback received{};
  if (!decode(frame, received).ok()) return false;
  return received.alive_counter == 9 && received.state == State::kOperationEnabled &&
         received.position_rad > -1.50001F && received.position_rad < -1.49999F &&
         received.torque_Nm > 12.49F && received.torque_Nm < 12.51F && frame.id == 0x105;
}
static_assert(feedback_round_trips());

constexpr bool flipped_bit_is_a_crc_error() {
  Frame frame{};
  (void)encode(MotorFeedback{}, frame, 5);
  frame.data[3] = static_cast<std::uint8_t>(frame.data[3] ^ 0x10U);
  MotorFeedback out{};
  return decode(frame, out).error == Error::kCrcError;
}
static_assert(flipped_bit_is_a_crc_error());

static_assert(classic_frame_bits(8) == 135);
static_assert(bus_load(layout::kLegBus, kFd1M5M) <= layout::kMaxBusLoad);
static_assert(bus_load(layout::kFootBus, kFd1M5M) <= layout::kMaxBusLoad);

}  // namespace
}  // namespace plantar::can
