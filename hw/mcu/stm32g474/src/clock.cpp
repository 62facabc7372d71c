// Clock tree (RM0440 §7.2.7 PLL, §6.1.5 range 1 boost mode, §3.3.3 flash wait states).
#include "plantar/hw/stm32g474/board.hpp"

namespace plantar::hw::stm32g474 {

ClockStatus configure_clock_tree(std::uint32_t ready_polls) {
  ClockStatus s{false, false, false, 16000000u};
  rcc::kApb1Enr1.set(rcc::kPwrEn);
  pwr::kCr5.clear(pwr::kR1Mode);  // range 1 boost: needed above 150 MHz (§6.1.5)
  // 4 wait states up to 170 MHz in boost mode (§3.3.3, Table 29), caches and prefetch on.
  flash::kAcr.write(flash::kLatency4Ws | flash::kPrften | flash::kIcen | flash::kDcen);
  if (!wait_for(flash::kAcr, 0xFu, flash::kLatency4Ws, ready_polls)) {
    return s;  // the wait states did not take: stay on HSI 16 MHz
  }
  rcc::kCr.set(rcc::kHseOn);
  s.hse_ready = wait_for(rcc::kCr, rcc::kHseRdy, rcc::kHseRdy, ready_polls);
  if (!s.hse_ready) {
    return s;
  }
  // 8 MHz / M 2 = 4 MHz (PLL input 2.66..8 MHz) x N 85 = 340 MHz VCO / R 2 = 170 MHz.
  rcc::kPllCfgr.write(rcc::kPllSrcHse | field(1u, 4, 4) | field(85u, 8, 7) | field(0u, 25, 2) |
                      rcc::kPllREn);
  rcc::kCr.set(rcc::kPllOn);
  s.pll_ready = wait_for(rcc::kCr, rcc::kPllRdy, rcc::kPllRdy, ready_polls);
  if (!s.pll_ready) {
    return s;
  }
  // Above 80 MHz the switch goes through AHB / 2 for at least 1 us (§7.2.7 note, §6.1.5).
  rcc::kCfgr.write(field(0x8u, 4, 4) | rcc::kSwPll);  // HPRE = /2, APB1 = APB2 = /1
  s.switched = wait_for(rcc::kCfgr, rcc::kSwsMask, rcc::kSwsPll, ready_polls);
  if (!s.switched) {
    return s;
  }
  spin(200u);                               // > 1 us at 85 MHz
  rcc::kCfgr.modify(field_mask(4, 4), 0u);  // HPRE = /1
  s.sysclk_hz = 170000000u;
  return s;
}

}  // namespace plantar::hw::stm32g474
