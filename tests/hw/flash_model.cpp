#include "flash_model.hpp"

namespace plantar::test::hw {
namespace {
// Offsets (RM0440 §3.7): KEYR 0x08, SR 0x10, CR 0x14. SR: PROGERR 3, PGAERR 5, PGSERR 7.
// CR: PG 0, PER 1, PNB[9:3], BKER 11, STRT 16, LOCK 31.
constexpr std::uint32_t kProgErr = 1u << 3, kPgaErr = 1u << 5, kPgsErr = 1u << 7;
constexpr std::uint32_t kPg = 1u << 0, kPer = 1u << 1, kBker = 1u << 11, kStrt = 1u << 16,
                        kLock = 1u << 31;
constexpr std::uintptr_t kPage = 0x800u, kBank = 0x40000u;
}  // namespace

FlashModel::FlashModel()
    : words_(kMemoryBytes / 4u, 0xFFFFFFFFu), programmed_(kMemoryBytes / 8u, false) {}

std::uint32_t FlashModel::read(std::uintptr_t a) {
  if (a >= kMemory && a < kMemory + kMemoryBytes) return words_[(a - kMemory) / 4u];
  switch (a - kInterface) {
    case 0x10:
      return sr_;
    case 0x14:
      return cr_;
    default:
      return 0u;
  }
}

void FlashModel::start_erase() {
  const std::uintptr_t bank = (cr_ & kBker) != 0u ? kBank : 0u;
  const std::uintptr_t page = (cr_ >> 3) & 0x7Fu;
  const std::uintptr_t first = bank + page * kPage;
  for (std::uintptr_t o = first; o < first + kPage; o += 4u) words_[o / 4u] = 0xFFFFFFFFu;
  for (std::uintptr_t o = first; o < first + kPage; o += 8u) programmed_[o / 8u] = false;
  ++erases_;
}

void FlashModel::write(std::uintptr_t a, std::uint32_t v) {
  if (a >= kInterface) {
    switch (a - kInterface) {
      case 0x08:  // KEYR: 0x45670123 then 0xCDEF89AB clears LOCK
        if (key_step_ == 0 && v == 0x45670123u) {
          key_step_ = 1;
        } else if (key_step_ == 1 && v == 0xCDEF89ABu) {
          cr_ &= ~kLock;
          key_step_ = 0;
        } else {
          key_step_ = 0;
        }
        return;
      case 0x10:
        sr_ &= ~v;  // write 1 to clear
        return;
      case 0x14:
        if ((cr_ & kLock) != 0u) return;  // locked: ignored
        cr_ = v;
        if ((v & kStrt) != 0u && (v & kPer) != 0u) {
          start_erase();
          cr_ &= ~kStrt;
        }
        return;
      default:
        return;
    }
  }
  const std::uintptr_t o = a - kMemory;
  if ((cr_ & kPg) == 0u || (cr_ & kLock) != 0u) {
    sr_ |= kPgsErr;
    return;
  }
  if (!latched_) {
    if (o % 8u != 0u) {
      sr_ |= kPgaErr;
      return;
    }
    latched_ = true;
    latched_address_ = o;
    latched_value_ = v;
    return;
  }
  latched_ = false;
  if (o != latched_address_ + 4u) {
    sr_ |= kPgaErr;
    return;
  }
  if (programmed_[latched_address_ / 8u]) {
    sr_ |= kProgErr;  // a double word programs once after an erase
    return;
  }
  words_[latched_address_ / 4u] = latched_value_;
  words_[o / 4u] = v;
  programmed_[latched_address_ / 8u] = true;
  ++programs_;
}

}  // namespace plantar::test::hw
