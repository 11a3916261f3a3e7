#pragma once
// Debug USART, 8N1, TX only needed (RM0090 §30). Baud rate (§30.3.4, OVER8 = 0):
// baud = f_PCLK / (16 USARTDIV) with USARTDIV = mantissa + fraction/16, so the whole BRR value
// (mantissa << 4 | fraction) is f_PCLK / baud, rounded to the nearest integer.
#include <cstddef>
#include <cstdint>

#include "drivers/stm32f4/registers/usart.hpp"
#include "drivers/stm32f4/status.hpp"

namespace comanip::drivers::stm32f4 {

constexpr std::uint32_t usart_brr(std::uint32_t pclk_Hz, std::uint32_t baud) {
  return baud == 0u ? 0u : (pclk_Hz + baud / 2u) / baud;
}
// Baud-rate error of a BRR value, in parts per million (signed: + means faster than asked).
// In unsigned arithmetic (no signed 64-bit division: libgcc's __aeabi_ldivmod, 160 B of the
// board's flash), the same value as the signed (actual − asked) / baud: C++ truncates a signed
// quotient toward zero, i.e. the magnitude's quotient with the sign, and narrows modulo 2³².
constexpr std::int32_t usart_baud_error_ppm(std::uint32_t pclk_Hz, std::uint32_t baud, std::uint32_t brr) {
  const std::uint64_t actual_x1e6 = static_cast<std::uint64_t>(pclk_Hz) * 1'000'000u / brr;
  const std::uint64_t asked_x1e6 = static_cast<std::uint64_t>(baud) * 1'000'000u;
  const bool slower = actual_x1e6 < asked_x1e6;
  const auto q = static_cast<std::uint32_t>((slower ? asked_x1e6 - actual_x1e6 : actual_x1e6 - asked_x1e6) / baud);
  return static_cast<std::int32_t>(slower ? 0u - q : q);
}
// Refused above 2 % (the receiver tolerates some 3-4 % in total, RM0090 §30.3.5).
inline constexpr std::int32_t kUsartMaxErrorPpm = 20'000;

// One byte at 115200 baud is 87 us; a poll is a few cycles at 168 MHz: 100,000 polls (> 1 ms) is
// more than one character time at any rate used here.
inline constexpr std::uint32_t kUsartTxPolls = 100'000;

DriverError usart_init(UsartRegs& u, std::uint32_t pclk_Hz, std::uint32_t baud);
// Sends `n` bytes, each after TXE (bounded); stops at the first timeout.
DriverError usart_write(UsartRegs& u, const std::uint8_t* bytes, std::size_t n, std::uint32_t polls = kUsartTxPolls);
// Waits for the last byte to leave the shift register (TC), bounded.
DriverError usart_flush(UsartRegs& u, std::uint32_t polls = kUsartTxPolls);

}  // namespace comanip::drivers::stm32f4
