// The generated codec against hand-computed bytes, an independent parse of the DBC, and bad
// input. Expected values come from the DBC text and by-hand bit arithmetic, not from the codec.
#include <cmath>
#include <cstring>
#include <tuple>

#include <gtest/gtest.h>
#include <plantar/can/e2e.hpp>
#include <plantar/can/messages.hpp>

#include "dbc_test_parser.hpp"

namespace plantar::can {
namespace {

using test::DbcMessage;
using test::DbcSignal;

const std::map<std::string, DbcMessage>& dbc() {
  static const auto parsed = test::parse_dbc_for_test(PLANTAR_CAN_DBC_PATH);
  return parsed;
}

// Raw bits of a signal read from the frame with the test's own (Intel) bit order.
long long raw_from_frame(const Frame& frame, const DbcSignal& s) {
  unsigned long long raw = 0;
  for (int i = 0; i < s.length; ++i) {
    const int bit = s.start + i;
    raw |= static_cast<unsigned long long>(
               (frame.data[static_cast<std::size_t>(bit / 8)] >> (bit % 8)) & 1)
           << i;
  }
  if (s.is_signed && s.length < 64 && ((raw >> (s.length - 1)) & 1ULL) != 0) {
    raw |= ~((1ULL << s.length) - 1ULL);
  }
  return static_cast<long long>(raw);
}

TEST(CanCodec, MotorFeedbackMatchesHandComputedBytes) {
  MotorFeedback fb;
  fb.alive_counter = 3;
  fb.state = State::kOperationEnabled;
  fb.position_rad = 1.0F;     // raw 10000 = 0x2710
  fb.velocity_rad_s = -2.0F;  // raw -1000 -> 14-bit 0x3C18
  fb.torque_Nm = 10.0F;       // raw 200 = 0x0C8
  fb.fault_overtemp = true;   // bit 61
  Frame frame;
  ASSERT_TRUE(encode(fb, frame, 5).ok());
  EXPECT_EQ(frame.id, 0x105U);
  EXPECT_EQ(frame.length, 8);
  EXPECT_FALSE(frame.fd);
  // bits 32..63 = 0x3C18 | 0x0C8 << 14 | 0b0010 << 28 = 0x20323C18; CRC-8/J1850 over
  // 05 01 43 10 27 18 3C 32 20 computed by a separate bitwise implementation = 0x6D.
  const std::array<std::uint8_t, 8> expected{0x6D, 0x43, 0x10, 0x27, 0x18, 0x3C, 0x32, 0x20};
  for (std::size_t i = 0; i < expected.size(); ++i)
    EXPECT_EQ(frame.data[i], expected[i]) << "byte " << i;
}

TEST(CanCodec, NodeControlMatchesHandComputedBytes) {
  NodeControl control;
  control.alive_counter = 1;
  control.command = Command::kQuickStop;
  Frame frame;
  ASSERT_TRUE(encode(control, frame, 3).ok());
  EXPECT_EQ(frame.id, 0x003U);
  ASSERT_EQ(frame.length, 3);
  EXPECT_EQ(frame.data[0], 0x88);  // CRC over 03 00 01 03
  EXPECT_EQ(frame.data[1], 0x01);
  EXPECT_EQ(frame.data[2], 0x03);
}

TEST(CanCodec, TimeSyncCarriesAll64Bits) {
  TimeSync sync;
  sync.host_time_us = 0xFEDCBA9876543210ULL;
  Frame frame;
  ASSERT_TRUE(encode(sync, frame).ok());
  EXPECT_EQ(frame.id, 0x040U);
  const std::array<std::uint8_t, 8> expected{0x10, 0x32, 0x54, 0x76, 0x98, 0xBA, 0xDC, 0xFE};
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(frame.data[i], expected[i]);
  TimeSync back;
  ASSERT_TRUE(decode(frame, back).ok());
  EXPECT_EQ(back.host_time_us, sync.host_time_us);
}

TEST(CanCodec, MotorStatusOffsetIsApplied) {
  MotorStatus status;
  status.alive_counter = 5;
  status.fault_code = FaultCode::kUndervoltage;  // 4, bits 12..16
  status.e2e_error_count = 3;                    // bits 17..20
  status.bus_voltage_V = 48.0F;                  // raw 960 = 0b11'1100'0000, bits 21..31
  status.temp_winding_degC = 25;                 // raw 65 = 0x41
  status.temp_driver_degC = -40;                 // raw 0
  status.can_tx_error_count = 7;
  status.can_rx_error_count = 9;
  Frame frame;
  ASSERT_TRUE(encode(status, frame, 12).ok());
  EXPECT_EQ(frame.id, 0x24CU);
  EXPECT_TRUE(e2e_crc_ok(frame));  // E2E-protected since issue 12: byte 0 is the CRC
  EXPECT_EQ(frame.data[1], 0x45);  // alive counter 5 | fault code bits 0..3 (4) << 4
  EXPECT_EQ(frame.data[2], 0x06);  // fault bit 4 (0) | e2e count 3 << 1 | voltage bits 0..2 (0)
  EXPECT_EQ(frame.data[3], 0x78);  // voltage bits 3..10: 960 >> 3 = 120
  EXPECT_EQ(frame.data[4], 0x41);
  EXPECT_EQ(frame.data[5], 0x00);
  EXPECT_EQ(frame.data[6], 7);
  EXPECT_EQ(frame.data[7], 9);
  MotorStatus back;
  ASSERT_TRUE(decode(frame, back).ok());
  EXPECT_FLOAT_EQ(back.bus_voltage_V, 48.0F);
  EXPECT_EQ(back.temp_winding_degC, 25);
  frame.data[3] ^= 0x01U;  // one voltage bit flipped past the CAN CRC: 47.6 V
  EXPECT_EQ(decode(frame, back).error, Error::kCrcError);
}

// ---- every message, every signal, against the test's own parse of the DBC -----------------

template <typename Msg>
void check_layout_against_dbc() {
  SCOPED_TRACE(std::string(Msg::kInfo.name));
  const auto it = dbc().find(std::string(Msg::kInfo.name));
  ASSERT_NE(it, dbc().end());
  const DbcMessage& d = it->second;
  EXPECT_EQ(Msg::kInfo.base_id, d.id);
  EXPECT_EQ(Msg::kInfo.length, d.length);
  EXPECT_EQ(Msg::kInfo.cycle_time_ms, std::stoi(d.attributes.at("GenMsgCycleTime")));
  EXPECT_EQ(Msg::kInfo.fd, d.attributes.at("VFrameFormat") == "14");
  EXPECT_EQ(Msg::kInfo.e2e, d.attributes.at("PlantarE2E") == "1");
  ASSERT_EQ(Msg::kSignals.size(), d.signals.size());
  for (std::size_t i = 0; i < d.signals.size(); ++i) {
    const DbcSignal& s = d.signals[i];
    const SignalInfo& c = Msg::kSignals[i];
    SCOPED_TRACE(s.name);
    EXPECT_EQ(c.name, s.name);
    EXPECT_EQ(c.start_bit, s.start);
    EXPECT_EQ(c.length_bits, s.length);
    EXPECT_EQ(c.little_endian, s.little_endian);
    EXPECT_EQ(c.is_signed, s.is_signed);
    EXPECT_DOUBLE_EQ(c.factor, s.factor);
    EXPECT_DOUBLE_EQ(c.offset, s.offset);
    EXPECT_DOUBLE_EQ(c.minimum, s.minimum);
    EXPECT_DOUBLE_EQ(c.maximum, s.maximum);
    EXPECT_EQ(c.unit, s.unit);
  }
}

// Physical test values for a signal: both ends of its DBC range and an interior point.
std::vector<double> probe_values(const DbcSignal& s) {
  if (s.length > 52) return {0.0, 4503599627370496.0, 12345.0};  // doubles end at 2^53
  const double span = s.maximum - s.minimum;
  const double interior = s.minimum + std::round(0.37 * span / s.factor) * s.factor;
  return {s.minimum, s.maximum, interior};
}

// Sets one signal, encodes, and reads the bits back with the test's own extraction: this is
// what proves start bit, length, byte order, sign, factor and offset of the codec.
template <typename Msg>
void check_each_signal_bits() {
  const DbcMessage& d = dbc().at(std::string(Msg::kInfo.name));
  for (std::size_t i = 0; i < d.signals.size(); ++i) {
    const DbcSignal& s = d.signals[i];
    if (s.name == "crc" && Msg::kInfo.e2e) continue;  // computed, not a field
    for (double value : probe_values(s)) {
      SCOPED_TRACE(std::string(Msg::kInfo.name) + "." + s.name + " = " + std::to_string(value));
      Msg m{};
      // Other signals whose range excludes 0 keep the struct's in-range defaults.
      ASSERT_TRUE(set_signal(m, i, value));
      Frame frame;
      ASSERT_TRUE(encode(m, frame, 1).ok());
      const double physical_from_bits =
          static_cast<double>(raw_from_frame(frame, s)) * s.factor + s.offset;
      EXPECT_NEAR(physical_from_bits, value, s.factor * 0.5 + std::abs(value) * 1e-6);
      Msg back{};
      ASSERT_TRUE(decode(frame, back).ok());
      EXPECT_NEAR(get_signal(back, i), value, s.factor * 0.5 + std::abs(value) * 1e-6);
    }
  }
}

// Round trip with every signal set at once to a distinct value.
template <typename Msg>
void check_round_trip_all_signals() {
  SCOPED_TRACE(std::string(Msg::kInfo.name));
  const DbcMessage& d = dbc().at(std::string(Msg::kInfo.name));
  Msg m{};
  std::vector<double> wanted(d.signals.size(), 0.0);
  for (std::size_t i = 0; i < d.signals.size(); ++i) {
    const DbcSignal& s = d.signals[i];
    const double fraction = 0.1 + 0.8 * static_cast<double>((i * 7) % 11) / 10.0;
    wanted[i] = s.minimum + std::round(fraction * (s.maximum - s.minimum) / s.factor) * s.factor;
    if (s.length > 52) wanted[i] = 1234567890123.0;
    if (!(s.name == "crc" && Msg::kInfo.e2e)) {
      ASSERT_TRUE(set_signal(m, i, wanted[i])) << s.name;
    }
  }
  Frame frame;
  ASSERT_TRUE(encode(m, frame, Msg::kInfo.node_addressed ? 42 : 0).ok());
  EXPECT_EQ(frame.id, Msg::kInfo.base_id | (Msg::kInfo.node_addressed ? 42U : 0U));
  Msg back{};
  ASSERT_TRUE(decode(frame, back).ok());
  for (std::size_t i = 0; i < d.signals.size(); ++i) {
    const DbcSignal& s = d.signals[i];
    if (s.name == "crc" && Msg::kInfo.e2e) continue;
    EXPECT_NEAR(get_signal(back, i), wanted[i], s.factor * 0.5 + std::abs(wanted[i]) * 1e-6)
        << s.name;
  }
}

template <typename... Msgs>
struct Each {
  static void layout() { (check_layout_against_dbc<Msgs>(), ...); }
  static void bits() { (check_each_signal_bits<Msgs>(), ...); }
  static void round_trip() { (check_round_trip_all_signals<Msgs>(), ...); }
  static constexpr std::size_t kCount = sizeof...(Msgs);
};
using All = ForAllMessages<Each>;

TEST(CanCodecVsDbc, EveryMessageOfTheDbcIsGenerated) {
  EXPECT_EQ(All::kCount, dbc().size());
}
TEST(CanCodecVsDbc, LayoutAgreesWithIndependentParse) {
  All::layout();
}
TEST(CanCodecVsDbc, EachSignalLandsOnTheDbcBits) {
  All::bits();
}
TEST(CanCodecVsDbc, EveryMessageRoundTrips) {
  All::round_trip();
}

// ---- bad input -------------------------------------------------------------------------------

Frame valid_feedback_frame() {
  MotorFeedback fb;
  fb.position_rad = 0.5F;
  Frame frame;
  EXPECT_TRUE(encode(fb, frame, 7).ok());
  return frame;
}

TEST(CanCodecBadInput, WrongDlcIsTypedAndLeavesOutputUntouched) {
  Frame frame = valid_feedback_frame();
  frame.length = 6;
  MotorFeedback out;
  out.position_rad = 1.25F;
  EXPECT_EQ(decode(frame, out).error, Error::kWrongLength);
  EXPECT_EQ(out.position_rad, 1.25F);
}

TEST(CanCodecBadInput, UnknownIdsAreTyped) {
  Frame frame = valid_feedback_frame();
  frame.id = 0x2C5;  // function code 11: unassigned
  DecodeCounters counters;
  const Status s =
      decode_any(frame, [](const auto&, std::uint8_t) { FAIL() << "must not be called"; });
  counters.count(s);
  EXPECT_EQ(s.error, Error::kUnknownId);
  frame.id = 0x12345678;  // extended id
  counters.count(decode_any(frame, [](const auto&, std::uint8_t) {}));
  EXPECT_EQ(counters[Error::kUnknownId], 2U);
  frame.id = 0x041;  // TimeSync is broadcast only (node bits must be 0)
  EXPECT_EQ(decode_any(frame, [](const auto&, std::uint8_t) {}).error, Error::kUnknownId);
}

TEST(CanCodecBadInput, NodeIdZeroIsRejected) {
  Frame frame = valid_feedback_frame();
  frame.id = 0x100;
  MotorFeedback out;
  EXPECT_EQ(decode(frame, out).error, Error::kBadNodeId);
  EXPECT_EQ(encode(MotorFeedback{}, frame, 0).error, Error::kBadNodeId);
  EXPECT_EQ(encode(MotorFeedback{}, frame, 64).error, Error::kBadNodeId);
}

TEST(CanCodecBadInput, CrcErrorOnAnyFlippedBit) {
  const Frame good = valid_feedback_frame();
  for (int bit = 0; bit < 64; ++bit) {
    Frame bad = good;
    bad.data[static_cast<std::size_t>(bit / 8)] ^= static_cast<std::uint8_t>(1U << (bit % 8));
    MotorFeedback out;
    EXPECT_EQ(decode(bad, out).error, Error::kCrcError) << "bit " << bit;
  }
  Frame rerouted = good;
  rerouted.id = 0x108;  // same payload presented as node 8's: the data id is in the CRC
  MotorFeedback out;
  EXPECT_EQ(decode(rerouted, out).error, Error::kCrcError);
}

TEST(CanCodecBadInput, OutOfRangeEncodeNamesTheSignal) {
  MotorFeedback fb;
  fb.velocity_rad_s = 16.5F;  // DBC max 16.382
  Frame frame = valid_feedback_frame();
  const Frame before = frame;
  Status s = encode(fb, frame, 1);
  EXPECT_EQ(s.error, Error::kOutOfRange);
  EXPECT_EQ(MotorFeedback::kSignals[s.signal].name, "velocity_rad_s");
  EXPECT_EQ(std::memcmp(frame.data.data(), before.data.data(), 8), 0);
  fb.velocity_rad_s = std::nanf("");
  EXPECT_EQ(encode(fb, frame, 1).error, Error::kOutOfRange);
  fb.velocity_rad_s = INFINITY;
  EXPECT_EQ(encode(fb, frame, 1).error, Error::kOutOfRange);
  fb.velocity_rad_s = 0.0F;
  fb.alive_counter = 16;
  EXPECT_EQ(encode(fb, frame, 1).error, Error::kOutOfRange);
  ImuConfig config;
  config.sample_rate_Hz = 20;  // DBC min 50
  EXPECT_EQ(encode(config, frame, 33).error, Error::kOutOfRange);
}

TEST(CanCodecBadInput, OutOfRangeRawValueOnDecode) {
  // A frame with a valid CRC but state = 9 (DBC range 0..7): built by hand.
  Frame frame;
  frame.id = 0x107;
  frame.length = 8;
  frame.data[1] = 0x90;  // counter 0, state 9
  frame.data[0] = e2e_crc(0x107, frame.data.data(), 8);
  MotorFeedback out;
  const Status s = decode(frame, out);
  EXPECT_EQ(s.error, Error::kOutOfRange);
  EXPECT_EQ(MotorFeedback::kSignals[s.signal].name, "state");
  // NodeControl command 0 is outside [1|6].
  Frame control;
  control.id = 0x002;
  control.length = 3;
  control.data[0] = e2e_crc(0x002, control.data.data(), 3);
  NodeControl nc;
  EXPECT_EQ(decode(control, nc).error, Error::kOutOfRange);
}

TEST(CanCodecBadInput, FdOnlyMessageInClassicFrameIsRejected) {
  Frame frame;
  ASSERT_TRUE(encode(JointCommandGroup{}, frame, 1).ok());
  EXPECT_TRUE(frame.fd);
  frame.fd = false;
  JointCommandGroup out;
  EXPECT_EQ(decode(frame, out).error, Error::kWrongFormat);
}

TEST(CanCodecBadInput, ArbitraryBytesNeverDecodeWithoutACheck) {
  // Every id x a few lengths of garbage: each outcome is a Status, counted, never a crash.
  DecodeCounters counters;
  for (std::uint32_t id = 0; id <= 0x7FF; ++id) {
    for (const std::uint8_t length : std::array<std::uint8_t, 5>{0, 3, 8, 32, 64}) {
      Frame frame;
      frame.id = id;
      frame.length = length;
      frame.fd = length > 8;
      for (std::size_t i = 0; i < length; ++i)
        frame.data[i] = static_cast<std::uint8_t>(id * 31U + i * 17U);
      counters.count(decode_any(frame, [](const auto&, std::uint8_t) {}));
    }
  }
  std::uint32_t total = 0;
  for (std::uint32_t n : counters.by_error) total += n;
  EXPECT_EQ(total, 0x800U * 5U);
  EXPECT_GT(counters[Error::kUnknownId], 0U);
  EXPECT_GT(counters[Error::kWrongLength], 0U);
  EXPECT_GT(counters[Error::kCrcError], 0U);
}

TEST(CanCodec, IsConstexpr) {
  constexpr auto encoded = [] {
    Frame f;
    MotorCommand c;
    c.mode = Mode::kPosition;
    c.position_rad = 0.25F;
    (void)encode(c, f, 2);
    return f;
  }();
  static_assert(encoded.id == 0x0C2);
  static_assert(encoded.data[2] == 0xC4 && encoded.data[3] == 0x09);  // 2500 = 0x09C4
}

}  // namespace
}  // namespace plantar::can
