#pragma once
// Quadrature encoders on TIM2..TIM5 (RM0090 §18.3.12 "Encoder interface mode"): SMS = 011 counts
// on both edges of both TI1 and TI2 (x4), the direction from their phase; the input filters
// reject glitches shorter than N samples. TIM2/TIM5 count 32 bits, TIM3/TIM4 16 bits: the law's
// JointEncoder takes the width and unwraps (firmware/encoders/joint_encoder.hpp).
//
// Index (homing): channel 3 as input capture on TI3 (the index pulse), rising edge: the counter
// value at the index is latched in CCR3 and CC3IF set, with no interrupt latency in the reading.
#include <cstdint>

#include "drivers/stm32f4/registers/tim.hpp"
#include "drivers/stm32f4/status.hpp"

namespace comanip::drivers::stm32f4 {

struct EncoderConfig {
  std::uint8_t counter_bits = 16;  // 16 (TIM3/TIM4) or 32 (TIM2/TIM5)
  std::uint8_t filter = 3;         // ICxF: 0011 = f_CK_INT, N = 8 (RM0090 §18.4.7)
  bool invert_direction = false;   // CC1P: TI1 inverted
  bool index_capture = true;       // channel 3 captures CNT on the index pulse
  std::uint8_t index_filter = 3;
};

// Configures and starts the counter at 0.
DriverError configure_encoder(TimRegs& tim, const EncoderConfig& c);

inline std::uint32_t encoder_count(const TimRegs& tim) { return tim.CNT; }

// True once an index pulse was seen since the last call; `count_at_index` is the counter then.
inline bool take_index_capture(TimRegs& tim, std::uint32_t& count_at_index) {
  if ((tim.SR & tim::ccif(2)) == 0u) return false;
  count_at_index = tim.CCR[2];        // reading CCR3 clears CC3IF in hardware...
  tim.SR = ~tim::ccif(2);             // ...and rc_w0: writing 0 clears it too (1s leave the rest)
  return true;
}

}  // namespace comanip::drivers::stm32f4
