// TIM1/TIM8 centre-aligned PWM: period, repetition and dead-time arithmetic, the register image
// of each configuration, the safe state (RM0090 §17.3, §17.4).
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/stm32f4/pwm_timer.hpp"

using namespace comanip::drivers::stm32f4;

TEST(PwmTimer, CentreAlignedPeriod) {
  // f_PWM = f_timer / (2 ARR): 168 MHz / (2 * 20 kHz) = 4200; at 84 MHz: 2100.
  EXPECT_EQ(centre_aligned_period(168'000'000u, 20'000u), 4200u);
  EXPECT_EQ(centre_aligned_period(84'000'000u, 20'000u), 2100u);
  EXPECT_EQ(centre_aligned_period(168'000'000u, 23'000u), 0u);  // 3652.17: inexact, refused
  EXPECT_EQ(centre_aligned_period(168'000'000u, 1'000u), 0u);   // 84000 > 16 bits
  EXPECT_EQ(centre_aligned_period(168'000'000u, 0u), 0u);
}

TEST(PwmTimer, RepetitionCounterGivesOneUpdatePerControlPeriod) {
  // Centre-aligned: 2 over/underflows per PWM period; 20 kHz -> 40 k/s; one update per 100 us
  // (10 kHz) is every 4th: RCR = 3. At 20 kHz control: RCR = 1; at 40 kHz: every one, RCR = 0.
  EXPECT_EQ(repetition_for_control(20'000u, 10'000u), 3);
  EXPECT_EQ(repetition_for_control(20'000u, 20'000u), 1);
  EXPECT_EQ(repetition_for_control(20'000u, 40'000u), 0);
  EXPECT_EQ(repetition_for_control(20'000u, 3'000u), -1);   // 40/3 not an integer
  EXPECT_EQ(repetition_for_control(20'000u, 100u), -1);     // 400 > 256
}

TEST(PwmTimer, DeadTimeGeneratorRanges) {
  // t_DTS = 1 / 168 MHz = 5.952 ns.
  // 500 ns -> 84 ticks (exact) -> DTG = 84 = 0x54, first range.
  DeadTime d = dead_time_for(168'000'000u, 500u);
  EXPECT_TRUE(d.ok);
  EXPECT_EQ(d.dtg, 0x54u);
  EXPECT_EQ(d.ticks, 84u);
  // 756 ns -> 127.008 ticks, rounded up to 128 -> second range (64 + 0) * 2: DTG = 0x80.
  d = dead_time_for(168'000'000u, 756u);
  EXPECT_EQ(d.dtg, 0x80u);
  EXPECT_EQ(d.ticks, 128u);
  // 1 us -> 168 ticks -> (64 + 20) * 2: DTG = 100 10100 = 0x94.
  d = dead_time_for(168'000'000u, 1000u);
  EXPECT_EQ(d.dtg, 0x94u);
  EXPECT_EQ(d.ticks, 168u);
  // 2 us -> 336 ticks -> (32 + 10) * 8: DTG = 110 01010 = 0xCA.
  d = dead_time_for(168'000'000u, 2000u);
  EXPECT_EQ(d.dtg, 0xCAu);
  EXPECT_EQ(d.ticks, 336u);
  // 5 us -> 840 ticks -> ceil(840 / 16) = 53 = 32 + 21: DTG = 111 10101 = 0xF5, 848 ticks (5.05 us).
  d = dead_time_for(168'000'000u, 5000u);
  EXPECT_EQ(d.dtg, 0xF5u);
  EXPECT_EQ(d.ticks, 848u);
  // 7 us -> 1176 ticks > 63 * 16 = 1008: not reachable.
  EXPECT_FALSE(dead_time_for(168'000'000u, 7000u).ok);
  EXPECT_EQ(dead_time_for(168'000'000u, 0u).dtg, 0u);
}

TEST(PwmTimer, Tim1ThreeComplementaryLegsImage) {
  TimRegs t{};
  EXPECT_EQ(configure_pwm(t, PwmConfig{}), DriverError::kOk);
  // CR1: CMS = 01 (6:5) -> 0x20, ARPE (7) -> 0x80; counter not started.
  EXPECT_EQ(t.CR1, 0xA0u);
  // CR2: MMS = 001 (enable, 6:4) -> 0x10; OIS1N (9), OIS2N (11), OIS3N (13) -> 0x2A00.
  EXPECT_EQ(t.CR2, 0x2A10u);
  EXPECT_EQ(t.SMCR, 0u);
  // CCMR1: OC1M = 110 (6:4), OC1PE (3) -> 0x68; channel 2 the same in the high byte -> 0x6868.
  EXPECT_EQ(t.CCMR1, 0x6868u);
  EXPECT_EQ(t.CCMR2, 0x68u);
  // CCER: CCxE and CCxNE of channels 1..3 -> bits 0, 2, 4, 6, 8, 10 -> 0x555.
  EXPECT_EQ(t.CCER, 0x555u);
  EXPECT_EQ(t.PSC, 0u);
  EXPECT_EQ(t.ARR, 4200u);
  EXPECT_EQ(t.RCR, 3u);
  for (unsigned ch = 0; ch < 4; ++ch) EXPECT_EQ(t.CCR[ch], 0u);
  // BDTR: DTG = 0x54 (500 ns), LOCK = 01 (9:8) -> 0x100, OSSI 0x400, OSSR 0x800, BKE 0x1000,
  // BKP = 0 (active low), MOE = 0 -> 0x1D54.
  EXPECT_EQ(t.BDTR, 0x1D54u);
  EXPECT_EQ(t.EGR, 1u);  // UG loaded the preloads
  EXPECT_EQ(t.SR, 0u);
}

TEST(PwmTimer, Tim8SlaveTriggerTimerImage) {
  TimRegs t{};
  PwmConfig c{};
  c.channel_mask = 0x1;
  c.complementary_mask = 0x1;
  c.trgo = TriggerOutput::kUpdate;
  c.slave_on_itr0 = true;
  EXPECT_EQ(configure_pwm(t, c), DriverError::kOk);
  EXPECT_EQ(t.CR2, 0x220u);   // MMS = 010 (update) -> 0x20, OIS1N -> 0x200
  EXPECT_EQ(t.SMCR, 0x6u);    // SMS = 110 trigger mode, TS = 000 (ITR0)
  EXPECT_EQ(t.CCMR1, 0x68u);
  EXPECT_EQ(t.CCMR2, 0u);
  EXPECT_EQ(t.CCER, 0x5u);
  EXPECT_EQ(t.RCR, 3u);
}

TEST(PwmTimer, FourthChannelHasNoComplementary) {
  TimRegs t{};
  PwmConfig c{};
  c.channel_mask = 0xF;
  c.complementary_mask = 0x7;
  EXPECT_EQ(configure_pwm(t, c), DriverError::kOk);
  EXPECT_EQ(t.CCMR2, 0x6868u);
  EXPECT_EQ(t.CCER, 0x1555u);  // + CC4E (12); no CC4NE on the F405
  EXPECT_EQ(t.CR2, 0x2A10u);   // OIS4 = 0
  c.complementary_mask = 0xF;
  TimRegs u{};
  u.CR1 = 0x1u;
  EXPECT_EQ(configure_pwm(u, c), DriverError::kInvalidConfig);
  EXPECT_EQ(u.CR1, 0x1u);  // refused before any write
}

TEST(PwmTimer, RefusesImpossibleConfigs) {
  TimRegs t{};
  PwmConfig c{};
  c.dead_time_ns = 7000;
  EXPECT_EQ(configure_pwm(t, c), DriverError::kInvalidConfig);
  c = {};
  c.complementary_mask = 0x3;
  c.channel_mask = 0x1;  // complementary on a channel not used
  EXPECT_EQ(configure_pwm(t, c), DriverError::kInvalidConfig);
  c = {};
  c.control_Hz = 3'000;
  EXPECT_EQ(configure_pwm(t, c), DriverError::kInvalidConfig);
  EXPECT_EQ(t.ARR, 0u);
}

TEST(PwmTimer, SafeStateClearsOnlyMoe) {
  TimRegs t{};
  ASSERT_EQ(configure_pwm(t, PwmConfig{}), DriverError::kOk);
  pwm_enable_outputs(t);
  EXPECT_EQ(t.BDTR, 0x9D54u);  // MOE (15)
  EXPECT_TRUE(pwm_outputs_enabled(t));
  pwm_start(t);
  EXPECT_EQ(t.CR1, 0xA1u);
  pwm_safe_state(t);
  EXPECT_EQ(t.BDTR, 0x1D54u);  // idle levels OISx = 0 / OISxN = 1 take over; dead time kept
  EXPECT_FALSE(pwm_outputs_enabled(t));
  EXPECT_EQ(t.CR2, 0x2A10u);
}

TEST(PwmTimer, DutyToCompare) {
  EXPECT_EQ(compare_for_duty(0.5f, 4200u), 2100u);
  EXPECT_EQ(compare_for_duty(0.25f, 4200u), 1050u);
  EXPECT_EQ(compare_for_duty(0.0f, 4200u), 0u);
  EXPECT_EQ(compare_for_duty(-0.1f, 4200u), 0u);
  EXPECT_EQ(compare_for_duty(1.2f, 4200u), 4200u);
  EXPECT_EQ(compare_for_duty(std::nanf(""), 4200u), 0u);
  TimRegs t{};
  t.ARR = 4200u;
  pwm_set_compare(t, 1, 5000u);
  EXPECT_EQ(t.CCR[1], 4200u);
  pwm_set_compare(t, 2, 17u);
  EXPECT_EQ(t.CCR[2], 17u);
}
