// The STM32G474 FDCAN driver against the RM0440 model of the peripheral (fdcan_model.hpp):
// bit-timing register values, the filter elements and message-RAM words, byte for byte, computed
// here by hand from the reference manual's field layouts.
#include <gtest/gtest.h>

#include <cstdint>

#include "fdcan_model.hpp"
#include "model_bus.hpp"
#include "plantar/hw/stm32g474/fdcan.hpp"

namespace {

using plantar::hw::CanFrame;
using plantar::hw::stm32g474::Fdcan;
using plantar::hw::stm32g474::FdcanInitResult;
using plantar::hw::stm32g474::FdcanPhaseTiming;
using plantar::hw::stm32g474::FdcanSettings;
using plantar::test::hw::FdcanModel;
using plantar::test::hw::ModelAdapter;
using plantar::test::hw::ModelBus;
using plantar::test::hw::WireFrame;

constexpr std::uint16_t kIds[] = {0x101, 0x141, 0x181, 0x7C0, 0x045};  // five: an odd count

struct Rig {
  ModelBus bus;
  FdcanModel model;
  ModelAdapter<FdcanModel> adapter{model};
  Fdcan can;
  Rig() { bus.attach(adapter); }
  FdcanInitResult init(bool fd = true) {
    FdcanSettings s;
    s.fd = fd;
    s.ids = kIds;
    s.id_count = 5;
    return can.init(s, 100);
  }
};

WireFrame wire(std::uint32_t id, std::uint8_t dlc, bool fd, bool brs = false) {
  WireFrame f;
  f.id = id;
  f.dlc = dlc;
  f.fd = fd;
  f.brs = brs;
  for (unsigned k = 0; k < FdcanModel::bytes_for_dlc(dlc, fd); ++k) {
    f.data.push_back(static_cast<std::uint8_t>(0xA0u + k));
  }
  return f;
}

TEST(G474Fdcan, BitTimingAt170MHz) {
  // 1 Mbit/s from 170 MHz: prescaler 1, 170 quanta; 80 % sample point -> 136 before it:
  // 1 + NTSEG1 135 + NTSEG2 34, SJW 34.
  FdcanPhaseTiming n{};
  ASSERT_TRUE(Fdcan::nominal_timing(170000000u, 1000000u, n));
  EXPECT_EQ(n.prescaler, 1u);
  EXPECT_EQ(n.seg1, 135u);
  EXPECT_EQ(n.seg2, 34u);
  EXPECT_EQ(n.sjw, 34u);
  // NBTP = NSJW-1 << 25 | NBRP-1 << 16 | NTSEG1-1 << 8 | NTSEG2-1 = 33<<25 | 134<<8 | 33
  EXPECT_EQ(Fdcan::nbtp_value(n), 0x42008621u);
  // 5 Mbit/s: 34 quanta; 75 % -> 25.5, rounded 26 before the sample point: 1 + 25 + 8.
  FdcanPhaseTiming d{};
  ASSERT_TRUE(Fdcan::data_timing(170000000u, 5000000u, d));
  EXPECT_EQ(d.prescaler, 1u);
  EXPECT_EQ(d.seg1, 25u);
  EXPECT_EQ(d.seg2, 8u);
  // DBTP = TDC bit 23 | DTSEG1-1 (24) << 8 | DTSEG2-1 (7) << 4 | DSJW-1 (7)
  EXPECT_EQ(Fdcan::dbtp_value(d, true), 0x00801877u);
  // 170 MHz / 3 Mbit/s is no whole number of quanta at any prescaler: no exact timing.
  EXPECT_FALSE(Fdcan::data_timing(170000000u, 3000000u, d));
}

TEST(G474Fdcan, InitWritesTimingFiltersAndLeavesInit) {
  Rig rig;
  ASSERT_EQ(rig.init(), FdcanInitResult::kOk);
  EXPECT_EQ(rig.model.reg(0x18) & 0x3u, 0u) << "INIT and CCE cleared";
  EXPECT_EQ(rig.model.reg(0x18) & 0x300u, 0x300u) << "FDOE and BRSE set";
  EXPECT_EQ(rig.model.reg(0x1C), 0x42008621u);
  EXPECT_EQ(rig.model.reg(0x0C), 0x00801877u);
  EXPECT_EQ(rig.model.reg(0x48), 26u << 8) << "TDCO = (1 + DTSEG1) x DBRP";
  // RXGFC: LSS 3 (five ids in dual elements), ANFS = ANFE = 10 (reject), RRFS, RRFE.
  EXPECT_EQ(rig.model.reg(0x80), (3u << 16) | (2u << 4) | (2u << 2) | 0x3u);
  // Standard filter elements: SFT 01 (dual) << 30 | SFEC 001 (FIFO 0) << 27 | id1 << 16 | id2.
  EXPECT_EQ(rig.model.ram(0x000), 0x48000000u | (0x101u << 16) | 0x141u);
  EXPECT_EQ(rig.model.ram(0x004), 0x48000000u | (0x181u << 16) | 0x7C0u);
  EXPECT_EQ(rig.model.ram(0x008), 0x48000000u | (0x045u << 16) | 0x045u);
  EXPECT_EQ(rig.model.ram(0x00C), 0u) << "element 3 disabled";
}

TEST(G474Fdcan, RangeElementsComeFirstAndAcceptTheirWholeRange) {
  Rig rig;
  const plantar::hw::stm32g474::FdcanIdRange groups{0x081, 0x08A};
  FdcanSettings s;
  s.ids = kIds;
  s.id_count = 2;
  s.ranges = &groups;
  s.range_count = 1;
  ASSERT_EQ(rig.can.init(s, 100), FdcanInitResult::kOk);
  // SFT 00 (range) | SFEC 001 << 27 | 0x081 << 16 | 0x08A
  EXPECT_EQ(rig.model.ram(0x000), 0x08000000u | (0x081u << 16) | 0x08Au);
  EXPECT_EQ(rig.model.ram(0x004), 0x48000000u | (0x101u << 16) | 0x141u);
  EXPECT_EQ((rig.model.reg(0x80) >> 16) & 0x1Fu, 2u) << "LSS = 2 elements";
  rig.model.deliver(wire(0x080, 8, false));  // below the range
  rig.model.deliver(wire(0x085, 8, false));
  rig.model.deliver(wire(0x08B, 8, false));  // above
  CanFrame f{};
  ASSERT_TRUE(rig.can.receive(f));
  EXPECT_EQ(f.id, 0x085u);
  EXPECT_FALSE(rig.can.receive(f));
}

TEST(G474Fdcan, InitRefusesWhatCannotWork) {
  Rig rig;
  FdcanSettings s;
  s.kernel_clock_hz = 170000000u;
  s.data_bit_rate = 3000000u;
  EXPECT_EQ(rig.can.init(s, 100), FdcanInitResult::kNoDataTiming);
  std::uint16_t many[56] = {};
  const plantar::hw::stm32g474::FdcanIdRange range{0, 1};
  s = FdcanSettings{};
  s.ids = many;
  s.id_count = 56;  // 28 elements: full
  s.ranges = &range;
  s.range_count = 1;  // one more
  EXPECT_EQ(rig.can.init(s, 100), FdcanInitResult::kTooManyIds);
}

TEST(G474Fdcan, SendWritesTheTxElementByteForByte) {
  Rig rig;
  ASSERT_EQ(rig.init(), FdcanInitResult::kOk);
  CanFrame f{};
  f.id = 0x123;
  f.length = 12;
  f.fd = true;
  f.bit_rate_switch = true;
  for (std::uint8_t k = 0; k < 12; ++k) f.data[k] = k;
  ASSERT_TRUE(rig.can.send(f));
  // TX buffer 0 at 0x278: T0 = id << 18; T1 = DLC 9 << 16 | FDF (21) | BRS (20).
  EXPECT_EQ(rig.model.ram(0x278), 0x123u << 18);
  EXPECT_EQ(rig.model.ram(0x27C), 0x00390000u);
  EXPECT_EQ(rig.model.ram(0x280), 0x03020100u);
  EXPECT_EQ(rig.model.ram(0x284), 0x07060504u);
  EXPECT_EQ(rig.model.ram(0x288), 0x0B0A0908u);
  EXPECT_EQ(rig.model.reg(0xC8), 1u) << "TXBRP: buffer 0 pending";
  const auto out = rig.model.transmit();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 0x123u);
  EXPECT_TRUE(out[0].fd);
  EXPECT_TRUE(out[0].brs);
  EXPECT_EQ(out[0].dlc, 9u);
  ASSERT_EQ(out[0].data.size(), 12u);
  for (std::uint8_t k = 0; k < 12; ++k) EXPECT_EQ(out[0].data[k], k);
}

