#pragma once
// Clock tree of the joint controller: HSE 8 MHz -> PLL (M 4, N 168, P 2, Q 7: VCO in 2 MHz,
// VCO out 336 MHz) -> SYSCLK 168 MHz, 48 MHz for USB/SDIO; AHB 168 MHz, APB1 42 MHz, APB2 84 MHz
// (their timers at 84 / 168 MHz, RM0090 §7.2 "the timer clock is twice the APB clock when the APB
// prescaler is not 1"); flash 5 wait states; regulator scale 1.
//
// The PLL arithmetic is constexpr and checked by static_assert below, so a wrong constant fails
// the build rather than the board. Limits from RM0090 §7.3.2 (RCC_PLLCFGR): 2 <= M <= 63, VCO
// input 1..2 MHz (2 MHz recommended to limit jitter), 50 <= N <= 432 with VCO output 100..432 MHz,
// P in {2,4,6,8}, 2 <= Q <= 15, USB clock 48 MHz; SYSCLK <= 168 MHz (datasheet). Wait states from
// RM0090 §3.5.1 Table 10 (2.7..3.6 V: one wait state per 30 MHz of HCLK).
#include <cstdint>

#include "drivers/stm32f4/registers/flash.hpp"
#include "drivers/stm32f4/registers/pwr.hpp"
#include "drivers/stm32f4/registers/rcc.hpp"
#include "drivers/stm32f4/status.hpp"

