// GPIO pin configuration against RM0090 §8.4 field positions (2 bits per pin in MODER/OSPEEDR/
// PUPDR, 1 in OTYPER, 4 in AFRL/AFRH).
#include <gtest/gtest.h>

#include "drivers/stm32f4/gpio.hpp"

using namespace comanip::drivers::stm32f4;

TEST(Gpio, AlternateFunctionPinLeavesOtherPinsAlone) {
  GpioRegs g{};
  g.MODER = 0xA8000000u;  // GPIOA reset value: PA13..15 on the debug port (AF)
  const PinConfig tim1_ch1{PinMode::kAlternate, OutputType::kPushPull, Speed::kHigh, Pull::kNone, af::kTim1, false};
  EXPECT_EQ(configure_pin(g, 8, tim1_ch1), DriverError::kOk);  // PA8 = TIM1_CH1
  EXPECT_EQ(g.MODER, 0xA8020000u);    // MODER8 (17:16) = 10
  EXPECT_EQ(g.OSPEEDR, 0x00030000u);  // OSPEEDR8 = 11
  EXPECT_EQ(g.PUPDR, 0u);
  EXPECT_EQ(g.OTYPER, 0u);
  EXPECT_EQ(g.AFR[1], 0x1u);          // AFRH8 (3:0) = AF1
  EXPECT_EQ(g.AFR[0], 0u);
  EXPECT_EQ(g.BSRR, 0u);              // not an output: no level written
}

TEST(Gpio, CanPinInLowAfr) {
  GpioRegs g{};
  const PinConfig can_rx{PinMode::kAlternate, OutputType::kPushPull, Speed::kHigh, Pull::kUp, af::kCan1, false};
  EXPECT_EQ(configure_pin(g, 0, can_rx), DriverError::kOk);  // PD0 = CAN1_RX, AF9
  EXPECT_EQ(g.MODER, 0x2u);
  EXPECT_EQ(g.PUPDR, 0x1u);  // pull-up: 01
  EXPECT_EQ(g.AFR[0], 0x9u);
}

TEST(Gpio, OutputLevelWrittenBeforeTheMode) {
  GpioRegs g{};
  const PinConfig brake{PinMode::kOutput, OutputType::kOpenDrain, Speed::kLow, Pull::kNone, 0, true};
  EXPECT_EQ(configure_pin(g, 5, brake), DriverError::kOk);
  EXPECT_EQ(g.BSRR, 0x20u);     // BS5
  EXPECT_EQ(g.MODER, 0x400u);   // MODER5 = 01
  EXPECT_EQ(g.OTYPER, 0x20u);   // OT5 = open drain
  write_pin(g, 5, false);
  EXPECT_EQ(g.BSRR, 0x00200000u);  // BR5 = bit 21
}

TEST(Gpio, AnalogAndPulledInput) {
  GpioRegs g{};
  EXPECT_EQ(configure_pin(g, 0, PinConfig{PinMode::kAnalog}), DriverError::kOk);
  EXPECT_EQ(g.MODER, 0x3u);
  PinConfig estop{};
  estop.pull = Pull::kUp;
  EXPECT_EQ(configure_pin(g, 2, estop), DriverError::kOk);
  EXPECT_EQ(g.MODER, 0x3u);   // MODER2 = 00 input
  EXPECT_EQ(g.PUPDR, 0x10u);  // PUPDR2 (5:4) = 01
  g.IDR = 0x4u;
  EXPECT_TRUE(read_pin(g, 2));
  EXPECT_FALSE(read_pin(g, 3));
}

TEST(Gpio, RefusesPin16AndAf16) {
  GpioRegs g{};
  EXPECT_EQ(configure_pin(g, 16, PinConfig{PinMode::kOutput}), DriverError::kInvalidConfig);
  PinConfig c{PinMode::kAlternate};
  c.alternate = 16;
  EXPECT_EQ(configure_pin(g, 1, c), DriverError::kInvalidConfig);
  EXPECT_EQ(g.MODER, 0u);
  EXPECT_EQ(g.BSRR, 0u);
}
