#pragma once
// A GPIO pin as an edge interrupt (RM0090 §12): route the pin's port to its EXTI line (SYSCFG
// EXTICR), pick the edges, unmask it. Used by the board for the e-stop loop, so that an opening
// loop stops the bridges within microseconds even if the control interrupt has stopped running.
// Lines 0..15 are the GPIO lines (pin n on line n, any one port per line).
#include <cstdint>

#include "drivers/stm32f4/gpio.hpp"
#include "drivers/stm32f4/registers/exti.hpp"

namespace comanip::drivers::stm32f4 {

struct ExtiEdges {
  bool rising = false;
  bool falling = false;
};

// False (nothing written) for a pin above 15.
inline bool exti_route_pin(SyscfgRegs& syscfg, ExtiRegs& exti, Port port, std::uint8_t pin, ExtiEdges edges) {
  if (pin > 15u) return false;
  const std::uint32_t line = 1u << pin;
  Reg& cr = syscfg.EXTICR[pin / 4u];
  const std::uint32_t shift = 4u * (pin % 4u);
  cr = (cr & ~(0xFu << shift)) | (static_cast<std::uint32_t>(port) << shift);
  exti.RTSR = edges.rising ? (exti.RTSR | line) : (exti.RTSR & ~line);
  exti.FTSR = edges.falling ? (exti.FTSR | line) : (exti.FTSR & ~line);
  exti.PR = line;  // a stale pending edge from before the routing: cleared (write 1 to clear)
  exti.IMR = exti.IMR | line;
  return true;
}

// True if line `pin` was pending; clears it (write 1: the other lines' bits are left alone).
inline bool exti_take_pending(ExtiRegs& exti, std::uint8_t pin) {
  const std::uint32_t line = 1u << pin;
  if ((exti.PR & line) == 0u) return false;
  exti.PR = line;
  return true;
}

}  // namespace comanip::drivers::stm32f4
