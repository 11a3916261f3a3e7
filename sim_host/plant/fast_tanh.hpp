#pragma once
// tanh for the drives' Coulomb friction, inlined: the same function as std::tanh to within
// 4.5e-16 absolute (two units in the last place of 1; checked against std::tanh in
// tests/sim/rcm_plant_test.cpp), exactly ±1 beyond |x| = 20 and exactly odd. Why: the four
// friction terms per integration step called libm's tanh, which calls expm1: two out-of-line
// calls per joint and ~5 % of a simulated run; this is a dozen multiplications and one division,
// and the compiler can interleave the four joints. The friction model itself is unchanged
// (docs/simulation.md, "Speed").
//
// tanh|x| = (1 − t)/(1 + t) with t = e^{−2|x|}. The exponential by Cody & Waite's range reduction
// y = k ln 2 + r, |r| ≤ ½ ln 2, with ln 2 split in two so that k ln 2 is exact, and e^r by the
// rational form of Cephes' exp (Moshier, "Methods and Programs for Mathematical Functions", 1989):
// e^r = (Q(r²) + r P(r²)) / (Q(r²) − r P(r²)), relative error below 2.2e-16 on that range. Written
// as one fraction, (1 − t)/(1 + t) = (Q(1 − 2^k) − rP(1 + 2^k)) / (Q(1 + 2^k) − rP(1 − 2^k)): for
// k = 0 (|x| < ln 2 / 4) the numerator is −2 rP with no cancellation, so small arguments keep
// their relative accuracy too.
#include <bit>
#include <cmath>
#include <cstdint>

namespace comanip::sim {

inline double fast_tanh(double x) {
  const double ax = std::fabs(x);
  // Beyond 20, tanh is 1 to within 8.5e-18, below half an ulp of 1: the result rounds to ±1.
  // Clamping there also keeps 2^k a normal number. (A NaN passes through as NaN.)
  const double a = ax > 20.0 ? 20.0 : ax;
  const double y = -2.0 * a;
  // k = round(y / ln 2) with the 1.5 · 2⁵² shift: the sum's low mantissa bits are k.
  constexpr double kLog2e = 1.4426950408889634074, kShift = 0x1.8p52;
  const double shifted = y * kLog2e + kShift;
  const double kf = shifted - kShift;
  const auto k = static_cast<std::int64_t>(static_cast<std::int32_t>(std::bit_cast<std::uint64_t>(shifted) & 0xFFFFFFFFu));
  // ln 2 = C1 + C2, C1 with few enough bits that kf · C1 is exact for |k| < 2¹¹.
  const double r = (y - kf * 6.93145751953125e-1) - kf * 1.42860682030941723212e-6;
  const double r2 = r * r;
  const double rp = r * ((1.26177193074810590878e-4 * r2 + 3.02994407707441961300e-2) * r2 + 9.99999999999999999910e-1);
  const double q = ((3.00198505138664455042e-6 * r2 + 2.52448340349684104192e-3) * r2 + 2.27265548208155028766e-1) * r2 +
                   2.00000000000000000009e0;
  const double scale = std::bit_cast<double>(static_cast<std::uint64_t>(k + 1023) << 52);  // 2^k, k in [−58, 0]
  const double num = q * (1.0 - scale) - rp * (1.0 + scale);
  const double den = q * (1.0 + scale) - rp * (1.0 - scale);
  return std::copysign(num / den, x);
}

}  // namespace comanip::sim
