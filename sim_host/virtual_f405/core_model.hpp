#pragma once
// The Cortex-M4 core's memory-mapped registers and interrupt state (docs/virtual-board.md), from
// the ARMv7-M Architecture Reference Manual (DDI 0403E: B3.2 SCB, B3.3 SysTick, B3.4 NVIC, B3.5
// MPU, C1.6.5 DEMCR, C1.8 DWT) and the Cortex-M4 Devices Generic User Guide (DUI 0553, §4), with
// the STM32F405's implementation choices from RM0090 (82 device interrupts, §12.1.2 Table 61; four
// priority bits, PM0214 §4.3.7). The board reaches it through cortex_m4.hpp's host backend.
//
//   NVIC    ISER/ICER, ISPR/ICPR (set/clear-enable and -pending, one bit per IRQ), IABR (read),
//           IPR (one byte per IRQ, bits 7:4 implemented).
//   SCB     CPUID (0x410F C241: Cortex-M4 r0p1, the F405's), ICSR (VECTACTIVE, PENDSTSET/CLR),
//           VTOR, AIRCR (VECTKEY 0x05FA on write, 0xFA05 on read; PRIGROUP; SYSRESETREQ),
//           CCR (reset 0x200: STKALIGN), SHPR1-3, SHCSR, CFSR and HFSR (write 1 to clear; a test
//           injects a fault's bits), MMFAR, BFAR, CPACR.
//   SysTick CSR (ENABLE, TICKINT, CLKSOURCE, COUNTFLAG cleared by a read), RVR (24 bits), CVR
//           (a write clears it and COUNTFLAG), counting in virtual time: from a value c it reaches
//           0 after c clocks, reloads RVR on the next, so it wraps every RVR + 1 clocks, and each
//           transition to 0 pends SysTick if TICKINT (B3.3.1). The clock is the core's (CLKSOURCE
//           = 1) or HCLK / 8 (0: the STM32F4's external reference, RM0090 §7.2 Figure 21).
//   DWT     CTRL (reset 0x4000 0000: NUMCOMP = 4), CYCCNT counting core clocks while DEMCR.TRCENA
//           and CTRL.CYCCNTENA are set, wrapping at 2^32.
//   MPU     TYPE (8 regions), CTRL, RNR, RBAR (VALID/REGION), RASR per region: stored, not enforced.
// Exceptions: pending SysTick and device interrupts are taken by take() in priority order (lowest
// priority value first, then lowest exception number), only if PRIMASK is clear and the priority
// is above the one running (nesting). The virtual MCU calls the handlers (virtual_f405.hpp).
#include <array>
#include <cstdint>

namespace comanip::sim::vf405 {

class CoreModel {
 public:
  static constexpr unsigned kIrqs = 82;  // STM32F405: IRQ 0..81 (RM0090 Table 61)
  static constexpr unsigned kSysTickException = 15;
  static constexpr std::uintptr_t kScsBase = 0xE0000000u;
  static constexpr std::uintptr_t kScsEnd = 0xE0100000u;  // the Private Peripheral Bus

  CoreModel() { reset(); }
  void reset() noexcept;

  // True if `address` is a core register this model answers for (the PPB range).
  static bool claims(std::uintptr_t address) noexcept { return address - kScsBase < kScsEnd - kScsBase; }
  std::uint32_t read(std::uintptr_t address) noexcept;
  void write(std::uintptr_t address, std::uint32_t value) noexcept;
  void write_byte(std::uintptr_t address, std::uint8_t value) noexcept;

  // `cycles` core clocks elapsed (the virtual MCU converts virtual time at the current HCLK).
  void advance_cycles(std::uint64_t cycles) noexcept;

