// E2E: CRC-8 SAE J1850 against its published check value, and the receiver state machine
// against injected corrupted, repeated, dropped and stale frames.
#include <gtest/gtest.h>
#include <plantar/can/e2e.hpp>
#include <plantar/can/messages.hpp>

namespace plantar::can {
namespace {

TEST(Crc8J1850, PublishedCheckValue) {
  // CRC-8/SAE-J1850 catalogue entry: check("123456789") = 0x4B; AUTOSAR SWS CRC examples:
  // 00 00 00 00 -> 0x59, F2 01 83 -> 0x37, FF FF FF FF -> 0x74.
  const std::uint8_t digits[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc8_j1850(digits, sizeof(digits)), 0x4B);
  const std::uint8_t zeros[] = {0, 0, 0, 0};
  EXPECT_EQ(crc8_j1850(zeros, 4), 0x59);
  const std::uint8_t mixed[] = {0xF2, 0x01, 0x83};
  EXPECT_EQ(crc8_j1850(mixed, 3), 0x37);
  const std::uint8_t ones[] = {0xFF, 0xFF, 0xFF, 0xFF};
  EXPECT_EQ(crc8_j1850(ones, 4), 0x74);
}

class E2eSequence : public ::testing::Test {
 protected:
  Frame feedback(std::uint8_t counter) {
    MotorFeedback fb;
    fb.alive_counter = counter;
    fb.position_rad = 0.1F * static_cast<float>(counter);
    Frame frame;
    EXPECT_TRUE(encode(fb, frame, 4).ok());
    return frame;
  }
  E2eReceiver rx{E2eConfig{2, 3000}};
  std::uint64_t t_us = 1'000'000;
  E2eStatus receive(std::uint8_t counter) {
    t_us += 1000;
    return rx.on_frame(feedback(counter), t_us);
  }
};

TEST_F(E2eSequence, InOrderFramesAreOkAcrossTheWrap) {
  for (int i = 0; i < 40; ++i)
    EXPECT_EQ(receive(static_cast<std::uint8_t>(i % 16)), E2eStatus::kOk) << i;
  EXPECT_EQ(rx.counters().ok, 40U);
}

TEST_F(E2eSequence, CorruptedFrameIsACrcError) {
  receive(0);
  Frame bad = feedback(1);
  bad.data[4] ^= 0x01;
  EXPECT_EQ(rx.on_frame(bad, t_us += 1000), E2eStatus::kCrcError);
  EXPECT_EQ(receive(1), E2eStatus::kOk);  // the corrupted one did not advance the counter
  EXPECT_EQ(rx.counters().crc_error, 1U);
}

TEST_F(E2eSequence, RepeatedFrameIsDetected) {
  receive(5);
  EXPECT_EQ(receive(5), E2eStatus::kRepeated);
  EXPECT_EQ(receive(5), E2eStatus::kRepeated);
  EXPECT_EQ(receive(6), E2eStatus::kOk);
  EXPECT_EQ(rx.counters().repeated, 2U);
}

TEST_F(E2eSequence, DroppedFramesAreCountedAndTooManyIsWrongSequence) {
  receive(0);
  EXPECT_EQ(receive(2), E2eStatus::kOkSomeLost);     // 1 lost, within max_delta 2
  EXPECT_EQ(receive(8), E2eStatus::kWrongSequence);  // 5 lost
  EXPECT_EQ(receive(9), E2eStatus::kOk);             // re-synchronised
  EXPECT_EQ(rx.counters().ok_some_lost, 1U);
  EXPECT_EQ(rx.counters().wrong_sequence, 1U);
  EXPECT_EQ(rx.counters().lost_frames, 6U);
}

TEST_F(E2eSequence, StaleDataTimesOutOncePerEpisode) {
  receive(0);
  EXPECT_EQ(rx.poll(t_us + 2000), E2eStatus::kOk);
  EXPECT_EQ(rx.poll(t_us + 3001), E2eStatus::kTimeout);
  EXPECT_EQ(rx.poll(t_us + 9000), E2eStatus::kTimeout);
  EXPECT_FALSE(rx.data_valid(t_us + 9000));
  EXPECT_EQ(rx.counters().timeout, 1U);
  t_us += 10'000;
  EXPECT_EQ(receive(13), E2eStatus::kOk);  // a new sequence starts after the timeout
  EXPECT_TRUE(rx.data_valid(t_us));
}

TEST(E2eCounterTest, WrapsAfter15) {
  E2eCounter counter;
  for (int i = 0; i < 16; ++i) EXPECT_EQ(counter.next(), i);
  EXPECT_EQ(counter.next(), 0);
}

}  // namespace
}  // namespace plantar::can
