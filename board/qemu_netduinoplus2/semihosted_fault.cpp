// The fault latch of board/stm32f405/fault_latch.hpp for the emulated test images (unit
// tests, benchmark): the same interface, but a latched fault is printed through semihosting and
// ends the emulation with exit status 120, instead of waiting for an independent watchdog that
// QEMU does not model (a test would otherwise hang until its timeout). The startup code and its
// fault entry are the board's own (board/stm32f405/startup.cpp). The emulated product image
// links the board's real fault_latch.cpp instead.
#include <cstdint>

#include "board/stm32f405/cortex_m4.hpp"
#include "board/stm32f405/fault_latch.hpp"
#include "board/qemu_netduinoplus2/semihosting.hpp"
#include "board/qemu_netduinoplus2/text_format.hpp"

namespace comanip::board {
namespace {

FaultRecord g_record{};
bool g_latched = false;

}  // namespace

bool latched_fault(FaultRecord& out) noexcept {
  if (!g_latched) return false;
  out = g_record;
  return true;
}

void clear_latched_fault() noexcept { g_latched = false; }

void latch_fault(FaultCode code, std::uint32_t exception, std::uint32_t pc) noexcept {
  if (g_latched) return;
  namespace m4 = cortex_m4;
  g_record = {static_cast<std::uint32_t>(code), exception, pc, m4::read(m4::kCfsr),
              m4::read(m4::kHfsr), m4::read(m4::kMmfar), m4::read(m4::kBfar), 0};
  g_latched = true;
  char line[200];
  (void)text::format(line, sizeof line,
                     "\nFAULT latched: code %lu, exception %lu, pc 0x%08lx, CFSR 0x%08lx, "
                     "HFSR 0x%08lx, MMFAR 0x%08lx, BFAR 0x%08lx\n",
                     static_cast<unsigned long>(g_record.code),
                     static_cast<unsigned long>(g_record.exception),
                     static_cast<unsigned long>(g_record.pc), static_cast<unsigned long>(g_record.cfsr),
                     static_cast<unsigned long>(g_record.hfsr),
                     static_cast<unsigned long>(g_record.mmfar),
                     static_cast<unsigned long>(g_record.bfar));
  semihosting::write0(line);
}

void safe_stop() noexcept {
  cortex_m4::disable_interrupts();
  semihosting::exit(120);
}

void halt(FaultCode code) noexcept {
  cortex_m4::disable_interrupts();
  latch_fault(code, cortex_m4::active_exception(), 0);
  safe_stop();
}

}  // namespace comanip::board
