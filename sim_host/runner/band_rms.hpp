#pragma once
// The RMS of a uniformly sampled signal's content in a frequency band, by its discrete Fourier
// transform (Parseval): mean removed, the bins whose frequency lies in [f_lo, f_hi] summed. Used
// for the tremor (8–12 Hz) in the summary and the loop tests; written out (a direct DFT of the
// band's bins, O(N × bins)) because only a handful of bins are wanted.
#include <cmath>
#include <vector>

namespace comanip::sim {

inline double band_rms(const std::vector<double>& x, double rate_Hz, double f_lo_Hz, double f_hi_Hz) {
  const std::size_t n = x.size();
  if (n < 4) return 0.0;
  double mean = 0.0;
  for (const double v : x) mean += v;
  mean /= static_cast<double>(n);
  const double df = rate_Hz / static_cast<double>(n);
  const auto k_lo = static_cast<std::size_t>(std::ceil(f_lo_Hz / df - 1e-9));
  const auto k_hi = static_cast<std::size_t>(std::floor(f_hi_Hz / df + 1e-9));
  constexpr double kTwoPi = 6.28318530717958647692;
  double power = 0.0;  // mean square of the band's content
  for (std::size_t k = std::max<std::size_t>(k_lo, 1); k <= k_hi && 2 * k < n; ++k) {
    double re = 0.0, im = 0.0;
    const double w = kTwoPi * static_cast<double>(k) / static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double v = x[i] - mean;
      re += v * std::cos(w * static_cast<double>(i));
      im -= v * std::sin(w * static_cast<double>(i));
    }
    // A one-sided bin k (0 < k < n/2) carries 2 |X_k|² / n² of the mean square.
    power += 2.0 * (re * re + im * im) / (static_cast<double>(n) * static_cast<double>(n));
  }
  return std::sqrt(power);
}

}  // namespace comanip::sim
