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

// Flash memory goes through mmio.hpp like the registers (so the host model sees it), by words.
std::uint32_t flash_word(std::uintptr_t address) {
  return Reg(address & ~std::uintptr_t{3}).read();
}

std::uint8_t flash_byte(std::uintptr_t address) {
  return static_cast<std::uint8_t>(flash_word(address) >> (8u * (address & 3u)));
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
    for (std::uintptr_t w = a; ok && w < a + kPageBytes; w += 4u) {
      ok = flash_word(w) == 0xFFFFFFFFu;
    }
  }
  flash::kCr.write(flash::kLock);
  return ok;
}

bool program_double_word(std::uintptr_t address, std::uint32_t lo, std::uint32_t hi) {
  flash::kCr.write(flash::kPg);
  Reg(address).write(lo);  // the second word starts the programming (§3.3.7)
  Reg(address + 4u).write(hi);
  const bool ok = wait_idle();
  flash::kCr.write(0u);
  return ok && flash_word(address) == lo && flash_word(address + 4u) == hi;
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
    for (std::size_t k = 0; k < 8u; ++k) bytes[k] = flash_byte(dw + k);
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

// Parameter storage: byte writes in any order, as the parameter store makes them (the header
// after the records, its magic last), on a flash that programs each double word once. Each
// 4-byte logical word lives in the low half of its own double word (the high half stays 0xFF),
// so writes of different words never meet in one double word; a word written twice fails
// (no bits can be cleared twice on this flash: erase first).
namespace {
std::uintptr_t parameter_word(std::size_t logical_offset) {
  return FlashPageStorage::kStart + (logical_offset / 4u) * 8u;
}
}  // namespace

bool FlashPageStorage::read(std::size_t offset, std::uint8_t* data, std::size_t length) {
  if (!in_range(offset, length, kSize) || (data == nullptr && length != 0u)) {
    return false;
  }
  for (std::size_t k = 0; k < length; ++k) {
    const std::size_t o = offset + k;
    data[k] = static_cast<std::uint8_t>(flash_word(parameter_word(o)) >> (8u * (o % 4u)));
  }
  return true;
}

bool FlashPageStorage::erase() {
  return erase_pages(kStart, kStart + kPhysicalSize - 1u);
}

bool FlashPageStorage::write(std::size_t offset, const std::uint8_t* data, std::size_t length) {
  if (!in_range(offset, length, kSize) || (data == nullptr && length != 0u)) {
    return false;
  }
  if (length == 0u) {
    return true;
  }
  if (!unlock() || !wait_idle()) {
    return false;
  }
  bool ok = true;
  for (std::size_t w = offset / 4u; ok && 4u * w < offset + length; ++w) {
    const std::uint32_t current = flash_word(parameter_word(4u * w));
    std::uint32_t next = current;
    for (std::size_t b = 0; b < 4u; ++b) {
      const std::size_t o = 4u * w + b;
      if (o >= offset && o < offset + length) {
        next = (next & ~(0xFFu << (8u * b))) |
               (static_cast<std::uint32_t>(data[o - offset]) << (8u * b));
      }
    }
    if (next == current) {
      continue;
    }
    ok = current == 0xFFFFFFFFu && program_double_word(parameter_word(4u * w), next, 0xFFFFFFFFu);
  }
  flash::kCr.write(flash::kLock);
  return ok;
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
  for (std::size_t k = 0; k < length; ++k) data[k] = flash_byte(kStart + offset + k);
  return true;
}

}  // namespace plantar::hw::stm32g474
