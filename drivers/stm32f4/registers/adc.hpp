#pragma once
// ADC1/2/3 and the common block (RM0090 §13.13 "ADC registers", maps §13.13.17/18). Layout
// checked against ST's CMSIS ADC_TypeDef / ADC_Common_TypeDef; ADC_CR2 bits against the CMSIS
// bit definitions (ADON 0, CONT 1, DMA 8, DDS 9, EOCS 10, ALIGN 11, EXTSEL 24/4, EXTEN 28/2,
// SWSTART 30); ADC_CCR against the SVD-derived table (MULTI 0/5, DELAY 8/4, DDS 13, DMA 14/2,
// ADCPRE 16/2).
#include <cstddef>

#include "drivers/stm32f4/registers/reg.hpp"

namespace comanip::drivers::stm32f4 {

struct AdcRegs {
  Reg SR;       // 0x00 §13.13.1
  Reg CR1;      // 0x04 §13.13.2
  Reg CR2;      // 0x08 §13.13.3
  Reg SMPR1;    // 0x0C channels 10..18
  Reg SMPR2;    // 0x10 channels 0..9
  Reg JOFR[4];  // 0x14..0x20
  Reg HTR;      // 0x24
  Reg LTR;      // 0x28
  Reg SQR1;     // 0x2C L[3:0] at 20, SQ13..16
  Reg SQR2;     // 0x30 SQ7..12
  Reg SQR3;     // 0x34 SQ1..6
  Reg JSQR;     // 0x38
  Reg JDR[4];   // 0x3C..0x48
  Reg DR;       // 0x4C
};
static_assert(offsetof(AdcRegs, CR2) == 0x08);
static_assert(offsetof(AdcRegs, SMPR2) == 0x10);
static_assert(offsetof(AdcRegs, SQR1) == 0x2C);
static_assert(offsetof(AdcRegs, SQR3) == 0x34);
static_assert(offsetof(AdcRegs, DR) == 0x4C);

struct AdcCommonRegs {
  Reg CSR;  // 0x00 (ADC1 base + 0x300)
  Reg CCR;  // 0x04 §13.13.16
  Reg CDR;  // 0x08 §13.13.17: dual mode data, ADC2 in [31:16], ADC1 in [15:0] (DMA mode 2)
};
static_assert(offsetof(AdcCommonRegs, CCR) == 0x04);
static_assert(offsetof(AdcCommonRegs, CDR) == 0x08);

namespace adc {
// ADC_SR
inline constexpr std::uint32_t kSrEoc = bit(1);
inline constexpr std::uint32_t kSrStrt = bit(4);
inline constexpr std::uint32_t kSrOvr = bit(5);
// ADC_CR1
inline constexpr std::uint32_t kCr1Scan = bit(8);
inline constexpr unsigned kResPos = 24, kResWidth = 2;  // 00: 12 bit
inline constexpr std::uint32_t kCr1Ovrie = bit(26);
// ADC_CR2
inline constexpr std::uint32_t kCr2Adon = bit(0);
inline constexpr std::uint32_t kCr2Cont = bit(1);
inline constexpr std::uint32_t kCr2Dma = bit(8);
inline constexpr std::uint32_t kCr2Dds = bit(9);
inline constexpr std::uint32_t kCr2Eocs = bit(10);
inline constexpr std::uint32_t kCr2Align = bit(11);
inline constexpr unsigned kExtselPos = 24, kExtselWidth = 4;
inline constexpr unsigned kExtenPos = 28, kExtenWidth = 2;  // 01: rising edge
inline constexpr std::uint32_t kExtenRising = 1u;
inline constexpr std::uint32_t kCr2Swstart = bit(30);
// EXTSEL codes for the regular group (RM0090 §13.13.3; same list in ST's F4 standard peripheral
// library). There is NO TIM1 TRGO among them on the F405 (only TIM1 CC1..CC3), hence TIM8 TRGO.
enum class RegularTrigger : std::uint32_t {
  kTim1Cc1 = 0, kTim1Cc2 = 1, kTim1Cc3 = 2, kTim2Cc2 = 3, kTim2Cc3 = 4, kTim2Cc4 = 5,
  kTim2Trgo = 6, kTim3Cc1 = 7, kTim3Trgo = 8, kTim4Cc4 = 9, kTim5Cc1 = 10, kTim5Cc2 = 11,
  kTim5Cc3 = 12, kTim8Cc1 = 13, kTim8Trgo = 14, kExti11 = 15,
};
// ADC_SQR1
inline constexpr unsigned kSqrLPos = 20, kSqrLWidth = 4;  // number of conversions - 1
// ADC_CCR
inline constexpr unsigned kMultiPos = 0, kMultiWidth = 5;
inline constexpr std::uint32_t kMultiDualRegularSimultaneous = 0x06u;  // 00110
inline constexpr unsigned kDelayPos = 8, kDelayWidth = 4;
inline constexpr std::uint32_t kCcrDds = bit(13);
inline constexpr unsigned kCcrDmaPos = 14, kCcrDmaWidth = 2;  // 10: DMA mode 2 (two halfwords)
inline constexpr std::uint32_t kCcrDmaMode2 = 2u;
inline constexpr unsigned kAdcprePos = 16, kAdcpreWidth = 2;  // 00 /2, 01 /4, 10 /6, 11 /8
}  // namespace adc

}  // namespace comanip::drivers::stm32f4
