#pragma once
// What the per-joint control path needs of its scalar type, so the same source serves float (the
// Cortex-M4F, the host) and fixed point (the FPU-less Cortex-M3). The conversions happen at the
// boundary of the per-joint path only; the arm model and the sensor pipelines stay in float.
#include <cmath>

#include "firmware/math/fixed_point.hpp"

namespace comanip::math {

template <class S>
struct ScalarOps;

template <>
struct ScalarOps<float> {
  static constexpr float from_float(float x) { return x; }
  static constexpr float to_float(float x) { return x; }
  static constexpr float lsb() { return 0.0f; }
};

template <int F>
struct ScalarOps<Fixed<F>> {
  static constexpr Fixed<F> from_float(float x) { return Fixed<F>::from_float(x); }
  static constexpr float to_float(Fixed<F> x) { return x.to_float(); }
  static constexpr float lsb() { return Fixed<F>::kLsb; }
};

template <class S>
constexpr S from_float(float x) {
  return ScalarOps<S>::from_float(x);
}
template <class S>
constexpr float to_float(S x) {
  return ScalarOps<S>::to_float(x);
}

template <class S>
constexpr S clamp(S x, S lo, S hi) {
  return x < lo ? lo : (hi < x ? hi : x);
}

// clamp(x, −bound, bound) for bound ≥ 0 (NaN passes); in float one comparison of |x| with the
// bound, the same result.
template <class S>
constexpr S clamp_abs(S x, S bound) {
  return clamp(x, -bound, bound);
}
inline float clamp_abs(float x, float bound) {
  if (bound < std::fabs(x)) return x < 0.0f ? -bound : bound;
  return x;
}

}  // namespace comanip::math
