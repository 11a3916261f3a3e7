#include "drivers/stm32f4/pwm_timer.hpp"

namespace comanip::drivers::stm32f4 {

DriverError configure_pwm(TimRegs& tim, const PwmConfig& c) {
  const std::uint32_t arr = centre_aligned_period(c.timer_Hz, c.pwm_Hz);
  const std::int32_t rcr = repetition_for_control(c.pwm_Hz, c.control_Hz);
  const DeadTime dt = dead_time_for(c.timer_Hz, c.dead_time_ns);
  if (arr == 0u || rcr < 0 || !dt.ok || (c.channel_mask & ~0xFu) != 0u ||
      (c.complementary_mask & ~c.channel_mask & 0xFu) != 0u || (c.complementary_mask & 0x8u) != 0u) {
    return DriverError::kInvalidConfig;
  }

  tim.CR1 = 0u;  // stopped while configured
  tim.BDTR = 0u; // MOE = 0 (outputs off) before anything else changes
  std::uint32_t ccmr[2] = {0u, 0u};
  std::uint32_t ccer = 0u;
  std::uint32_t cr2 = field(static_cast<std::uint32_t>(c.trgo), tim::kMmsPos, tim::kMmsWidth);
  for (unsigned ch = 0; ch < 4u; ++ch) {
    if ((c.channel_mask & (1u << ch)) == 0u) continue;
    const unsigned shift = 8u * (ch % 2u);
    ccmr[ch / 2u] |= (field(tim::kOcmPwm1, tim::kOcmPos, tim::kOcmWidth) | tim::kOcPe) << shift;
    ccer |= tim::cce(ch);
    if ((c.complementary_mask & (1u << ch)) != 0u) {
      ccer |= tim::ccne(ch);
      cr2 |= tim::oisn(ch);  // idle: low side on; OISx = 0: high side off
    }
    tim.CCR[ch] = 0u;
  }
  tim.PSC = 0u;
  tim.ARR = arr;
  tim.RCR = static_cast<std::uint32_t>(rcr);
  tim.CCMR1 = ccmr[0];
  tim.CCMR2 = ccmr[1];
  tim.CCER = ccer;
  tim.CR2 = cr2;
  tim.SMCR = c.slave_on_itr0 ? field(tim::kSmsTrigger, tim::kSmsPos, tim::kSmsWidth) : 0u;  // TS = 000: ITR0
  tim.BDTR = field(dt.dtg, tim::kDtgPos, tim::kDtgWidth) | field(1u, 8, 2) /* LOCK level 1 */ |
             tim::kBdtrOssi | tim::kBdtrOssr | (c.break_enabled ? tim::kBdtrBke : 0u) |
             (c.break_active_high ? tim::kBdtrBkp : 0u);
  // Load PSC, ARR, RCR and the compare preloads now (UG), then drop the update flag it raised.
  tim.EGR = tim::kEgrUg;
  tim.SR = 0u;
  tim.CR1 = field(1u, tim::kCmsPos, tim::kCmsWidth) | tim::kCr1Arpe;
  return DriverError::kOk;
}

}  // namespace comanip::drivers::stm32f4
