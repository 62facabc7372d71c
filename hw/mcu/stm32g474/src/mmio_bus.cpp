// The MmioBus switch of mmio.hpp (model builds only: host tests and the QEMU timing image).
#include "plantar/hw/stm32g474/mmio.hpp"

#if defined(PLANTAR_G474_MMIO_MODEL)
namespace plantar::hw::stm32g474 {
namespace {
MmioBus* g_bus = nullptr;
}

void set_mmio_bus(MmioBus* bus) {
  g_bus = bus;
}
std::uint32_t mmio_read(std::uintptr_t address) {
  if (g_bus == nullptr) {
    __builtin_trap();
  }
  return g_bus->read32(address);
}
void mmio_write(std::uintptr_t address, std::uint32_t value) {
  if (g_bus == nullptr) {
    __builtin_trap();
  }
  g_bus->write32(address, value);
}
std::uint8_t mmio_read8(std::uintptr_t address) {
  if (g_bus == nullptr) {
    __builtin_trap();
  }
  return g_bus->read8(address);
}
void mmio_write8(std::uintptr_t address, std::uint8_t value) {
  if (g_bus == nullptr) {
    __builtin_trap();
  }
  g_bus->write8(address, value);
}

}  // namespace plantar::hw::stm32g474
#endif
