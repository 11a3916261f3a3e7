#pragma once
// Reset and clock control (RM0090 §7.3 "RCC registers", register map §7.3.24).
// Layout checked against ST's CMSIS RCC_TypeDef; field positions of RCC_PLLCFGR against the
// SVD-derived field table (PLLM 0/6, PLLN 6/9, PLLP 16/2, PLLSRC 22, PLLQ 24/4).
#include <cstddef>

#include "drivers/stm32f4/registers/reg.hpp"

namespace comanip::drivers::stm32f4 {

struct RccRegs {
  Reg CR;          // 0x00 §7.3.1
  Reg PLLCFGR;     // 0x04 §7.3.2
  Reg CFGR;        // 0x08 §7.3.3
  Reg CIR;         // 0x0C
  Reg AHB1RSTR;    // 0x10
  Reg AHB2RSTR;    // 0x14
  Reg AHB3RSTR;    // 0x18
  Reg reserved0;   // 0x1C
  Reg APB1RSTR;    // 0x20
  Reg APB2RSTR;    // 0x24
  Reg reserved1[2];
  Reg AHB1ENR;     // 0x30 §7.3.10
  Reg AHB2ENR;     // 0x34
  Reg AHB3ENR;     // 0x38
  Reg reserved2;
  Reg APB1ENR;     // 0x40 §7.3.13
  Reg APB2ENR;     // 0x44 §7.3.14
  Reg reserved3[2];
  Reg AHB1LPENR;   // 0x50
  Reg AHB2LPENR;   // 0x54
  Reg AHB3LPENR;   // 0x58
  Reg reserved4;
  Reg APB1LPENR;   // 0x60
  Reg APB2LPENR;   // 0x64
  Reg reserved5[2];
  Reg BDCR;        // 0x70
  Reg CSR;         // 0x74 §7.3.21 (reset flags: IWDGRSTF tells a watchdog reset at boot)
  Reg reserved6[2];
  Reg SSCGR;       // 0x80
  Reg PLLI2SCFGR;  // 0x84
};
static_assert(offsetof(RccRegs, PLLCFGR) == 0x04);
static_assert(offsetof(RccRegs, CFGR) == 0x08);
static_assert(offsetof(RccRegs, APB1RSTR) == 0x20);
static_assert(offsetof(RccRegs, AHB1ENR) == 0x30);
static_assert(offsetof(RccRegs, APB1ENR) == 0x40);
static_assert(offsetof(RccRegs, APB2ENR) == 0x44);
static_assert(offsetof(RccRegs, BDCR) == 0x70);
static_assert(offsetof(RccRegs, CSR) == 0x74);
static_assert(offsetof(RccRegs, PLLI2SCFGR) == 0x84);

namespace rcc {
// RCC_CR (§7.3.1)
inline constexpr std::uint32_t kCrHsiOn = bit(0);
inline constexpr std::uint32_t kCrHsiRdy = bit(1);
inline constexpr std::uint32_t kCrHseOn = bit(16);
inline constexpr std::uint32_t kCrHseRdy = bit(17);
inline constexpr std::uint32_t kCrHseByp = bit(18);
inline constexpr std::uint32_t kCrCssOn = bit(19);
inline constexpr std::uint32_t kCrPllOn = bit(24);
inline constexpr std::uint32_t kCrPllRdy = bit(25);
// RCC_PLLCFGR (§7.3.2)
inline constexpr unsigned kPllmPos = 0, kPllmWidth = 6;
inline constexpr unsigned kPllnPos = 6, kPllnWidth = 9;
inline constexpr unsigned kPllpPos = 16, kPllpWidth = 2;  // 00: /2, 01: /4, 10: /6, 11: /8
inline constexpr std::uint32_t kPllSrcHse = bit(22);
inline constexpr unsigned kPllqPos = 24, kPllqWidth = 4;
// RCC_CFGR (§7.3.3)
inline constexpr unsigned kSwPos = 0, kSwWidth = 2;    // 00 HSI, 01 HSE, 10 PLL
inline constexpr unsigned kSwsPos = 2, kSwsWidth = 2;
inline constexpr std::uint32_t kSwPll = 2u;
inline constexpr unsigned kHprePos = 4, kHpreWidth = 4;    // 0xxx: /1
inline constexpr unsigned kPpre1Pos = 10, kPpre1Width = 3;  // 0xx /1, 100 /2, 101 /4, 110 /8, 111 /16
inline constexpr unsigned kPpre2Pos = 13, kPpre2Width = 3;
// RCC_AHB1ENR (§7.3.10)
inline constexpr std::uint32_t kAhb1GpioAEn = bit(0);  // GPIOx: bit x (A=0 .. I=8)
inline constexpr std::uint32_t kAhb1CcmDataRamEn = bit(20);
inline constexpr std::uint32_t kAhb1Dma1En = bit(21);
inline constexpr std::uint32_t kAhb1Dma2En = bit(22);
// RCC_APB1ENR (§7.3.13)
inline constexpr std::uint32_t kApb1Tim2En = bit(0);
inline constexpr std::uint32_t kApb1Tim3En = bit(1);
inline constexpr std::uint32_t kApb1Tim4En = bit(2);
inline constexpr std::uint32_t kApb1Tim5En = bit(3);
inline constexpr std::uint32_t kApb1Usart2En = bit(17);
inline constexpr std::uint32_t kApb1Usart3En = bit(18);
inline constexpr std::uint32_t kApb1Can1En = bit(25);
inline constexpr std::uint32_t kApb1PwrEn = bit(28);
// RCC_APB2ENR (§7.3.14)
inline constexpr std::uint32_t kApb2Tim1En = bit(0);
inline constexpr std::uint32_t kApb2Tim8En = bit(1);
inline constexpr std::uint32_t kApb2Usart1En = bit(4);
inline constexpr std::uint32_t kApb2Usart6En = bit(5);
inline constexpr std::uint32_t kApb2Adc1En = bit(8);
inline constexpr std::uint32_t kApb2Adc2En = bit(9);
inline constexpr std::uint32_t kApb2Adc3En = bit(10);
inline constexpr std::uint32_t kApb2SyscfgEn = bit(14);  // SYSCFG: the EXTI routing (CMSIS RCC_APB2ENR_SYSCFGEN_Pos = 14)
}  // namespace rcc

}  // namespace comanip::drivers::stm32f4
