#include "drivers/stm32f4/gpio.hpp"

namespace comanip::drivers::stm32f4 {

DriverError configure_pin(GpioRegs& gpio, std::uint8_t pin, const PinConfig& c) {
  if (pin > 15u || c.alternate > 15u) return DriverError::kInvalidConfig;
  const unsigned two = 2u * pin;
  if (c.mode == PinMode::kOutput) write_pin(gpio, pin, c.initial_high);
  modify(gpio.OTYPER, bit(pin), field(static_cast<std::uint32_t>(c.type), pin, 1));
  modify(gpio.OSPEEDR, field_mask(two, 2), field(static_cast<std::uint32_t>(c.speed), two, 2));
  modify(gpio.PUPDR, field_mask(two, 2), field(static_cast<std::uint32_t>(c.pull), two, 2));
  if (c.mode == PinMode::kAlternate) {
    const unsigned four = 4u * (pin % 8u);
    modify(gpio.AFR[pin / 8u], field_mask(four, 4), field(c.alternate, four, 4));
  }
  modify(gpio.MODER, field_mask(two, 2), field(static_cast<std::uint32_t>(c.mode), two, 2));
  return DriverError::kOk;
}

}  // namespace comanip::drivers::stm32f4
