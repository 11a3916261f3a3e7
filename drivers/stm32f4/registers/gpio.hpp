#pragma once
// General-purpose I/O (RM0090 §8.4 "GPIO registers", map §8.4.11); layout checked against ST's
// CMSIS GPIO_TypeDef. Every per-pin field is 2 bits at 2*pin (MODER, OSPEEDR, PUPDR), 1 bit at pin
// (OTYPER, IDR, ODR), or 4 bits at 4*(pin%8) in AFR[pin/8].
#include <cstddef>

#include "drivers/stm32f4/registers/reg.hpp"

namespace comanip::drivers::stm32f4 {

struct GpioRegs {
  Reg MODER;    // 0x00 §8.4.1
  Reg OTYPER;   // 0x04 §8.4.2
  Reg OSPEEDR;  // 0x08 §8.4.3
  Reg PUPDR;    // 0x0C §8.4.4
  Reg IDR;      // 0x10 §8.4.5
  Reg ODR;      // 0x14 §8.4.6
  Reg BSRR;     // 0x18 §8.4.7: write-only, bit n sets pin n, bit n+16 resets it (atomic)
  Reg LCKR;     // 0x1C
  Reg AFR[2];   // 0x20 AFRL (pins 0..7), 0x24 AFRH (pins 8..15) §8.4.9/10
};
static_assert(offsetof(GpioRegs, OTYPER) == 0x04);
static_assert(offsetof(GpioRegs, PUPDR) == 0x0C);
static_assert(offsetof(GpioRegs, IDR) == 0x10);
static_assert(offsetof(GpioRegs, BSRR) == 0x18);
static_assert(offsetof(GpioRegs, AFR) == 0x20);
static_assert(sizeof(GpioRegs) == 0x28);

}  // namespace comanip::drivers::stm32f4
