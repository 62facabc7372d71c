// The G474 IMU board's SPI bus and chip-select decoder against a model of SPI1 in 8-bit mode
// (RM0440 §39.5.9 data packing: a 32-bit DR access would send two frames, so the model refuses
// it) and of GPIOB's BSRR, with an MPU-9250 stand-in answering WHO_AM_I (0x75 -> 0x71).
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "model_bus.hpp"
#include "plantar/hw/stm32g474/imu_board.hpp"

namespace {

namespace g4 = plantar::hw::stm32g474;

struct SentByte {
  std::uint8_t value;
  std::uint32_t baud_code;  // CR1.BR when it was sent
};

class Spi1ByteModel {
 public:
  static constexpr std::uintptr_t kBase = 0x40013000u, kBsrrB = 0x48000418u;
  bool owns(std::uintptr_t a) const { return (a >= kBase && a < kBase + 0x20u) || a == kBsrrB; }
  std::uint32_t read(std::uintptr_t a) {
    if (a == kBase + 0x08u) return (rx_.empty() ? 0u : 1u) | 2u;  // RXNE, TXE; not BSY
    if (a == kBase + 0x00u) return cr1_;
    if (a == kBase + 0x04u) return cr2_;
    return 0u;
  }
  void write(std::uintptr_t a, std::uint32_t v) {
    if (a == kBsrrB) {
      bsrr_.push_back(v);
    } else if (a == kBase + 0x00u) {
      cr1_ = v;
    } else if (a == kBase + 0x04u) {
      cr2_ = v;
    } else if (a == kBase + 0x0Cu) {
      word_writes_to_dr++;  // would pack two frames in 8-bit mode
    }
  }
  std::uint8_t read8(std::uintptr_t a) {
    if (a != kBase + 0x0Cu || rx_.empty()) return 0u;
    const std::uint8_t b = rx_.front();
    rx_.erase(rx_.begin());
    return b;
  }
  void write8(std::uintptr_t a, std::uint8_t v) {
    if (a != kBase + 0x0Cu) return write(a, v);
    // Shifts only with SPE, MSTR, mode 3 (CPOL, CPHA), 8-bit data and FRXTH set.
    const bool ok = (cr1_ & 0x44u) == 0x44u && (cr1_ & 3u) == 3u && ((cr2_ >> 8) & 0xFu) == 7u &&
                    (cr2_ & (1u << 12)) != 0u;
    if (!ok) return;
    sent.push_back({v, (cr1_ >> 3) & 7u});
    // The MPU-9250 stand-in: the byte after a WHO_AM_I read command is 0x71.
    rx_.push_back(last_ == 0xF5u ? 0x71u : 0x00u);
    last_ = v;
  }
  std::vector<SentByte> sent;
  std::vector<std::uint32_t> bsrr_;
  int word_writes_to_dr = 0;

 private:
  std::uint32_t cr1_ = 0, cr2_ = 0;
  std::vector<std::uint8_t> rx_;
  std::uint8_t last_ = 0;
};

struct Rig {
  plantar::test::hw::ModelBus bus;
  Spi1ByteModel spi;
  plantar::test::hw::ModelAdapter<Spi1ByteModel> adapter{spi};
  Rig() { bus.attach(adapter); }
};

TEST(G474ImuBoard, ExchangeIsByteWiseAndReadsWhoAmI) {
  Rig rig;
  g4::ImuSpiBus bus;
  bus.init();
  const std::uint8_t tx[2] = {0xF5u, 0x00u};  // read 0x75 WHO_AM_I
  std::uint8_t rx[2] = {};
  ASSERT_TRUE(bus.exchange(tx, rx, 2));
  EXPECT_EQ(rx[1], 0x71u);
  ASSERT_EQ(rig.spi.sent.size(), 2u);
  EXPECT_EQ(rig.spi.word_writes_to_dr, 0) << "8-bit frames need byte accesses to DR";
  EXPECT_EQ(rig.spi.sent[0].baud_code, 7u) << "WHO_AM_I: a configuration register, <= 1 MHz";
}

TEST(G474ImuBoard, SensorBurstsRunFastConfigurationSlow) {
  // 170 MHz / 2^(3+1) = 10.6 MHz (<= 20 MHz) for 0x3A..0x60 reads; / 2^8 = 664 kHz otherwise.
  EXPECT_TRUE(g4::ImuSpiBus::fast_transfer(0x80u | 0x3Bu));   // ACCEL_XOUT_H burst
  EXPECT_TRUE(g4::ImuSpiBus::fast_transfer(0x80u | 0x3Au));   // INT_STATUS
  EXPECT_FALSE(g4::ImuSpiBus::fast_transfer(0x3Bu));          // a write
  EXPECT_FALSE(g4::ImuSpiBus::fast_transfer(0x80u | 0x61u));  // above the sensor block
  EXPECT_FALSE(g4::ImuSpiBus::fast_transfer(0x80u | 0x1Au));  // CONFIG read
  Rig rig;
  g4::ImuSpiBus bus;
  bus.init();
  std::uint8_t tx[15] = {0x80u | 0x3Bu};
  std::uint8_t rx[15] = {};
  ASSERT_TRUE(bus.exchange(tx, rx, 15));
  for (const SentByte& b : rig.spi.sent) EXPECT_EQ(b.baud_code, 3u);
  const std::uint8_t write[2] = {0x6Bu, 0x01u};  // PWR_MGMT_1
  ASSERT_TRUE(bus.exchange(write, rx, 2));
  EXPECT_EQ(rig.spi.sent.back().baud_code, 7u);
}

TEST(G474ImuBoard, DecoderSelectsAddressFirstAndReleasesEnableFirst) {
  Rig rig;
  g4::DecoderChipSelect decoder(13);
  rig.spi.bsrr_.clear();
  decoder.drive({0x0Bu, true});  // slot 11: A0, A1, A3 high, A2 low
  decoder.drive({0x0Bu, false});
  ASSERT_EQ(rig.spi.bsrr_.size(), 4u);
  // BSRR low half sets, high half resets. Select: address with /E1 still high, then /E1 low.
  EXPECT_EQ(rig.spi.bsrr_[0], 0x0Bu | (0x04u << 16) | (1u << 4));
  EXPECT_EQ(rig.spi.bsrr_[1], 1u << 20);
  // Deselect: /E1 high first, then the address lines.
  EXPECT_EQ(rig.spi.bsrr_[2], 1u << 4);
  EXPECT_EQ(rig.spi.bsrr_[3], 0x0Bu | (0x04u << 16));
  EXPECT_EQ(decoder.slot_count(), 13u);
}

TEST(G474ImuBoard, NoAnswerIsATimeoutNotAHang) {
  plantar::test::hw::ModelBus bus;  // no SPI model: SR reads 0 (TXE never set)
  g4::ImuSpiBus spi;
  spi.init();
  const std::uint8_t tx[1] = {0xF5u};
  std::uint8_t rx[1] = {};
  EXPECT_FALSE(spi.exchange(tx, rx, 1));
  EXPECT_EQ(spi.timeouts(), 1u);
}

}  // namespace
