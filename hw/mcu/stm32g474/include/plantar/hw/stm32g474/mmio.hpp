// Memory-mapped register access for the STM32G474 port, with one switch: where the accesses go.
//
// On the board every access is a volatile 32-bit load or store at the register's address. With
// PLANTAR_G474_MMIO_MODEL defined (host tests in tests/hw, and the QEMU timing image, which runs
// on an STM32F405 model that has none of these peripherals) every access goes to an MmioBus: a
// model of the peripherals built from RM0440, which sees each write as the silicon would (a
// TXBAR write queues a frame at once, an RXF0A write frees the FIFO element at once). The
// drivers are the same source in all three builds.
#pragma once

#include <cstdint>

namespace plantar::hw::stm32g474 {

// The hw/ interfaces have virtual destructors, whose deleting variants would link the global
// ::operator delete (and with it free()). Port objects are static and never deleted: a
// class-specific operator delete takes its place and is never called.
struct StaticStorageOnly {
  static void operator delete(void*) noexcept { __builtin_trap(); }
};

// A model of the memory-mapped peripherals (tests/hw; the QEMU image's register file).
class MmioBus {
 public:
  virtual ~MmioBus() = default;
  virtual std::uint32_t read32(std::uintptr_t address) = 0;
  virtual void write32(std::uintptr_t address, std::uint32_t value) = 0;
  // Byte accesses (SPI DR in 8-bit frames: a 32-bit access would pack two frames, RM0440
  // §39.5.9); a model without byte semantics sees them as word accesses.
  virtual std::uint8_t read8(std::uintptr_t address) {
    return static_cast<std::uint8_t>(read32(address));
  }
  virtual void write8(std::uintptr_t address, std::uint8_t value) { write32(address, value); }
};

#if defined(PLANTAR_G474_MMIO_MODEL)
// The model every access goes to (must be set before a driver runs; null traps).
void set_mmio_bus(MmioBus* bus);
std::uint32_t mmio_read(std::uintptr_t address);
void mmio_write(std::uintptr_t address, std::uint32_t value);
std::uint8_t mmio_read8(std::uintptr_t address);
void mmio_write8(std::uintptr_t address, std::uint8_t value);
#else
inline std::uint32_t mmio_read(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
inline void mmio_write(std::uintptr_t address, std::uint32_t value) {
  *reinterpret_cast<volatile std::uint32_t*>(address) = value;
}
inline std::uint8_t mmio_read8(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint8_t*>(address);
}
inline void mmio_write8(std::uintptr_t address, std::uint8_t value) {
  *reinterpret_cast<volatile std::uint8_t*>(address) = value;
}
#endif

// One 32-bit register (the interface of hw::mcu::Register, routed through mmio_read/write).
class Reg {
 public:
  constexpr explicit Reg(std::uintptr_t address) : address_(address) {}
  std::uint32_t read() const { return mmio_read(address_); }
  void write(std::uint32_t value) const { mmio_write(address_, value); }
  void set(std::uint32_t mask) const { write(read() | mask); }
  void clear(std::uint32_t mask) const { write(read() & ~mask); }
  void modify(std::uint32_t mask, std::uint32_t value) const {
    write((read() & ~mask) | (value & mask));
  }
  bool any(std::uint32_t mask) const { return (read() & mask) != 0u; }
  std::uint8_t read8() const { return mmio_read8(address_); }
  void write8(std::uint8_t value) const { mmio_write8(address_, value); }
  constexpr std::uintptr_t address() const { return address_; }

 private:
  std::uintptr_t address_;
};

constexpr Reg reg(std::uintptr_t base, std::uintptr_t offset) {
  return Reg(base + offset);
}
constexpr std::uint32_t bit(unsigned n) {
  return 1u << n;
}
constexpr std::uint32_t field_mask(unsigned shift, unsigned width) {
  return ((width >= 32u) ? 0xFFFFFFFFu : ((1u << width) - 1u)) << shift;
}
constexpr std::uint32_t field(std::uint32_t value, unsigned shift, unsigned width) {
  return (value << shift) & field_mask(shift, width);
}
constexpr std::uint32_t get_field(std::uint32_t word, unsigned shift, unsigned width) {
  return (word & field_mask(shift, width)) >> shift;
}

// Polls until (register & mask) == expected, at most `polls` reads; true on success.
inline bool wait_for(Reg r, std::uint32_t mask, std::uint32_t expected, std::uint32_t polls) {
  for (std::uint32_t i = 0; i < polls; ++i) {
    if ((r.read() & mask) == expected) {
      return true;
    }
  }
  return false;
}

// A start-up delay of about `loops` iterations (not optimised away); only for waits the
// hardware gives no flag for (regulator and gate-driver start-up).
inline void spin(std::uint32_t loops) {
  for (std::uint32_t i = 0; i < loops; ++i) {
    asm volatile("" ::: "memory");
  }
}

}  // namespace plantar::hw::stm32g474
