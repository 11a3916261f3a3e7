#include "drivers/stm32f4/debug_usart.hpp"

namespace comanip::drivers::stm32f4 {

DriverError usart_init(UsartRegs& u, std::uint32_t pclk_Hz, std::uint32_t baud) {
  const std::uint32_t brr = usart_brr(pclk_Hz, baud);
  if (brr < 16u || brr > 0xFFFFu) return DriverError::kInvalidConfig;
  const std::int32_t err = usart_baud_error_ppm(pclk_Hz, baud, brr);
  if (err > kUsartMaxErrorPpm || err < -kUsartMaxErrorPpm) return DriverError::kInvalidConfig;
  u.CR1 = 0u;  // UE = 0 while the frame format and rate change
  u.CR2 = 0u;  // 1 stop bit
  u.CR3 = 0u;
  u.BRR = brr;
  u.CR1 = usart::kCr1Ue | usart::kCr1Te | usart::kCr1Re;  // 8 data bits, no parity, OVER8 = 0
  return DriverError::kOk;
}

DriverError usart_write(UsartRegs& u, const std::uint8_t* bytes, std::size_t n, std::uint32_t polls) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!wait_until([&] { return (u.SR & usart::kSrTxe) != 0u; }, polls)) return DriverError::kUsartTxTimeout;
    u.DR = bytes[i];
  }
  return DriverError::kOk;
}

DriverError usart_flush(UsartRegs& u, std::uint32_t polls) {
  return wait_until([&] { return (u.SR & usart::kSrTc) != 0u; }, polls) ? DriverError::kOk
                                                                          : DriverError::kUsartTxTimeout;
}

}  // namespace comanip::drivers::stm32f4
