#include "drivers/stm32f4/adc_sampling.hpp"

namespace comanip::drivers::stm32f4 {
namespace {

template <std::size_t N>
bool channels_valid(const std::array<std::uint8_t, N>& ch) {
  for (std::uint8_t c : ch) {
    if (c > 18u) return false;
  }
  return true;
}

// Regular sequence of up to 6 conversions (SQR3 only) plus their sample times, scan mode on.
template <std::size_t N>
void program_sequence(AdcRegs& a, const std::array<std::uint8_t, N>& ch, std::uint8_t smp) {
  static_assert(N >= 1 && N <= 6);
  std::uint32_t smpr1 = 0u, smpr2 = 0u, sqr3 = 0u;
  for (std::size_t k = 0; k < N; ++k) {
    const std::uint32_t c = ch[k];
    if (c >= 10u) smpr1 |= field(smp, 3u * (c - 10u), 3); else smpr2 |= field(smp, 3u * c, 3);
    sqr3 |= field(c, 5u * static_cast<unsigned>(k), 5);
  }
  a.CR1 = adc::kCr1Scan;  // RES = 00: 12 bit
  a.SMPR1 = smpr1;
  a.SMPR2 = smpr2;
  a.SQR1 = field(static_cast<std::uint32_t>(N - 1u), adc::kSqrLPos, adc::kSqrLWidth);
  a.SQR2 = 0u;
  a.SQR3 = sqr3;
}

}  // namespace

DriverError configure_sampling(AdcCommonRegs& common, AdcRegs& adc1, AdcRegs& adc2, AdcRegs& adc3, DmaRegs& dma2,
                               const SamplingConfig& c) {
  const std::uint32_t pre = adc_prescaler_code(c.adc_divider);
  if (pre == 0xFFu || c.sample_time_code > 7u || !channels_valid(c.sensor1_channels) ||
      !channels_valid(c.sensor2_channels) || !channels_valid(c.adc3_channels)) {
    return DriverError::kInvalidConfig;
  }
  // ADCs off while their mode changes (RM0090 §13.9: change MULTI only with the ADCs disabled).
  adc1.CR2 = 0u;
  adc2.CR2 = 0u;
  adc3.CR2 = 0u;

  DriverError e = configure_dma_stream(
      dma2, {kDualDmaStream, kDualDmaChannel, memory_map::kAdcCommon + 0x08u /* ADC_CDR */, c.dual_buffer_address,
             static_cast<std::uint16_t>(kGaugesPerSensor), 2, 3, true});
  if (e != DriverError::kOk) return e;
  e = configure_dma_stream(dma2, {kAdc3DmaStream, kAdc3DmaChannel, memory_map::kAdc3 + 0x4Cu /* ADC3_DR */,
                                  c.adc3_buffer_address, static_cast<std::uint16_t>(kAdc3Conversions), 1, 2, false});
  if (e != DriverError::kOk) return e;

  common.CCR = field(adc::kMultiDualRegularSimultaneous, adc::kMultiPos, adc::kMultiWidth) |
               field(adc::kCcrDmaMode2, adc::kCcrDmaPos, adc::kCcrDmaWidth) | adc::kCcrDds |
               field(pre, adc::kAdcprePos, adc::kAdcpreWidth);

  program_sequence(adc1, c.sensor1_channels, c.sample_time_code);
  program_sequence(adc2, c.sensor2_channels, c.sample_time_code);
  program_sequence(adc3, c.adc3_channels, c.sample_time_code);

  const std::uint32_t trig = field(static_cast<std::uint32_t>(c.trigger), adc::kExtselPos, adc::kExtselWidth) |
                             field(adc::kExtenRising, adc::kExtenPos, adc::kExtenWidth);
  // In multi-ADC mode the DMA requests come from ADC_CCR.DMA, so ADC1/ADC2 CR2.DMA stay 0; the
  // slave ADC2 converts on the master's trigger, its own EXTEN stays 0.
  adc2.CR2 = adc::kCr2Adon;
  adc1.CR2 = adc::kCr2Adon | trig;
  adc3.CR2 = adc::kCr2Adon | adc::kCr2Dma | adc::kCr2Dds | trig;
  return DriverError::kOk;
}

AdcFrame unpack_frame(const volatile std::uint32_t* dual, const volatile std::uint16_t* adc3) {
  AdcFrame out;
  for (std::size_t k = 0; k < kGaugesPerSensor; ++k) {
    const std::uint32_t w = dual[k];
    out.sensor1_counts[k] = static_cast<std::uint16_t>(w & 0xFFFFu);  // ADC1, master
    out.sensor2_counts[k] = static_cast<std::uint16_t>(w >> 16);      // ADC2, slave
  }
  for (std::size_t j = 0; j < kMotors; ++j) out.motor_current_counts[j] = adc3[j];
  out.bus_voltage_counts = adc3[kMotors];
  return out;
}

}  // namespace comanip::drivers::stm32f4
