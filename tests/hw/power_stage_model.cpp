#include "power_stage_model.hpp"

namespace plantar::test::hw {
namespace {
// TIM1 offsets (RM0440 §28.6): CR1 0x00, CR2 0x04, CCMR2 0x1C, ARR 0x2C, CCR4 0x40
constexpr std::uintptr_t kCr1 = 0x00, kCr2 = 0x04, kCcmr2 = 0x1C, kArr = 0x2C, kCcr4 = 0x40;
// ADC offsets (§21.7): ISR 0x00, CR 0x08, JSQR 0x4C, JDR1 0x80; common CCR at +0x08
constexpr std::uintptr_t kIsr = 0x00, kCr = 0x08, kJsqr = 0x4C, kJdr1 = 0x80, kCcr = 0x08;
constexpr std::uint32_t kAdrdy = 1u << 0, kJeoc = 1u << 5, kJeos = 1u << 6;
constexpr std::uint32_t kAden = 1u << 0, kJadstart = 1u << 3, kAdvregen = 1u << 28,
                        kDeeppwd = 1u << 29, kAdcal = 1u << 31;
}  // namespace

bool PowerStageModel::owns(std::uintptr_t a) const {
  return (a >= kTim1 && a < kTim1 + 0x400u) || (a >= kAdc1 && a < kCommon + 0x10u);
}

std::uint32_t PowerStageModel::read(std::uintptr_t a) {
  if (a == kAdc1 + kIsr && auto_every_ != 0u && (get(a) & kJeos) == 0u && ++polls_ >= auto_every_) {
    polls_ = 0;
    (void)trigger();
  }
  return get(a);
}

void PowerStageModel::write(std::uintptr_t a, std::uint32_t v) {
  if (a >= kAdc1 && a < kAdc1 + 0x100u) {
    write_adc(kAdc1, a - kAdc1, v);
  } else if (a >= kAdc2 && a < kAdc2 + 0x100u) {
    write_adc(kAdc2, a - kAdc2, v);
  } else if (a == kTim1 + 0x14u) {
    // EGR: event generation bits are self-clearing (nothing stored)
  } else {
    regs_[a] = v;
  }
}

void PowerStageModel::write_adc(std::uintptr_t base, std::uintptr_t off, std::uint32_t v) {
  const unsigned i = base == kAdc1 ? 0u : 1u;
  const std::uintptr_t a = base + off;
  if (off == kIsr) {
    regs_[a] = get(a) & ~v;  // write 1 to clear
    return;
  }
  if (off != kCr) {
    regs_[a] = v;
    return;
  }
  std::uint32_t cr = v;
  const bool regulator = (v & kAdvregen) != 0u && (v & kDeeppwd) == 0u;
  if ((v & kAdcal) != 0u) {
    // Calibration needs the regulator on and the ADC disabled (§21.4.8); it then completes.
    if (regulator && (get(a) & kAden) == 0u) {
      calibrated_[i] = true;
      cr &= ~kAdcal;
    }
  }
  if ((v & kAden) != 0u && regulator && calibrated_[i]) {
    regs_[base + kIsr] = get(base + kIsr) | kAdrdy;
  } else if ((v & kAden) != 0u) {
    cr &= ~kAden;  // cannot enable: ADRDY never comes
  }
  if ((v & kJadstart) != 0u && (get(base + kIsr) & kAdrdy) == 0u) {
    cr &= ~kJadstart;
  }
  regs_[a] = cr;
}

bool PowerStageModel::trigger_path_ok() const {
  const std::uint32_t cr2 = tim1(kCr2);
  const std::uint32_t mms = ((cr2 >> 4) & 7u) | (((cr2 >> 25) & 1u) << 3);
  const std::uint32_t ccmr2 = tim1(kCcmr2);
  const std::uint32_t oc4m = ((ccmr2 >> 12) & 7u) | (((ccmr2 >> 24) & 1u) << 3);
  const std::uint32_t jsqr = adc(0, kJsqr);
  const bool timer =
      (tim1(kCr1) & 1u) != 0u && mms == 7u && oc4m == 7u && tim1(kCcr4) + 1u == tim1(kArr);
  const bool adc1_armed =
      (adc(0, kCr) & kJadstart) != 0u && ((jsqr >> 2) & 31u) == 0u && ((jsqr >> 7) & 3u) == 1u;
  const bool dual = (common(kCcr) & 31u) == 5u && (adc(1, kIsr) & kAdrdy) != 0u;
  return timer && adc1_armed && dual;
}

void PowerStageModel::convert(unsigned index) {
  const std::uintptr_t base = index == 0 ? kAdc1 : kAdc2;
  const std::uint32_t jsqr = get(base + kJsqr);
  const unsigned length = (jsqr & 3u) + 1u;
  for (unsigned rank = 0; rank < length; ++rank) {
    const std::uint32_t channel = (jsqr >> (9u + 6u * rank)) & 31u;
    regs_[base + kJdr1 + 4u * rank] = input_[index][channel];
  }
  regs_[base + kIsr] = get(base + kIsr) | kJeoc | kJeos;
}

bool PowerStageModel::trigger() {
  if (!trigger_path_ok()) return false;
  convert(0);
  convert(1);  // the slave converts in the same instant (dual injected simultaneous)
  ++triggers_;
  return true;
}

std::uint32_t Drv8323Model::read(std::uintptr_t a) {
  switch (a - kSpi2) {
    case 0x00:
      return cr1_;
    case 0x04:
      return cr2_;
    case 0x08:
      return (rx_full_ ? 1u : 0u) | (1u << 1);  // RXNE, TXE; never BSY
    case 0x0C:
      rx_full_ = false;
      return rx_;
    default:
      return 0u;
  }
}

void Drv8323Model::write(std::uintptr_t a, std::uint32_t v) {
  switch (a - kSpi2) {
    case 0x00:
      cr1_ = v;
      return;
    case 0x04:
      cr2_ = v;
      return;
    case 0x0C:
      break;
    default:
      return;
  }
  // A frame shifts only with SPE, MSTR, 16-bit data size and mode 1 (CPOL 0, CPHA 1).
  const bool configured = (cr1_ & (1u << 6)) != 0u && (cr1_ & (1u << 2)) != 0u &&
                          ((cr2_ >> 8) & 0xFu) == 0xFu && (cr1_ & 3u) == 1u;
  if (!configured) return;
  ++frames_;
  rx_full_ = true;
  if (dead_) {
    rx_ = 0;
    return;
  }
  const bool is_read = (v & 0x8000u) != 0u;
  const unsigned address = (v >> 11) & 0xFu;
  if (is_read) {
    rx_ = address < 8u ? regs_[address] : 0u;
  } else {
    rx_ = 0;
    if (address >= 2u && address <= 6u) regs_[address] = static_cast<std::uint16_t>(v & 0x7FFu);
  }
}

}  // namespace plantar::test::hw
