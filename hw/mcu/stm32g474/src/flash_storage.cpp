// Program flash of the G474 (RM0440 §3.3.6 page erase, §3.3.7 double-word programming) in
// dual-bank mode (DBANK = 1, the factory default: two banks of 128 pages of 2 KiB, §3.3.1).
// Two users: the parameter pages and the bootloader's application slot (board.hpp).
#include <cstring>

#include "plantar/hw/stm32g474/board.hpp"

namespace plantar::hw::stm32g474 {
namespace {

constexpr std::uint32_t kBusyPolls = 4000000u;  // > 40 ms page erase (DS12288 Table 57)
constexpr std::uint32_t kBker = bit(11);        // CR.BKER: bank 2
constexpr std::uintptr_t kBankBytes = 0x40000u;
constexpr std::uintptr_t kPageBytes = 0x800u;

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

bool in_range(std::size_t offset, std::size_t length, std::size_t size) {
  return offset <= size && length <= size - offset;
}

// Erases every page overlapping [first, last] (absolute addresses) and checks it reads 0xFF.
bool erase_pages(std::uintptr_t first, std::uintptr_t last) {
  if (!unlock() || !wait_idle()) {
    return false;
  }
  bool ok = true;
  for (std::uintptr_t a = first & ~(kPageBytes - 1u); ok && a <= last; a += kPageBytes) {
    const std::uintptr_t in_flash = a - base::kFlash;
    const std::uint32_t bank2 = in_flash >= kBankBytes ? kBker : 0u;
    const auto page = static_cast<std::uint32_t>((in_flash % kBankBytes) / kPageBytes);
    flash::kCr.write(flash::kPer | bank2 | field(page, 3, 7));
    flash::kCr.set(flash::kStrt);
    ok = wait_idle();
    const auto* p = reinterpret_cast<const volatile std::uint32_t*>(a);
    for (std::size_t i = 0; ok && i < kPageBytes / 4u; ++i) {
      ok = p[i] == 0xFFFFFFFFu;
    }
  }
  flash::kCr.write(flash::kLock);
  return ok;
}

bool program_double_word(std::uintptr_t address, std::uint32_t lo, std::uint32_t hi) {
  flash::kCr.write(flash::kPg);
  *reinterpret_cast<volatile std::uint32_t*>(address) = lo;
  *reinterpret_cast<volatile std::uint32_t*>(address + 4u) = hi;
  const bool ok = wait_idle();
  flash::kCr.write(0u);
  return ok && *reinterpret_cast<const volatile std::uint32_t*>(address) == lo &&
         *reinterpret_cast<const volatile std::uint32_t*>(address + 4u) == hi;
}

// Programs bytes at an absolute address: whole double words only (§3.3.7); the bytes around
// the range keep what the flash holds (0xFF after an erase). A double word can be programmed
// only once after an erase (its ECC is written with it, §3.3.7 "programming errors"), so one
// that stays all ones is left erased: the image's commit word (firmware/boot/image.hpp) is then
// programmed later into a still-erased double word.
bool program_bytes(std::uintptr_t address, const std::uint8_t* data, std::size_t length) {
  if (!unlock() || !wait_idle()) {
    return false;
  }
  bool ok = true;
  for (std::uintptr_t dw = address & ~std::uintptr_t{7}; ok && dw < address + length; dw += 8u) {
    std::uint8_t bytes[8];
    std::memcpy(bytes, reinterpret_cast<const void*>(dw), 8u);
    for (std::size_t k = 0; k < 8u; ++k) {
      if (dw + k >= address && dw + k < address + length) bytes[k] = data[dw + k - address];
    }
    std::uint32_t lo = 0;
    std::uint32_t hi = 0;
    std::memcpy(&lo, bytes, 4u);
    std::memcpy(&hi, bytes + 4u, 4u);
    if (lo == 0xFFFFFFFFu && hi == 0xFFFFFFFFu) {
      continue;  // nothing to clear: stays erased (and programmable)
    }
    ok = program_double_word(dw, lo, hi);
  }
  flash::kCr.write(flash::kLock);
  return ok;
}

}  // namespace

bool FlashPageStorage::read(std::size_t offset, std::uint8_t* data, std::size_t length) {
  if (!in_range(offset, length, kSize)) {
    return false;
  }
  std::memcpy(data, reinterpret_cast<const void*>(kStart + offset), length);
  return true;
}

bool FlashPageStorage::erase() {
  return erase_pages(kStart, kStart + kSize - 1u);
}

bool FlashPageStorage::write(std::size_t offset, const std::uint8_t* data, std::size_t length) {
  return in_range(offset, length, kSize) && program_bytes(kStart + offset, data, length);
}

bool AppSlotFlash::erase_range(std::size_t offset, std::size_t length) {
  if (!in_range(offset, length, kSize)) {
    return false;
  }
  return length == 0u || erase_pages(kStart + offset, kStart + offset + length - 1u);
}

bool AppSlotFlash::program(std::size_t offset, const std::uint8_t* data, std::size_t length) {
  return in_range(offset, length, kSize) && (data != nullptr || length == 0u) &&
         program_bytes(kStart + offset, data, length);
}

bool AppSlotFlash::read_bytes(std::size_t offset, std::uint8_t* data, std::size_t length) {
  if (!in_range(offset, length, kSize) || (data == nullptr && length != 0u)) {
    return false;
  }
  std::memcpy(data, reinterpret_cast<const void*>(kStart + offset), length);
  return true;
}

}  // namespace plantar::hw::stm32g474
