// Host models of TIM1, ADC1/ADC2 (dual injected simultaneous mode) and SPI2 with a DRV8323 on
// it, written from RM0440 (§28.6 TIM1, §21.4/21.7 ADC) and TI SLVSDJ3 (§8.5-8.6 DRV8323S SPI).
//
// TIM1 is register storage plus one check: the ADC trigger only fires when TIM1 runs with OC4REF
// as TRGO, CH4 in PWM mode 2 and CCR4 = ARR - 1 (the counter's peak), and ADC1 is armed for
// TIM1_TRGO on the rising edge with dual injected simultaneous mode set. The ADC refuses to
// calibrate without its regulator, to enable without calibration, and converts its JSQR
// sequence (length JL + 1, channels JSQ1..4) from the analogue inputs the test sets. Not
// modelled: sampling time, ADC clock, analogue behaviour, the timer's waveform itself.
#pragma once

#include <array>
#include <cstdint>
#include <map>

namespace plantar::test::hw {

class PowerStageModel {
 public:
  bool owns(std::uintptr_t a) const;
  std::uint32_t read(std::uintptr_t a);
  void write(std::uintptr_t a, std::uint32_t v);

  void set_input(unsigned adc, std::uint32_t channel, std::uint16_t counts) {
    input_[adc][channel & 31u] = counts;
  }
  // One PWM peak: true when both sequences converted (the trigger path is set up right).
  bool trigger();
  // Converts by itself every `polls` reads of ADC1's ISR (time passing while the driver polls).
  void auto_trigger_every(unsigned polls) { auto_every_ = polls; }
  std::uint32_t tim1(std::uintptr_t offset) const { return get(kTim1 + offset); }
  std::uint32_t adc(unsigned index, std::uintptr_t offset) const {
    return get((index == 0 ? kAdc1 : kAdc2) + offset);
  }
  std::uint32_t common(std::uintptr_t offset) const { return get(kCommon + offset); }
  unsigned triggers() const { return triggers_; }

  static constexpr std::uintptr_t kTim1 = 0x40012C00u, kAdc1 = 0x50000000u, kAdc2 = 0x50000100u,
                                  kCommon = 0x50000300u;

 private:
  std::uint32_t get(std::uintptr_t a) const {
    const auto it = regs_.find(a);
    return it == regs_.end() ? 0u : it->second;
  }
  void write_adc(std::uintptr_t base, std::uintptr_t off, std::uint32_t v);
  bool trigger_path_ok() const;
  void convert(unsigned index);

  std::map<std::uintptr_t, std::uint32_t> regs_;
  std::array<std::array<std::uint16_t, 32>, 2> input_{};
  bool calibrated_[2] = {false, false};
  unsigned auto_every_ = 0, polls_ = 0, triggers_ = 0;
};

class Drv8323Model {
 public:
  static constexpr std::uintptr_t kSpi2 = 0x40003800u;
  bool owns(std::uintptr_t a) const { return a >= kSpi2 && a < kSpi2 + 0x400u; }
  std::uint32_t read(std::uintptr_t a);
  void write(std::uintptr_t a, std::uint32_t v);

  void set_dead(bool dead) { dead_ = dead; }  // no answer: SDO stays low
  void set_register(unsigned address, std::uint16_t v) { regs_[address & 7u] = v & 0x7FFu; }
  std::uint16_t reg(unsigned address) const { return regs_[address & 7u]; }
  unsigned frames() const { return frames_; }

 private:
  std::uint16_t regs_[8] = {0, 0, 0, 0x3FF, 0x3FF, 0x159, 0x283, 0};  // SLVSDJ3 Table 15 resets
  std::uint32_t cr1_ = 0, cr2_ = 0;
  std::uint16_t rx_ = 0;
  bool rx_full_ = false, dead_ = false;
  unsigned frames_ = 0;
};

}  // namespace plantar::test::hw
