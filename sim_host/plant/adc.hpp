#pragma once
// An ADC's conversion as the plant models it: the input in counts (volts over volts per count,
// offset included) rounded to the nearest count, halves away from zero, and clipped to the
// converter's range [0, full scale].
#include <cstdint>

namespace comanip::sim {

// Equal to std::clamp(std::round(x), 0, full_scale), and what it was written as; std::round is an
// out-of-line libm call on baseline x86-64 (no SSE4.1 roundsd), 18 of them per control period.
// For 0 < x < full scale the integer part i is exact and so is x − i, so rounding up exactly when
// x − i ≥ ½ is std::round's halves-away-from-zero. NaN maps to 0 (the comparisons fail), as the
// clamped cast did in practice.
inline std::uint16_t adc_counts(double x, int full_scale) {
  const auto top = static_cast<double>(full_scale);
  if (!(x > 0.0)) return 0;
  if (x >= top) return static_cast<std::uint16_t>(full_scale);
  const auto i = static_cast<std::int32_t>(x);
  // Added as 0 or 1, not branched on: with sensor noise the fraction is a coin toss, and a
  // mispredicted branch per conversion cost more than the rest of it.
  return static_cast<std::uint16_t>(i + static_cast<std::int32_t>(x - static_cast<double>(i) >= 0.5));
}

}  // namespace comanip::sim
