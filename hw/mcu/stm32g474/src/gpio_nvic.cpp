// NVIC priorities and enables (PM0214 §4.3) and GPIO modes (RM0440 §9.4): plain register
// writes, so they build for the host models too (the asm parts are in system.cpp).
#include "plantar/hw/stm32g474/board.hpp"

namespace plantar::hw::stm32g474 {

void enable_irq(unsigned n, std::uint8_t priority) {
  // IPR: a byte per interrupt, 4 priority bits implemented (PM0214 §4.3.7). Byte accesses are
  // done as a read-modify-write of the word so they go through mmio.hpp like every access.
  const Reg ipr(base::kNvicIpr + 4u * (n / 4u));
  ipr.modify(field_mask(8u * (n % 4u), 8), field((priority & 0x0Fu) << 4, 8u * (n % 4u), 8));
  Reg(base::kNvicIcpr + 4u * (n / 32u)).write(bit(n % 32u));
  Reg(base::kNvicIser + 4u * (n / 32u)).write(bit(n % 32u));
}

void gpio_alternate(gpio::Port port, unsigned pin, std::uint32_t af) {
  const Reg afr = pin < 8u ? gpio::afrl(port) : gpio::afrh(port);
  afr.modify(field_mask(4u * (pin % 8u), 4), field(af, 4u * (pin % 8u), 4));
  gpio::ospeedr(port).modify(field_mask(2u * pin, 2), field(2u, 2u * pin, 2));
  gpio::moder(port).modify(field_mask(2u * pin, 2), field(gpio::kAlternate, 2u * pin, 2));
}

void gpio_analog(gpio::Port port, unsigned pin) {
  gpio::pupdr(port).modify(field_mask(2u * pin, 2), 0u);
  gpio::moder(port).modify(field_mask(2u * pin, 2), field(gpio::kAnalog, 2u * pin, 2));
}

void gpio_output(gpio::Port port, unsigned pin, bool initial_high) {
  gpio::bsrr(port).write(initial_high ? bit(pin) : bit(pin + 16u));
  gpio::moder(port).modify(field_mask(2u * pin, 2), field(gpio::kOutput, 2u * pin, 2));
}

void gpio_input_pull_up(gpio::Port port, unsigned pin) {
  gpio::pupdr(port).modify(field_mask(2u * pin, 2), field(gpio::kPullUp, 2u * pin, 2));
  gpio::moder(port).modify(field_mask(2u * pin, 2), field(gpio::kInput, 2u * pin, 2));
}

}  // namespace plantar::hw::stm32g474
