#pragma once
// Saturating two's-complement fixed point, Q(31-F).F in an int32_t.
//
// Why: the FPU-less Cortex-M3 build runs the per-joint path (β, G, C_τ, −Bq̇, limits) on this type.
// Why saturating: a wrapped torque flips sign; a saturated one is merely limited, and the torque
// limits downstream keep it safe. Why rounding (not truncation) in products: truncation biases every
// product by −½ LSB, which an integrator accumulates into drift; rounding makes the error zero-mean.
//
// The default format Q7.24 (Fixed<24>) spans ±128 with a resolution of 6.0e-8: joint torques (N·m,
// N), speeds (rad/s, m/s) and the discrete coefficients (α of G, K_i·T, K_p, B) all fit. Gains that
// do not (K_i in 1/s) are never stored: the law stores K_i·T, which is what the step uses.
#include <cstdint>
#include <limits>

namespace comanip::math {

template <int FracBits>
class Fixed {
  static_assert(FracBits > 0 && FracBits < 31, "Fixed: 1..30 fractional bits");

 public:
  using Raw = std::int32_t;
  static constexpr int kFracBits = FracBits;
  static constexpr float kLsb = 1.0f / static_cast<float>(std::int64_t{1} << FracBits);
  static constexpr float kMax = static_cast<float>(std::numeric_limits<Raw>::max()) * kLsb;

  constexpr Fixed() = default;

  static constexpr Fixed from_raw(Raw r) {
    Fixed f;
    f.raw_ = r;
    return f;
  }
  // Round to nearest; out-of-range and NaN saturate (NaN → 0 so no garbage reaches a motor).
  static constexpr Fixed from_float(float x) {
    if (!(x == x)) return from_raw(0);
    const float scaled = x * static_cast<float>(std::int64_t{1} << FracBits);
    if (scaled >= 2147483520.0f) return from_raw(std::numeric_limits<Raw>::max());
    if (scaled <= -2147483520.0f) return from_raw(std::numeric_limits<Raw>::min());
    return from_raw(static_cast<Raw>(scaled >= 0.0f ? scaled + 0.5f : scaled - 0.5f));
  }
  static constexpr Fixed max() { return from_raw(std::numeric_limits<Raw>::max()); }
  static constexpr Fixed lowest() { return from_raw(std::numeric_limits<Raw>::min()); }

  constexpr Raw raw() const { return raw_; }
  constexpr float to_float() const { return static_cast<float>(raw_) * kLsb; }

  friend constexpr Fixed operator+(Fixed a, Fixed b) {
    return from_raw(saturate(std::int64_t{a.raw_} + std::int64_t{b.raw_}));
  }
  friend constexpr Fixed operator-(Fixed a, Fixed b) {
    return from_raw(saturate(std::int64_t{a.raw_} - std::int64_t{b.raw_}));
  }
  friend constexpr Fixed operator-(Fixed a) { return from_raw(saturate(-std::int64_t{a.raw_})); }
  friend constexpr Fixed operator*(Fixed a, Fixed b) {
    const std::int64_t p = std::int64_t{a.raw_} * std::int64_t{b.raw_};
    return from_raw(saturate((p + (std::int64_t{1} << (FracBits - 1))) >> FracBits));
  }
  // Division by zero saturates toward the numerator's sign (callers guard the divisor anyway).
  friend constexpr Fixed operator/(Fixed a, Fixed b) {
    if (b.raw_ == 0) return a.raw_ >= 0 ? max() : lowest();
    // Round half away from zero, on magnitudes so the rule does not depend on the signs.
    const std::int64_t n = std::int64_t{a.raw_} * (std::int64_t{1} << FracBits);
    const std::int64_t d = b.raw_;
    const std::int64_t n_abs = n < 0 ? -n : n;
    const std::int64_t d_abs = d < 0 ? -d : d;
    const std::int64_t q_abs = (n_abs + d_abs / 2) / d_abs;
    const std::int64_t q = ((n < 0) != (d < 0)) ? -q_abs : q_abs;
    return from_raw(saturate(q));
  }
  constexpr Fixed& operator+=(Fixed b) { return *this = *this + b; }
  constexpr Fixed& operator-=(Fixed b) { return *this = *this - b; }
  constexpr Fixed& operator*=(Fixed b) { return *this = *this * b; }

  friend constexpr bool operator==(Fixed a, Fixed b) { return a.raw_ == b.raw_; }
  friend constexpr auto operator<=>(Fixed a, Fixed b) { return a.raw_ <=> b.raw_; }

 private:
  static constexpr Raw saturate(std::int64_t v) {
    if (v > std::numeric_limits<Raw>::max()) return std::numeric_limits<Raw>::max();
    if (v < std::numeric_limits<Raw>::min()) return std::numeric_limits<Raw>::min();
    return static_cast<Raw>(v);
  }

  Raw raw_ = 0;
};

// The format the per-joint path uses when it runs without an FPU.
using Q7_24 = Fixed<24>;

}  // namespace comanip::math
