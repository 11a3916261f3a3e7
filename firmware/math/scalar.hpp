#pragma once
// What the per-joint control path needs of its scalar type, so the same source serves float (the
// Cortex-M4F, the host) and fixed point (the FPU-less Cortex-M3). The conversions happen at the
// boundary of the per-joint path only; the arm model and the sensor pipelines stay in float.
#include <cmath>
#include <cstdint>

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

// clamp(x, −bound, bound) for bound ≥ 0, the same result (NaN passes) with one comparison in
// float (|x| > bound is the rare case).
template <class S>
constexpr S clamp_abs(S x, S bound) {
  return clamp(x, -bound, bound);
}
inline float clamp_abs(float x, float bound) {
  if (bound < std::fabs(x)) return x < 0.0f ? -bound : bound;
  return x;
}

// The values as they are, but hidden from the optimiser: on the Cortex-M4F an empty asm that may
// change them (no instruction), elsewhere nothing. What is computed from them afterwards is computed
// again rather than kept from before (the control step re-forms the pose's axis after its sensor
// blocks this way, so that fewer values stay live across them: ComanipLaw::step).
[[gnu::always_inline]] inline void opaque(float& x) {
#if defined(__arm__) && defined(__ARM_FP) && (__ARM_FP & 4)
  __asm__("" : "+t"(x));
#else
  (void)x;
#endif
}
// The same for a word in a core register (the law tests a flag again after an assembly block this
// way: ComanipLaw::joint_commands).
[[gnu::always_inline]] inline void opaque(std::uint32_t& x) {
#if defined(__arm__)
  __asm__("" : "+r"(x));
#else
  (void)x;
#endif
}
template <class... T>
[[gnu::always_inline]] inline void opaque(float& x, T&... rest) {
  opaque(x);
  (opaque(rest), ...);
}

}  // namespace comanip::math
