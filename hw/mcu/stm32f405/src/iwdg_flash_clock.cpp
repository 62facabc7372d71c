// IWDG (RM0090 §21.3), flash sector 11 as parameter storage (RM0090 §3.5-3.6), and TIM2 as the
// microsecond clock (RM0090 §18.3).
#include "plantar/hw/stm32f405/board.hpp"

namespace plantar::hw::stm32f405 {

// ---- IWDG ----------------------------------------------------------------------------------
void Iwdg::start(std::uint32_t timeout_ms) {
  // Prescaler /32 (PR = 3): 32 kHz LSI -> 1 kHz, so RLR counts milliseconds (max 4095).
  std::uint32_t reload = timeout_ms == 0u ? 1u : timeout_ms;
  reload = reload > 0x0FFFu ? 0x0FFFu : reload;
  iwdg::kKr.write(iwdg::kKeyStart);   // starts LSI and the counter (§21.3.2)
  iwdg::kKr.write(iwdg::kKeyUnlock);  // enables PR/RLR writes
  iwdg::kPr.write(3u);
  iwdg::kRlr.write(reload);
  (void)wait_for(iwdg::kSr, iwdg::kPvu | iwdg::kRvu, 0u, 100000u);  // values reached the LSI
  iwdg::kKr.write(iwdg::kKeyReload);
}

void Iwdg::kick() {
  iwdg::kKr.write(iwdg::kKeyReload);
}

bool Iwdg::caused_last_reset() {
  const bool was = rcc::kCsr.any(rcc::kIwdgRstF);
  rcc::kCsr.set(rcc::kRmvF);
  return was;
}

// ---- flash ---------------------------------------------------------------------------------
namespace {

volatile std::uint8_t* sector_byte(std::size_t offset) {
  return reinterpret_cast<volatile std::uint8_t*>(flash::kSector11 + offset);
}

bool in_range(std::size_t offset, std::size_t length) {
  return offset <= flash::kSector11Size && length <= flash::kSector11Size - offset;
}

}  // namespace

bool FlashSectorStorage::read(std::size_t offset, std::uint8_t* data, std::size_t length) {
  if (!in_range(offset, length) || (data == nullptr && length != 0u)) {
    return false;
  }
  for (std::size_t k = 0; k < length; ++k) {
    data[k] = *sector_byte(offset + k);
  }
  return true;
}

bool FlashSectorStorage::wait_idle(std::uint32_t polls) {
  const bool idle = wait_for(flash::kSr, flash::kBsy, 0u, polls);
  last_sr_ = flash::kSr.read();
  return idle && (last_sr_ & flash::kErrors) == 0u;
}

bool FlashSectorStorage::unlock() {
  if (!wait_idle(kProgramPolls)) {
    flash::kSr.write(flash::kErrors | flash::kEop);  // rc_w1: clear stale flags
    if (!wait_for(flash::kSr, flash::kBsy, 0u, kProgramPolls)) {
      return false;
    }
  }
  if (flash::kCr.any(flash::kLock)) {
    flash::kKeyr.write(flash::kKey1);  // §3.5.1: KEY1 then KEY2, or the CR stays locked
    flash::kKeyr.write(flash::kKey2);
  }
  return !flash::kCr.any(flash::kLock);
}

void FlashSectorStorage::lock_and_flush_caches() {
  flash::kCr.write(flash::kLock);
  // The data cache may hold the old contents (§3.5.2): reset it with the cache disabled.
  const bool dcache = flash::kAcr.any(flash::kDcEn);
  flash::kAcr.clear(flash::kDcEn);
  flash::kAcr.set(flash::kDcRst);
  flash::kAcr.clear(flash::kDcRst);
  if (dcache) {
    flash::kAcr.set(flash::kDcEn);
  }
}

bool FlashSectorStorage::erase() {
  if (!unlock()) {
    return false;
  }
  // Sector erase (§3.6.3): SER, SNB = 11, PSIZE x8, then STRT.
  flash::kCr.write(flash::kSer | field(11u, 3, 4));
  flash::kCr.set(flash::kStrt);
  const bool done = wait_idle(kErasePolls);
  lock_and_flush_caches();
  if (!done) {
    return false;
  }
  for (std::size_t k = 0; k < flash::kSector11Size; k += 4u) {
    if (*reinterpret_cast<volatile std::uint32_t*>(flash::kSector11 + k) != 0xFFFFFFFFu) {
      return false;  // not erased (in QEMU the flash interface is not modelled)
    }
  }
  return true;
}

bool FlashSectorStorage::write(std::size_t offset, const std::uint8_t* data, std::size_t length) {
  if (!in_range(offset, length) || (data == nullptr && length != 0u)) {
    return false;
  }
  if (!unlock()) {
    return false;
  }
  bool ok = true;
  // Byte programming (§3.6.4): PG with PSIZE x8, one write per byte, wait BSY.
  flash::kCr.write(flash::kPg);
  for (std::size_t k = 0; k < length && ok; ++k) {
    *sector_byte(offset + k) = data[k];
    ok = wait_idle(kProgramPolls);
  }
  lock_and_flush_caches();
  for (std::size_t k = 0; k < length && ok; ++k) {
    ok = *sector_byte(offset + k) == data[k];
  }
  return ok;
}

// ---- TIM2 clock ----------------------------------------------------------------------------
void Tim2Clock::init(std::uint32_t timer_clock_hz) {
  rcc::kApb1Enr.set(rcc::kTim2En);
  tim2::kCr1.write(0u);
  tim2::kPsc.write(timer_clock_hz / 1000000u - 1u);  // 1 MHz count (§18.4.11)
  tim2::kArr.write(0xFFFFFFFFu);                     // TIM2 is 32 bits wide
  tim2::kEgr.write(tim2::kUg);                       // load the prescaler now
  tim2::kCr1.write(tim2::kCen);
}

std::uint64_t Tim2Clock::now_us() const {
  const std::uint32_t now = tim2::kCnt.read();
  if (now < last_) {
    high_ += std::uint64_t{1} << 32;
  }
  last_ = now;
  return high_ | now;
}

}  // namespace plantar::hw::stm32f405
