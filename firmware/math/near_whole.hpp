#pragma once
// Whether a ratio of rates is a whole number (ticks per step, steps per telemetry frame), without
// libm's roundf (a library call on the board, which has no rounding instruction).
#include <cmath>
#include <cstdint>

namespace comanip::math {

// |x − round(x)| ≤ tol for a finite x ≥ 0 and 0 ≤ tol < 0.5: from 2²³ on every float is whole;
// below, truncating x + 0.5 gives round(x) except where x + 0.5 rounds up across a whole number,
// i.e. for x within an ulp of a half, where x is half a unit from both candidates, so neither is
// within tol.
inline bool near_whole(float x, float tol) {
  if (x >= 8388608.0f) return true;  // 2²³
  const float w = static_cast<float>(static_cast<std::uint32_t>(x + 0.5f));
  return std::fabs(x - w) <= tol;
}

}  // namespace comanip::math
