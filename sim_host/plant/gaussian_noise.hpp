#pragma once
// Seeded Gaussian noise for the plant's sensors: the 64-bit Mersenne Twister (std::mt19937_64,
// bit-for-bit the same on every platform) and the Marsaglia polar method, keeping the second
// value of each pair. Written out rather than std::normal_distribution because libstdc++'s
// generate_canonical takes a long-double logarithm on every draw, which made the noise of the
// two F/T sensors a quarter of the plant's cost; and because the standard leaves the
// distribution's algorithm to the library, so its sequence may differ between libraries, while
// the simulator promises the same output for the same seed.
#include <cmath>
#include <cstdint>
#include <random>

namespace comanip::sim {

class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) : engine_(seed) {}

  // A standard normal draw.
  double standard() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double k = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * k;
    has_spare_ = true;
    return u * k;
  }
  double operator()(double sigma) { return sigma * standard(); }

 private:
  // Uniform on [0, 1) from the top 53 bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace comanip::sim
