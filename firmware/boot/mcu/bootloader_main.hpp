// What the STM32 bootloaders (bootloader_stm32f405.cpp, bootloader_stm32g474.cpp) share: the
// reset-time decision, the jump into the application, the node id from the stored parameters,
// and the QEMU smoke report. Header-only; each board's file adds its clock, CAN and flash.
#pragma once

#include <cstdint>
#include <new>

#include "plantar/boot/board_layout.hpp"
#include "plantar/boot/boot_flag.hpp"
#include "plantar/boot/bootloader.hpp"
#include "plantar/node/param_store.hpp"

#if defined(PLANTAR_QEMU_SMOKE)
#include "plantar/hw/mcu/semihost.hpp"
#endif

namespace plantar::boot::mcu {

inline constexpr Version kBootloaderVersion{1, 0, 0};

template <class T>
T& construct_once() {
  alignas(T) static unsigned char storage[sizeof(T)];
  return *new (storage) T();
}

// Starts the application as if from reset: its stack pointer and reset handler from its vector
// table, VTOR pointing there (PM0214 §2.3.4: the table base must be 512-byte aligned).
[[noreturn]] inline void jump_to_application() {
  const auto* vectors = reinterpret_cast<const std::uint32_t*>(kApplicationBase);
  const std::uint32_t stack = vectors[0];
  const std::uint32_t entry = vectors[1];
  asm volatile("cpsid i" ::: "memory");
  *reinterpret_cast<volatile std::uint32_t*>(0xE000ED08u) = kApplicationBase;  // VTOR
  asm volatile("dsb\n\tisb\n\tmsr msp, %0\n\tcpsie i\n\tbx %1" ::"r"(stack), "r"(entry) : "memory");
  __builtin_unreachable();
}

// The node id the application stored (its default when the parameters are missing): `id` is
// the member of the application's configuration that holds it.
template <class Table, class Config>
std::uint8_t node_id_from_parameters(const Table& table, Config config, std::int32_t Config::*id,
                                     hw::ParameterStorage& storage) {
  (void)node::load_parameters(table, config, storage);
  return static_cast<std::uint8_t>(config.*id);
}

struct ResetDecision {
  BootDecision decision;
  std::uint8_t node_id;  // from the application's request, 0 if none
};

// Reads (and clears) the application's "stay" request and checks the slot. With
// PLANTAR_QEMU_SMOKE it reports the decision under `name` and, when staying, ends main's work
// (the caller returns 0).
inline ResetDecision decide_at_reset(hw::ImageFlash& slot, [[maybe_unused]] const char* name) {
  std::uint32_t requested_node = 0;
  const bool stay = take_bootloader_request(requested_node);
  const BootDecision d = decide(slot, kMotorDriverBoardId, stay);
#if defined(PLANTAR_QEMU_SMOKE)
  hw::mcu::semihost_write(name);
  if (d.run_application()) {
    hw::mcu::semihost_write(": valid committed image, starting the application at 0x08008200\n");
  } else {
    hw::mcu::semihost_write(": staying in the bootloader: ");
    hw::mcu::semihost_write(stay ? "requested" : image_status_name(d.image.status));
    hw::mcu::semihost_write("\n");
  }
#endif
  return {d, static_cast<std::uint8_t>(requested_node)};
}

}  // namespace plantar::boot::mcu
