// The plant's Gaussian noise source (sim_host/plant/gaussian_noise.hpp: xoshiro256++ and a
// 256-layer ziggurat) is standard normal: its histogram against Φ (χ²), the Kolmogorov–Smirnov
// distance, the tails on both sides of the ziggurat's base layer edge r = 3.654 (beyond it the
// draws come from a different branch), symmetry, no correlation between consecutive draws, and
// the same sequence for the same seed. Every figure is drawn from a fixed seed, so each test is
// one deterministic sample: the bounds are five standard errors (or the 1e-6 quantile), which a
// correct generator passes with room and a wrong layer table or wedge test does not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sim_host/plant/gaussian_noise.hpp"

namespace {

using comanip::sim::GaussianNoise;

double phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// 4·10⁶ draws into 0.05-wide bins over [−5, 5] plus the two tails (202 bins, 201 degrees of
// freedom: χ² has mean 201 and standard deviation 20; its 1e-6 quantile is about 310).
TEST(GaussianNoiseDistribution, HistogramMatchesTheNormalCdf) {
  GaussianNoise g(7);
  constexpr int n = 4000000, inner = 200;
  constexpr double lo = -5.0, width = 0.05;
  std::vector<long> count(inner + 2, 0);
  for (int i = 0; i < n; ++i) {
    const double x = g.standard();
    std::size_t bin;
    if (x < lo) {
      bin = 0;
    } else if (x >= -lo) {
      bin = inner + 1;
    } else {
      bin = 1 + std::min<std::size_t>(inner - 1, static_cast<std::size_t>((x - lo) / width));
    }
    ++count[bin];
  }
  double chi2 = 0.0;
  for (std::size_t b = 0; b < count.size(); ++b) {
    double p;
    if (b == 0) {
      p = phi(lo);
    } else if (b == inner + 1) {
      p = 1.0 - phi(-lo);
    } else {
      const double a = lo + width * static_cast<double>(b - 1);
      p = phi(a + width) - phi(a);
    }
    const double expected = n * p;
    const double d = static_cast<double>(count[b]) - expected;
    chi2 += d * d / expected;
  }
  EXPECT_LT(chi2, 310.0);
  EXPECT_GT(chi2, 110.0);  // far too good a fit would mean the draws are not random
}

// Kolmogorov–Smirnov on 2·10⁵ sorted draws: √n D below 1.95 (the 0.1 % level of Kolmogorov's
// distribution).
TEST(GaussianNoiseDistribution, KolmogorovSmirnovDistance) {
  GaussianNoise g(11);
  constexpr int n = 200000;
  std::vector<double> x(n);
  for (double& v : x) v = g.standard();
  std::sort(x.begin(), x.end());
  double d = 0.0;
  for (int i = 0; i < n; ++i) {
    const double F = phi(x[static_cast<std::size_t>(i)]);
    d = std::max({d, F - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - F});
  }
  EXPECT_LT(std::sqrt(static_cast<double>(n)) * d, 1.95);
}

// The tail, which the ziggurat samples by a separate method beyond r = 3.6541528853610088, and
// the upper part of the base layer just inside r: frequencies against 2(1 − Φ), within five
// standard errors (binomial, √(n p)); both signs equally; some draws well beyond r.
TEST(GaussianNoiseDistribution, TailsBeyondTheBaseLayer) {
  GaussianNoise g(3);
  constexpr int n = 10000000;
  constexpr double r = 3.6541528853610088;
  long beyond_r = 0, beyond_45 = 0, band = 0, positive = 0, beyond_r_positive = 0;
  double largest = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = g.standard();
    const double a = std::fabs(x);
    if (x > 0.0) ++positive;
    if (a > r) {
      ++beyond_r;
      if (x > 0.0) ++beyond_r_positive;
    }
    if (a > 4.5) ++beyond_45;
    if (a > 3.0 && a <= r) ++band;
    largest = std::max(largest, a);
  }
  const auto check = [](long observed, double p, const char* what) {
    const double expected = n * p;
    EXPECT_LT(std::fabs(static_cast<double>(observed) - expected), 5.0 * std::sqrt(expected) + 1.0)
        << what << ": " << observed << " against " << expected;
  };
  check(beyond_r, 2.0 * (1.0 - phi(r)), "|x| > r");
  check(beyond_45, 2.0 * (1.0 - phi(4.5)), "|x| > 4.5");
  check(band, 2.0 * (phi(r) - phi(3.0)), "3 < |x| <= r");
  check(positive, 0.5, "x > 0");
  EXPECT_LT(std::fabs(static_cast<double>(beyond_r_positive) - 0.5 * static_cast<double>(beyond_r)),
            5.0 * 0.5 * std::sqrt(static_cast<double>(beyond_r)));
  EXPECT_GT(largest, 4.8);  // P(no |x| > 4.8 in 10⁷) ≈ e^{−16}
}

// Consecutive draws are uncorrelated, and so are their squares (a layer chosen from the same bits
// as the abscissa would show in the squares): each correlation within 5/√n of zero.
TEST(GaussianNoiseDistribution, ConsecutiveDrawsUncorrelated) {
  GaussianNoise g(5);
  constexpr int n = 2000000;
  double prev = g.standard();
  double sxy = 0.0, sq = 0.0, s2xy = 0.0, s2 = 0.0, s4 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = g.standard();
    sxy += prev * x;
    sq += x * x;
    s2xy += (prev * prev - 1.0) * (x * x - 1.0);
    s2 += x * x - 1.0;
    s4 += (x * x - 1.0) * (x * x - 1.0);
    prev = x;
  }
  const double rho = sxy / sq;
  const double rho2 = (s2xy / n - (s2 / n) * (s2 / n)) / (s4 / n);
  EXPECT_LT(std::fabs(rho), 5.0 / std::sqrt(static_cast<double>(n)));
  EXPECT_LT(std::fabs(rho2), 5.0 / std::sqrt(static_cast<double>(n)));
}

// Same seed, same sequence bit for bit (the simulator's promise); neighbouring seeds, and seed 0,
// give different ones; σ scales; a batch is the same draws.
TEST(GaussianNoiseDistribution, SeededAndDeterministic) {
  GaussianNoise a(123), b(123), c(124), z(0);
  bool differs = false, zero_differs = false;
  for (int i = 0; i < 100000; ++i) {
    const double x = a.standard();
    ASSERT_EQ(x, b.standard());
    const double y = c.standard(), w = z.standard();
    differs = differs || x != y;
    zero_differs = zero_differs || w != x;
    ASSERT_TRUE(std::isfinite(x));
  }
  EXPECT_TRUE(differs);
  EXPECT_TRUE(zero_differs);
  GaussianNoise s1(9), s2(9);
  EXPECT_EQ(s1(0.25), 0.25 * s2.standard());
  // fill() is that many calls, in order, and leaves the generator where they would.
  double batch[7];
  s1.fill(batch, 7, 0.5);
  for (const double v : batch) EXPECT_EQ(v, s2(0.5));
  EXPECT_EQ(s1.standard(), s2.standard());
}

}  // namespace
