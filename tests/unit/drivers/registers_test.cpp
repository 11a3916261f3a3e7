// Base addresses of the peripherals the drivers use, against RM0090 §2.3 Table 1 (typed here from
// the table, not from memory_map.hpp); the register offsets inside each block are static_asserts
// in drivers/stm32f4/registers/*.hpp. Also the error names and the bounded wait.
#include <gtest/gtest.h>

#include <cstring>

#include "drivers/stm32f4/gpio.hpp"
#include "drivers/stm32f4/registers/memory_map.hpp"
#include "drivers/stm32f4/status.hpp"

using namespace comanip::drivers::stm32f4;
namespace mm = comanip::drivers::stm32f4::memory_map;

TEST(DriverRegisters, BaseAddressesMatchRm0090MemoryMap) {
  EXPECT_EQ(mm::kTim2, 0x40000000u);
  EXPECT_EQ(mm::kTim3, 0x40000400u);
  EXPECT_EQ(mm::kTim4, 0x40000800u);
  EXPECT_EQ(mm::kTim5, 0x40000C00u);
  EXPECT_EQ(mm::kIwdg, 0x40003000u);
  EXPECT_EQ(mm::kUsart3, 0x40004800u);
  EXPECT_EQ(mm::kCan1, 0x40006400u);
  EXPECT_EQ(mm::kPwr, 0x40007000u);
  EXPECT_EQ(mm::kTim1, 0x40010000u);
  EXPECT_EQ(mm::kTim8, 0x40010400u);
  EXPECT_EQ(mm::kUsart1, 0x40011000u);
  EXPECT_EQ(mm::kAdc1, 0x40012000u);
  EXPECT_EQ(mm::kAdc2, 0x40012100u);
  EXPECT_EQ(mm::kAdc3, 0x40012200u);
  EXPECT_EQ(mm::kAdcCommon, 0x40012300u);
  EXPECT_EQ(mm::kRcc, 0x40023800u);
  EXPECT_EQ(mm::kFlashInterface, 0x40023C00u);
  EXPECT_EQ(mm::kDma2, 0x40026400u);
  EXPECT_EQ(mm::kDbgmcu, 0xE0042000u);
}

TEST(DriverRegisters, GpioPortBasesAndClockBits) {
  // GPIOA 0x40020000 .. GPIOI 0x40022000, 0x400 apart; RCC_AHB1ENR GPIOxEN = bit x.
  EXPECT_EQ(gpio_base(Port::A), 0x40020000u);
  EXPECT_EQ(gpio_base(Port::C), 0x40020800u);
  EXPECT_EQ(gpio_base(Port::I), 0x40022000u);
  EXPECT_EQ(gpio_clock_enable_bit(Port::D), 0x8u);
}

TEST(DriverRegisters, FlashParameterSectors) {
  // RM0090 Table 5: sector 10 0x080C0000..0x080DFFFF, sector 11 0x080E0000..0x080FFFFF (128 KB).
  EXPECT_EQ(mm::kFlashSector10, 0x080C0000u);
  EXPECT_EQ(mm::kFlashSector11, mm::kFlashSector10 + 128u * 1024u);
  EXPECT_EQ(mm::kFlashEnd, 0x08100000u);
}

TEST(DriverRegisters, FieldHelpers) {
  EXPECT_EQ(field(5u, 10, 3), 0x1400u);       // 101 at bits 12:10
  EXPECT_EQ(field(0xFu, 10, 3), 0x1C00u);     // masked to 3 bits
  EXPECT_EQ(field_mask(24, 4), 0x0F000000u);
  Reg r = 0xF0u;
  modify(r, 0x30u, 0x01u);
  EXPECT_EQ(r, 0xC1u);
  set_bits(r, 0x100u);
  clear_bits(r, 0x80u);
  EXPECT_EQ(r, 0x141u);
}

TEST(DriverRegisters, EveryErrorHasAName) {
  for (int e = 0; e <= static_cast<int>(DriverError::kFlashOperationError); ++e) {
    EXPECT_STRNE(to_string(static_cast<DriverError>(e)), "unknown") << e;
  }
}

TEST(DriverRegisters, BoundedWaitGivesUpAfterItsBound) {
  int polls = 0;
  EXPECT_FALSE(wait_until([&] { ++polls; return false; }, 1000u));
  EXPECT_EQ(polls, 1000);
  polls = 0;
  EXPECT_TRUE(wait_until([&] { return ++polls == 3; }, 1000u));
  EXPECT_EQ(polls, 3);
}
