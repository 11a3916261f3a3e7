// Debug USART: BRR arithmetic (RM0090 §30.3.4, OVER8 = 0) and bounded TX.
#include <gtest/gtest.h>

#include "drivers/stm32f4/debug_usart.hpp"

using namespace comanip::drivers::stm32f4;

TEST(DebugUsart, BaudRateRegister) {
  // USART1 on APB2 84 MHz, 115200: USARTDIV = 84e6 / (16 * 115200) = 45.573 -> mantissa 45
  // (0x2D), fraction 0.573 * 16 = 9.17 -> 9: BRR = 0x2D9; real rate 84e6 / 729 = 115226 (+228 ppm).
  EXPECT_EQ(usart_brr(84'000'000u, 115'200u), 0x2D9u);
  EXPECT_EQ(usart_baud_error_ppm(84'000'000u, 115'200u, 0x2D9u), 228);
  // USART3 on APB1 42 MHz: 22.786 -> 22 (0x16), 12.58 -> 13 (0xD): 0x16D; 115068 (-1141 ppm).
  EXPECT_EQ(usart_brr(42'000'000u, 115'200u), 0x16Du);
  EXPECT_EQ(usart_baud_error_ppm(42'000'000u, 115'200u, 0x16Du), -1141);
  // 1 Mbaud at 84 MHz: 84 exactly.
  EXPECT_EQ(usart_brr(84'000'000u, 1'000'000u), 84u);
  EXPECT_EQ(usart_baud_error_ppm(84'000'000u, 1'000'000u, 84u), 0);
  // A quotient that is not whole truncates toward zero on both sides, as a signed division does:
  // 16 MHz / 139 = 115107.9 baud (−799.4 ppm → −799), 16 MHz / 138 = 115942.0 (+6441.2 → +6441).
  EXPECT_EQ(usart_baud_error_ppm(16'000'000u, 115'200u, 139u), -799);
  EXPECT_EQ(usart_baud_error_ppm(16'000'000u, 115'200u, 138u), 6441);
}

TEST(DebugUsart, InitImage) {
  UsartRegs u{};
  EXPECT_EQ(usart_init(u, 84'000'000u, 115'200u), DriverError::kOk);
  EXPECT_EQ(u.BRR, 0x2D9u);
  EXPECT_EQ(u.CR1, 0x200Cu);  // UE (13), TE (3), RE (2)
  EXPECT_EQ(u.CR2, 0u);
  EXPECT_EQ(usart_init(u, 84'000'000u, 6'000'000u), DriverError::kInvalidConfig);  // BRR 14 < 16
  EXPECT_EQ(usart_init(u, 84'000'000u, 0u), DriverError::kInvalidConfig);
}

TEST(DebugUsart, WriteWaitsForTxeAndGivesUp) {
  UsartRegs u{};
  const std::uint8_t msg[3] = {'o', 'k', '\n'};
  EXPECT_EQ(usart_write(u, msg, 3, 10), DriverError::kUsartTxTimeout);  // TXE never set
  EXPECT_EQ(u.DR, 0u);
  u.SR = usart::kSrTxe;
  EXPECT_EQ(usart_write(u, msg, 3, 10), DriverError::kOk);
  EXPECT_EQ(u.DR, static_cast<std::uint32_t>('\n'));
  EXPECT_EQ(usart_flush(u, 10), DriverError::kUsartTxTimeout);  // TC never set
  u.SR = usart::kSrTc;
  EXPECT_EQ(usart_flush(u, 10), DriverError::kOk);
}