TEST(G474Fdcan, TxFifoOfThreeRefusesTheFourthAndCountsIt) {
  Rig rig;
  ASSERT_EQ(rig.init(), FdcanInitResult::kOk);
  CanFrame f{};
  f.length = 32;
  f.fd = true;
  for (std::uint32_t i = 0; i < 3; ++i) {
    f.id = 0x200 + i;
    ASSERT_TRUE(rig.can.send(f));
  }
  f.id = 0x203;
  EXPECT_FALSE(rig.can.send(f));
  EXPECT_EQ(rig.can.counters().tx_refused, 1u);
  EXPECT_EQ(rig.model.ram(0x278 + 2 * 72), 0x202u << 18) << "third frame in buffer 2";
  const auto out = rig.model.transmit();
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[2].id, 0x202u);
  EXPECT_EQ(out[2].dlc, 13u) << "32 bytes = DLC 13";
  f.id = 0x204;
  EXPECT_TRUE(rig.can.send(f)) << "the FIFO wraps to buffer 0";
  EXPECT_EQ(rig.model.ram(0x278), 0x204u << 18);
}

TEST(G474Fdcan, RefusesFramesThisSetupCannotSend) {
  Rig rig;
  ASSERT_EQ(rig.init(false), FdcanInitResult::kOk);  // classic node
  EXPECT_FALSE(rig.can.supports_fd());
  CanFrame f{};
  f.id = 0x10;
  f.length = 8;
  f.fd = true;
  EXPECT_FALSE(rig.can.send(f)) << "FD frame on a classic node";
  f.fd = false;
  f.length = 12;
  EXPECT_FALSE(rig.can.send(f)) << "12 bytes classic";
  f.length = 8;
  f.id = 0x800;
  EXPECT_FALSE(rig.can.send(f)) << "not an 11-bit id";
  f.id = 0x10;
  EXPECT_TRUE(rig.can.send(f));
  EXPECT_EQ(rig.can.counters().tx_refused, 3u);
  rig.model.set_bus_off(true);
  EXPECT_FALSE(rig.can.send(f)) << "bus off";
}