  // Interrupt state.
  void set_pending(unsigned irq) noexcept { if (irq < kIrqs) pending_[irq / 32u] |= 1u << (irq % 32u); }
  bool pending(unsigned irq) const noexcept { return irq < kIrqs && ((pending_[irq / 32u] >> (irq % 32u)) & 1u) != 0u; }
  bool enabled(unsigned irq) const noexcept { return irq < kIrqs && ((enabled_[irq / 32u] >> (irq % 32u)) & 1u) != 0u; }
  std::uint8_t priority(unsigned irq) const noexcept { return irq < kIrqs ? ipr_[irq] : std::uint8_t{0}; }
  bool systick_pending() const noexcept { return systick_pending_; }
  bool primask() const noexcept { return primask_; }
  void set_primask(bool masked) noexcept { primask_ = masked; }
  std::uint32_t ipsr() const noexcept { return depth_ == 0u ? 0u : active_[depth_ - 1u]; }
  // The exception to take now (0: none): PRIMASK clear, enabled and pending, priority above the
  // running one. take() marks it active (IPSR) and clears its pending bit; done() returns from it.
  unsigned next() const noexcept;
  unsigned take() noexcept;
  void done() noexcept;
  // A test hook, no register: while held, a device interrupt's request stays pending but is not
  // taken, as when the core is kept busy elsewhere (a handler that does not return, a masked
  // section) — a stalled control interrupt (docs/virtual-board.md, "Fault events"). Released, the
  // request still pending is taken once, as the NVIC would: requests made meanwhile coalesce.
  void hold(unsigned irq, bool held) noexcept {
    if (irq >= kIrqs) return;
    if (held) {
      held_[irq / 32u] |= 1u << (irq % 32u);
    } else {
      held_[irq / 32u] &= ~(1u << (irq % 32u));
    }
  }

  // A test's view.
  std::uint32_t systick_reload() const noexcept { return rvr_; }
  std::uint32_t systick_value() const noexcept { return cvr_; }
  bool systick_enabled() const noexcept { return (syst_csr_ & 1u) != 0u; }
  std::uint32_t cycle_counter() const noexcept { return cyccnt_; }
  bool system_reset_requested() const noexcept { return sysresetreq_; }
  // A fault's status bits and addresses as the hardware would leave them (B3.2.15-18).
  void inject_fault_status(std::uint32_t cfsr, std::uint32_t hfsr, std::uint32_t mmfar, std::uint32_t bfar) noexcept {
    cfsr_ |= cfsr;
    hfsr_ |= hfsr;
    mmfar_ = mmfar;
    bfar_ = bfar;
  }
  bool systick_uses_core_clock() const noexcept { return (syst_csr_ & 4u) != 0u; }

 private:
  int exception_priority(unsigned exception) const noexcept;
  void systick_count(std::uint64_t clocks) noexcept;

  std::array<std::uint32_t, 3> enabled_{}, pending_{}, active_bits_{}, held_{};
  std::array<std::uint8_t, kIrqs> ipr_{};
  std::array<std::uint8_t, 12> shpr_{};  // system handler priorities 4..15, bits 7:4
  std::uint32_t vtor_ = 0, aircr_prigroup_ = 0, ccr_ = 0, shcsr_ = 0, cfsr_ = 0, hfsr_ = 0, mmfar_ = 0, bfar_ = 0,
                cpacr_ = 0, scr_ = 0;
  bool sysresetreq_ = false;
  std::uint32_t syst_csr_ = 0, rvr_ = 0, cvr_ = 0;
  bool countflag_ = false, systick_pending_ = false;
  std::uint64_t systick_prescale_ = 0;  // core clocks toward the next HCLK/8 tick
  std::uint32_t demcr_ = 0, dwt_ctrl_ = 0, cyccnt_ = 0;
  std::uint32_t mpu_ctrl_ = 0, mpu_rnr_ = 0;
  std::array<std::uint32_t, 8> mpu_rbar_{}, mpu_rasr_{};
  bool primask_ = false;
  std::array<std::uint32_t, 8> active_{};  // nesting stack of exception numbers
  unsigned depth_ = 0;
};

}  // namespace comanip::sim::vf405
