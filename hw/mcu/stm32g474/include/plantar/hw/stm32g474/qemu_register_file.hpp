// The register "model" of the QEMU timing image (netduinoplus2 is an STM32F405: none of the
// G474's peripherals exist there). Not a model of the peripherals' behaviour: a direct-mapped
// store that reads back what was written, with the few status bits the bring-up waits for held
// set (RCC ready flags, ADC ADRDY/JEOS, SPI TXE/RXNE, FDCAN INIT read-back) and the ADC results
// at mid-scale. The Cortex-M system space (NVIC, SCB, SysTick, >= 0xE0000000) goes to the real
// (emulated) core. Its only purpose is instruction counts of the control path; every access costs
// more than a real load or store: reads and writes are counted, and the timing report takes
// their measured extra cost off each call.
#pragma once

#include <cstdint>

#include "plantar/hw/stm32g474/mmio.hpp"

namespace plantar::hw::stm32g474 {

class QemuRegisterFile final : public MmioBus, public StaticStorageOnly {
 public:
  // phase_b_counts: ADC2's first rank (phase B) at zero current; drv_fault_status: the DRV8323
  // stand-in's Fault Status 1 register (start-up fault cases of the bring-up check).
  explicit QemuRegisterFile(std::uint16_t phase_b_counts = 2048u,
                            std::uint16_t drv_fault_status = 0u);
  std::uint32_t read32(std::uintptr_t address) override;
  void write32(std::uintptr_t address, std::uint32_t value) override;
  std::uint32_t reads() const { return reads_; }
  std::uint32_t writes() const { return writes_; }
  // TIM2's count (the board's microsecond clock): the harness advances it by the PWM period.
  void set_tim2_count(std::uint32_t us) { tim2_count_ = us; }

 private:
  static constexpr unsigned kSlots = 2048u;
  static unsigned slot(std::uintptr_t a) {
    return static_cast<unsigned>(((a >> 2) ^ (a >> 13)) & (kSlots - 1u));
  }
  std::uint32_t store_[kSlots] = {};
  std::uint32_t reads_ = 0;
  std::uint32_t writes_ = 0;
  std::uint16_t drv_registers_[8] = {};
  std::uint32_t tim2_count_ = 0;
};

}  // namespace plantar::hw::stm32g474
