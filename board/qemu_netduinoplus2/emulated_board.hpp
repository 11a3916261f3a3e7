#pragma once
// The few peripherals the emulated board uses, on an STM32F405 as QEMU 7.2's `netduinoplus2`
// models it (board/qemu_netduinoplus2/README.md): USART1 (QEMU's serial0) for output, SysTick for the control
// period, TIM2's counter as an instruction counter. Register addresses: RM0090 §2.3 (memory
// map), §7.3 (RCC), §18.4 (TIM2), §30.6 (USART); SysTick: ARMv7-M ARM B3.3.
//
// These are not the product's drivers (drivers/, the board-firmware issue): just enough for the
// emulated variant to run the control step on a timer and report, with every wait bounded.
// RCC is not modelled by QEMU (writes ignored); its enable bits are written anyway so that the
// same code runs on a real F405 (from the 16 MHz HSI it resets to: no clock tree is set up).
#include <cstdint>

namespace comanip::board::emulated {

namespace reg {
inline constexpr std::uintptr_t kRccApb1Enr = 0x40023840;  // bit 0: TIM2EN
inline constexpr std::uintptr_t kRccApb2Enr = 0x40023844;  // bit 4: USART1EN
inline constexpr std::uintptr_t kTim2Cr1 = 0x40000000;     // bit 0: CEN
inline constexpr std::uintptr_t kTim2Egr = 0x40000014;     // bit 0: UG
inline constexpr std::uintptr_t kTim2Cnt = 0x40000024;
inline constexpr std::uintptr_t kTim2Psc = 0x40000028;
inline constexpr std::uintptr_t kTim2Arr = 0x4000002C;
inline constexpr std::uintptr_t kUsart1Sr = 0x40011000;    // bit 7: TXE
inline constexpr std::uintptr_t kUsart1Dr = 0x40011004;
inline constexpr std::uintptr_t kUsart1Brr = 0x40011008;
inline constexpr std::uintptr_t kUsart1Cr1 = 0x4001100C;   // bit 13: UE, bit 3: TE
inline constexpr std::uintptr_t kSystCsr = 0xE000E010;     // ENABLE, TICKINT, CLKSOURCE
inline constexpr std::uintptr_t kSystRvr = 0xE000E014;
inline constexpr std::uintptr_t kSystCvr = 0xE000E018;
}  // namespace reg

inline void write(std::uintptr_t address, std::uint32_t value) {
  *reinterpret_cast<volatile std::uint32_t*>(address) = value;
}
inline std::uint32_t read(std::uintptr_t address) {
  return *reinterpret_cast<volatile const std::uint32_t*>(address);
}

// USART1, transmit only, polled: 115200 8N1 from the 16 MHz APB2 clock of an unconfigured F405
// (BRR = 16e6 / 115200 = 8 + 11/16). The wait for TXE is bounded: a character that finds the
// transmitter busy for that long is dropped and counted.
void usart1_init() noexcept;
void usart1_write(const char* s) noexcept;
std::uint32_t usart1_dropped() noexcept;

// SysTick from the core clock, interrupting every `reload + 1` cycles (SysTick_Handler).
void systick_start(std::uint32_t reload) noexcept;
void systick_stop() noexcept;

// TIM2 as a free-running 32-bit up-counter (prescaler 1, ARR = 2^32 − 1). In QEMU 7.2 it counts
// at a fixed 1 GHz of virtual time; with `-icount shift=0` one instruction is one nanosecond, so
// the difference of two reads is the number of instructions between them (measure the empty
// difference and subtract it). On a real F405 it counts APB1 timer clocks instead.
void tim2_start() noexcept;
inline std::uint32_t tim2_count() noexcept { return read(reg::kTim2Cnt); }

}  // namespace comanip::board::emulated
