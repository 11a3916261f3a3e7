#pragma once
// Independent watchdog (RM0090 §21.4 "IWDG registers", map §21.4.5); layout checked against ST's
// CMSIS IWDG_TypeDef.
#include <cstddef>

#include "drivers/stm32f4/registers/reg.hpp"

namespace comanip::drivers::stm32f4 {

struct IwdgRegs {
  Reg KR;   // 0x00 §21.4.1 (write-only keys)
  Reg PR;   // 0x04 §21.4.2 PR[2:0]: /4 << PR (0../4 .. 6../256; 7 also /256)
  Reg RLR;  // 0x08 §21.4.3 RL[11:0]
  Reg SR;   // 0x0C §21.4.4 PVU 0, RVU 1: an update of PR/RLR still in progress (LSI domain)
};
static_assert(offsetof(IwdgRegs, PR) == 0x04);
static_assert(offsetof(IwdgRegs, RLR) == 0x08);
static_assert(offsetof(IwdgRegs, SR) == 0x0C);

namespace iwdg {
inline constexpr std::uint32_t kKeyReload = 0xAAAAu;
inline constexpr std::uint32_t kKeyUnlock = 0x5555u;
inline constexpr std::uint32_t kKeyStart = 0xCCCCu;
inline constexpr std::uint32_t kSrPvu = bit(0);
inline constexpr std::uint32_t kSrRvu = bit(1);
inline constexpr std::uint32_t kRlrMax = 0x0FFFu;
}  // namespace iwdg

}  // namespace comanip::drivers::stm32f4
