#include "drivers/stm32f4/dma_stream.hpp"

namespace comanip::drivers::stm32f4 {

DriverError configure_dma_stream(DmaRegs& dma, const DmaStreamConfig& c) {
  if (c.stream > 7u || c.channel > 7u || c.count == 0u || (c.item_size != 1u && c.item_size != 2u) ||
      c.priority > 3u) {
    return DriverError::kInvalidConfig;
  }
  DmaStreamRegs& s = dma.S[c.stream];
  clear_bits(s.CR, dma::kCrEn);
  if (!wait_until([&] { return (s.CR & dma::kCrEn) == 0u; }, kDmaDisablePolls)) {
    return DriverError::kDmaStreamBusy;
  }
  dma_clear_flags(dma, c.stream, dma::kAllFlags);  // a stale TCIF would fire at once
  s.PAR = c.peripheral_address;
  s.M0AR = c.memory_address;
  s.NDTR = c.count;
  s.FCR = 0u;  // direct mode: same size on both sides, no FIFO latency
  const std::uint32_t cr = field(c.channel, dma::kChselPos, dma::kChselWidth) |
                           field(c.priority, dma::kPlPos, dma::kPlWidth) |
                           field(c.item_size, dma::kMsizePos, dma::kSizeWidth) |
                           field(c.item_size, dma::kPsizePos, dma::kSizeWidth) | dma::kCrMinc | dma::kCrCirc |
                           (c.transfer_complete_interrupt ? (dma::kCrTcie | dma::kCrTeie) : 0u);
  s.CR = cr;  // DIR = 00: peripheral to memory
  s.CR = cr | dma::kCrEn;
  return DriverError::kOk;
}

}  // namespace comanip::drivers::stm32f4