TEST(G474Fdcan, ReceivesOnlyTheFilteredIdsByteForByte) {
  Rig rig;
  ASSERT_EQ(rig.init(), FdcanInitResult::kOk);
  rig.model.deliver(wire(0x102, 8, false));        // not ours: rejected by the filters
  rig.model.deliver(wire(0x141, 13, true, true));  // ours, 32 bytes FD BRS
  WireFrame ext = wire(0x141, 8, false);
  ext.extended = true;
  rig.model.deliver(ext);  // extended: rejected (ANFE)
  WireFrame remote = wire(0x101, 0, false);
  remote.remote = true;
  rig.model.deliver(remote);  // remote: rejected (RRFS)
  // RX FIFO 0 element 0 at 0x0B0: R0 = 0x141 << 18; R1 = FIDX 0 (element 0 holds 0x141) |
  // FDF | BRS | DLC 13 << 16; data from 0x0B8.
  EXPECT_EQ(rig.model.ram(0x0B0), 0x141u << 18);
  EXPECT_EQ(rig.model.ram(0x0B4), (1u << 21) | (1u << 20) | (13u << 16));
  EXPECT_EQ(rig.model.ram(0x0B8), 0xA3A2A1A0u);
  CanFrame f{};
  ASSERT_TRUE(rig.can.receive(f));
  EXPECT_EQ(f.id, 0x141u);
  EXPECT_TRUE(f.fd);
  EXPECT_TRUE(f.bit_rate_switch);
  ASSERT_EQ(f.length, 32u);
  for (unsigned k = 0; k < 32; ++k) EXPECT_EQ(f.data[k], 0xA0u + k);
  EXPECT_FALSE(rig.can.receive(f)) << "nothing else got through";
  EXPECT_EQ(rig.model.read(FdcanModel::kRegisterBase + 0x90) & 0xFu, 0u) << "FIFO acknowledged";
}

TEST(G474Fdcan, FullFifoLosesTheFourthFrameAndTheDriverCountsIt) {
  Rig rig;
  ASSERT_EQ(rig.init(), FdcanInitResult::kOk);
  for (int i = 0; i < 4; ++i) rig.model.deliver(wire(0x181, 1, false));
  CanFrame f{};
  int got = 0;
  while (rig.can.receive(f)) ++got;
  EXPECT_EQ(got, 3);
  EXPECT_EQ(rig.can.counters().rx_overruns, 1u);
  EXPECT_EQ(rig.can.error_state().rx_overruns, 1u);
  // Drained: the next three fit again, in elements 0, 1, 2 after the wrap.
  for (int i = 0; i < 3; ++i) rig.model.deliver(wire(0x181, 2, false));
  got = 0;
  while (rig.can.receive(f)) ++got;
  EXPECT_EQ(got, 3);
  EXPECT_EQ(rig.can.counters().rx_overruns, 1u);
}

TEST(G474Fdcan, WrongClassicDlcIsCountedAndDropped) {
  Rig rig;
  ASSERT_EQ(rig.init(), FdcanInitResult::kOk);
  rig.model.deliver(wire(0x101, 12, false));  // classic frame with DLC 12: 8 bytes on the wire
  rig.model.deliver(wire(0x101, 3, false));
  CanFrame f{};
  ASSERT_TRUE(rig.can.receive(f)) << "the bad frame is skipped, the good one returned";
  EXPECT_EQ(f.length, 3u);
  EXPECT_EQ(rig.can.counters().rx_bad_frames, 1u);
  EXPECT_FALSE(rig.can.receive(f));
}

TEST(G474Fdcan, FdFrameAtAClassicNodeIsAProtocolErrorNotAFrame) {
  Rig rig;
  ASSERT_EQ(rig.init(false), FdcanInitResult::kOk);
  rig.model.deliver(wire(0x101, 9, true));
  CanFrame f{};
  EXPECT_FALSE(rig.can.receive(f));
  EXPECT_EQ(rig.can.counters().protocol_errors, 1u);
  EXPECT_EQ(rig.can.error_state().rx_error_count, 1u);
  rig.model.deliver(wire(0x101, 8, false));
  EXPECT_TRUE(rig.can.receive(f)) << "classic traffic still arrives";
}

}  // namespace
