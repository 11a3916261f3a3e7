// Clock tree: PLL arithmetic and the RCC/FLASH/PWR register sequence, against a register fake
// whose ready flags are preset (or left clear, to check each bounded wait's error).
#include <gtest/gtest.h>

#include "drivers/stm32f4/clock_tree.hpp"
#include "drivers/stm32f4/peripheral_clocks.hpp"

using namespace comanip::drivers::stm32f4;

TEST(ClockTree, PllArithmetic) {
  // RM0090 §7.3.2: f_VCO_in = 8 MHz / M(4) = 2 MHz; f_VCO = 2 MHz * N(168) = 336 MHz;
  // SYSCLK = 336 / P(2) = 168 MHz; PLL48CLK = 336 / Q(7) = 48 MHz.
  const ClockConfig c{};
  EXPECT_EQ(pll_vco_input_Hz(c.hse_Hz, c.pll), 2'000'000u);
  EXPECT_EQ(pll_vco_output_Hz(c.hse_Hz, c.pll), 336'000'000u);
  EXPECT_EQ(sysclk_Hz(c), 168'000'000u);
  EXPECT_EQ(pll48_Hz(c), 48'000'000u);
  // AHB /1 = 168; APB1 /4 = 42, its timers x2 = 84; APB2 /2 = 84, its timers x2 = 168.
  EXPECT_EQ(hclk_Hz(c), 168'000'000u);
  EXPECT_EQ(pclk1_Hz(c), 42'000'000u);
  EXPECT_EQ(apb1_timer_Hz(c), 84'000'000u);
  EXPECT_EQ(pclk2_Hz(c), 84'000'000u);
  EXPECT_EQ(apb2_timer_Hz(c), 168'000'000u);
  EXPECT_TRUE(pll_config_valid(c));
}

TEST(ClockTree, FlashWaitStatesPerTable10) {
  // 2.7..3.6 V: 0 WS up to 30 MHz, 1 WS to 60, ... 5 WS to 168 MHz.
  EXPECT_EQ(flash_wait_states(30'000'000u), 0u);
  EXPECT_EQ(flash_wait_states(30'000'001u), 1u);
  EXPECT_EQ(flash_wait_states(150'000'000u), 4u);
  EXPECT_EQ(flash_wait_states(168'000'000u), 5u);
}

TEST(ClockTree, RefusesPllOutsideItsLimits) {
  ClockConfig c{};
  c.pll.m = 1;  // M >= 2
  EXPECT_FALSE(pll_config_valid(c));
  c = {};
  c.pll.m = 2;  // VCO input 4 MHz > 2 MHz
  EXPECT_FALSE(pll_config_valid(c));
  c = {};
  c.pll.p = 3;  // P in {2, 4, 6, 8}
  EXPECT_FALSE(pll_config_valid(c));
  c = {};
  c.pll.n = 192;  // VCO 384 MHz is fine, but SYSCLK 192 MHz > 168 MHz
  EXPECT_FALSE(pll_config_valid(c));
  c = {};
  c.apb1_divider = 2;  // APB1 84 MHz > 42 MHz
  EXPECT_FALSE(pll_config_valid(c));
  c = {};
  c.apb2_divider = 3;  // no such prescaler
  EXPECT_FALSE(pll_config_valid(c));
}

TEST(ClockTree, PllcfgrImage) {
  // PLLM = 4 at 5:0 -> 0x4; PLLN = 168 at 14:6 -> 168 * 64 = 0x2A00; PLLP = /2 -> 00 at 17:16;
  // PLLSRC = HSE, bit 22 -> 0x400000; PLLQ = 7 at 27:24 -> 0x07000000. Sum 0x07402A04.
  EXPECT_EQ(pllcfgr_value(PllConfig{}), 0x07402A04u);
  // P = 4 -> PLLP = 01 -> +0x10000.
  EXPECT_EQ(pllcfgr_value(PllConfig{4, 168, 4, 7}), 0x07412A04u);
}

namespace {
struct ClockFake {
  RccRegs rcc{};
  FlashRegs flash{};
  PwrRegs pwr{};
  void all_ready() {
    rcc.CR = rcc::kCrHseRdy | rcc::kCrPllRdy;
    pwr.CSR = pwr::kCsrVosRdy;
    rcc.CFGR = 0x8u;  // SWS = 10: PLL is the system clock
  }
};
}  // namespace

