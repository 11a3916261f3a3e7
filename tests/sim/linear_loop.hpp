#pragma once
// The insertion joint's closed loop, linearised and written as transfer functions at s = jω, from
// docs/control-law.md's equations — not from the simulator's or the law's classes — for the loop
// tests of `comanip-sim freqresp` (docs/feel.md). x is the insertion's small motion about the
// pushed pose (m, deeper > 0), x_i the hand's intended one.
//
//   organ           τ_e = Z_o x,             Z_o = k + λ s            (Kelvin–Voigt, in contact)
//   hand            τ_s = Z_h (x_i − x) − m_h s² x                    (sensor 2 is between hand and handle)
//   drive + arm     M s² x = τ_m − b s x + τ_s − τ_e                  (M: instrument + N² J_r)
//   motor           τ_m = N k_t i,  (R + L s) i = V − k_t N s x
//   law (step 4–7)  τ_d = β G τ_s,  ε = τ_d − τ_e,  τ_c = τ_d + C ε,  τ = −B q̇_est + τ_c,
//                   V_cmd = R τ / (N k_t) + k_t N q̇_est,  V = H_d V_cmd
// with the law's discretisations at z = e^{sT} (docs/control-law.md §Discretisations):
//   G(z) = α / (1 − (1 − α) z⁻¹), α = 1 − e^{−ω_c T}          step-invariant low-pass
//   C(z) = K_p + K_i T / (1 − z⁻¹)                             rectangle rule on the current sample
//   q̇_est = F_v(z) (1 − z⁻¹)/T x, F_v the same low-pass at velocity_cutoff_Hz
//   H_d = z⁻¹ (1 − e^{−sT})/(sT)                               the duty applied from the next period, held
// Eliminating τ_m and i: τ_m = P τ + E s x with P = R H_d/(R + L s), E = (N k_t)² (H_d V − 1)/(R + L s),
// V = q̇_est/(s x). Then with Q = 1 + P (1 + C) β G and A = M s² + (b − E + P B V) s + (1 + P C) Z_o,
//   A x = Q τ_s,  so  τ_e / τ_s = Z_o Q / A,
// the hand's impedance Z_h and mass cancelling out of the ratio (they set how large τ_s is, not
// how τ_e follows it). At s → 0, C → ∞ and τ_e/τ_s → β (eq. 7).
#include <cmath>
#include <complex>

namespace comanip::test {

struct InsertionLoop {
  // Plant.
  double mass_kg;               // instrument (the bodies the insertion moves) + N² J_r
  double viscous_Ns_per_m;      // joint friction b
  double resistance_ohm, inductance_H, torque_constant_NmA, gear_rad_per_m;
  double organ_stiffness_N_per_m, organ_damping_Ns_per_m;
  // Law.
  double beta, kp, ki_per_s, damping_Ns_per_m, cutoff_Hz, velocity_cutoff_Hz, period_s;
};

// τ_e / τ_s at f (Hz).
inline std::complex<double> organ_over_surgeon(const InsertionLoop& p, double f_Hz) {
  using C = std::complex<double>;
  constexpr double kTwoPi = 6.28318530717958647692;
  const double T = p.period_s;
  const C s(0.0, kTwoPi * f_Hz);
  const C z_inv = std::exp(-s * T);
  const auto low_pass = [&](double fc) {
    const double a = 1.0 - std::exp(-kTwoPi * fc * T);
    return a / (1.0 - (1.0 - a) * z_inv);
  };
  const C G = low_pass(p.cutoff_Hz);
  const C Cpi = p.kp + p.ki_per_s * T / (1.0 - z_inv);
  const C V = low_pass(p.velocity_cutoff_Hz) * (1.0 - z_inv) / (T * s);
  const C Hd = z_inv * (1.0 - z_inv) / (s * T);
  const double Nk = p.gear_rad_per_m * p.torque_constant_NmA;
  const C RL = p.resistance_ohm + p.inductance_H * s;
  const C P = p.resistance_ohm * Hd / RL;
  const C E = Nk * Nk * (Hd * V - 1.0) / RL;
  const C Zo = p.organ_stiffness_N_per_m + p.organ_damping_Ns_per_m * s;
  const C Q = 1.0 + P * (1.0 + Cpi) * p.beta * G;
  const C A = p.mass_kg * s * s + (p.viscous_Ns_per_m - E + P * p.damping_Ns_per_m * V) * s + (1.0 + P * Cpi) * Zo;
  return Zo * Q / A;
}

}  // namespace comanip::test
