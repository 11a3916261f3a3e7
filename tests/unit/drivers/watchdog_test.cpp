// IWDG: prescaler/reload for a timeout (RM0090 §21.3.3: T = 4 * 2^PR * (RLR + 1) / f_LSI) and the
// start sequence with its bounded update wait.
#include <gtest/gtest.h>

#include "drivers/stm32f4/watchdog.hpp"

using namespace comanip::drivers::stm32f4;

TEST(Watchdog, SettingForTimeout) {
  // 100 ms at 32 kHz: /4 -> 100e-3 * 32000 / 4 = 800 ticks -> PR 0, RLR 799.
  IwdgSetting s = iwdg_setting_for(100);
  EXPECT_TRUE(s.ok);
  EXPECT_EQ(s.pr, 0u);
  EXPECT_EQ(s.rlr, 799u);
  EXPECT_EQ(iwdg_timeout_us(s), 100'000u);
  // 512 ms: /4 -> 4096 ticks, the largest reload: RLR 4095.
  s = iwdg_setting_for(512);
  EXPECT_EQ(s.pr, 0u);
  EXPECT_EQ(s.rlr, 4095u);
  // 513 ms: /4 needs 4104 > 4096; /8 -> 2052 -> PR 1, RLR 2051.
  s = iwdg_setting_for(513);
  EXPECT_EQ(s.pr, 1u);
  EXPECT_EQ(s.rlr, 2051u);
  // 1 s: /8 -> 4000 -> PR 1, RLR 3999.
  s = iwdg_setting_for(1000);
  EXPECT_EQ(s.pr, 1u);
  EXPECT_EQ(s.rlr, 3999u);
  // 32.768 s: /256 -> 4096 -> PR 6, RLR 4095: the longest.
  s = iwdg_setting_for(32'768);
  EXPECT_EQ(s.pr, 6u);
  EXPECT_EQ(s.rlr, 4095u);
  EXPECT_FALSE(iwdg_setting_for(33'000).ok);  // 4125 ticks at /256
  EXPECT_FALSE(iwdg_setting_for(0).ok);
}

TEST(Watchdog, StartSequence) {
  IwdgRegs w{};
  EXPECT_EQ(iwdg_start(w, 1000), DriverError::kOk);
  EXPECT_EQ(w.PR, 1u);
  EXPECT_EQ(w.RLR, 3999u);
  EXPECT_EQ(w.KR, 0xAAAAu);  // last key: reload
  w.KR = 0u;
  iwdg_feed(w);
  EXPECT_EQ(w.KR, 0xAAAAu);
}

TEST(Watchdog, UpdateNeverCompletes) {
  IwdgRegs w{};
  w.SR = iwdg::kSrPvu;  // LSI not running: the prescaler update stays pending
  EXPECT_EQ(iwdg_start(w, 100), DriverError::kIwdgUpdateTimeout);
  EXPECT_EQ(w.KR, 0x5555u);  // stopped after unlock, no reload with a half-written setting
}

TEST(Watchdog, OutOfRangeTouchesNothing) {
  IwdgRegs w{};
  EXPECT_EQ(iwdg_start(w, 40'000), DriverError::kIwdgTimeoutOutOfRange);
  EXPECT_EQ(w.KR, 0u);
}
