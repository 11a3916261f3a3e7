#pragma once
// Independent watchdog (RM0090 §21): clocked by the LSI, so it keeps running whatever happens to
// the main clock. Timeout = 4 * 2^PR * (RLR + 1) / f_LSI (§21.3.3 Table 107 at 32 kHz).
// The LSI is only nominally 32 kHz (datasheet: 17..47 kHz), so the real timeout lies between
// 0.68x and 1.9x the nominal one: choose the timeout with that margin over the longest healthy
// feeding interval. Once started, the IWDG cannot be stopped until reset.
#include <cstdint>

#include "drivers/stm32f4/registers/iwdg.hpp"
#include "drivers/stm32f4/status.hpp"

namespace comanip::drivers::stm32f4 {

struct IwdgSetting {
  bool ok = false;
  std::uint32_t pr = 0;   // prescaler code: divider 4 << pr
  std::uint32_t rlr = 0;  // reload, 0..4095
};

// The finest prescaler whose 12-bit reload reaches the timeout (nearest tick).
constexpr IwdgSetting iwdg_setting_for(std::uint32_t timeout_ms, std::uint32_t lsi_Hz = 32'000) {
  if (timeout_ms == 0u) return {};
  for (std::uint32_t pr = 0; pr <= 6u; ++pr) {
    const std::uint64_t divider = 4ull << pr;
    const std::uint64_t ticks = (static_cast<std::uint64_t>(timeout_ms) * lsi_Hz + 500u * divider) / (1000u * divider);
    if (ticks >= 1u && ticks <= iwdg::kRlrMax + 1u) return {true, pr, static_cast<std::uint32_t>(ticks - 1u)};
  }
  return {};
}
constexpr std::uint32_t iwdg_timeout_us(const IwdgSetting& s, std::uint32_t lsi_Hz = 32'000) {
  return static_cast<std::uint32_t>((4ull << s.pr) * (s.rlr + 1ull) * 1'000'000ull / lsi_Hz);
}

// The PR/RLR update crosses into the LSI domain: some 5 LSI periods (~160 us). 100,000 polls at
// 16..168 MHz is well above that.
inline constexpr std::uint32_t kIwdgUpdatePolls = 100'000;

// Starts the watchdog with `timeout_ms` (KR = 0xCCCC, unlock 0x5555, PR, RLR, wait PVU = RVU = 0,
// reload 0xAAAA). If the update never completes, the watchdog runs at its reset setting
// (/4, 0xFFF: 512 ms nominal) and the error says so.
DriverError iwdg_start(IwdgRegs& w, std::uint32_t timeout_ms, std::uint32_t lsi_Hz = 32'000);
inline void iwdg_feed(IwdgRegs& w) { w.KR = iwdg::kKeyReload; }

}  // namespace comanip::drivers::stm32f4
