#pragma once
// Why the chip last reset (RM0090 §7.3.21 RCC_CSR): read once at boot, reported on USART1 and kept
// for the application, then cleared (RMVF) so that the next boot sees only its own cause. A
// watchdog reset means the control loop stopped being healthy: the fault record kept across the
// reset (board/stm32f405/fault_latch.hpp, app::PersistentFaults) says what was latched.
// Bits checked against ST's CMSIS stm32f405xx.h (RCC_CSR_*_Pos).
#include <cstdint>

#include "drivers/stm32f4/registers/dbgmcu.hpp"
#include "drivers/stm32f4/registers/rcc.hpp"

namespace comanip::drivers::stm32f4 {

namespace rcc_csr {
inline constexpr std::uint32_t kRmvf = 1u << 24;      // write 1: clear the flags below
inline constexpr std::uint32_t kBorRst = 1u << 25;    // brown-out (set with POR as well)
inline constexpr std::uint32_t kPinRst = 1u << 26;    // NRST pin (set by every reset source)
inline constexpr std::uint32_t kPorRst = 1u << 27;    // power-on / power-down
inline constexpr std::uint32_t kSftRst = 1u << 28;    // software (SYSRESETREQ)
inline constexpr std::uint32_t kIwdgRst = 1u << 29;   // independent watchdog
inline constexpr std::uint32_t kWwdgRst = 1u << 30;   // window watchdog
inline constexpr std::uint32_t kLpwrRst = 1u << 31;   // low-power management
inline constexpr std::uint32_t kAllFlags = 0xFE000000u;
}  // namespace rcc_csr

enum class ResetCause : std::uint8_t {
  kUnknown = 0,
  kPowerOn,        // POR/PDR (BOR alongside)
  kBrownOut,       // BOR alone: the supply dipped
  kIndependentWatchdog,
  kWindowWatchdog,
  kSoftware,
  kLowPower,
  kPin,            // NRST alone: the reset button or a debugger
};

// The most telling cause among the flags: every reset also pulls NRST (PINRSTF is set by all of
// them), and a power-on sets BORRSTF too, so those two count only when alone.
constexpr ResetCause reset_cause_of(std::uint32_t csr) {
  using namespace rcc_csr;
  if ((csr & kIwdgRst) != 0u) return ResetCause::kIndependentWatchdog;
  if ((csr & kWwdgRst) != 0u) return ResetCause::kWindowWatchdog;
  if ((csr & kLpwrRst) != 0u) return ResetCause::kLowPower;
  if ((csr & kSftRst) != 0u) return ResetCause::kSoftware;
  if ((csr & kPorRst) != 0u) return ResetCause::kPowerOn;
  if ((csr & kBorRst) != 0u) return ResetCause::kBrownOut;
  if ((csr & kPinRst) != 0u) return ResetCause::kPin;
  return ResetCause::kUnknown;
}

constexpr const char* reset_cause_name(ResetCause c) {
  switch (c) {
    case ResetCause::kPowerOn: return "power-on";
    case ResetCause::kBrownOut: return "brown-out";
    case ResetCause::kIndependentWatchdog: return "independent watchdog";
    case ResetCause::kWindowWatchdog: return "window watchdog";
    case ResetCause::kSoftware: return "software";
    case ResetCause::kLowPower: return "low-power";
    case ResetCause::kPin: return "reset pin";
    case ResetCause::kUnknown: break;
  }
  return "unknown";
}

// Reads the flags, clears them, returns what they were (the whole flag field, for the record).
inline std::uint32_t take_reset_flags(RccRegs& rcc) {
  const std::uint32_t flags = rcc.CSR & rcc_csr::kAllFlags;
  rcc.CSR = rcc.CSR | rcc_csr::kRmvf;
  return flags;
}

// While a debugger holds the core: the IWDG stops (a breakpoint does not reset the board), and so
// do TIM1 and TIM8, whose outputs then go to their idle state (every low side on: dynamic braking)
// — a halted control loop must not leave the bridges driving with the last duty. The brake output
// is a GPIO and keeps its level: on a bench, halting an armed board holds the arm by braking only.
inline void freeze_in_debug(DbgmcuRegs& dbg) {
  dbg.APB1_FZ = dbg.APB1_FZ | dbgmcu::kApb1IwdgStop;
  dbg.APB2_FZ = dbg.APB2_FZ | dbgmcu::kApb2Tim1Stop | dbgmcu::kApb2Tim8Stop;
}

}  // namespace comanip::drivers::stm32f4
