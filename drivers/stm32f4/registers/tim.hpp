#pragma once
// Timers. One register layout serves the advanced timers TIM1/TIM8 (RM0090 §17.4, map §17.4.21)
// and the general-purpose TIM2..TIM5 (§18.4, map §18.4.21): the general-purpose ones simply have
// no RCR/BDTR (reserved, read 0). Layout checked against ST's CMSIS TIM_TypeDef; BDTR fields
// against the SVD-derived table (DTG 0/8, LOCK 8/2, OSSI 10, OSSR 11, BKE 12, BKP 13, AOE 14,
// MOE 15).
#include <cstddef>

#include "drivers/stm32f4/registers/reg.hpp"

namespace comanip::drivers::stm32f4 {

struct TimRegs {
  Reg CR1;    // 0x00 §17.4.1
  Reg CR2;    // 0x04 §17.4.2
  Reg SMCR;   // 0x08 §17.4.3
  Reg DIER;   // 0x0C
  Reg SR;     // 0x10 §17.4.5 (flags cleared by writing 0)
  Reg EGR;    // 0x14
  Reg CCMR1;  // 0x18 §17.4.7
  Reg CCMR2;  // 0x1C
  Reg CCER;   // 0x20 §17.4.9
  Reg CNT;    // 0x24
  Reg PSC;    // 0x28
  Reg ARR;    // 0x2C
  Reg RCR;    // 0x30 §17.4.13 (TIM1/TIM8 only)
  Reg CCR[4]; // 0x34..0x40
  Reg BDTR;   // 0x44 §17.4.18 (TIM1/TIM8 only)
  Reg DCR;    // 0x48
  Reg DMAR;   // 0x4C
  Reg OR;     // 0x50 (TIM2/TIM5 remap)
};
static_assert(offsetof(TimRegs, SMCR) == 0x08);
static_assert(offsetof(TimRegs, SR) == 0x10);
static_assert(offsetof(TimRegs, CCMR1) == 0x18);
static_assert(offsetof(TimRegs, CCER) == 0x20);
static_assert(offsetof(TimRegs, CNT) == 0x24);
static_assert(offsetof(TimRegs, ARR) == 0x2C);
static_assert(offsetof(TimRegs, RCR) == 0x30);
static_assert(offsetof(TimRegs, CCR) == 0x34);
static_assert(offsetof(TimRegs, BDTR) == 0x44);
static_assert(offsetof(TimRegs, OR) == 0x50);

namespace tim {
// TIMx_CR1
inline constexpr std::uint32_t kCr1Cen = bit(0);
inline constexpr std::uint32_t kCr1Udis = bit(1);
inline constexpr std::uint32_t kCr1Urs = bit(2);
inline constexpr std::uint32_t kCr1Dir = bit(4);
inline constexpr unsigned kCmsPos = 5, kCmsWidth = 2;  // 01: centre-aligned mode 1
inline constexpr std::uint32_t kCr1Arpe = bit(7);
inline constexpr unsigned kCkdPos = 8, kCkdWidth = 2;  // t_DTS = t_CK_INT for 00
// TIMx_CR2
inline constexpr unsigned kMmsPos = 4, kMmsWidth = 3;  // 000 reset, 001 enable, 010 update
inline constexpr std::uint32_t kMmsReset = 0u, kMmsEnable = 1u, kMmsUpdate = 2u;
// OISx at bit 8 + 2(x-1), OISxN at bit 9 + 2(x-1) (x = 1..3; OIS4 at 14): idle levels when MOE=0.
constexpr std::uint32_t ois(unsigned ch) { return bit(8u + 2u * ch); }       // ch 0-based
constexpr std::uint32_t oisn(unsigned ch) { return bit(9u + 2u * ch); }
// TIMx_SMCR
inline constexpr unsigned kSmsPos = 0, kSmsWidth = 3;  // 011 encoder mode 3, 110 trigger mode
inline constexpr std::uint32_t kSmsEncoder3 = 3u, kSmsTrigger = 6u;
inline constexpr unsigned kTsPos = 4, kTsWidth = 3;    // 000..011: ITR0..ITR3
// TIMx_DIER / TIMx_SR
inline constexpr std::uint32_t kUif = bit(0);
constexpr std::uint32_t ccif(unsigned ch) { return bit(1u + ch); }  // CC1IF..CC4IF, ch 0-based
inline constexpr std::uint32_t kBif = bit(7);
// TIMx_EGR
inline constexpr std::uint32_t kEgrUg = bit(0);
// TIMx_CCMRx: each register holds two channels, 8 bits each (channel 1/3 low byte, 2/4 high).
inline constexpr unsigned kCcsPos = 0, kCcsWidth = 2;  // 00 output, 01 input on TIx (own pin)
inline constexpr std::uint32_t kOcPe = bit(3);          // preload: CCR changes on the update event
inline constexpr unsigned kOcmPos = 4, kOcmWidth = 3;   // 110 PWM mode 1
inline constexpr std::uint32_t kOcmPwm1 = 6u;
inline constexpr unsigned kIcfPos = 4, kIcfWidth = 4;   // input filter (input mode)
// TIMx_CCER: 4 bits per channel: CCxE, CCxP, CCxNE, CCxNP.
constexpr std::uint32_t cce(unsigned ch) { return bit(4u * ch); }
constexpr std::uint32_t ccp(unsigned ch) { return bit(4u * ch + 1u); }
constexpr std::uint32_t ccne(unsigned ch) { return bit(4u * ch + 2u); }
constexpr std::uint32_t ccnp(unsigned ch) { return bit(4u * ch + 3u); }
// TIMx_BDTR
inline constexpr unsigned kDtgPos = 0, kDtgWidth = 8;
inline constexpr std::uint32_t kBdtrOssi = bit(10);
inline constexpr std::uint32_t kBdtrOssr = bit(11);
inline constexpr std::uint32_t kBdtrBke = bit(12);
inline constexpr std::uint32_t kBdtrBkp = bit(13);
inline constexpr std::uint32_t kBdtrAoe = bit(14);
inline constexpr std::uint32_t kBdtrMoe = bit(15);
}  // namespace tim

}  // namespace comanip::drivers::stm32f4
