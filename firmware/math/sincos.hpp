#pragma once
// sin and cos of one float angle with one shared argument reduction, inline (the control step's
// pose: docs/control-law.md "How the step evaluates it"). One reduction for the pair instead of
// the library's two (sinf + cosf), and the same bits on the host and the target up to FMA
// contraction; a float build that uses it links no sinf/cosf.
//
// Method (Cephes sinf/cosf): k = nearest integer to x·2/π, r = x − k·π/2 by a three-part
// Cody–Waite reduction (k·P1 and k·P2 exact for |k| < 2^15), so |r| ≤ π/4 (+ rounding); on
// [−π/4, π/4] sin r and cos r by Cephes' minimax polynomials of degree 7 and 8; the quadrant
// k mod 4 swaps and negates them (kSinCosQuadrant).
//
// Error bound (tests/unit/math/sincos_test.cpp, against double sin/cos on a grid of 2·10^6 points
// of [−100, 100] and on the joint ranges): |sin − sin_exact|, |cos − cos_exact| ≤ 2.5e-7 absolute for
// |x| ≤ 100 (≈ 2 ulp of 1; newlib's sinf is within 1 ulp). Beyond |x| ≈ 5·10^4 the reduction loses
// accuracy, beyond 2^22 it is meaningless; the step's angles are joint positions (|q| ≤ π in every
// range the parameters allow, plus the pitch tilt). NaN or ±Inf give NaN (as sinf/cosf do).
#include <cstdint>
#include <cmath>
#include <cstring>
#include <type_traits>

namespace comanip::math {

struct SinCos {
  float s, c;
};

// sin(r + kπ/2) = a sin r + b cos r and cos(r + kπ/2) = a cos r − b sin r with
// {a, b} = {cos kπ/2, sin kπ/2} for k mod 4 = 0..3: each result is one exact product plus an exact
// zero (a zero result is +0, where sin(−0) is −0).
inline constexpr float kSinCosQuadrant[4][2] = {{1.0f, 0.0f}, {0.0f, 1.0f}, {-1.0f, 0.0f}, {0.0f, -1.0f}};

// The reduction's and the polynomials' constants.
struct SinCosConstants {
  float two_over_pi, shift, p1, p2, p3;
  float s3, s2, s1;  // sin r = r + r z ((s3 z + s2) z + s1)
  float c3, c2, c1;  // cos r = 1 − z/2 + z² ((c3 z + c2) z + c1)
};
inline constexpr SinCosConstants kSinCosConstants = {
    0.636619772367581343076f, 12582912.0f, 1.5703125f, 4.837512969970703125e-4f, 7.54978995489188216e-8f,
    -1.9515295891e-4f, 8.3321608736e-3f, -1.6666654611e-1f,
    2.443315711809948e-5f, -1.388731625493765e-3f, 4.166664568298827e-2f};

inline SinCos sincos(float x) {
  constexpr SinCosConstants kc = kSinCosConstants;
  constexpr float kTwoOverPi = kc.two_over_pi;
  // π/2 = P1 + P2 + P3; P1 and P2 have few significant bits, so k·P1 and k·P2 are exact.
  constexpr float kP1 = kc.p1;
  constexpr float kP2 = kc.p2;
  constexpr float kP3 = kc.p3;
  // Round to nearest through the float format: adding 1.5·2^23 leaves the integer in the low
  // mantissa bits (valid for |x·2/π| < 2^22).
  constexpr float kShift = kc.shift;
  const float shifted = x * kTwoOverPi + kShift;
  std::uint32_t bits;
  std::memcpy(&bits, &shifted, sizeof bits);
  const float k = shifted - kShift;
  float r = x - k * kP1;
  r = r - k * kP2;
  r = r - k * kP3;
  const float z = r * r;
  const float sin_r = r + r * z * ((kc.s3 * z + kc.s2) * z + kc.s1);
  const float cos_r = 1.0f - 0.5f * z + z * z * ((kc.c3 * z + kc.c2) * z + kc.c1);
  // Quadrant: sin(r + kπ/2), cos(r + kπ/2) for k mod 4 = 0, 1, 2, 3.
  const float* q = kSinCosQuadrant[bits & 3u];
  return {q[0] * sin_r + q[1] * cos_r, q[0] * cos_r - q[1] * sin_r};
}

// sin and cos in the scalar of the code that asks: sincos() in float (the board's code, which
// then links no sinf/cosf and their ≈4 KB of argument reduction), the library's in double (the
// host's references and tools).
template <class S>
struct SinCosOf {
  S s, c;
};
template <class S>
inline SinCosOf<S> sincos_of(S x) {
  if constexpr (std::is_same_v<S, float>) {
    const SinCos t = sincos(x);
    return {t.s, t.c};
  } else {
    return {std::sin(x), std::cos(x)};
  }
}

}  // namespace comanip::math
