// The simulator's signal helpers against closed forms: the noise generator's moments, the band
// RMS of sinusoids (A/√2), and the settling time of an exponential.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sim_host/plant/gaussian_noise.hpp"
#include "sim_host/runner/band_rms.hpp"

namespace {

using namespace comanip::sim;

// N(0, 1) over 10⁶ draws: the mean's standard error is 10⁻³ and the variance's √2 × 10⁻³; five of
// those. Same seed, same sequence.
TEST(GaussianNoise, MomentsAndReproducibility) {
  GaussianNoise g(42), h(42);
  constexpr int n = 1000000;
  double sum = 0.0, sq = 0.0, fourth = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = g.standard();
    ASSERT_EQ(x, h.standard());
    sum += x;
    sq += x * x;
    fourth += x * x * x * x;
  }
  const double mean = sum / n, var = sq / n - mean * mean;
  EXPECT_LT(std::fabs(mean), 5e-3);
  EXPECT_LT(std::fabs(var - 1.0), 5 * std::sqrt(2.0) * 1e-3);
  EXPECT_NEAR(fourth / n, 3.0, 0.05);  // a Gaussian's kurtosis; √(96/n) ≈ 0.01 standard error
  GaussianNoise other(43);
  EXPECT_NE(GaussianNoise(42).standard(), other.standard());
}

std::vector<double> tone(double amplitude, double f_Hz, double rate_Hz, double seconds, double phase = 0.3) {
  std::vector<double> x;
  for (int i = 0; i < static_cast<int>(seconds * rate_Hz); ++i)
    x.push_back(amplitude * std::sin(2.0 * 3.14159265358979 * f_Hz * i / rate_Hz + phase));
  return x;
}

TEST(BandRms, SinusoidsInAndOutOfTheBand) {
  const double rate = 1000.0;
  auto x = tone(0.3, 10.0, rate, 5.0);
  EXPECT_NEAR(band_rms(x, rate, 8.0, 12.0), 0.3 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(band_rms(x, rate, 20.0, 40.0), 0.0, 1e-9);
  // Two tones and an offset: only the in-band one counts, the mean never.
  const auto y = tone(0.5, 3.0, rate, 5.0);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] += y[i] + 7.0;
  EXPECT_NEAR(band_rms(x, rate, 8.0, 12.0), 0.3 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(band_rms(x, rate, 1.0, 12.0), std::sqrt(0.3 * 0.3 + 0.5 * 0.5) / std::sqrt(2.0), 1e-9);
}

}  // namespace
