#pragma once
// SYSCFG's external-interrupt routing and the EXTI controller (RM0090 §9.2, §12.3). Offsets and the
// port codes checked against ST's CMSIS stm32f405xx.h (SYSCFG_EXTICR1_EXTI2_PG = 0x0600: PG2 on
// EXTI line 2 is code 6 in bits 11:8 of EXTICR1).
#include <cstddef>
#include <cstdint>

#include "drivers/stm32f4/registers/reg.hpp"

namespace comanip::drivers::stm32f4 {

struct SyscfgRegs {
  Reg MEMRMP;     // 0x00
  Reg PMC;        // 0x04
  Reg EXTICR[4];  // 0x08..0x14: four lines a register, four bits a line (port A = 0 … I = 8)
  Reg reserved[2];
  Reg CMPCR;      // 0x20
};
static_assert(offsetof(SyscfgRegs, EXTICR) == 0x08);
static_assert(offsetof(SyscfgRegs, CMPCR) == 0x20);

struct ExtiRegs {
  Reg IMR;    // 0x00 interrupt mask (1: enabled)
  Reg EMR;    // 0x04 event mask
  Reg RTSR;   // 0x08 rising-edge trigger
  Reg FTSR;   // 0x0C falling-edge trigger
  Reg SWIER;  // 0x10 software trigger
  Reg PR;     // 0x14 pending, write 1 to clear
};
static_assert(offsetof(ExtiRegs, PR) == 0x14);

inline constexpr std::uint32_t kSyscfgBase = 0x40013800u;  // APB2 + 0x3800
inline constexpr std::uint32_t kExtiBase = 0x40013C00u;    // APB2 + 0x3C00

}  // namespace comanip::drivers::stm32f4
