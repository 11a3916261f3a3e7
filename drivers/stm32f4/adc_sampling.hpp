#pragma once
// Synchronous sampling of both F/T sensors, the motor currents and the bus voltage, once per
// control period, with no CPU involvement until the data are complete.
//
//   - ADC1 (master) and ADC2 (slave) in dual regular simultaneous mode (ADC_CCR.MULTI = 00110,
//     RM0090 §13.9.2): conversion k of ADC1 (sensor 1, gauge k) and of ADC2 (sensor 2, gauge k)
//     sample at the same instant. DMA mode 2 (CCR.DMA = 10): one 32-bit request per pair, read
//     from ADC_CDR (ADC2 in [31:16], ADC1 in [15:0]), DMA2 stream 0 channel 0, 6 words circular;
//     its transfer-complete interrupt is the control interrupt. DDS = 1 keeps requests coming
//     after the last transfer of a cycle (needed with a circular stream).
//   - ADC3 alone: the four motor currents and the bus voltage, DMA2 stream 1 channel 2, 5 half
//     words circular. Same trigger, shorter sequence, so its data are complete before the dual
//     stream's transfer-complete interrupt (checked by static_assert below at the default timing).
//   - Trigger: TIM8 TRGO, rising edge (EXTSEL 1110, EXTEN 01; no TIM1 TRGO exists for the regular
//     group on this part, see pwm_timer.hpp). ADC2 takes the master's trigger in dual mode.
//   - ADCCLK = PCLK2 / 4 = 21 MHz (<= 36 MHz, datasheet); 12-bit; a conversion takes the sample
//     time + 12 cycles (RM0090 §13.5).
#include <array>
#include <cstdint>

#include "drivers/stm32f4/dma_stream.hpp"
#include "drivers/stm32f4/registers/adc.hpp"
#include "drivers/stm32f4/registers/memory_map.hpp"
#include "drivers/stm32f4/status.hpp"

namespace comanip::drivers::stm32f4 {

inline constexpr std::size_t kGaugesPerSensor = 6;
inline constexpr std::size_t kMotors = 4;
inline constexpr std::size_t kAdc3Conversions = kMotors + 1;  // currents, then bus voltage

// Sample time codes SMPx (RM0090 §13.13.4): cycles 3, 15, 28, 56, 84, 112, 144, 480.
constexpr std::uint32_t sample_cycles(std::uint8_t code) {
  constexpr std::uint32_t cycles[8] = {3, 15, 28, 56, 84, 112, 144, 480};
  return cycles[code & 7u];
}
constexpr std::uint32_t conversion_cycles_12bit(std::uint8_t code) { return sample_cycles(code) + 12u; }
constexpr std::uint32_t sequence_ns(std::uint32_t conversions, std::uint8_t code, std::uint32_t adc_Hz) {
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(conversions) * conversion_cycles_12bit(code) *
                                    1'000'000'000ull / adc_Hz);
}
// ADCPRE code for a PCLK2 divider 2, 4, 6, 8; 0xFF otherwise.
constexpr std::uint32_t adc_prescaler_code(std::uint32_t divider) {
  return (divider >= 2u && divider <= 8u && divider % 2u == 0u) ? divider / 2u - 1u : 0xFFu;
}

struct SamplingConfig {
  std::array<std::uint8_t, kGaugesPerSensor> sensor1_channels{0, 1, 2, 3, 4, 5};     // ADC1
  std::array<std::uint8_t, kGaugesPerSensor> sensor2_channels{6, 7, 8, 9, 14, 15};   // ADC2
  std::array<std::uint8_t, kAdc3Conversions> adc3_channels{10, 11, 12, 13, 4};       // I0..I3, Vbus
  std::uint8_t sample_time_code = 1;   // 15 cycles
  std::uint32_t adc_divider = 4;       // PCLK2 84 MHz / 4 = 21 MHz
  adc::RegularTrigger trigger = adc::RegularTrigger::kTim8Trgo;
  std::uint32_t dual_buffer_address = 0;  // 6 x uint32_t, written by DMA2 stream 0
  std::uint32_t adc3_buffer_address = 0;  // 5 x uint16_t, written by DMA2 stream 1
};

inline constexpr std::uint8_t kDualDmaStream = 0, kDualDmaChannel = 0;
inline constexpr std::uint8_t kAdc3DmaStream = 1, kAdc3DmaChannel = 2;

// Default timing: 6 conversions of 27 cycles at 21 MHz = 7.7 us, a small part of the 100 us period.
static_assert(sequence_ns(kGaugesPerSensor, 1, 21'000'000u) == 7714u);
static_assert(sequence_ns(kAdc3Conversions, 1, 21'000'000u) < sequence_ns(kGaugesPerSensor, 1, 21'000'000u));

// Configures ADC1/2/3 and both DMA streams, armed on the trigger. The timers start the sampling.
DriverError configure_sampling(AdcCommonRegs& common, AdcRegs& adc1, AdcRegs& adc2, AdcRegs& adc3, DmaRegs& dma2,
                               const SamplingConfig& c);

// One control period's conversions, as the two DMA streams left them: the driver's own frame
// (the board maps it onto the law's raw sample, board/joint_ctrl_f405/board_io.cpp), so that the
// drivers know nothing of the control code. Counts, unconverted, in SamplingConfig's channel order.
struct AdcFrame {
  std::array<std::uint16_t, kGaugesPerSensor> sensor1_counts{};  // ADC1: sensor 1's gauges
  std::array<std::uint16_t, kGaugesPerSensor> sensor2_counts{};  // ADC2, the same instants
  std::array<std::uint16_t, kMotors> motor_current_counts{};     // ADC3: I0..I3
  std::uint16_t bus_voltage_counts = 0;                          // ADC3: the bus divider
};

// The frame from the DMA buffers. Called in the dual stream's transfer-complete interrupt, before
// the next trigger.
AdcFrame unpack_frame(const volatile std::uint32_t* dual, const volatile std::uint16_t* adc3);

}  // namespace comanip::drivers::stm32f4
