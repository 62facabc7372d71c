// ADC1 + ADC2 in dual injected simultaneous mode on TIM1_TRGO, and the current-offset
// calibration (power_stage.hpp; RM0440 §21.4.6-21.4.8 start-up, §21.4.30 dual mode).
#include "plantar/hw/stm32g474/power_stage.hpp"

namespace plantar::hw::stm32g474 {
namespace {

constexpr Reg adc1(std::uintptr_t off) {
  return reg(base::kAdc1, off);
}
constexpr Reg adc2(std::uintptr_t off) {
  return reg(base::kAdc2, off);
}
constexpr Reg jdr(std::uintptr_t adc_base, unsigned rank) {
  return reg(adc_base, adc::kJdr1 + 4u * (rank - 1u));
}

std::uint32_t jsqr(const std::uint32_t (&ch)[3], bool master) {
  const std::uint32_t trigger = master ? (field(adc::kJextselTim1Trgo, 2, 5) | adc::kJextenRising)
                                       : 0u;  // the slave follows the master's trigger
  return field(2u, 0, 2) | trigger | adc::jsq(1, ch[0]) | adc::jsq(2, ch[1]) | adc::jsq(3, ch[2]);
}

std::uint32_t short_sampling(const std::uint32_t (&ch)[3]) {
  // SMPR1: 3 bits per channel 0..9; 010 = 12.5 ADC cycles (§21.7.6), enough for the CSA's
  // low-impedance outputs.
  std::uint32_t v = 0;
  for (std::uint32_t c : ch) {
    if (c <= 9u) v |= field(2u, 3u * c, 3);
  }
  return v;
}

bool power_up(std::uintptr_t base_address, std::uint32_t polls, std::uint32_t delay_loops) {
  const Reg cr = reg(base_address, adc::kCr);
  cr.clear(adc::kDeeppwd);
  cr.set(adc::kAdvregen);
  spin(delay_loops);
  cr.set(adc::kAdcal);  // single-ended calibration (ADCALDIF = 0)
  return wait_for(cr, adc::kAdcal, 0u, polls);
}

bool enable(std::uintptr_t base_address, std::uint32_t polls) {
  const Reg isr = reg(base_address, adc::kIsr);
  isr.write(adc::kAdrdy);
  reg(base_address, adc::kCr).set(adc::kAden);
  return wait_for(isr, adc::kAdrdy, adc::kAdrdy, polls);
}

}  // namespace

BoardFault DualInjectedAdc::init(const AdcChannels& ch, std::uint32_t polls,
                                 std::uint32_t delay_loops) {
  adc::kCommonCcr.write(adc::kCkmodeHclkDiv4 | adc::kDualInjectedSimultaneous);
  if (!power_up(base::kAdc1, polls, delay_loops) || !power_up(base::kAdc2, polls, delay_loops)) {
    return BoardFault::kAdcNotReady;
  }
  adc1(adc::kCfgr).write(adc::kJqdis);
  adc2(adc::kCfgr).write(adc::kJqdis);
  adc1(adc::kSmpr1).write(short_sampling(ch.adc1));
  adc2(adc::kSmpr1).write(short_sampling(ch.adc2));
  if (!enable(base::kAdc1, polls) || !enable(base::kAdc2, polls)) {
    return BoardFault::kAdcNotReady;
  }
  adc1(adc::kJsqr).write(jsqr(ch.adc1, true));
  adc2(adc::kJsqr).write(jsqr(ch.adc2, false));
  adc1(adc::kIsr).write(adc::kJeos | adc::kJeoc);
  adc2(adc::kIsr).write(adc::kJeos | adc::kJeoc);
  adc1(adc::kIer).write(adc::kJeos);
  adc1(adc::kCr).set(adc::kJadstart);  // arms the master (and with it the slave) on the trigger
  return BoardFault::kNone;
}

std::uint16_t DualInjectedAdc::apply_offset(std::uint16_t raw, std::uint16_t offset) {
  const std::int32_t v = static_cast<std::int32_t>(raw) - static_cast<std::int32_t>(offset) + 2048;
  return static_cast<std::uint16_t>(v < 0 ? 0 : (v > 4095 ? 4095 : v));
}

bool DualInjectedAdc::read_raw_phases(std::uint16_t (&counts)[3]) {
  if (!adc1(adc::kIsr).any(adc::kJeos) || !adc2(adc::kIsr).any(adc::kJeos)) {
    return false;
  }
  counts[0] = static_cast<std::uint16_t>(jdr(base::kAdc1, 1).read());
  counts[1] = static_cast<std::uint16_t>(jdr(base::kAdc2, 1).read());
  counts[2] = static_cast<std::uint16_t>(jdr(base::kAdc1, 2).read());
  adc1(adc::kIsr).write(adc::kJeos | adc::kJeoc);  // write 1 to clear
  adc2(adc::kIsr).write(adc::kJeos | adc::kJeoc);
  return true;
}

void DualInjectedAdc::read(MotorSensorSample& sample) {
  // Both ADCs end together in simultaneous mode; the slave is checked all the same.
  complete_ = adc1(adc::kIsr).any(adc::kJeos) && adc2(adc::kIsr).any(adc::kJeos);
  if (!complete_) {
    ++incomplete_;
    return;
  }
  sample.current_counts[0] =
      apply_offset(static_cast<std::uint16_t>(jdr(base::kAdc1, 1).read()), offsets_.counts[0]);
  sample.current_counts[1] =
      apply_offset(static_cast<std::uint16_t>(jdr(base::kAdc2, 1).read()), offsets_.counts[1]);
  sample.current_counts[2] =
      apply_offset(static_cast<std::uint16_t>(jdr(base::kAdc1, 2).read()), offsets_.counts[2]);
  sample.bus_voltage_counts =
      static_cast<std::uint16_t>((jdr(base::kAdc2, 2).read() + jdr(base::kAdc2, 3).read()) / 2u);
  sample.temperature_counts = static_cast<std::uint16_t>(jdr(base::kAdc1, 3).read());
  adc1(adc::kIsr).write(adc::kJeos | adc::kJeoc);
  adc2(adc::kIsr).write(adc::kJeos | adc::kJeoc);
}

OffsetCalibrationResult judge_offsets(const std::uint32_t (&sums)[3], std::uint32_t samples,
                                      const OffsetCalibrationSettings& s) {
  OffsetCalibrationResult r{};
  if (samples == 0u) {
    r.fault = BoardFault::kCurrentOffsetNoSamples;
    return r;
  }
  std::uint32_t worst = 0;
  for (std::uint8_t k = 0; k < 3u; ++k) {
    const std::uint32_t mean = (sums[k] + samples / 2u) / samples;
    r.offsets.counts[k] = static_cast<std::uint16_t>(mean);
    const std::uint32_t dev = mean > s.mid_scale ? mean - s.mid_scale : s.mid_scale - mean;
    if (dev >= worst) {
      worst = dev;
      r.worst_phase = k;
    }
  }
  if (worst > s.tolerance_counts) {
    r.fault = BoardFault::kCurrentOffsetOutOfRange;
  }
  return r;
}

OffsetCalibrationResult calibrate_current_offsets(DualInjectedAdc& adc,
                                                  const OffsetCalibrationSettings& s) {
  std::uint32_t sums[3] = {0u, 0u, 0u};
  std::uint32_t taken = 0;
  for (std::uint32_t n = 0; n < s.samples; ++n) {
    std::uint16_t c[3] = {};
    bool got = false;
    for (std::uint32_t p = 0; p < s.polls_per_sample && !got; ++p) {
      got = adc.read_raw_phases(c);
    }
    if (!got) {
      break;  // no conversions: the trigger or the ADC is dead
    }
    for (unsigned k = 0; k < 3u; ++k) sums[k] += c[k];
    ++taken;
  }
  if (taken < s.samples) {
    OffsetCalibrationResult r{};
    r.fault = BoardFault::kCurrentOffsetNoSamples;
    return r;
  }
  return judge_offsets(sums, taken, s);
}

}  // namespace plantar::hw::stm32g474
