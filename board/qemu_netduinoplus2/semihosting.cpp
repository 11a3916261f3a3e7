#include "board/qemu_netduinoplus2/semihosting.hpp"

namespace comanip::board::semihosting {

void exit(int code) noexcept {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(code)};
  (void)call(kSysExitExtended, block);
  // Not supported: AArch32 SYS_EXIT takes the reason in r1 itself (no exit code).
  (void)call(kSysExit, reinterpret_cast<const void*>(static_cast<std::uintptr_t>(
                           code == 0 ? kAdpStoppedApplicationExit : kAdpStoppedInternalError)));
  for (;;) {
    __asm__ volatile("wfi");
  }
}

}  // namespace comanip::board::semihosting
