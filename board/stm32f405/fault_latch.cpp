#include "board/stm32f405/fault_latch.hpp"

#include <initializer_list>

#include "board/stm32f405/cortex_m4.hpp"

// The board's safe-state writes (board_io.cpp), if the image has any.
extern "C" void comanip_board_safe_outputs() noexcept __attribute__((weak));

namespace comanip::board {
namespace {

// Placed in .noinit (NOBITS, never cleared by the reset handler): see fault_latch.hpp.
[[gnu::noinit]] volatile FaultRecord g_latched_fault;

constexpr std::uint32_t kSeed = 0x1A7C4ED5u;

// A rotate-xor fold: power-on SRAM noise passes it with a chance of about 2^-32.
std::uint32_t seal(std::uint32_t code, std::uint32_t exception, std::uint32_t pc, std::uint32_t cfsr,
                   std::uint32_t hfsr, std::uint32_t mmfar, std::uint32_t bfar) {
  std::uint32_t h = kSeed;
  for (const std::uint32_t w : {code, exception, pc, cfsr, hfsr, mmfar, bfar}) {
    h = ((h << 5) | (h >> 27)) ^ w;
  }
  return h;
}

bool valid(const volatile FaultRecord& r) {
  return r.code != static_cast<std::uint32_t>(FaultCode::kNone) &&
         r.check == seal(r.code, r.exception, r.pc, r.cfsr, r.hfsr, r.mmfar, r.bfar);
}

}  // namespace

bool latched_fault(FaultRecord& out) noexcept {
  if (!valid(g_latched_fault)) return false;
  out.code = g_latched_fault.code;
  out.exception = g_latched_fault.exception;
  out.pc = g_latched_fault.pc;
  out.cfsr = g_latched_fault.cfsr;
  out.hfsr = g_latched_fault.hfsr;
  out.mmfar = g_latched_fault.mmfar;
  out.bfar = g_latched_fault.bfar;
  out.check = g_latched_fault.check;
  return true;
}

void clear_latched_fault() noexcept {
  g_latched_fault.code = static_cast<std::uint32_t>(FaultCode::kNone);
  g_latched_fault.check = 0;
}

void latch_fault(FaultCode code, std::uint32_t exception, std::uint32_t pc) noexcept {
  if (valid(g_latched_fault)) return;
  namespace m4 = cortex_m4;
  const auto c = static_cast<std::uint32_t>(code);
  const std::uint32_t cfsr = m4::read(m4::kCfsr);
  const std::uint32_t hfsr = m4::read(m4::kHfsr);
  const std::uint32_t mmfar = m4::read(m4::kMmfar);
  const std::uint32_t bfar = m4::read(m4::kBfar);
  g_latched_fault.code = c;
  g_latched_fault.exception = exception;
  g_latched_fault.pc = pc;
  g_latched_fault.cfsr = cfsr;
  g_latched_fault.hfsr = hfsr;
  g_latched_fault.mmfar = mmfar;
  g_latched_fault.bfar = bfar;
  g_latched_fault.check = seal(c, exception, pc, cfsr, hfsr, mmfar, bfar);
  cortex_m4::data_sync_barrier();  // the record is in SRAM before anything resets the core
}

void safe_stop() noexcept {
  cortex_m4::disable_interrupts();
  // Safe state (docs/board-firmware.md, "Faults"): PWM off with every low side on, brake engaged. Single register
  // writes, no stack to speak of: safe from any fault. Before the board's bring-up has clocked
  // the GPIO and timers these writes are lost, and the reset state holds: every pin an input,
  // the board's pull-downs keep the gate drivers off and the brake unpowered (engaged).
  if (comanip_board_safe_outputs != nullptr) comanip_board_safe_outputs();
  // The wait ends with the independent watchdog's reset (nothing feeds it from here), or lasts
  // until a debugger or a power cycle if the IWDG was not started yet (a bring-up failure).
  for (;;) {
    __asm__ volatile("nop");
  }
}

void halt(FaultCode code) noexcept {
  cortex_m4::disable_interrupts();
  latch_fault(code, cortex_m4::active_exception(), 0);
  safe_stop();
}

}  // namespace comanip::board
