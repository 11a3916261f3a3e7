#pragma once
// Pin map of the joint controller (STM32F405ZG, LQFP144), the table README.md prints. Configured in
// one pass at boot (board_io.cpp), outputs at their safe level before they become outputs.
//
// H-bridges: each motor is a full bridge of two half-bridge legs, each leg driven by a gate driver
// with ONE logic input, its own dead time and shoot-through interlock (IR2184 / DRV8304-class in
// 1-input mode): input high = high side on, input low = low side on, driver enable low = both off.
// Eight timer channels with no complementary output: TIM1 CH1-4 (motors 0, 1) and TIM8 CH1-4
// (motors 2, 3). So TIM1 CH4 lacking CH4N does not matter, and the MOE-off idle level (OISx = 0,
// every input low) is every low side on: dynamic braking, in hardware, also from TIM1's break
// input. Unipolar PWM: leg A at (1 + d)/2, leg B at (1 - d)/2 of the period (centre-aligned, so the
// motor sees 40 kHz ripple and zero volts at d = 0).
//
// Alternate-function numbers and the ADC3-only channels on port F are from the STM32F405
// datasheet (DS8626, "alternate function mapping" and "pin definitions") as remembered, like the
// drivers' AF table: to check against the datasheet before the first board is laid out.
#include <array>
#include <cstdint>

#include "drivers/stm32f4/gpio.hpp"

