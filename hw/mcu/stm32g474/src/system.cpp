// The full STM32G474 vector table (RM0440 §12.3, Table 97: 102 device interrupts), NVIC, GPIO,
// IWDG (§42) and TIM2 as the microsecond clock (§29).
//
// hw/mcu/startup.cpp's 16 core vectors start the image; this table adds the device vectors and
// is activated through VTOR (PM0214 §4.4.4): 118 words, aligned to 512 bytes.
#include "plantar/hw/stm32g474/board.hpp"

extern "C" {
extern std::uint32_t __stack_top;
void plantar_reset_handler();
void plantar_default_handler();
void plantar_systick_handler();
void plantar_g474_unused_irq();
void plantar_g474_fault_handler();
void plantar_g474_after_fault();
// Device handlers: weak, so the image defines the ones it uses.
void plantar_adc12_handler() __attribute__((weak, alias("plantar_g474_unused_irq")));
void plantar_fdcan1_it0_handler() __attribute__((weak, alias("plantar_g474_unused_irq")));
void plantar_joint_loop_handler() __attribute__((weak, alias("plantar_g474_unused_irq")));
void plantar_tim6_handler() __attribute__((weak, alias("plantar_g474_unused_irq")));
}

extern "C" void plantar_g474_unused_irq() {
  for (;;) {
  }
}

// HardFault and friends: bridge off first (TIM1 BDTR.MOE, RM0440 §28.6.21; INLx low), then
// plantar_g474_after_fault (default: wait for the watchdog; a test image may exit instead).
extern "C" void plantar_g474_fault_handler() {
  namespace g4 = plantar::hw::stm32g474;
  g4::tim1::kBdtr.clear(g4::tim1::kMoe);
  g4::gpio::bsrr(g4::gpio::Port::kC)
      .write(g4::bit(6u + 16u) | g4::bit(7u + 16u) | g4::bit(8u + 16u));
  plantar_g474_after_fault();
}

extern "C" __attribute__((weak)) void plantar_g474_after_fault() {
  for (;;) {
  }
}

namespace plantar::hw::stm32g474 {
namespace {

using Vector = void (*)();
constexpr unsigned kCoreVectors = 16;
constexpr unsigned kVectors = kCoreVectors + irq::kCount;

struct alignas(512) VectorTable {
  Vector entries[kVectors];
};
static_assert(sizeof(Vector) * kVectors <= 512);

constexpr VectorTable make_table() {
  VectorTable t{};
  t.entries[1] = plantar_reset_handler;
  t.entries[2] = plantar_default_handler;
  for (unsigned i = 3; i <= 6; ++i) t.entries[i] = plantar_g474_fault_handler;
  t.entries[11] = plantar_default_handler;
  t.entries[12] = plantar_default_handler;
  t.entries[14] = plantar_default_handler;
  t.entries[15] = plantar_systick_handler;
  for (unsigned i = kCoreVectors; i < kVectors; ++i) t.entries[i] = plantar_g474_unused_irq;
  t.entries[kCoreVectors + irq::kAdc12] = plantar_adc12_handler;
  t.entries[kCoreVectors + irq::kFdcan1It0] = plantar_fdcan1_it0_handler;
  t.entries[kCoreVectors + irq::kJointLoopSoftware] = plantar_joint_loop_handler;
  t.entries[kCoreVectors + irq::kTim6] = plantar_tim6_handler;
  return t;
}
const VectorTable kTable = make_table();

Reg nvic_word(std::uintptr_t bank, unsigned n) {
  return Reg(bank + 4u * (n / 32u));
}

// TIM2 (RM0440 §29.5): CR1 0x00, EGR 0x14, CNT 0x24, PSC 0x28, ARR 0x2C
constexpr Reg kTim2Cr1 = reg(base::kTim2, 0x00), kTim2Egr = reg(base::kTim2, 0x14),
              kTim2Cnt = reg(base::kTim2, 0x24), kTim2Psc = reg(base::kTim2, 0x28),
              kTim2Arr = reg(base::kTim2, 0x2C);

}  // namespace

void install_vector_table() {
  asm volatile("cpsid i" ::: "memory");
  Reg(base::kScbVtor).write(static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&kTable)));
  asm volatile("dsb\n\tisb\n\tcpsie i" ::: "memory");
}

void pend_irq(unsigned n) {
  nvic_word(base::kNvicIspr, n).write(bit(n % 32u));
  asm volatile("dsb\n\tisb" ::: "memory");
}

void system_reset() {
  asm volatile("dsb" ::: "memory");
  Reg(base::kScbAircr).write(0x05FA0004u);  // VECTKEY | SYSRESETREQ (PM0214 §4.4.5)
  asm volatile("dsb" ::: "memory");
  for (;;) {
  }
}

void Iwdg::start(std::uint32_t timeout_ms) {
  iwdg::kKr.write(iwdg::kStart);
  iwdg::kKr.write(iwdg::kUnlock);
  iwdg::kPr.write(3u);  // /32: 1 ms per count at 32 kHz (§42.4.2)
  iwdg::kRlr.write(timeout_ms > 0xFFFu ? 0xFFFu : timeout_ms);
  (void)wait_for(iwdg::kSr, 0x7u, 0u, 100000u);
  iwdg::kKr.write(iwdg::kReload);
}

void Iwdg::kick() {
  iwdg::kKr.write(iwdg::kReload);
}

void Tim2Clock::init(std::uint32_t timer_clock_hz) {
  rcc::kApb1Enr1.set(rcc::kTim2En);
  kTim2Cr1.write(0u);
  kTim2Psc.write(timer_clock_hz / 1000000u - 1u);
  kTim2Arr.write(0xFFFFFFFFu);
  kTim2Egr.write(1u);
  kTim2Cr1.write(1u);
}

std::uint64_t Tim2Clock::now_us() const {
  const std::uint32_t now = kTim2Cnt.read();
  if (now < last_) {
    high_ += 1ull << 32;
  }
  last_ = now;
  return high_ | now;
}

}  // namespace plantar::hw::stm32g474
