// G(s) = ω_c/(s + ω_c) discretised step-invariantly (control/low_pass.hpp), against the analytic
// continuous responses.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "firmware/control/low_pass.hpp"
#include "firmware/math/fixed_point.hpp"

using comanip::control::LowPass;
using comanip::control::low_pass_alpha;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr float kT = 1e-4f;  // 10 kHz
}  // namespace

// Step response: y[k] = 1 − exp(−ω_c (k+1) T), the continuous step response sampled exactly.
TEST(LowPass, StepResponseSamplesTheContinuousOne) {
  const float fc = 5.0f;
  const float alpha = low_pass_alpha(fc, kT);
  LowPass<float> g;
  for (int k = 0; k < 5000; ++k) {
    const float y = g.step(1.0f, alpha);
    const double expected = 1.0 - std::exp(-2.0 * kPi * 5.0 * (k + 1) * 1e-4);
    ASSERT_NEAR(static_cast<double>(y), expected, 2e-5) << "k = " << k;
  }
}

// Unit DC gain, up to the rounding dead band of y += α(u − y): the increment is lost once
// α|u − y| < ½ ulp(u), i.e. y settles within ulp(u)/(2α) of u (38 µN·m at u = 2.5, f_c = 5 Hz,
// 10 kHz: far below the 1 mN·m a sensor count resolves). It must settle there, not drift.
TEST(LowPass, UnitDcGainUpToTheRoundingDeadBand) {
  const float alpha = low_pass_alpha(5.0f, kT);
  LowPass<float> g;
  float y = 0.0f;
  for (int k = 0; k < 200000; ++k) y = g.step(-2.5f, alpha);
  const float ulp = std::nextafter(2.5f, 3.0f) - 2.5f;
  EXPECT_LE(std::fabs(y + 2.5f), ulp / (2.0f * alpha) + ulp);
  for (int k = 0; k < 100000; ++k) EXPECT_EQ(g.step(-2.5f, alpha), y);
}

// Frequency response: the steady-state amplitude and phase of a sinusoid through the filter,
// measured by projection over whole periods, against |G(jω)| = 1/√(1 + (f/f_c)²) and
// arg G = −atan(f/f_c). The discretisation error at f ≪ f_s is below 0.1 %.
TEST(LowPass, FrequencyResponseMatchesTheContinuousFilter) {
  const float fc = 5.0f;
  const float alpha = low_pass_alpha(fc, kT);
  for (const double f : {1.0, 5.0, 10.0, 12.0, 50.0}) {
    LowPass<float> g;
    const int per_period = static_cast<int>(std::lround(1.0 / (f * 1e-4)));
    const int settle = 20000;
    const int periods = 10;
    std::complex<double> acc{0.0, 0.0};
    for (int k = 0; k < settle + periods * per_period; ++k) {
      const double t = k * 1e-4;
      const float y = g.step(static_cast<float>(std::sin(2.0 * kPi * f * t)), alpha);
      if (k >= settle) acc += static_cast<double>(y) * std::exp(std::complex<double>(0.0, -2.0 * kPi * f * t));
    }
    // y = A sin(ωt + φ) projects to (A/2)·(−j)·e^{jφ} per sample on average.
    const std::complex<double> phasor = acc / static_cast<double>(periods * per_period) * std::complex<double>(0.0, 2.0);
    const double gain = std::abs(phasor);
    const double phase = std::arg(phasor);
    const double r = f / 5.0;
    EXPECT_NEAR(gain, 1.0 / std::sqrt(1.0 + r * r), 2e-3) << f << " Hz";
    // The advanced form leads the continuous filter by half a period's worth of phase, ωT/2.
    EXPECT_NEAR(phase, -std::atan(r) + kPi * f * 1e-4, 2e-3) << f << " Hz";
  }
}

// Tremor: at 10 Hz a 5 Hz cutoff passes 1/√5 of the amplitude.
TEST(LowPass, AttenuatesTremorBand) {
  const float alpha = low_pass_alpha(2.0f, kT);
  LowPass<float> g;
  float peak = 0.0f;
  for (int k = 0; k < 40000; ++k) {
    const float y = g.step(static_cast<float>(std::sin(2.0 * kPi * 10.0 * k * 1e-4)), alpha);
    if (k > 20000) peak = std::fmax(peak, std::fabs(y));
  }
  EXPECT_NEAR(peak, 1.0f / std::sqrt(1.0f + 25.0f), 2e-3f);
}

// Fixed point: the update y += α(u − y) with rounded products stops within ½/α LSB of u (the
// increment rounds to zero there), so its DC error is bounded by that and never drifts.
TEST(LowPass, FixedPointDcErrorIsBounded) {
  using comanip::math::Q7_24;
  const float a = low_pass_alpha(5.0f, kT);
  const Q7_24 alpha = Q7_24::from_float(a);
  LowPass<Q7_24> g;
  const Q7_24 u = Q7_24::from_float(1.2345f);
  Q7_24 y{};
  for (int k = 0; k < 100000; ++k) y = g.step(u, alpha);
  const float bound = 0.5f / alpha.to_float() * Q7_24::kLsb + Q7_24::kLsb;
  EXPECT_LE(std::fabs(y.to_float() - u.to_float()), bound);
  EXPECT_LT(bound, 2e-5f);  // the bound itself: ~10 µN·m at 5 Hz and 10 kHz
}
