// Parameter storage in the last two flash pages (board.hpp; RM0440 §3.3.6 erase, §3.3.7 program).
#include <cstring>

#include "plantar/hw/stm32g474/board.hpp"

namespace plantar::hw::stm32g474 {
namespace {

constexpr std::uint32_t kBusyPolls = 4000000u;  // > 40 ms page erase (DS12288 Table 57)
constexpr std::uint32_t kBker = bit(11);        // CR.BKER: bank 2

bool unlock() {
  if (flash::kCr.any(flash::kLock)) {
    flash::kKeyr.write(flash::kKey1);
    flash::kKeyr.write(flash::kKey2);
  }
  return !flash::kCr.any(flash::kLock);
}

bool wait_idle() {
  const bool idle = wait_for(flash::kSr, flash::kSrBsy, 0u, kBusyPolls);
  const bool clean = !flash::kSr.any(flash::kSrErrors);
  flash::kSr.write(flash::kSrErrors | flash::kSrEop);  // write 1 to clear
  return idle && clean;
}

}  // namespace

bool FlashPageStorage::read(std::size_t offset, std::uint8_t* data, std::size_t length) {
  if (offset > kSize || length > kSize - offset) {
    return false;
  }
  std::memcpy(data, reinterpret_cast<const void*>(kStart + offset), length);
  return true;
}

bool FlashPageStorage::erase() {
  if (!unlock() || !wait_idle()) {
    return false;
  }
  // Bank 2 pages 126 and 127 (2 KiB pages in dual-bank mode: 0x0807F000 = bank 2 page 126).
  bool ok = true;
  for (std::uint32_t page = 126u; page <= 127u && ok; ++page) {
    flash::kCr.write(flash::kPer | kBker | field(page, 3, 7));
    flash::kCr.set(flash::kStrt);
    ok = wait_idle();
  }
  flash::kCr.write(flash::kLock);
  const auto* p = reinterpret_cast<const volatile std::uint32_t*>(kStart);
  for (std::size_t i = 0; ok && i < kSize / 4u; ++i) {
    ok = p[i] == 0xFFFFFFFFu;
  }
  return ok;
}

bool FlashPageStorage::program_double_word(std::uintptr_t address, std::uint32_t lo,
                                           std::uint32_t hi) {
  flash::kCr.write(flash::kPg);
  *reinterpret_cast<volatile std::uint32_t*>(address) = lo;
  *reinterpret_cast<volatile std::uint32_t*>(address + 4u) = hi;
  const bool ok = wait_idle();
  flash::kCr.write(0u);
  return ok && *reinterpret_cast<const volatile std::uint32_t*>(address) == lo &&
         *reinterpret_cast<const volatile std::uint32_t*>(address + 4u) == hi;
}

bool FlashPageStorage::write(std::size_t offset, const std::uint8_t* data, std::size_t length) {
  if (offset > kSize || length > kSize - offset || !unlock() || !wait_idle()) {
    return false;
  }
  // Double words only (§3.3.7): bytes around the range keep what the flash holds (0xFF after
  // an erase), so unaligned writes program whole double words.
  bool ok = true;
  const std::size_t first = offset & ~std::size_t{7};
  for (std::size_t dw = first; ok && dw < offset + length; dw += 8u) {
    std::uint8_t bytes[8];
    std::memcpy(bytes, reinterpret_cast<const void*>(kStart + dw), 8u);
    for (std::size_t k = 0; k < 8u; ++k) {
      if (dw + k >= offset && dw + k < offset + length) bytes[k] = data[dw + k - offset];
    }
    std::uint32_t lo = 0;
    std::uint32_t hi = 0;
    std::memcpy(&lo, bytes, 4u);
    std::memcpy(&hi, bytes + 4u, 4u);
    ok = program_double_word(kStart + dw, lo, hi);
  }
  flash::kCr.write(flash::kLock);
  return ok;
}

}  // namespace plantar::hw::stm32g474
