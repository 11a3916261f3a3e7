// The reset cause from RCC_CSR and the debug freeze, against register blocks in RAM. Bit positions
// by hand from RM0090 §7.3.21 (RCC_CSR) and §38.16.4–5 (DBGMCU_APB1_FZ, APB2_FZ).
#include <gtest/gtest.h>

#include "drivers/stm32f4/reset_cause.hpp"

namespace comanip::drivers::stm32f4 {
namespace {

TEST(ResetCause, TheMostTellingFlagWins) {
  // Power-on: PORRSTF (27), BORRSTF (25) and PINRSTF (26) all set: 0x0E000000.
  EXPECT_EQ(reset_cause_of(0x0E000000u), ResetCause::kPowerOn);
  // A watchdog reset also pulls NRST: IWDGRSTF (29) + PINRSTF: 0x24000000.
  EXPECT_EQ(reset_cause_of(0x24000000u), ResetCause::kIndependentWatchdog);
  EXPECT_EQ(reset_cause_of(0x44000000u), ResetCause::kWindowWatchdog);
  EXPECT_EQ(reset_cause_of(0x14000000u), ResetCause::kSoftware);
  EXPECT_EQ(reset_cause_of(0x84000000u), ResetCause::kLowPower);
  EXPECT_EQ(reset_cause_of(0x06000000u), ResetCause::kBrownOut);  // BOR with the pin, no POR
  EXPECT_EQ(reset_cause_of(0x04000000u), ResetCause::kPin);       // the button / a debugger
  EXPECT_EQ(reset_cause_of(0x00000003u), ResetCause::kUnknown);    // LSION | LSIRDY only
  EXPECT_STREQ(reset_cause_name(ResetCause::kIndependentWatchdog), "independent watchdog");
}

TEST(ResetCause, TakingTheFlagsClearsThemWithRmvfAndKeepsLsi) {
  RccRegs rcc{};
  rcc.CSR = 0x24000003u;  // IWDG + pin reset flags, LSI on and ready
  EXPECT_EQ(take_reset_flags(rcc), 0x24000000u);
  // RMVF is bit 24 (0x01000000); the LSI bits are written back as they were.
  EXPECT_EQ(rcc.CSR, 0x25000003u);
}

TEST(DebugFreeze, StopsTheWatchdogAndBothPwmTimers) {
  DbgmcuRegs dbg{};
  dbg.APB1_FZ = 0x00000001u;  // TIM2 already frozen: kept
  freeze_in_debug(dbg);
  EXPECT_EQ(dbg.APB1_FZ, 0x00001001u);  // DBG_IWDG_STOP is bit 12
  EXPECT_EQ(dbg.APB2_FZ, 0x00000003u);  // DBG_TIM1_STOP bit 0, DBG_TIM8_STOP bit 1
}

}  // namespace
}  // namespace comanip::drivers::stm32f4
