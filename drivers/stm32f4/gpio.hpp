#pragma once
// GPIO pin configuration (RM0090 §8.3, registers §8.4). A pin is (port, number); the board's pin
// map is a constexpr table of PinSpec, configured in one pass at boot. Alternate-function numbers
// come from the STM32F405 datasheet (DS8626, "Alternate function mapping"): AF1 TIM1/TIM2,
// AF2 TIM3/4/5, AF3 TIM8, AF7 USART1..3, AF9 CAN1/CAN2.
#include <cstdint>

#include "drivers/stm32f4/registers/gpio.hpp"
#include "drivers/stm32f4/registers/memory_map.hpp"
#include "drivers/stm32f4/status.hpp"

namespace comanip::drivers::stm32f4 {

enum class Port : std::uint8_t { A, B, C, D, E, F, G, H, I };
enum class PinMode : std::uint8_t { kInput = 0, kOutput = 1, kAlternate = 2, kAnalog = 3 };
enum class OutputType : std::uint8_t { kPushPull = 0, kOpenDrain = 1 };
enum class Speed : std::uint8_t { kLow = 0, kMedium = 1, kFast = 2, kHigh = 3 };
enum class Pull : std::uint8_t { kNone = 0, kUp = 1, kDown = 2 };

namespace af {
inline constexpr std::uint8_t kTim1 = 1, kTim2 = 1, kTim3 = 2, kTim4 = 2, kTim5 = 2, kTim8 = 3;
inline constexpr std::uint8_t kUsart1 = 7, kUsart2 = 7, kUsart3 = 7, kCan1 = 9;
}  // namespace af

struct PinConfig {
  PinMode mode = PinMode::kInput;
  OutputType type = OutputType::kPushPull;
  Speed speed = Speed::kLow;
  Pull pull = Pull::kNone;
  std::uint8_t alternate = 0;  // 0..15, used in kAlternate mode
  bool initial_high = false;   // output level set (through BSRR) before the pin becomes an output
};

struct PinSpec {
  Port port;
  std::uint8_t pin;  // 0..15
  PinConfig config;
};

constexpr std::uint32_t gpio_base(Port p) {
  return memory_map::kGpioA + memory_map::kGpioStride * static_cast<std::uint32_t>(p);
}
// RCC_AHB1ENR bit of the port's clock (GPIOAEN .. GPIOIEN = bits 0..8, RM0090 §7.3.10).
constexpr std::uint32_t gpio_clock_enable_bit(Port p) { return 1u << static_cast<std::uint32_t>(p); }

// Configures one pin. The output level is written first so that an output never glitches to the
// wrong level (a motor enable or the brake) between the mode write and the level write.
DriverError configure_pin(GpioRegs& gpio, std::uint8_t pin, const PinConfig& c);

inline void write_pin(GpioRegs& gpio, std::uint8_t pin, bool high) {
  // BSRR is atomic: no read-modify-write of ODR that an interrupt could interleave with.
  gpio.BSRR = high ? (1u << pin) : (1u << (pin + 16u));
}
inline bool read_pin(const GpioRegs& gpio, std::uint8_t pin) { return ((gpio.IDR >> pin) & 1u) != 0u; }

}  // namespace comanip::drivers::stm32f4
