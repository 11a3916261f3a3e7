#pragma once
// The few Cortex-M4 core registers the board's startup and fault path use (System Control
// Block, MPU, FPU access control): ARMv7-M ARM B3.2 and the Cortex-M4 Generic User Guide
// (DUI 0553) §4.3, §4.5, §4.6. Core registers, identical on every Cortex-M4F; the STM32F4
// peripherals' registers belong to drivers/.
#include <cstdint>

namespace comanip::board::cortex_m4 {

inline constexpr std::uintptr_t kVtor = 0xE000ED08;   // vector table offset
inline constexpr std::uintptr_t kShcsr = 0xE000ED24;  // system handler control and state
inline constexpr std::uintptr_t kCfsr = 0xE000ED28;   // configurable fault status (MMFSR|BFSR|UFSR)
inline constexpr std::uintptr_t kHfsr = 0xE000ED2C;   // hard fault status
inline constexpr std::uintptr_t kMmfar = 0xE000ED34;  // MemManage fault address
inline constexpr std::uintptr_t kBfar = 0xE000ED38;   // bus fault address
inline constexpr std::uintptr_t kCpacr = 0xE000ED88;  // coprocessor access control
inline constexpr std::uintptr_t kMpuCtrl = 0xE000ED94;
inline constexpr std::uintptr_t kMpuRnr = 0xE000ED98;
inline constexpr std::uintptr_t kMpuRbar = 0xE000ED9C;
inline constexpr std::uintptr_t kMpuRasr = 0xE000EDA0;

// SHCSR: let MemManage, BusFault and UsageFault reach their own handlers (otherwise they
// escalate to HardFault and the fault record loses which one it was).
inline constexpr std::uint32_t kShcsrMemFaultEna = 1u << 16;
inline constexpr std::uint32_t kShcsrBusFaultEna = 1u << 17;
inline constexpr std::uint32_t kShcsrUsgFaultEna = 1u << 18;

// MPU_CTRL: ENABLE, and PRIVDEFENA (the default memory map stays in force for privileged code
// outside the programmed regions). HFNMIENA stays 0: the MPU is off in HardFault and NMI.
inline constexpr std::uint32_t kMpuCtrlEnable = 1u << 0;
inline constexpr std::uint32_t kMpuCtrlPrivDefEna = 1u << 2;

// MPU_RASR fields.
inline constexpr std::uint32_t kRasrEnable = 1u << 0;
inline constexpr std::uint32_t kRasrXn = 1u << 28;              // no instruction fetch
inline constexpr std::uint32_t kRasrApNoAccess = 0u << 24;      // AP = 000: no access at all
inline constexpr std::uint32_t kRasrNormalSram = (1u << 18) | (1u << 17);  // S=1, C=1 (TEX 000, B 0)
inline constexpr std::uint32_t rasr_size(std::uint32_t log2_bytes) { return (log2_bytes - 1u) << 1; }

inline void write(std::uintptr_t address, std::uint32_t value) {
  *reinterpret_cast<volatile std::uint32_t*>(address) = value;
}
inline std::uint32_t read(std::uintptr_t address) {
  return *reinterpret_cast<volatile const std::uint32_t*>(address);
}

inline void data_sync_barrier() { __asm__ volatile("dsb" ::: "memory"); }
inline void instruction_sync_barrier() { __asm__ volatile("isb" ::: "memory"); }
inline void disable_interrupts() { __asm__ volatile("cpsid i" ::: "memory"); }

// IPSR: the active exception number (0 in thread mode, 16 + n for device interrupt n).
inline std::uint32_t active_exception() {
  std::uint32_t ipsr;
  __asm__ volatile("mrs %0, ipsr" : "=r"(ipsr));
  return ipsr & 0x1FFu;
}

}  // namespace comanip::board::cortex_m4
