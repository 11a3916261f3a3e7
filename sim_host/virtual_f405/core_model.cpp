#include "sim_host/virtual_f405/core_model.hpp"

namespace comanip::sim::vf405 {
namespace {

// Addresses: ARMv7-M ARM B3.2.2 (SCB), B3.3.2 (SysTick), B3.4.3 (NVIC), B3.5.3 (MPU), C1.6.5
// (DEMCR), C1.8.6 (DWT); the same as cortex_m4.hpp's, written here again on purpose (the model
// shares no constant with the code it checks).
constexpr std::uintptr_t kSystCsr = 0xE000E010u, kSystRvr = 0xE000E014u, kSystCvr = 0xE000E018u,
                         kSystCalib = 0xE000E01Cu;
constexpr std::uintptr_t kIser = 0xE000E100u, kIcer = 0xE000E180u, kIspr = 0xE000E200u, kIcpr = 0xE000E280u,
                         kIabr = 0xE000E300u, kIpr = 0xE000E400u;
constexpr std::uintptr_t kCpuid = 0xE000ED00u, kIcsr = 0xE000ED04u, kVtor = 0xE000ED08u, kAircr = 0xE000ED0Cu,
                         kScr = 0xE000ED10u, kCcr = 0xE000ED14u, kShpr1 = 0xE000ED18u, kShcsr = 0xE000ED24u,
                         kCfsr = 0xE000ED28u, kHfsr = 0xE000ED2Cu, kMmfar = 0xE000ED34u, kBfar = 0xE000ED38u,
                         kCpacr = 0xE000ED88u;
constexpr std::uintptr_t kMpuType = 0xE000ED90u, kMpuCtrl = 0xE000ED94u, kMpuRnr = 0xE000ED98u,
                         kMpuRbar = 0xE000ED9Cu, kMpuRasr = 0xE000EDA0u;
constexpr std::uintptr_t kDemcr = 0xE000EDFCu, kDwtCtrl = 0xE0001000u, kDwtCyccnt = 0xE0001004u;

constexpr std::uint32_t kCpuidCortexM4r0p1 = 0x410FC241u;
constexpr std::uint32_t kCcrReset = 0x00000200u;         // STKALIGN (Cortex-M4 r0p1: reset 1)
constexpr std::uint32_t kDwtCtrlReset = 0x40000000u;     // NUMCOMP = 4, counters off
constexpr std::uint32_t kMpuTypeEightRegions = 0x00000800u;
constexpr std::uint32_t kPendstset = 1u << 26, kPendstclr = 1u << 25;
constexpr std::uint32_t kCountflag = 1u << 16;
constexpr std::uint32_t kTrcena = 1u << 24, kCyccntena = 1u << 0;

}  // namespace

void CoreModel::reset() noexcept {
  enabled_ = {};
  pending_ = {};
  active_bits_ = {};
  held_ = {};  // a reset ends whatever kept the core busy
  ipr_ = {};
  shpr_ = {};
  vtor_ = 0;
  aircr_prigroup_ = 0;
  ccr_ = kCcrReset;
  shcsr_ = cfsr_ = hfsr_ = mmfar_ = bfar_ = cpacr_ = scr_ = 0;
  sysresetreq_ = false;
  syst_csr_ = 0;
  rvr_ = 0;  // UNKNOWN at reset (B3.3.3): 0 here
  cvr_ = 0;
  countflag_ = systick_pending_ = false;
  systick_prescale_ = 0;
  demcr_ = 0;
  dwt_ctrl_ = kDwtCtrlReset;
  cyccnt_ = 0;
  mpu_ctrl_ = mpu_rnr_ = 0;
  mpu_rbar_ = {};
  mpu_rasr_ = {};
  primask_ = false;
  active_ = {};
  depth_ = 0;
}

std::uint32_t CoreModel::read(std::uintptr_t a) noexcept {
  if (a >= kIser && a < kIser + 12u) return enabled_[(a - kIser) / 4u];
  if (a >= kIcer && a < kIcer + 12u) return enabled_[(a - kIcer) / 4u];
  if (a >= kIspr && a < kIspr + 12u) return pending_[(a - kIspr) / 4u];
  if (a >= kIcpr && a < kIcpr + 12u) return pending_[(a - kIcpr) / 4u];
  if (a >= kIabr && a < kIabr + 12u) return active_bits_[(a - kIabr) / 4u];
  if (a >= kIpr && a < kIpr + kIrqs) {
    const std::uintptr_t n = (a - kIpr) & ~std::uintptr_t{3};
    std::uint32_t v = 0;
    for (unsigned k = 0; k < 4u && n + k < kIrqs; ++k) v |= static_cast<std::uint32_t>(ipr_[n + k]) << (8u * k);
    return v;
  }
  if (a >= kShpr1 && a < kShpr1 + 12u) {
    const std::uintptr_t n = a - kShpr1;
    return static_cast<std::uint32_t>(shpr_[n]) | (static_cast<std::uint32_t>(shpr_[n + 1u]) << 8) |
           (static_cast<std::uint32_t>(shpr_[n + 2u]) << 16) | (static_cast<std::uint32_t>(shpr_[n + 3u]) << 24);
  }
  if (a >= kMpuRbar && a < kMpuRbar + 0x18u) {  // RBAR/RASR and their aliases A1..A3 (B3.5.3)
    const bool rasr = ((a - kMpuRbar) / 4u) % 2u == 1u;
    const unsigned r = mpu_rnr_ & 7u;
    return rasr ? mpu_rasr_[r] : (mpu_rbar_[r] | r);
  }
  switch (a) {
    case kSystCsr: {
      const std::uint32_t v = syst_csr_ | (countflag_ ? kCountflag : 0u);
      countflag_ = false;  // cleared by a read (B3.3.3)
      return v;
    }
    case kSystRvr: return rvr_;
    case kSystCvr: return cvr_;
    case kSystCalib: return 0u;  // implementation defined; the STM32F4's value is not modelled
    case kCpuid: return kCpuidCortexM4r0p1;
    case kIcsr: return ipsr() | (systick_pending_ ? kPendstset : 0u);
    case kVtor: return vtor_;
    case kAircr: return 0xFA050000u | (aircr_prigroup_ << 8);
    case kScr: return scr_;
    case kCcr: return ccr_;
    case kShcsr: return shcsr_;
    case kCfsr: return cfsr_;
    case kHfsr: return hfsr_;
    case kMmfar: return mmfar_;
    case kBfar: return bfar_;
    case kCpacr: return cpacr_;
    case kMpuType: return kMpuTypeEightRegions;
    case kMpuCtrl: return mpu_ctrl_;
    case kMpuRnr: return mpu_rnr_;
    case kDemcr: return demcr_;
    case kDwtCtrl: return dwt_ctrl_;
    case kDwtCyccnt: return cyccnt_;
    default: return 0u;
  }
}

void CoreModel::write(std::uintptr_t a, std::uint32_t v) noexcept {
  const std::uint32_t last_word_mask = (1u << (kIrqs - 64u)) - 1u;  // IRQs 64..81
  auto mask = [&](std::uintptr_t base) { return (a - base) / 4u == 2u ? v & last_word_mask : v; };
  if (a >= kIser && a < kIser + 12u) { enabled_[(a - kIser) / 4u] |= mask(kIser); return; }
  if (a >= kIcer && a < kIcer + 12u) { enabled_[(a - kIcer) / 4u] &= ~v; return; }
  if (a >= kIspr && a < kIspr + 12u) { pending_[(a - kIspr) / 4u] |= mask(kIspr); return; }
  if (a >= kIcpr && a < kIcpr + 12u) { pending_[(a - kIcpr) / 4u] &= ~v; return; }
  if (a >= kIpr && a < kIpr + kIrqs) {
    const std::uintptr_t n = (a - kIpr) & ~std::uintptr_t{3};
    for (unsigned k = 0; k < 4u && n + k < kIrqs; ++k) ipr_[n + k] = static_cast<std::uint8_t>((v >> (8u * k)) & 0xF0u);
    return;
  }
  if (a >= kShpr1 && a < kShpr1 + 12u) {
    const std::uintptr_t n = a - kShpr1;
    for (unsigned k = 0; k < 4u; ++k) shpr_[n + k] = static_cast<std::uint8_t>((v >> (8u * k)) & 0xF0u);
    return;
  }
  if (a >= kMpuRbar && a < kMpuRbar + 0x18u) {
    const bool rasr = ((a - kMpuRbar) / 4u) % 2u == 1u;
    if (rasr) {
      mpu_rasr_[mpu_rnr_ & 7u] = v;
    } else {
      if ((v & 0x10u) != 0u) mpu_rnr_ = v & 0xFu;  // VALID: REGION selects the region
      mpu_rbar_[mpu_rnr_ & 7u] = v & ~0x1Fu;
    }
    return;
  }
  switch (a) {
    case kSystCsr: syst_csr_ = v & 0x7u; return;
    case kSystRvr: rvr_ = v & 0x00FFFFFFu; return;
    case kSystCvr:  // any write clears the counter and COUNTFLAG, and pends nothing (B3.3.4)
      cvr_ = 0;
      countflag_ = false;
      return;
    case kIcsr:
      if ((v & kPendstset) != 0u) systick_pending_ = true;
      if ((v & kPendstclr) != 0u) systick_pending_ = false;
      return;
    case kVtor: vtor_ = v & 0xFFFFFF80u; return;
    case kAircr:
      if ((v >> 16) != 0x05FAu) return;  // without the key the write is ignored (B3.2.6)
      aircr_prigroup_ = (v >> 8) & 7u;
      if ((v & (1u << 2)) != 0u) sysresetreq_ = true;
      return;
    case kScr: scr_ = v & 0x16u; return;
    case kCcr: ccr_ = v & 0x31Bu; return;
    case kShcsr: shcsr_ = v & 0x0007FD8Bu; return;
    case kCfsr: cfsr_ &= ~v; return;  // write 1 to clear
    case kHfsr: hfsr_ &= ~v; return;
    case kMmfar: mmfar_ = v; return;
    case kBfar: bfar_ = v; return;
    case kCpacr: cpacr_ = v & 0x00F00000u; return;  // CP10/CP11: the FPU (the rest reads 0)
    case kMpuCtrl: mpu_ctrl_ = v & 7u; return;
    case kMpuRnr: mpu_rnr_ = v & 0xFFu; return;
    case kDemcr: demcr_ = v & 0x010F07F1u; return;
    case kDwtCtrl: dwt_ctrl_ = (dwt_ctrl_ & 0xF0000000u) | (v & 0x0FFFFFFFu); return;
    case kDwtCyccnt: cyccnt_ = v; return;
    default: return;
  }
}

void CoreModel::write_byte(std::uintptr_t a, std::uint8_t v) noexcept {
  if (a >= kIpr && a < kIpr + kIrqs) {
    ipr_[a - kIpr] = static_cast<std::uint8_t>(v & 0xF0u);
  } else if (a >= kShpr1 && a < kShpr1 + 12u) {
    shpr_[a - kShpr1] = static_cast<std::uint8_t>(v & 0xF0u);
  } else {
    // A byte store elsewhere in the SCS: as a word with the other bytes kept.
    const std::uintptr_t word = a & ~std::uintptr_t{3};
    const unsigned shift = 8u * static_cast<unsigned>(a & 3u);
    write(word, (read(word) & ~(0xFFu << shift)) | (static_cast<std::uint32_t>(v) << shift));
  }
}

void CoreModel::systick_count(std::uint64_t n) noexcept {
  // From c > 0 the counter reaches 0 after c clocks (COUNTFLAG, SysTick pended if TICKINT); at 0
  // the next clock reloads RVR (B3.3.1). RVR = 0: it stays at 0.
  while (n > 0u) {
    if (cvr_ == 0u) {
      if (rvr_ == 0u) return;
      cvr_ = rvr_;
      --n;
      continue;
    }
    if (n < cvr_) {
      cvr_ -= static_cast<std::uint32_t>(n);
      return;
    }
    // Whole periods at once: c clocks to the first 0, then RVR + 1 clocks a wrap.
    n -= cvr_;
    cvr_ = 0;
    countflag_ = true;
    if ((syst_csr_ & 2u) != 0u) systick_pending_ = true;
    const std::uint64_t period = static_cast<std::uint64_t>(rvr_) + 1u;
    if (rvr_ != 0u && n >= period) n %= period;  // further wraps only set what is already set
  }
}

void CoreModel::advance_cycles(std::uint64_t cycles) noexcept {
  if ((demcr_ & kTrcena) != 0u && (dwt_ctrl_ & kCyccntena) != 0u) {
    cyccnt_ = static_cast<std::uint32_t>(cyccnt_ + cycles);
  }
  if ((syst_csr_ & 1u) == 0u) return;
  if ((syst_csr_ & 4u) != 0u) {
    systick_count(cycles);
  } else {  // HCLK / 8 (RM0090 §7.2)
    systick_prescale_ += cycles;
    const std::uint64_t ticks = systick_prescale_ / 8u;
    systick_prescale_ %= 8u;
    systick_count(ticks);
  }
}

int CoreModel::exception_priority(unsigned exception) const noexcept {
  if (exception >= 16u) return ipr_[exception - 16u];
  if (exception >= 4u) return shpr_[exception - 4u];
  return -1;  // NMI, HardFault (fixed, above every configurable one)
}

unsigned CoreModel::next() const noexcept {
  if (primask_) return 0u;
  const int running = depth_ == 0u ? 256 : exception_priority(active_[depth_ - 1u]);
  unsigned best = 0;
  int best_priority = running;
  if (systick_pending_ && exception_priority(kSysTickException) < best_priority) {
    best = kSysTickException;
    best_priority = exception_priority(kSysTickException);
  }
  for (unsigned irq = 0; irq < kIrqs; ++irq) {
    const bool held = ((held_[irq / 32u] >> (irq % 32u)) & 1u) != 0u;
    if (pending(irq) && enabled(irq) && !held && ipr_[irq] < best_priority) {
      best = 16u + irq;
      best_priority = ipr_[irq];
    }
  }
  return best;
}

unsigned CoreModel::take() noexcept {
  const unsigned e = next();
  if (e == 0u || depth_ == active_.size()) return 0u;
  if (e == kSysTickException) {
    systick_pending_ = false;
  } else {
    const unsigned irq = e - 16u;
    pending_[irq / 32u] &= ~(1u << (irq % 32u));
    active_bits_[irq / 32u] |= 1u << (irq % 32u);
  }
  active_[depth_++] = e;
  return e;
}

void CoreModel::done() noexcept {
  if (depth_ == 0u) return;
  const unsigned e = active_[--depth_];
  if (e >= 16u) active_bits_[(e - 16u) / 32u] &= ~(1u << ((e - 16u) % 32u));
}

}  // namespace comanip::sim::vf405
