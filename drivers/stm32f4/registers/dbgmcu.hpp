#pragma once
// DBGMCU (RM0090 §38.16): what the peripherals do while a debugger holds the core halted.
#include <cstddef>
#include <cstdint>

#include "drivers/stm32f4/registers/reg.hpp"

namespace comanip::drivers::stm32f4 {

struct DbgmcuRegs {
  Reg IDCODE;   // 0x00 §38.6.1
  Reg CR;       // 0x04 §38.16.3
  Reg APB1_FZ;  // 0x08 §38.16.4
  Reg APB2_FZ;  // 0x0C §38.16.5
};
static_assert(offsetof(DbgmcuRegs, APB1_FZ) == 0x08);
static_assert(offsetof(DbgmcuRegs, APB2_FZ) == 0x0C);

inline constexpr std::uint32_t kDbgmcuBase = 0xE0042000u;

namespace dbgmcu {
// APB1_FZ (checked against ST's CMSIS stm32f405xx.h: DBGMCU_APB1_FZ_DBG_IWDG_STOP_Pos = 12).
inline constexpr std::uint32_t kApb1IwdgStop = 1u << 12;
// APB2_FZ: TIM1 bit 0, TIM8 bit 1. With the counter stopped in debug, an advanced timer's outputs
// go to their idle state as if MOE were cleared (RM0090 §17.4.18, OSSI) — on this board every low
// side on: dynamic braking.
inline constexpr std::uint32_t kApb2Tim1Stop = 1u << 0;
inline constexpr std::uint32_t kApb2Tim8Stop = 1u << 1;
}  // namespace dbgmcu

}  // namespace comanip::drivers::stm32f4