TEST(ClockTree, RegisterSequenceWithEveryFlagReady) {
  ClockFake f;
  f.all_ready();
  EXPECT_EQ(configure_clock_tree(f.rcc, f.flash, f.pwr, ClockConfig{}), DriverError::kOk);
  // RCC_CR: HSEON (16) and PLLON (24) added to the preset ready flags (17, 25).
  EXPECT_EQ(f.rcc.CR, 0x03030000u);
  EXPECT_EQ(f.rcc.PLLCFGR, 0x07402A04u);
  // RCC_CFGR: SW = 10 (0x2), SWS preset (0x8), HPRE = 0000, PPRE1 = 101 (/4) at 12:10 -> 0x1400,
  // PPRE2 = 100 (/2) at 15:13 -> 0x8000. Sum 0x940A.
  EXPECT_EQ(f.rcc.CFGR, 0x940Au);
  // FLASH_ACR: LATENCY = 5, PRFTEN (8), ICEN (9), DCEN (10) -> 0x705.
  EXPECT_EQ(f.flash.ACR, 0x705u);
  EXPECT_EQ(f.pwr.CR, 0x4000u);            // VOS (14): scale 1
  EXPECT_EQ(f.rcc.APB1ENR, 0x10000000u);   // PWREN (28)
}

TEST(ClockTree, DeadCrystalGivesHseTimeoutAndLeavesThePllOff) {
  ClockFake f;  // HSERDY never set
  EXPECT_EQ(configure_clock_tree(f.rcc, f.flash, f.pwr, ClockConfig{}), DriverError::kHseTimeout);
  EXPECT_EQ(f.rcc.CR, 0x00010000u);  // HSEON only
  EXPECT_EQ(f.rcc.PLLCFGR, 0u);
  EXPECT_EQ(f.rcc.CFGR, 0u);         // still on HSI
}

TEST(ClockTree, PllNeverLocking) {
  ClockFake f;
  f.all_ready();
  f.rcc.CR = rcc::kCrHseRdy;
  EXPECT_EQ(configure_clock_tree(f.rcc, f.flash, f.pwr, ClockConfig{}), DriverError::kPllTimeout);
  EXPECT_EQ(f.rcc.CFGR & 0x3u, 0u);  // SW not switched to the PLL
}

TEST(ClockTree, VoltageScaleNeverReady) {
  ClockFake f;
  f.all_ready();
  f.pwr.CSR = 0u;
  EXPECT_EQ(configure_clock_tree(f.rcc, f.flash, f.pwr, ClockConfig{}), DriverError::kVoltageScaleTimeout);
  EXPECT_EQ(f.rcc.CFGR & 0x3u, 0u);
}

TEST(ClockTree, SwitchNeverConfirmed) {
  ClockFake f;
  f.all_ready();
  f.rcc.CFGR = 0u;  // SWS stays HSI
  EXPECT_EQ(configure_clock_tree(f.rcc, f.flash, f.pwr, ClockConfig{}), DriverError::kClockSwitchTimeout);
  EXPECT_EQ(f.rcc.CFGR & 0x3u, 0x2u);  // the switch was requested
}

TEST(ClockTree, InvalidConfigTouchesNothing) {
  ClockFake f;
  ClockConfig c{};
  c.pll.q = 1;
  EXPECT_EQ(configure_clock_tree(f.rcc, f.flash, f.pwr, c), DriverError::kInvalidConfig);
  EXPECT_EQ(f.rcc.CR, 0u);
  EXPECT_EQ(f.rcc.APB1ENR, 0u);
}

TEST(ClockTree, PeripheralClockGates) {
  RccRegs rcc{};
  enable_joint_controller_clocks(rcc);
  // AHB1ENR: GPIOA..I (8:0) 0x1FF, CCMDATARAMEN (20), DMA2EN (22) -> 0x005001FF.
  EXPECT_EQ(rcc.AHB1ENR, 0x005001FFu);
  // APB1ENR: TIM2..5 (3:0) 0xF, USART3 (18), CAN1 (25), PWR (28) -> 0x1204000F.
  EXPECT_EQ(rcc.APB1ENR, 0x1204000Fu);
  // APB2ENR: TIM1 (0), TIM8 (1), USART1 (4), ADC1..3 (10:8), SYSCFG (14) -> 0x4713.
  EXPECT_EQ(rcc.APB2ENR, 0x4713u);
}
