#pragma once
// Arm semihosting, as QEMU implements it with `-semihosting-config enable=on,target=native`:
// the core executes BKPT 0xAB with r0 = operation and r1 = its argument (a pointer to a block),
// and the emulator performs the operation on the host. Semihosting for AArch32 (Arm IHI 0098,
// "Semihosting for AArch32 and AArch64"):
//   SYS_WRITE0         0x04  r1 -> NUL-terminated string; QEMU writes it to its stderr
//   SYS_EXIT           0x18  r1 = reason (AArch32: the reason itself, no block)
//   SYS_EXIT_EXTENDED  0x20  r1 -> {reason, exit code}; QEMU exits with the exit code
//   ADP_Stopped_ApplicationExit = 0x20026, ADP_Stopped_InternalError = 0x20024
//
// Only for images that run under an emulator or a debugger: on a bare board with no debugger
// attached, BKPT escalates to HardFault. The product image (board/joint_ctrl_f405) has none.
#include <cstdint>

namespace comanip::board::semihosting {

inline constexpr std::uint32_t kSysWrite0 = 0x04;
inline constexpr std::uint32_t kSysExit = 0x18;
inline constexpr std::uint32_t kSysExitExtended = 0x20;
inline constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;
inline constexpr std::uint32_t kAdpStoppedInternalError = 0x20024;

// One semihosting call: r0 = op, r1 = arg; returns r0.
inline std::uint32_t call(std::uint32_t op, const void* arg) noexcept {
  register std::uint32_t r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

// Writes a NUL-terminated string to the host (QEMU: its stderr).
inline void write0(const char* s) noexcept { (void)call(kSysWrite0, s); }

// Ends the emulation with `code` as QEMU's exit status. Falls back to SYS_EXIT (status 0 or 1)
// where SYS_EXIT_EXTENDED is not supported, and waits if even that returns.
[[noreturn]] void exit(int code) noexcept;

}  // namespace comanip::board::semihosting
