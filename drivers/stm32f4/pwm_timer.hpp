#pragma once
// Centre-aligned PWM on an advanced timer (TIM1 or TIM8, RM0090 §17): the H-bridge legs, with
// complementary outputs and hardware dead time on channels 1..3 (channel 4 has no CH4N on the
// F405), a repetition counter so that the update event (and TRGO) comes once per control period,
// and a safe state that needs no software to hold.
//
// Counting: centre-aligned mode 1, counter 0 -> ARR -> 0, so f_PWM = f_timer / (2 ARR) and an
// over- or underflow every half period; RCR = N gives an update every N + 1 of them (§17.3.3).
// 20 kHz PWM and a 10 kHz control period: ARR = 168 MHz / (2 * 20 kHz) = 4200, RCR = 3.
//
// Safe state (docs/board-firmware.md, dynamic braking): MOE = 0 with OSSI = 1, OISx = 0, OISxN = 1. RM0090
// §17.4.18 and its table of output control bits for complementary channels: with MOE cleared the outputs first go to their inactive level, then, after
// the dead time, to the idle levels: every high side off (OCx = OISx = 0), every low side on
// (OCxN = OISxN = 1). Chosen over forcing OCxM to "force inactive" because
//   - it is a single write of BDTR, safe from a fault handler with the stack in any state;
//   - the break input (BKIN: e-stop / gate-driver fault) clears MOE in hardware through the very
//     same path, asynchronously, without any code running, and AOE = 0 keeps it cleared until
//     software sets MOE again: a latched safe state;
//   - the dead time is still inserted on that transition, so no shoot-through;
//   - LOCK level 1 freezes DTG, BKE/BKP, AOE and OISx/OISxN after configuration, so a stray write
//     cannot change what the safe state is.
// OSSR = 1 as well, so a channel disabled while running drives its outputs inactive instead of
// letting the gate-driver inputs float.
//
// The F405's regular ADC triggers include no TIM1 TRGO (RM0090 §13.13.3, EXTSEL): the sampling
// trigger is TIM8's TRGO, TIM8 being started in step by TIM1 (TIM1 MMS = enable, TIM8 slave in
// trigger mode on ITR0 = TIM1 TRGO, RM0090 §17.3 "TIMx internal trigger
// connection" table; ITR index not confirmed by search, see README), same PSC/ARR/RCR, TIM8 MMS = update.
#include <cstdint>

#include "drivers/stm32f4/registers/tim.hpp"
#include "drivers/stm32f4/status.hpp"

