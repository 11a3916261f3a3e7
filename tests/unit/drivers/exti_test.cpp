// EXTI routing against register blocks in RAM; expected values by hand from RM0090 §9.2.3–6
// (SYSCFG_EXTICRx: four bits a line, port A = 0 … G = 6) and §12.3 (IMR, RTSR, FTSR, PR).
#include <gtest/gtest.h>

#include "drivers/stm32f4/exti.hpp"

namespace comanip::drivers::stm32f4 {
namespace {

TEST(Exti, RoutesTheEstopPinPG2ToLine2OnItsRisingEdge) {
  SyscfgRegs syscfg{};
  ExtiRegs exti{};
  syscfg.EXTICR[0] = 0x0000F00Fu;  // lines 0 and 3 routed elsewhere: kept
  exti.FTSR = 0x4u;                // a falling edge left over on line 2: removed
  ASSERT_TRUE(exti_route_pin(syscfg, exti, Port::G, 2, {true, false}));
  EXPECT_EQ(syscfg.EXTICR[0], 0x0000F60Fu);  // bits 11:8 = 6 (port G)
  EXPECT_EQ(exti.RTSR, 0x4u);
  EXPECT_EQ(exti.FTSR, 0x0u);
  EXPECT_EQ(exti.IMR, 0x4u);
  EXPECT_EQ(exti.PR, 0x4u);  // the clear written (write 1 to clear)
  // Pin 13 of port C: EXTICR4 (index 3), bits 7:4 = 2.
  ASSERT_TRUE(exti_route_pin(syscfg, exti, Port::C, 13, {false, true}));
  EXPECT_EQ(syscfg.EXTICR[3], 0x00000020u);
  EXPECT_EQ(exti.FTSR, 1u << 13);
  EXPECT_FALSE(exti_route_pin(syscfg, exti, Port::A, 16, {true, true}));
}

TEST(Exti, TakingThePendingBitClearsOnlyThatLine) {
  ExtiRegs exti{};
  exti.PR = 0x0u;
  EXPECT_FALSE(exti_take_pending(exti, 2));
  exti.PR = 0x4u | 0x1u;
  EXPECT_TRUE(exti_take_pending(exti, 2));
  EXPECT_EQ(exti.PR, 0x4u);  // only line 2's bit written (the hardware clears it)
}

}  // namespace
}  // namespace comanip::drivers::stm32f4
