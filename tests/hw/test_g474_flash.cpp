// The G474 parameter pages and application slot against the RM0440 flash model
// (flash_model.hpp): the parameter store's save order and the update server's commit on a flash
// that programs each double word once.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "flash_model.hpp"
#include "model_bus.hpp"
#include "plantar/boot/image.hpp"
#include "plantar/hw/stm32g474/board.hpp"
#include "plantar/node/param_store.hpp"
#include "plantar/node/parameters.hpp"

namespace {

namespace g4 = plantar::hw::stm32g474;
using plantar::test::hw::FlashModel;

struct Rig {
  plantar::test::hw::ModelBus bus;
  FlashModel flash;
  plantar::test::hw::ModelAdapter<FlashModel> adapter{flash};
  Rig() { bus.attach(adapter); }
};

struct Settings {
  float gain;
  std::int32_t count;
};
constexpr auto kEntries = std::array{
    plantar::node::f32_param<&Settings::gain>(0x2000, 0, "gain", 0.0f, 10.0f),
    plantar::node::i32_param<&Settings::count>(0x2000, 1, "count", 0, 100),
};
bool always_valid(const Settings&) {
  return true;
}
constexpr plantar::node::ParamTable<Settings, 2> kTable{kEntries, &always_valid};

TEST(G474Flash, ParameterStoreRoundTripsOnDoubleWordFlash) {
  // save_parameters writes the records, then header bytes 4..15, then the magic at 0..3: on this
  // flash bytes 0..7 are one double word, which programs once — hence one word per double word.
  Rig rig;
  g4::FlashPageStorage storage;
  const Settings saved{2.5f, 42};
  ASSERT_EQ(plantar::node::save_parameters(kTable, saved, storage), plantar::node::StoreResult::kOk)
      << "SR " << rig.flash.sr();
  EXPECT_EQ(rig.flash.sr(), 0u);
  EXPECT_EQ(rig.flash.erases(), 2u) << "bank 2 pages 126 and 127";
  Settings loaded{0.0f, 0};
  ASSERT_EQ(plantar::node::load_parameters(kTable, loaded, storage),
            plantar::node::StoreResult::kOk);
  EXPECT_EQ(loaded.gain, 2.5f);
  EXPECT_EQ(loaded.count, 42);
  // The magic sits in the low word of the first double word at 0x0807F000, its high word erased.
  EXPECT_EQ(rig.flash.read(0x0807F004u), 0xFFFFFFFFu);
  EXPECT_NE(rig.flash.read(0x0807F000u), 0xFFFFFFFFu);
}

TEST(G474Flash, AWordWrittenTwiceNeedsAnErase) {
  Rig rig;
  g4::FlashPageStorage storage;
  ASSERT_TRUE(storage.erase());
  const std::uint8_t a[4] = {1, 2, 3, 4};
  const std::uint8_t b[4] = {5, 6, 7, 8};
  ASSERT_TRUE(storage.write(8, a, 4));
  EXPECT_FALSE(storage.write(8, b, 4)) << "no second programming of a double word";
  EXPECT_TRUE(storage.write(8, a, 4)) << "the same bytes again: nothing to program";
  EXPECT_TRUE(storage.write(12, b, 4)) << "the next word is its own double word";
  std::uint8_t back[8] = {};
  ASSERT_TRUE(storage.read(8, back, 8));
  EXPECT_EQ(back[0], 1u);
  EXPECT_EQ(back[7], 8u);
  EXPECT_FALSE(storage.read(g4::FlashPageStorage::kSize - 2u, back, 4)) << "past the end";
}

TEST(G474Flash, SlotCommitProgramsADoubleWordTheImageLeftErased) {
  // The update server writes 1 KiB blocks (header region 0xFF from byte 64 on), verifies, then
  // programs the commit word at offset 64: possible only because the block write left the all-ones
  // double word 64..71 erased.
  Rig rig;
  g4::AppSlotFlash slot;
  ASSERT_TRUE(slot.erase_range(0, 2048));
  std::vector<std::uint8_t> block(1024, 0xFFu);
  for (std::size_t k = 0; k < 64; ++k) block[k] = static_cast<std::uint8_t>(k);
  for (std::size_t k = 512; k < 1024; ++k) block[k] = static_cast<std::uint8_t>(k * 7u);
  ASSERT_TRUE(slot.program(0, block.data(), block.size()));
  const unsigned programmed = rig.flash.double_words_programmed();
  EXPECT_EQ(programmed, 8u + 64u) << "64 header bytes + 512 payload bytes; the 0xFF ones skipped";
  const std::uint8_t zero[4] = {0, 0, 0, 0};
  ASSERT_TRUE(slot.program(plantar::boot::kCommitOffset, zero, 4)) << "SR " << rig.flash.sr();
  std::uint8_t back[8] = {};
  ASSERT_TRUE(slot.read_bytes(64, back, 8));
  EXPECT_EQ(back[0], 0u);
  EXPECT_EQ(back[4], 0xFFu);
  EXPECT_FALSE(slot.program(plantar::boot::kCommitOffset, zero, 4)) << "committed once";
  EXPECT_EQ(g4::AppSlotFlash::kSize, 0x0807F000u - 0x08008000u);
}

TEST(G474Flash, SlotEraseSpansBothBanks) {
  Rig rig;
  g4::AppSlotFlash slot;
  // Offset 0x37800 from 0x08008000 is 0x0803F800: the last page of bank 1; 2 KiB on, bank 2 page 0.
  ASSERT_TRUE(slot.erase_range(0x37800, 0x1000));
  EXPECT_EQ(rig.flash.erases(), 2u);
  const std::uint8_t data[8] = {9, 9, 9, 9, 9, 9, 9, 9};
  EXPECT_TRUE(slot.program(0x38000, data, 8)) << "bank 2 page 0 erased and programmable";
  EXPECT_FALSE(slot.erase_range(g4::AppSlotFlash::kSize - 4u, 8u)) << "past the slot";
}

}  // namespace