namespace comanip::drivers::stm32f4 {

// ARR of a centre-aligned timer for `pwm_Hz`; 0 if not exact or out of the 16-bit range.
constexpr std::uint32_t centre_aligned_period(std::uint32_t timer_Hz, std::uint32_t pwm_Hz) {
  if (pwm_Hz == 0u) return 0u;
  const std::uint64_t two_f = 2ull * pwm_Hz;
  if (timer_Hz % two_f != 0u) return 0u;
  const std::uint64_t arr = timer_Hz / two_f;
  return (arr >= 2u && arr <= 0xFFFFu) ? static_cast<std::uint32_t>(arr) : 0u;
}

// RCR giving one update per control period: 2 f_PWM / f_control - 1; -1 if not an integer >= 1
// or above 255 (RCR is 8 bits on TIM1/TIM8).
constexpr std::int32_t repetition_for_control(std::uint32_t pwm_Hz, std::uint32_t control_Hz) {
  if (control_Hz == 0u || (2ull * pwm_Hz) % control_Hz != 0u) return -1;
  const std::uint64_t n = 2ull * pwm_Hz / control_Hz;
  return (n >= 1u && n <= 256u) ? static_cast<std::int32_t>(n - 1u) : -1;
}

// Dead-time generator (RM0090 §17.4.18, DTG[7:0], t_DTS = timer clock with CKD = 00):
//   DTG[7:5] = 0xx: DT = DTG[6:0] * t_DTS             (0..127 ticks)
//   DTG[7:5] = 10x: DT = (64 + DTG[5:0]) * 2 t_DTS    (128..254)
//   DTG[7:5] = 110: DT = (32 + DTG[4:0]) * 8 t_DTS    (256..504)
//   DTG[7:5] = 111: DT = (32 + DTG[4:0]) * 16 t_DTS   (512..1008)
// The request is rounded *up* to the next representable dead time: never shorter than asked.
struct DeadTime {
  bool ok = false;
  std::uint8_t dtg = 0;
  std::uint32_t ticks = 0;  // the dead time programmed, in t_DTS
};
constexpr DeadTime dead_time_for(std::uint32_t dts_Hz, std::uint32_t dead_time_ns) {
  const std::uint64_t ticks = (static_cast<std::uint64_t>(dead_time_ns) * dts_Hz + 999'999'999u) / 1'000'000'000u;
  auto ceil_div = [](std::uint64_t a, std::uint64_t b) { return (a + b - 1u) / b; };
  if (ticks <= 127u) return {true, static_cast<std::uint8_t>(ticks), static_cast<std::uint32_t>(ticks)};
  if (ticks <= 254u) {
    const std::uint64_t x = ceil_div(ticks, 2u) - 64u;
    return {true, static_cast<std::uint8_t>(0x80u | x), static_cast<std::uint32_t>((64u + x) * 2u)};
  }
  if (ticks <= 504u) {
    const std::uint64_t x = ceil_div(ticks, 8u) - 32u;
    return {true, static_cast<std::uint8_t>(0xC0u | x), static_cast<std::uint32_t>((32u + x) * 8u)};
  }
  if (ticks <= 1008u) {
    const std::uint64_t x = ceil_div(ticks, 16u) - 32u;
    return {true, static_cast<std::uint8_t>(0xE0u | x), static_cast<std::uint32_t>((32u + x) * 16u)};
  }
  return {};
}

static_assert(centre_aligned_period(168'000'000u, 20'000u) == 4200u);
static_assert(repetition_for_control(20'000u, 10'000u) == 3);
static_assert(dead_time_for(168'000'000u, 500u).dtg == 84u);

enum class TriggerOutput : std::uint8_t { kReset = 0, kEnable = 1, kUpdate = 2 };

struct PwmConfig {
  std::uint32_t timer_Hz = 168'000'000;  // TIM1/TIM8 on APB2 x2
  std::uint32_t pwm_Hz = 20'000;
  std::uint32_t control_Hz = 10'000;
  std::uint32_t dead_time_ns = 500;
  std::uint8_t channel_mask = 0x7;        // bit k: channel k+1 drives a leg
  std::uint8_t complementary_mask = 0x7;  // channels with a CHxN low-side output (1..3 only)
  TriggerOutput trgo = TriggerOutput::kEnable;
  bool slave_on_itr0 = false;   // start on ITR0 (TIM8: TIM1's TRGO) in trigger mode
  bool break_enabled = true;    // BKIN pin forces the safe state in hardware
  bool break_active_high = false;
};

// Configures the timer with outputs in the safe state (MOE = 0) and the counter stopped; every
// compare at 0 (high sides never on). Start with `pwm_enable_outputs` then `pwm_start`.
DriverError configure_pwm(TimRegs& tim, const PwmConfig& c);

// Compare value of a duty in [0, 1] of the period (clamped): high side on for that fraction.
constexpr std::uint32_t compare_for_duty(float duty, std::uint32_t arr) {
  if (!(duty > 0.0f)) return 0u;  // also NaN
  if (duty >= 1.0f) return arr;
  return static_cast<std::uint32_t>(duty * static_cast<float>(arr) + 0.5f);
}
inline void pwm_set_compare(TimRegs& tim, unsigned channel0, std::uint32_t compare) {
  const std::uint32_t arr = tim.ARR;
  tim.CCR[channel0 & 3u] = compare > arr ? arr : compare;
}

inline void pwm_enable_outputs(TimRegs& tim) { set_bits(tim.BDTR, tim::kBdtrMoe); }
inline void pwm_start(TimRegs& tim) { set_bits(tim.CR1, tim::kCr1Cen); }
// The safe state (see above): one write, callable from any fault handler.
inline void pwm_safe_state(TimRegs& tim) { clear_bits(tim.BDTR, tim::kBdtrMoe); }
inline bool pwm_outputs_enabled(const TimRegs& tim) { return (tim.BDTR & tim::kBdtrMoe) != 0u; }

}  // namespace comanip::drivers::stm32f4
