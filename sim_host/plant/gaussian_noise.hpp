#pragma once
// Seeded Gaussian noise for the plant's sensors: xoshiro256++ (Blackman & Vigna, "Scrambled
// linear pseudorandom number generators", 2021) seeded through splitmix64, and the ziggurat
// method (Marsaglia & Tsang, "The Ziggurat Method for Generating Random Variables", J. Stat.
// Softw. 5(8), 2000) with 256 layers. Both written out, with integer arithmetic and tables built
// once by the same code, so that the same seed gives the same sequence bit for bit (the
// simulator's promise); not std::normal_distribution, whose algorithm the standard leaves to the
// library. Why these: the sensors draw 12 values per control period, and the previous
// Mersenne Twister + polar method (a logarithm, a square root, a division and on average 2.5
// uniforms per pair) was a fifth of the plant's cost; a ziggurat draw is one 64-bit random
// number, a table look-up and a multiplication 98.8 % of the time (the rest: a wedge test with
// one exp, or the tail beyond r with two logs).
//
// One 64-bit draw gives the layer (8 low bits), the sign (bit 8) and a 53-bit uniform (the top
// bits): disjoint bits, so the layer and the abscissa are independent (the flaw of the original
// 32-bit RNOR, which reused the same bits for both; Leong, Zhang et al., J. Stat. Softw. 12(7),
// 2005).
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>

namespace comanip::sim {

class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (auto& w : s_) w = splitmix64(x);
  }

  // A standard normal draw.
  double standard() {
    State st = s_;
    const double x = draw(st, tables());
    s_ = st;
    return x;
  }
  // `count` draws times sigma into `out`: the same values, in the same order, as that many calls
  // of operator()(sigma), with the generator's state kept in registers across them (one draw at
  // a time it goes through memory, a store-to-load chain per draw).
  void fill(double* out, int count, double sigma) {
    State st = s_;
    const Tables& t = tables();
    for (int k = 0; k < count; ++k) out[k] = sigma * draw(st, t);
    s_ = st;
  }
  double operator()(double sigma) { return sigma * standard(); }

 private:
  static constexpr int kLayers = 256;
  // r (the base layer's right edge) and v (each layer's area) for 256 layers of
  // f(x) = exp(−x²/2), from Marsaglia & Tsang (2000), Table 1 / their RNOR code.
  static constexpr double kR = 3.6541528853610088;
  static constexpr double kV = 4.92867323399e-3;

  struct Tables {
    std::array<std::uint64_t, kLayers> k;  // accept when the 53-bit uniform is below: 2⁵³ x_{i+1}/x_i
    std::array<double, kLayers> w;         // x_i / 2⁵³: the 53-bit uniform → abscissa
    std::array<double, kLayers + 1> f;     // f(x_i)
  };
  // Layer i spans [0, x_i) with x_0 = v / f(r) (the base strip plus the tail's area), x_1 = r,
  // x_{i+1} = f⁻¹(v / x_i + f(x_i)), down to x_256 = 0.
  static Tables build() {
    Tables t{};
    std::array<double, kLayers + 1> x{};
    const double fr = std::exp(-0.5 * kR * kR);
    x[0] = kV / fr;
    x[1] = kR;
    for (int i = 1; i < kLayers - 1; ++i) {
      const auto u = static_cast<std::size_t>(i);
      x[u + 1] = std::sqrt(-2.0 * std::log(kV / x[u] + std::exp(-0.5 * x[u] * x[u])));
    }
    x[kLayers] = 0.0;
    for (std::size_t i = 0; i < kLayers; ++i) {
      t.k[i] = static_cast<std::uint64_t>(std::ldexp(x[i + 1] / x[i], 53));
      t.w[i] = std::ldexp(x[i], -53);
    }
    for (std::size_t i = 0; i <= kLayers; ++i) t.f[i] = std::exp(-0.5 * x[i] * x[i]);
    return t;
  }
  static const Tables& tables() {
    static const Tables t = build();
    return t;
  }

  using State = std::array<std::uint64_t, 4>;

  static double draw(State& st, const Tables& t) {
    for (;;) {
      const std::uint64_t r = next(st);
      const auto i = static_cast<std::size_t>(r & 0xFFu);
      // The sign: bit 8 moved to the double's sign bit, branch-free (a branch on a fair coin is
      // mispredicted half the time, which had doubled the cost of a draw).
      const std::uint64_t sign = (r & 0x100u) << 55;
      const bool negative = sign != 0u;
      const std::uint64_t u53 = r >> 11;
      // Through int64 (exact: u53 < 2⁵³): the unsigned conversion costs a branch on x86-64.
      const double x = static_cast<double>(static_cast<std::int64_t>(u53)) * t.w[i];  // uniform on [0, x_i)
      // Inside the rectangle that lies wholly under the curve: accept (the common case).
      if (u53 < t.k[i]) return std::bit_cast<double>(std::bit_cast<std::uint64_t>(x) | sign);
      if (i == 0) {
        // The base layer beyond r: the tail, by Marsaglia's method (1964): x = r + e1/r with
        // e1, e2 exponential, accepted when 2 e2 > (e1/r)².
        double e1, e2;
        do {
          e1 = -std::log(uniform_open(st)) / kR;
          e2 = -std::log(uniform_open(st));
        } while (2.0 * e2 <= e1 * e1);
        return negative ? -(kR + e1) : kR + e1;
      }
      // The wedge between the rectangle and the curve: y uniform in [f(x_i), f(x_{i+1})).
      const double y = t.f[i] + uniform(st) * (t.f[i + 1] - t.f[i]);
      if (y < std::exp(-0.5 * x * x)) return negative ? -x : x;
    }
  }

  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitmix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // xoshiro256++ 1.0.
  static std::uint64_t next(State& s) {
    const std::uint64_t result = rotl(s[0] + s[3], 23) + s[0];
    const std::uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
  }
  // Uniform on [0, 1) and on (0, 1) (for a logarithm), from the top 53 bits.
  static double uniform(State& s) { return static_cast<double>(static_cast<std::int64_t>(next(s) >> 11)) * 0x1.0p-53; }
  static double uniform_open(State& s) {
    return (static_cast<double>(static_cast<std::int64_t>(next(s) >> 11)) + 0.5) * 0x1.0p-53;
  }

  State s_{};
};

}  // namespace comanip::sim
