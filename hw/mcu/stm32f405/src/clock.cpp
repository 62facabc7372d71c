// Clock tree: HSE 8 MHz -> PLL (M 4, N 168, P 2, Q 7) -> SYSCLK 168 MHz (RM0090 §6.2, §6.3.2).
#include "plantar/hw/stm32f405/board.hpp"

namespace plantar::hw::stm32f405 {
namespace {

// VCO input = 8 MHz / M = 2 MHz (1..2 MHz, 2 MHz recommended to limit jitter: §6.3.2 PLLM);
// VCO = 2 MHz * N = 336 MHz (100..432 MHz); SYSCLK = VCO / P = 168 MHz (<= 168 MHz);
// USB/SDIO = VCO / Q = 48 MHz.
constexpr std::uint32_t kPllM = 4u, kPllN = 168u, kPllP = 2u, kPllQ = 7u;
constexpr std::uint32_t kPllCfgr = field(kPllM, 0, 6) | field(kPllN, 6, 9) |
                                   field(kPllP / 2u - 1u, 16, 2) | rcc::kPllSrcHse |
                                   field(kPllQ, 24, 4);
constexpr std::uint32_t kHseHz = 8000000u, kHsiHz = 16000000u;
constexpr std::uint32_t kSysclkHz = kHseHz / kPllM * kPllN / kPllP;
static_assert(kSysclkHz == 168000000u);

// CFGR prescalers (§6.3.3): HPRE /1, PPRE1 /4 (APB1 <= 42 MHz), PPRE2 /2 (APB2 <= 84 MHz).
constexpr std::uint32_t kPrescalerMask = field_mask(4, 4) | field_mask(10, 3) | field_mask(13, 3);
constexpr std::uint32_t kPrescalers168 =
    field(rcc::kPpreDiv4, 10, 3) | field(rcc::kPpreDiv2, 13, 3);

ClockFrequencies hsi_frequencies() {
  return {kHsiHz, kHsiHz, kHsiHz, kHsiHz, kHsiHz};
}

ClockStatus fall_back_to_hsi(ClockStatus status) {
  rcc::kCfgr.modify(field_mask(0, 2), 0u);  // SW = HSI
  rcc::kCfgr.modify(kPrescalerMask, 0u);    // all buses /1
  rcc::kCr.clear(rcc::kPllOn);
  if (!status.hse_ready) {
    rcc::kCr.clear(rcc::kHseOn);
  }
  status.source = ClockSource::kHsiFallback;
  status.frequencies = hsi_frequencies();
  return status;
}

}  // namespace

ClockStatus configure_clock_tree(std::uint32_t ready_polls) {
  ClockStatus status{ClockSource::kHsiFallback, false, false, false, hsi_frequencies()};
  // Power scale 1 (PWR_CR.VOS, §5.4.1) for 168 MHz; the PWR clock must be on to write it.
  rcc::kApb1Enr.set(rcc::kPwrEn);
  pwr::kCr.set(pwr::kVos);
  // 5 wait states before raising the clock (§3.5.1, Table 10), prefetch and caches on.
  flash::kAcr.modify(flash::kLatencyMask | flash::kPrftEn | flash::kIcEn | flash::kDcEn,
                     flash::kLatency5 | flash::kPrftEn | flash::kIcEn | flash::kDcEn);

  rcc::kCr.set(rcc::kHseOn);
  status.hse_ready = wait_for(rcc::kCr, rcc::kHseRdy, rcc::kHseRdy, ready_polls);
  if (!status.hse_ready) {
    return fall_back_to_hsi(status);
  }
  rcc::kCr.clear(rcc::kPllOn);  // PLLCFGR may only be written with the PLL off (§6.3.2)
  rcc::kPllCfgr.write(kPllCfgr);
  rcc::kCr.set(rcc::kPllOn);
  status.pll_ready = wait_for(rcc::kCr, rcc::kPllRdy, rcc::kPllRdy, ready_polls);
  if (!status.pll_ready) {
    return fall_back_to_hsi(status);
  }
  rcc::kCfgr.modify(kPrescalerMask, kPrescalers168);  // bus limits hold before the switch
  rcc::kCfgr.modify(field_mask(0, 2), rcc::kSwPll);
  status.switched = wait_for(rcc::kCfgr, rcc::kSwsMask, rcc::kSwsPll, ready_polls);
  if (!status.switched) {
    return fall_back_to_hsi(status);
  }
  status.source = ClockSource::kPllFromHse;
  // APB timer clocks are twice the bus clock when its prescaler is not 1 (§6.2).
  status.frequencies = {kSysclkHz, kSysclkHz / 4u, kSysclkHz / 2u, kSysclkHz / 2u, kSysclkHz};
  return status;
}

}  // namespace plantar::hw::stm32f405
