// TIM2..TIM5 encoder mode with index capture (RM0090 §18.3.12, §18.4).
#include <gtest/gtest.h>

#include "drivers/stm32f4/encoder_timer.hpp"

using namespace comanip::drivers::stm32f4;

TEST(EncoderTimer, SixteenBitWithIndexImage) {
  TimRegs t{};
  EXPECT_EQ(configure_encoder(t, EncoderConfig{}), DriverError::kOk);
  EXPECT_EQ(t.SMCR, 0x3u);  // SMS = 011: encoder mode 3, both edges of TI1 and TI2
  // CCMR1: CC1S = 01 and IC1F = 0011 (7:4) -> 0x31; channel 2 the same at 15:8 -> 0x3131.
  EXPECT_EQ(t.CCMR1, 0x3131u);
  EXPECT_EQ(t.CCMR2, 0x31u);  // CC3S = 01 (IC3 on TI3, the index), IC3F = 0011
  EXPECT_EQ(t.CCER, 0x100u);  // CC3E (8): capture enabled, rising edge (CC3P = 0)
  EXPECT_EQ(t.ARR, 0xFFFFu);
  EXPECT_EQ(t.PSC, 0u);
  EXPECT_EQ(t.CR1, 0x1u);     // CEN
  EXPECT_EQ(t.EGR, 0x1u);
}

TEST(EncoderTimer, ThirtyTwoBitInvertedWithoutIndex) {
  TimRegs t{};
  EncoderConfig c{};
  c.counter_bits = 32;
  c.invert_direction = true;
  c.index_capture = false;
  c.filter = 0xF;
  EXPECT_EQ(configure_encoder(t, c), DriverError::kOk);
  EXPECT_EQ(t.ARR, 0xFFFFFFFFu);
  EXPECT_EQ(t.CCER, 0x2u);  // CC1P: TI1 inverted
  EXPECT_EQ(t.CCMR1, 0xF1F1u);
  EXPECT_EQ(t.CCMR2, 0u);
}

TEST(EncoderTimer, RefusesOtherWidths) {
  TimRegs t{};
  EncoderConfig c{};
  c.counter_bits = 24;
  EXPECT_EQ(configure_encoder(t, c), DriverError::kInvalidConfig);
  EXPECT_EQ(t.SMCR, 0u);
}

TEST(EncoderTimer, IndexCaptureTakenOnce) {
  TimRegs t{};
  std::uint32_t at = 0;
  EXPECT_FALSE(take_index_capture(t, at));
  t.SR = tim::ccif(2);  // CC3IF = bit 3
  t.CCR[2] = 12345u;
  t.CNT = 12400u;
  EXPECT_TRUE(take_index_capture(t, at));
  EXPECT_EQ(at, 12345u);  // the latched value, not the counter now
  EXPECT_EQ(t.SR & 0x8u, 0u);
  EXPECT_FALSE(take_index_capture(t, at));
  EXPECT_EQ(encoder_count(t), 12400u);
}
