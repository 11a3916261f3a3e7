#pragma once
// USART (RM0090 §30.6 "USART registers", map §30.6.8); layout checked against ST's CMSIS
// USART_TypeDef.
#include <cstddef>

#include "drivers/stm32f4/registers/reg.hpp"

namespace comanip::drivers::stm32f4 {

struct UsartRegs {
  Reg SR;    // 0x00 §30.6.1
  Reg DR;    // 0x04
  Reg BRR;   // 0x08 §30.6.3: DIV_Mantissa[15:4], DIV_Fraction[3:0]
  Reg CR1;   // 0x0C §30.6.4
  Reg CR2;   // 0x10
  Reg CR3;   // 0x14
  Reg GTPR;  // 0x18
};
static_assert(offsetof(UsartRegs, BRR) == 0x08);
static_assert(offsetof(UsartRegs, CR1) == 0x0C);
static_assert(offsetof(UsartRegs, GTPR) == 0x18);

namespace usart {
inline constexpr std::uint32_t kSrRxne = bit(5);
inline constexpr std::uint32_t kSrTc = bit(6);
inline constexpr std::uint32_t kSrTxe = bit(7);
inline constexpr std::uint32_t kCr1Re = bit(2);
inline constexpr std::uint32_t kCr1Te = bit(3);
inline constexpr std::uint32_t kCr1Ue = bit(13);
inline constexpr std::uint32_t kCr1Over8 = bit(15);
}  // namespace usart

}  // namespace comanip::drivers::stm32f4
