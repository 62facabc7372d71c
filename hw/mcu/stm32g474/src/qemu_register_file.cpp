#include "plantar/hw/stm32g474/qemu_register_file.hpp"

#include <initializer_list>

#include "plantar/hw/stm32g474/registers.hpp"

namespace plantar::hw::stm32g474 {

QemuRegisterFile::QemuRegisterFile(std::uint16_t phase_b_counts, std::uint16_t drv_fault_status) {
  for (std::uintptr_t adc_base : {base::kAdc1, base::kAdc2}) {
    for (unsigned rank = 0; rank < 4u; ++rank) {
      store_[slot(adc_base + adc::kJdr1 + 4u * rank)] = 2048u;  // zero current, mid-scale
    }
  }
  store_[slot(base::kAdc2 + adc::kJdr1)] = phase_b_counts;
  drv_registers_[0] = drv_fault_status;
}

std::uint32_t QemuRegisterFile::read32(std::uintptr_t a) {
  ++reads_;
  if (a >= 0xE0000000u) {
    return *reinterpret_cast<volatile std::uint32_t*>(a);
  }
  const std::uint32_t v = store_[slot(a)];
  switch (a) {
    case base::kRcc + 0x00u:
      return v | rcc::kHseRdy | rcc::kPllRdy | rcc::kHsiRdy;
    case base::kRcc + 0x08u:
      return (v & ~rcc::kSwsMask) | field(v & 3u, 2, 2);  // SWS follows SW
    case base::kAdc1 + adc::kIsr:
    case base::kAdc2 + adc::kIsr:
      return adc::kAdrdy | adc::kJeoc | adc::kJeos;
    case base::kSpi1 + 0x08u:
    case base::kSpi2 + 0x08u:
    case base::kSpi3 + 0x08u:
      return spi::kTxe | spi::kRxne;
    case base::kGpioA + 0x400u + 0x10u:  // GPIOB IDR: nFAULT high
      return bit(11);
    case base::kFdcan1 + fdcan::kTxfqs:
      return 3u;  // three free TX buffers (frames vanish: there is no bus)
    case base::kFdcan1 + fdcan::kRxf0s:
    case base::kFdcan1 + fdcan::kIr:
    case base::kFdcan1 + fdcan::kPsr:
      return 0u;  // nothing received, no flags, not bus off
    case base::kTim2 + 0x24u:
      return tim2_count_;  // the microsecond clock, set by the harness
    default:
      return v;
  }
}

void QemuRegisterFile::write32(std::uintptr_t a, std::uint32_t value) {
  ++writes_;
  if (a >= 0xE0000000u) {
    *reinterpret_cast<volatile std::uint32_t*>(a) = value;
    return;
  }
  if (a == base::kAdc1 + adc::kCr || a == base::kAdc2 + adc::kCr) {
    value &= ~adc::kAdcal;  // calibration done at once
  }
  if (a == base::kSpi2 + 0x0Cu) {
    // A DRV8323 stand-in: a read frame answers with the register last written there.
    const unsigned address = (value >> 11) & 7u;
    if ((value & 0x8000u) != 0u) {
      store_[slot(a)] = drv_registers_[address];
    } else {
      drv_registers_[address] = static_cast<std::uint16_t>(value & 0x7FFu);
      store_[slot(a)] = 0u;
    }
    return;
  }
  store_[slot(a)] = value;
}

}  // namespace plantar::hw::stm32g474
