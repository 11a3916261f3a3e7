#pragma once
// Peripheral base addresses of the STM32F405 (RM0090 §2.3 "Memory map", Table 1 "register
// boundary addresses"; cross-checked against ST's CMSIS device header stm32f405xx.h).
// Only the board (board/joint_ctrl_f405) turns these into references, through `at<T>()`; drivers
// and tests never use the addresses, so the host never dereferences them.
#include <cstdint>

namespace comanip::drivers::stm32f4::memory_map {

inline constexpr std::uint32_t kApb1 = 0x40000000u;
inline constexpr std::uint32_t kApb2 = 0x40010000u;
inline constexpr std::uint32_t kAhb1 = 0x40020000u;

// APB1
inline constexpr std::uint32_t kTim2 = kApb1 + 0x0000u;
inline constexpr std::uint32_t kTim3 = kApb1 + 0x0400u;
inline constexpr std::uint32_t kTim4 = kApb1 + 0x0800u;
inline constexpr std::uint32_t kTim5 = kApb1 + 0x0C00u;
inline constexpr std::uint32_t kIwdg = kApb1 + 0x3000u;
inline constexpr std::uint32_t kUsart2 = kApb1 + 0x4400u;
inline constexpr std::uint32_t kUsart3 = kApb1 + 0x4800u;
inline constexpr std::uint32_t kCan1 = kApb1 + 0x6400u;
inline constexpr std::uint32_t kPwr = kApb1 + 0x7000u;
// APB2
inline constexpr std::uint32_t kTim1 = kApb2 + 0x0000u;
inline constexpr std::uint32_t kTim8 = kApb2 + 0x0400u;
inline constexpr std::uint32_t kUsart1 = kApb2 + 0x1000u;
inline constexpr std::uint32_t kUsart6 = kApb2 + 0x1400u;
inline constexpr std::uint32_t kAdc1 = kApb2 + 0x2000u;
inline constexpr std::uint32_t kAdc2 = kApb2 + 0x2100u;
inline constexpr std::uint32_t kAdc3 = kApb2 + 0x2200u;
inline constexpr std::uint32_t kAdcCommon = kApb2 + 0x2300u;  // ADC_CSR at +0x300 from ADC1
// AHB1
inline constexpr std::uint32_t kGpioA = kAhb1 + 0x0000u;  // GPIOx at kGpioA + 0x400 * x (A..I)
inline constexpr std::uint32_t kGpioStride = 0x0400u;
inline constexpr std::uint32_t kRcc = kAhb1 + 0x3800u;
inline constexpr std::uint32_t kFlashInterface = kAhb1 + 0x3C00u;
inline constexpr std::uint32_t kDma1 = kAhb1 + 0x6000u;
inline constexpr std::uint32_t kDma2 = kAhb1 + 0x6400u;
// Core (debug)
inline constexpr std::uint32_t kDbgmcu = 0xE0042000u;

// Flash memory: parameter sectors 10 and 11, 128 KB each (RM0090 §3.3 Table 5, "Flash module
// organization", STM32F40x/41x). Same numbers as linker/stm32f405xg.ld's PARAM_A / PARAM_B.
inline constexpr std::uint32_t kFlashSector10 = 0x080C0000u;
inline constexpr std::uint32_t kFlashSector11 = 0x080E0000u;
inline constexpr std::uint32_t kFlashParamSectorBytes = 128u * 1024u;
inline constexpr std::uint32_t kFlashEnd = 0x08100000u;

// The peripheral at `base` as a register block. Board code only (the host never calls it).
template <typename Regs>
Regs& at(std::uint32_t base) {
  return *reinterpret_cast<Regs*>(static_cast<std::uintptr_t>(base));
}

}  // namespace comanip::drivers::stm32f4::memory_map
