#pragma once
// One DMA stream, peripheral to memory, circular (RM0090 §10.3, registers §10.5). Request
// mapping of DMA2 (RM0090 §10.3.3 Table 43): ADC1 on stream 0 or 4, channel 0; ADC2 on stream 2
// or 3, channel 1; ADC3 on stream 0 or 1, channel 2.
#include <cstdint>

#include "drivers/stm32f4/registers/dma.hpp"
#include "drivers/stm32f4/status.hpp"

namespace comanip::drivers::stm32f4 {

struct DmaStreamConfig {
  std::uint8_t stream = 0;   // 0..7
  std::uint8_t channel = 0;  // CHSEL 0..7
  std::uint32_t peripheral_address = 0;
  std::uint32_t memory_address = 0;  // the board passes its buffer's address (32-bit on target)
  std::uint16_t count = 0;           // items per cycle (NDTR)
  std::uint8_t item_size = 2;        // 1 = 16 bit, 2 = 32 bit (both sides)
  std::uint8_t priority = 3;         // PL: 3 very high
  bool transfer_complete_interrupt = false;
};

// Disabling a stream takes effect only after its current transfer: bounded wait on EN = 0.
inline constexpr std::uint32_t kDmaDisablePolls = 10'000;

DriverError configure_dma_stream(DmaRegs& dma, const DmaStreamConfig& c);

inline std::uint32_t dma_flags(const DmaRegs& dma, unsigned stream) {
  const std::uint32_t isr = stream < 4u ? dma.LISR : dma.HISR;
  return (isr >> dma::flag_shift(stream)) & dma::kAllFlags;
}
inline void dma_clear_flags(DmaRegs& dma, unsigned stream, std::uint32_t flags) {
  const std::uint32_t v = (flags & dma::kAllFlags) << dma::flag_shift(stream);
  if (stream < 4u) dma.LIFCR = v; else dma.HIFCR = v;
}

}  // namespace comanip::drivers::stm32f4
