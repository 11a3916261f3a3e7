#pragma once
// Peripheral clock gates of the joint controller (RM0090 §7.3.10/13/14): every peripheral a
// driver here touches is clocked before its registers are written (a write to an unclocked
// peripheral is silently lost).
#include "drivers/stm32f4/registers/rcc.hpp"

namespace comanip::drivers::stm32f4 {

inline constexpr std::uint32_t kJointControllerAhb1 =
    0x1FFu /* GPIOA..GPIOI */ | rcc::kAhb1CcmDataRamEn | rcc::kAhb1Dma2En;
inline constexpr std::uint32_t kJointControllerApb1 = rcc::kApb1Tim2En | rcc::kApb1Tim3En | rcc::kApb1Tim4En |
                                                      rcc::kApb1Tim5En | rcc::kApb1Usart3En | rcc::kApb1Can1En |
                                                      rcc::kApb1PwrEn;
inline constexpr std::uint32_t kJointControllerApb2 = rcc::kApb2Tim1En | rcc::kApb2Tim8En | rcc::kApb2Usart1En |
                                                      rcc::kApb2Adc1En | rcc::kApb2Adc2En | rcc::kApb2Adc3En |
                                                      rcc::kApb2SyscfgEn;

inline void enable_joint_controller_clocks(RccRegs& rcc) {
  set_bits(rcc.AHB1ENR, kJointControllerAhb1);
  set_bits(rcc.APB1ENR, kJointControllerApb1);
  set_bits(rcc.APB2ENR, kJointControllerApb2);
  // ST's F40x errata sheet (ES0182, "delay after an RCC peripheral clock enabling"): a read-back
  // lets the enable reach the peripheral before its first register write.
  (void)rcc.APB2ENR;
}

}  // namespace comanip::drivers::stm32f4
