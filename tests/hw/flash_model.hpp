// Host model of the STM32G474 flash (RM0440 §3.3, §3.7) in dual-bank mode: 512 KiB of main
// memory in 2 KiB pages, the flash interface's KEYR/SR/CR. Modelled: the unlock sequence and
// LOCK; page erase (PER, BKER, PNB, STRT) to 0xFF; programming by double word with PG set —
// the first word latched, the second (address + 4) programs both; a double word can be
// programmed once after an erase (its ECC is written with it: even all ones), otherwise PROGERR
// and nothing changes; a misaligned or non-consecutive pair is PGAERR; a write without PG is
// PGSERR. Not modelled: timing (BSY never stays set), option bytes, read protection, ECC errors.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

namespace plantar::test::hw {

class FlashModel {
 public:
  static constexpr std::uintptr_t kMemory = 0x08000000u, kMemoryBytes = 0x80000u;
  static constexpr std::uintptr_t kInterface = 0x40022000u;

  FlashModel();
  bool owns(std::uintptr_t a) const {
    return (a >= kMemory && a < kMemory + kMemoryBytes) ||
           (a >= kInterface && a < kInterface + 0x100u);
  }
  std::uint32_t read(std::uintptr_t a);
  void write(std::uintptr_t a, std::uint32_t v);
  std::uint32_t sr() const { return sr_; }
  unsigned erases() const { return erases_; }
  unsigned double_words_programmed() const { return programs_; }

 private:
  void start_erase();
  std::vector<std::uint32_t> words_;
  std::vector<bool> programmed_;  // per double word, since its last erase
  std::uint32_t cr_ = 1u << 31;   // LOCK
  std::uint32_t sr_ = 0;
  unsigned key_step_ = 0;
  bool latched_ = false;
  std::uintptr_t latched_address_ = 0;
  std::uint32_t latched_value_ = 0;
  unsigned erases_ = 0, programs_ = 0;
};

}  // namespace plantar::test::hw
