#pragma once
// G(s) = ω_c / (s + ω_c): the per-joint low-pass of τ_d = β G(s) τ_s (docs/control-law.md step 4), unit DC
// gain, also the tremor filter (8–12 Hz).
//
// Discretisation: step-invariant (zero-order hold) with the current sample, i.e.
//   y[k] = y[k−1] + α (u[k] − y[k−1]),   α = 1 − exp(−ω_c T).
// Its step response y[k] = 1 − (1 − α)^(k+1) = 1 − exp(−ω_c (k+1) T) samples the continuous one
// exactly (advanced by one period: no added delay), its pole is the exact image exp(−ω_c T), and
// the update form keeps the DC gain 1 up to a rounding dead band: y stops where α|u − y| is below
// half a unit of the last place, within ulp/(2α) of u. In Q7.24 that is ~10 µN·m, in float ~40 µN·m
// at |u| = 2.5 (f_c = 5 Hz, 10 kHz), against the ~1 mN·m a sensor count resolves. It never drifts.
#include <cmath>

namespace comanip::control {

inline float low_pass_alpha(float cutoff_Hz, float period_s) {
  constexpr float kTwoPi = 6.28318530717958647692f;
  return 1.0f - std::exp(-kTwoPi * cutoff_Hz * period_s);
}

template <class S>
class LowPass {
 public:
  void reset(S value) { y_ = value; }
  S step(S u, S alpha) {
    y_ = y_ + alpha * (u - y_);
    return y_;
  }
  S value() const { return y_; }

 private:
  S y_{};
};

}  // namespace comanip::control
