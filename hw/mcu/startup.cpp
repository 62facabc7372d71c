// Reset handler and vector table for the plantar Cortex-M images (M3 and M4F).
//
// Reset: copy .data from flash, zero .bss, enable the FPU on M4F (before any float code runs),
// run static constructors, call main() and pass its result to exit().
#include <cstdint>
#include <cstdlib>

extern "C" {
extern std::uint32_t __data_start, __data_end, __data_load, __bss_start, __bss_end, __stack_top;
using InitFn = void (*)();
extern InitFn __init_array_start[], __init_array_end[];
int main();
void plantar_reset_handler();
void plantar_default_handler();
void plantar_hardfault_handler();
void plantar_systick_handler();
}

namespace {

void copy_data_and_zero_bss() {
  const std::uint32_t* src = &__data_load;
  for (std::uint32_t* dst = &__data_start; dst < &__data_end;) {
    *dst++ = *src++;
  }
  for (std::uint32_t* dst = &__bss_start; dst < &__bss_end;) {
    *dst++ = 0;
  }
}

void enable_fpu() {
#if defined(__ARM_FP)
  // CPACR: full access to coprocessors CP10 and CP11 (the FPU).
  volatile std::uint32_t& cpacr = *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u);
  cpacr = cpacr | (0xFu << 20);
  asm volatile("dsb\n\tisb" ::: "memory");
#endif
}

void run_static_constructors() {
  for (InitFn* fn = __init_array_start; fn < __init_array_end; ++fn) {
    (*fn)();
  }
}

using Vector = void (*)();

}  // namespace

extern "C" void plantar_reset_handler() {
  copy_data_and_zero_bss();
  enable_fpu();
  run_static_constructors();
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"  // C++ forbids calling main(); a reset handler must
  const int code = main();
#pragma GCC diagnostic pop
  std::exit(code);
}

extern "C" void plantar_default_handler() {
  for (;;) {
  }
}

// A fault in a test image ends the emulation with a distinct code instead of hanging.
extern "C" void plantar_hardfault_handler() {
  std::exit(135);
}

extern "C" __attribute__((weak, alias("plantar_default_handler"))) void plantar_systick_handler();

// Cortex-M core vectors; device interrupts are added per board when a driver needs them.
__attribute__((section(".isr_vector"), used)) const Vector kVectorTable[16] = {
    reinterpret_cast<Vector>(&__stack_top),  // initial stack pointer
    plantar_reset_handler,
    plantar_default_handler,    // NMI
    plantar_hardfault_handler,  // HardFault
    plantar_hardfault_handler,  // MemManage
    plantar_hardfault_handler,  // BusFault
    plantar_hardfault_handler,  // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    plantar_default_handler,  // SVCall
    plantar_default_handler,  // DebugMonitor
    nullptr,
    plantar_default_handler,  // PendSV
    plantar_systick_handler,
};
