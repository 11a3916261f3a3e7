#include "drivers/stm32f4/encoder_timer.hpp"

namespace comanip::drivers::stm32f4 {

DriverError configure_encoder(TimRegs& tim, const EncoderConfig& c) {
  if ((c.counter_bits != 16u && c.counter_bits != 32u) || c.filter > 15u || c.index_filter > 15u) {
    return DriverError::kInvalidConfig;
  }
  tim.CR1 = 0u;
  tim.SMCR = field(tim::kSmsEncoder3, tim::kSmsPos, tim::kSmsWidth);
  // CC1S = 01 (IC1 on TI1), CC2S = 01 (IC2 on TI2), both filtered.
  tim.CCMR1 = field(1u, tim::kCcsPos, tim::kCcsWidth) | field(c.filter, tim::kIcfPos, tim::kIcfWidth) |
              ((field(1u, tim::kCcsPos, tim::kCcsWidth) | field(c.filter, tim::kIcfPos, tim::kIcfWidth)) << 8);
  tim.CCMR2 = c.index_capture ? (field(1u, tim::kCcsPos, tim::kCcsWidth) |
                                 field(c.index_filter, tim::kIcfPos, tim::kIcfWidth))
                              : 0u;
  tim.CCER = (c.invert_direction ? tim::ccp(0) : 0u) | (c.index_capture ? tim::cce(2) : 0u);
  tim.PSC = 0u;
  tim.ARR = c.counter_bits == 32u ? 0xFFFFFFFFu : 0xFFFFu;  // full range: wraps like the law expects
  tim.EGR = tim::kEgrUg;  // counter to 0, ARR/PSC loaded
  tim.SR = 0u;
  tim.CR1 = tim::kCr1Cen;
  return DriverError::kOk;
}

}  // namespace comanip::drivers::stm32f4
