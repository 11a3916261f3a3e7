// ADC1+ADC2 dual regular simultaneous with DMA mode 2, ADC3 with its own stream, TIM8 TRGO
// trigger (RM0090 §13.9, §13.13, §10.5), and the unpacking into the driver's frame.
#include <gtest/gtest.h>

#include "drivers/stm32f4/adc_sampling.hpp"

using namespace comanip::drivers::stm32f4;

namespace {
struct AdcFake {
  AdcCommonRegs common{};
  AdcRegs adc1{}, adc2{}, adc3{};
  DmaRegs dma2{};
};
SamplingConfig config() {
  SamplingConfig c{};
  c.dual_buffer_address = 0x20001000u;
  c.adc3_buffer_address = 0x20001020u;
  return c;
}
}  // namespace

TEST(AdcSampling, Timing) {
  // ADCCLK 84 MHz / 4 = 21 MHz; 15 + 12 cycles per 12-bit conversion; 6 of them 162 cycles
  // = 7.714 us. At 480-cycle sampling the sequence (6 * 492 / 21 MHz = 140.6 us) no longer fits
  // a 100 us control period.
  EXPECT_EQ(adc_prescaler_code(2), 0u);
  EXPECT_EQ(adc_prescaler_code(4), 1u);
  EXPECT_EQ(adc_prescaler_code(8), 3u);
  EXPECT_EQ(adc_prescaler_code(3), 0xFFu);
  EXPECT_EQ(conversion_cycles_12bit(1), 27u);
  EXPECT_EQ(sequence_ns(6, 1, 21'000'000u), 7714u);
  EXPECT_GT(sequence_ns(6, 7, 21'000'000u), 100'000u);
}

TEST(AdcSampling, CommonRegisterDualModeDma2) {
  AdcFake f;
  ASSERT_EQ(configure_sampling(f.common, f.adc1, f.adc2, f.adc3, f.dma2, config()), DriverError::kOk);
  // MULTI = 00110 -> 0x6; DMA = 10 (15:14) -> 0x8000; DDS (13) -> 0x2000; ADCPRE = 01 (/4, 17:16)
  // -> 0x10000. Sum 0x1A006.
  EXPECT_EQ(f.common.CCR, 0x0001A006u);
}

TEST(AdcSampling, Adc1MasterSequenceAndTrigger) {
  AdcFake f;
  ASSERT_EQ(configure_sampling(f.common, f.adc1, f.adc2, f.adc3, f.dma2, config()), DriverError::kOk);
  EXPECT_EQ(f.adc1.CR1, 0x100u);         // SCAN, 12-bit
  EXPECT_EQ(f.adc1.SQR1, 0x00500000u);   // L = 5: six conversions
  // SQ1..SQ6 = 0..5 at 5-bit steps: 1<<5 + 2<<10 + 3<<15 + 4<<20 + 5<<25 = 0x0A418820.
  EXPECT_EQ(f.adc1.SQR3, 0x0A418820u);
  // SMP0..5 = 001 at bits 0, 3, 6, 9, 12, 15 -> 0x9249.
  EXPECT_EQ(f.adc1.SMPR2, 0x9249u);
  EXPECT_EQ(f.adc1.SMPR1, 0u);
  // ADON (0), EXTSEL = 1110 TIM8 TRGO (27:24) -> 0x0E000000, EXTEN = 01 (29:28) -> 0x10000000;
  // no CR2.DMA in multi-ADC mode.
  EXPECT_EQ(f.adc1.CR2, 0x1E000001u);
}

TEST(AdcSampling, Adc2SlaveSequence) {
  AdcFake f;
  ASSERT_EQ(configure_sampling(f.common, f.adc1, f.adc2, f.adc3, f.dma2, config()), DriverError::kOk);
  // Channels 6, 7, 8, 9, 14, 15: 6 + 7<<5 + 8<<10 + 9<<15 + 14<<20 + 15<<25 = 0x1EE4A0E6.
  EXPECT_EQ(f.adc2.SQR3, 0x1EE4A0E6u);
  // SMP6..9 at bits 18, 21, 24, 27 -> 0x09240000; SMP14, SMP15 at 12, 15 of SMPR1 -> 0x9000.
  EXPECT_EQ(f.adc2.SMPR2, 0x09240000u);
  EXPECT_EQ(f.adc2.SMPR1, 0x9000u);
  EXPECT_EQ(f.adc2.CR2, 0x1u);  // ADON only: converts on the master's trigger
}

TEST(AdcSampling, Adc3CurrentsAndBus) {
  AdcFake f;
  ASSERT_EQ(configure_sampling(f.common, f.adc1, f.adc2, f.adc3, f.dma2, config()), DriverError::kOk);
  EXPECT_EQ(f.adc3.SQR1, 0x00400000u);  // L = 4: five conversions
  // 10 + 11<<5 + 12<<10 + 13<<15 + 4<<20 = 0x0046B16A.
  EXPECT_EQ(f.adc3.SQR3, 0x0046B16Au);
  EXPECT_EQ(f.adc3.SMPR1, 0x249u);   // SMP10..13
  EXPECT_EQ(f.adc3.SMPR2, 0x1000u);  // SMP4
  // ADON, DMA (8), DDS (9), EXTSEL TIM8 TRGO, EXTEN rising.
  EXPECT_EQ(f.adc3.CR2, 0x1E000301u);
}

TEST(AdcSampling, DmaStreams) {
  AdcFake f;
  ASSERT_EQ(configure_sampling(f.common, f.adc1, f.adc2, f.adc3, f.dma2, config()), DriverError::kOk);
  // Stream 0, channel 0 (ADC1 request, RM0090 Table 43) from ADC_CDR = 0x40012300 + 0x08.
  const DmaStreamRegs& s0 = f.dma2.S[0];
  EXPECT_EQ(s0.PAR, 0x40012308u);
  EXPECT_EQ(s0.M0AR, 0x20001000u);
  EXPECT_EQ(s0.NDTR, 6u);
  EXPECT_EQ(s0.FCR, 0u);
  // CHSEL 0; PL = 11 (17:16) 0x30000; MSIZE = 10 (14:13) 0x4000; PSIZE = 10 (12:11) 0x1000;
  // MINC 0x400; CIRC 0x100; DIR = 00; TCIE 0x10; TEIE 0x4; EN 0x1. Sum 0x35515.
  EXPECT_EQ(s0.CR, 0x00035515u);
  // Stream 1, channel 2 (ADC3) from ADC3_DR = 0x40012200 + 0x4C.
  const DmaStreamRegs& s1 = f.dma2.S[1];
  EXPECT_EQ(s1.PAR, 0x4001224Cu);
  EXPECT_EQ(s1.M0AR, 0x20001020u);
  EXPECT_EQ(s1.NDTR, 5u);
  // CHSEL = 010 (27:25) 0x04000000; PL = 10 0x20000; MSIZE = PSIZE = 01 -> 0x2000 + 0x800;
  // MINC, CIRC, EN; no interrupts. Sum 0x04022D01.
  EXPECT_EQ(s1.CR, 0x04022D01u);
  // LIFCR: the last write cleared stream 1's flags, bits 6, 8..11 -> 0xF40.
  EXPECT_EQ(f.dma2.LIFCR, 0xF40u);
}

TEST(AdcSampling, RefusesBadChannelOrPrescaler) {
  AdcFake f;
  SamplingConfig c = config();
  c.adc_divider = 3;
  EXPECT_EQ(configure_sampling(f.common, f.adc1, f.adc2, f.adc3, f.dma2, c), DriverError::kInvalidConfig);
  c = config();
  c.adc3_channels[4] = 19;
  EXPECT_EQ(configure_sampling(f.common, f.adc1, f.adc2, f.adc3, f.dma2, c), DriverError::kInvalidConfig);
  EXPECT_EQ(f.common.CCR, 0u);
  EXPECT_EQ(f.dma2.S[0].CR, 0u);
}

TEST(AdcSampling, UnpackFrame) {
  volatile std::uint32_t dual[6];
  for (std::uint32_t k = 0; k < 6; ++k) dual[k] = (0x0800u + k) | ((0x0100u + k) << 16);
  volatile std::uint16_t adc3[5] = {10, 20, 30, 40, 2708};
  const AdcFrame s = unpack_frame(dual, adc3);
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(s.sensor1_counts[k], 0x0800u + k);  // ADC1 in the low half word
    EXPECT_EQ(s.sensor2_counts[k], 0x0100u + k);  // ADC2 in the high half word
  }
  EXPECT_EQ(s.motor_current_counts[0], 10u);
  EXPECT_EQ(s.motor_current_counts[3], 40u);
  EXPECT_EQ(s.bus_voltage_counts, 2708u);
}

TEST(AdcSampling, DmaFlagHelpers) {
  DmaRegs d{};
  d.LISR = 0x20u | (0x20u << 22);  // TCIF0 and TCIF3
  EXPECT_EQ(dma_flags(d, 0), dma::kTcif);
  EXPECT_EQ(dma_flags(d, 3), dma::kTcif);
  EXPECT_EQ(dma_flags(d, 1), 0u);
  dma_clear_flags(d, 0, dma::kTcif);
  EXPECT_EQ(d.LIFCR, 0x20u);
  dma_clear_flags(d, 6, dma::kTcif);  // stream 6: HIFCR, offset 16
  EXPECT_EQ(d.HIFCR, 0x00200000u);
}