namespace comanip::drivers::stm32f4 {

struct PllConfig {
  std::uint32_t m = 4;
  std::uint32_t n = 168;
  std::uint32_t p = 2;
  std::uint32_t q = 7;
};

struct ClockConfig {
  std::uint32_t hse_Hz = 8'000'000;
  PllConfig pll{};
  std::uint32_t ahb_divider = 1;   // 1 (the only one used here)
  std::uint32_t apb1_divider = 4;  // 1, 2, 4, 8, 16
  std::uint32_t apb2_divider = 2;
};

constexpr std::uint32_t pll_vco_input_Hz(std::uint32_t hse_Hz, const PllConfig& c) { return hse_Hz / c.m; }
constexpr std::uint32_t pll_vco_output_Hz(std::uint32_t hse_Hz, const PllConfig& c) {
  return pll_vco_input_Hz(hse_Hz, c) * c.n;
}
constexpr std::uint32_t sysclk_Hz(const ClockConfig& c) { return pll_vco_output_Hz(c.hse_Hz, c.pll) / c.pll.p; }
constexpr std::uint32_t pll48_Hz(const ClockConfig& c) { return pll_vco_output_Hz(c.hse_Hz, c.pll) / c.pll.q; }
constexpr std::uint32_t hclk_Hz(const ClockConfig& c) { return sysclk_Hz(c) / c.ahb_divider; }
constexpr std::uint32_t pclk1_Hz(const ClockConfig& c) { return hclk_Hz(c) / c.apb1_divider; }
constexpr std::uint32_t pclk2_Hz(const ClockConfig& c) { return hclk_Hz(c) / c.apb2_divider; }
// Timers on an APB run at twice its clock unless the APB prescaler is 1 (RM0090 §7.2).
constexpr std::uint32_t apb1_timer_Hz(const ClockConfig& c) { return pclk1_Hz(c) * (c.apb1_divider == 1 ? 1u : 2u); }
constexpr std::uint32_t apb2_timer_Hz(const ClockConfig& c) { return pclk2_Hz(c) * (c.apb2_divider == 1 ? 1u : 2u); }

// Wait states for HCLK at 2.7..3.6 V: ceil(HCLK / 30 MHz) - 1 (RM0090 Table 10).
constexpr std::uint32_t flash_wait_states(std::uint32_t hclk) { return (hclk + 29'999'999u) / 30'000'000u - 1u; }

// APB prescaler code of RCC_CFGR.PPREx: /1 -> 0b000, /2 -> 0b100 ... /16 -> 0b111; 0xFF if invalid.
constexpr std::uint32_t apb_prescaler_code(std::uint32_t divider) {
  switch (divider) {
    case 1: return 0u;
    case 2: return 4u;
    case 4: return 5u;
    case 8: return 6u;
    case 16: return 7u;
    default: return 0xFFu;
  }
}

constexpr bool pll_config_valid(const ClockConfig& c) {
  const PllConfig& p = c.pll;
  if (p.m < 2 || p.m > 63 || p.n < 50 || p.n > 432 || p.q < 2 || p.q > 15) return false;
  if (p.p != 2 && p.p != 4 && p.p != 6 && p.p != 8) return false;
  if (c.hse_Hz % p.m != 0) return false;  // keep the arithmetic exact
  const std::uint32_t vin = pll_vco_input_Hz(c.hse_Hz, p);
  if (vin < 1'000'000u || vin > 2'000'000u) return false;
  const std::uint32_t vco = pll_vco_output_Hz(c.hse_Hz, p);
  if (vco < 100'000'000u || vco > 432'000'000u) return false;
  if (sysclk_Hz(c) > 168'000'000u) return false;
  if (c.ahb_divider != 1) return false;
  if (apb_prescaler_code(c.apb1_divider) == 0xFFu || apb_prescaler_code(c.apb2_divider) == 0xFFu) return false;
  if (pclk1_Hz(c) > 42'000'000u || pclk2_Hz(c) > 84'000'000u) return false;  // APB1/APB2 maxima
  return true;
}

// RCC_PLLCFGR image: source HSE, M, N, P as (P/2 - 1), Q.
constexpr std::uint32_t pllcfgr_value(const PllConfig& p) {
  return field(p.m, rcc::kPllmPos, rcc::kPllmWidth) | field(p.n, rcc::kPllnPos, rcc::kPllnWidth) |
         field(p.p / 2u - 1u, rcc::kPllpPos, rcc::kPllpWidth) | rcc::kPllSrcHse |
         field(p.q, rcc::kPllqPos, rcc::kPllqWidth);
}

inline constexpr ClockConfig kJointControllerClocks{};
static_assert(pll_config_valid(kJointControllerClocks));
static_assert(pll_vco_input_Hz(8'000'000u, PllConfig{}) == 2'000'000u);
static_assert(pll_vco_output_Hz(8'000'000u, PllConfig{}) == 336'000'000u);
static_assert(sysclk_Hz(kJointControllerClocks) == 168'000'000u);
static_assert(pll48_Hz(kJointControllerClocks) == 48'000'000u);
static_assert(pclk1_Hz(kJointControllerClocks) == 42'000'000u);
static_assert(pclk2_Hz(kJointControllerClocks) == 84'000'000u);
static_assert(apb1_timer_Hz(kJointControllerClocks) == 84'000'000u);
static_assert(apb2_timer_Hz(kJointControllerClocks) == 168'000'000u);
static_assert(flash_wait_states(168'000'000u) == 5u);

// Poll bounds. At reset the core runs on HSI 16 MHz; a poll is a load, a test and a branch, a few
// cycles, so 1,000,000 polls are some 0.2..0.5 s: far above HSE start-up (a few ms) and PLL lock
// (< 1 ms), short enough for a boot to report the fault.
inline constexpr std::uint32_t kHseReadyPolls = 1'000'000;
inline constexpr std::uint32_t kPllReadyPolls = 1'000'000;
inline constexpr std::uint32_t kVosReadyPolls = 1'000'000;
inline constexpr std::uint32_t kClockSwitchPolls = 1'000'000;

// Brings the clock tree up from reset state (HSI, PLL off). Order (RM0090 §7.2, §3.5.1): PWR
// clock and scale 1; HSE on and ready; flash wait states, prefetch and caches *before* the clock
// rises; bus prescalers; PLL configured and locked; VOSRDY; switch SYSCLK to the PLL and wait for
// SWS. On an error the core stays on HSI, which every later driver tolerates.
DriverError configure_clock_tree(RccRegs& rcc, FlashRegs& flash, PwrRegs& pwr, const ClockConfig& c);

}  // namespace comanip::drivers::stm32f4