namespace comanip::board::pins {

namespace d = comanip::drivers::stm32f4;

struct Pin {
  d::Port port;
  std::uint8_t pin;
};

// Digital I/O (port G: free of every alternate function used here).
inline constexpr Pin kBrakeRelease{d::Port::G, 0};  // out, high = brake coil energised (released)
inline constexpr Pin kGateEnable{d::Port::G, 1};    // out, high = gate drivers enabled
inline constexpr Pin kEstop{d::Port::G, 2};         // in, pull-up, high = e-stop loop open
inline constexpr std::array<Pin, 4> kDriverFault{{  // in, pull-up, low = gate driver nFAULT
    {d::Port::G, 3}, {d::Port::G, 4}, {d::Port::G, 5}, {d::Port::G, 6}}};
inline constexpr Pin kLed{d::Port::G, 7};           // out, high = on

// Timer channel of each leg: motor j, leg A then leg B.
struct Leg {
  std::uint8_t timer;    // 1 = TIM1, 8 = TIM8
  std::uint8_t channel;  // 0-based
};
inline constexpr std::array<std::array<Leg, 2>, 4> kMotorLegs{{
    {{{1, 0}, {1, 1}}}, {{{1, 2}, {1, 3}}}, {{{8, 0}, {8, 1}}}, {{{8, 2}, {8, 3}}}}};

// ADC channels (the drivers' SamplingConfig). ADC1/ADC2 share their 16 pins; TIM5's encoder takes
// PA0-PA2, so sensor 1 is on IN3-IN7 and IN9, sensor 2 on IN10-IN15, and ADC3 takes its own
// port-F inputs.
inline constexpr std::array<std::uint8_t, 6> kSensor1Channels{3, 4, 5, 6, 7, 9};       // PA3-PA7, PB1
inline constexpr std::array<std::uint8_t, 6> kSensor2Channels{10, 11, 12, 13, 14, 15};  // PC0-PC5
inline constexpr std::array<std::uint8_t, 5> kAdc3Channels{4, 5, 6, 7, 8};  // PF6-PF9 currents, PF10 bus

constexpr d::PinConfig analog() { return {d::PinMode::kAnalog, d::OutputType::kPushPull, d::Speed::kLow, d::Pull::kNone, 0, false}; }
constexpr d::PinConfig alt(std::uint8_t af, d::Speed s = d::Speed::kHigh, d::Pull p = d::Pull::kNone) {
  return {d::PinMode::kAlternate, d::OutputType::kPushPull, s, p, af, false};
}
constexpr d::PinConfig output(bool initial_high) {
  return {d::PinMode::kOutput, d::OutputType::kPushPull, d::Speed::kLow, d::Pull::kNone, 0, initial_high};
}
constexpr d::PinConfig input_pull_up() { return {d::PinMode::kInput, d::OutputType::kPushPull, d::Speed::kLow, d::Pull::kUp, 0, false}; }

// Every pin the board uses. The outputs first, at their safe level: brake engaged, gate drivers
// off (the bridges coast until the PWM timers hold every low side on).
inline constexpr auto kPinMap = std::to_array<d::PinSpec>({
    // Safety outputs and inputs.
    {d::Port::G, 0, output(false)},
    {d::Port::G, 1, output(false)},
    {d::Port::G, 7, output(false)},
    {d::Port::G, 2, input_pull_up()},
    {d::Port::G, 3, input_pull_up()},
    {d::Port::G, 4, input_pull_up()},
    {d::Port::G, 5, input_pull_up()},
    {d::Port::G, 6, input_pull_up()},
    // TIM1 CH1-CH4 (legs of motors 0, 1) and BKIN (active low: e-stop loop or any nFAULT), AF1.
    {d::Port::E, 9, alt(d::af::kTim1)},
    {d::Port::E, 11, alt(d::af::kTim1)},
    {d::Port::E, 13, alt(d::af::kTim1)},
    {d::Port::E, 14, alt(d::af::kTim1)},
    {d::Port::E, 15, alt(d::af::kTim1, d::Speed::kLow, d::Pull::kUp)},
    // TIM8 CH1-CH4 (legs of motors 2, 3), AF3. (TIM8_BKIN exists only on PA6 and PI4: PA6 is an
    // ADC input here and port I is not bonded on the LQFP144, so TIM8's break is the software's.)
    {d::Port::C, 6, alt(d::af::kTim8)},
    {d::Port::C, 7, alt(d::af::kTim8)},
    {d::Port::C, 8, alt(d::af::kTim8)},
    {d::Port::C, 9, alt(d::af::kTim8)},
    // Encoders: CH1 = A, CH2 = B, CH3 = index. TIM2 (AF1) joint 0, TIM3 (AF2) joint 1,
    // TIM4 (AF2) joint 2, TIM5 (AF2) joint 3.
    {d::Port::A, 15, alt(d::af::kTim2, d::Speed::kLow)},
    {d::Port::B, 3, alt(d::af::kTim2, d::Speed::kLow)},
    {d::Port::B, 10, alt(d::af::kTim2, d::Speed::kLow)},
    {d::Port::B, 4, alt(d::af::kTim3, d::Speed::kLow)},
    {d::Port::B, 5, alt(d::af::kTim3, d::Speed::kLow)},
    {d::Port::B, 0, alt(d::af::kTim3, d::Speed::kLow)},
    {d::Port::D, 12, alt(d::af::kTim4, d::Speed::kLow)},
    {d::Port::D, 13, alt(d::af::kTim4, d::Speed::kLow)},
    {d::Port::D, 14, alt(d::af::kTim4, d::Speed::kLow)},
    {d::Port::A, 0, alt(d::af::kTim5, d::Speed::kLow)},
    {d::Port::A, 1, alt(d::af::kTim5, d::Speed::kLow)},
    {d::Port::A, 2, alt(d::af::kTim5, d::Speed::kLow)},
    // Sensor 1 (ADC1).
    {d::Port::A, 3, analog()},
    {d::Port::A, 4, analog()},
    {d::Port::A, 5, analog()},
    {d::Port::A, 6, analog()},
    {d::Port::A, 7, analog()},
    {d::Port::B, 1, analog()},
    // Sensor 2 (ADC2).
    {d::Port::C, 0, analog()},
    {d::Port::C, 1, analog()},
    {d::Port::C, 2, analog()},
    {d::Port::C, 3, analog()},
    {d::Port::C, 4, analog()},
    {d::Port::C, 5, analog()},
    // Motor currents and bus voltage (ADC3).
    {d::Port::F, 6, analog()},
    {d::Port::F, 7, analog()},
    {d::Port::F, 8, analog()},
    {d::Port::F, 9, analog()},
    {d::Port::F, 10, analog()},
    // CAN1 (AF9): PD0 RX, PD1 TX.
    {d::Port::D, 0, alt(d::af::kCan1, d::Speed::kHigh, d::Pull::kUp)},
    {d::Port::D, 1, alt(d::af::kCan1)},
    // USART1 (AF7): PA9 TX, PA10 RX (the debug port; QEMU's serial0).
    {d::Port::A, 9, alt(d::af::kUsart1, d::Speed::kMedium)},
    {d::Port::A, 10, alt(d::af::kUsart1, d::Speed::kLow, d::Pull::kUp)},
    // SWD (PA13/PA14) and the HSE crystal (PH0/PH1) keep their reset functions. The leg inputs
    // and the gate enable have pull-downs on the board, so a pin not driven yet (at reset, before
    // this table is applied) leaves the bridges off.
});

}  // namespace comanip::board::pins
