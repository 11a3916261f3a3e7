// The sampled-data model (admittance.hpp): the loop at period T with zero-order hold, one period
// of delay, the q̇ estimate's low-pass and the motors' back-EMF cancelled through it. Checked
// against its continuous limit, against closed forms, and for the sign of the inertia that the
// lagged back-EMF compensation adds.
#include <gtest/gtest.h>

#include "tests/unit/passivity/passivity_test_support.hpp"

using namespace passivity_test;

namespace {

SampledLoop<1, double> loop(double T, double fv, double be, int delay = 1) {
  SampledLoop<1, double> sd;
  sd.period_s = T;
  sd.delay_periods = delay;
  sd.velocity_alpha = 1.0 - std::exp(-2.0 * kPi * fv * T);
  sd.electrical_damping(0) = be;
  return sd;
}

double sinc(double x) { return x == 0.0 ? 1.0 : std::sin(x) / x; }

}  // namespace

// T → 0 (and a fast velocity filter): H, D_v → 1, G_d → G, C_d → C_τ, and the electrical damping
// is cancelled exactly, so the sampled margin tends to the continuous one at fixed ω.
TEST(PassivitySampled, TendsToTheContinuousModelAsThePeriodVanishes) {
  const Scalar s{0.08, 2.0, 0.5, 5.0, 1.0, 4.0 * kPi};
  const LoopGains<1, double> g = s.gains();
  const Normaliser<1, double> norm(g.damping);
  const SampledLoop<1, double> sd = loop(1e-7, 1e5, 1.0);
  for (const double w : {0.1, 1.0, 10.0, 100.0}) {
    for (const Port p : {Port::kSurgeon, Port::kOrgan}) {
      const double c = continuous_margin(p, g, norm, s.inertia(), w);
      EXPECT_NEAR(sampled_margin(p, g, sd, norm, s.inertia(), w), c, 1e-3 * (1.0 + std::fabs(c))) << "omega = " << w;
    }
  }
}

// No force loop (K_p = K_i = 0, Y_e = W_d⁻¹): P/2 = Re W_d = b_e + (B − b_e) Re(H D_v), with
// |H| ≤ 1 (a delayed sinc) and |D_v| ≤ 1 (a difference and a low-pass). With B ≤ b_e this is
// ≥ b_e + (B − b_e) = B: the lagged q̇ cannot erode the damping, μ ≥ 1 up to Nyquist. With b_e = 0
// (an ideal torque source) μ = Re(H D_v), which turns negative where the lag passes 90°.
TEST(PassivitySampled, LaggedDampingAndBackEmf) {
  Scalar s{0.05, 0.5, 0.0, 0.0, 1.0, 10.0};
  const LoopGains<1, double> g = s.gains();
  const Normaliser<1, double> norm(g.damping);
  const double T = 1e-4;
  const SampledLoop<1, double> with_emf = loop(T, 150.0, 1.0);  // b_e = 1 ≥ B = 0.5
  const SampledLoop<1, double> torque_source = loop(T, 150.0, 0.0);
  const double alpha = with_emf.velocity_alpha;
  bool negative_somewhere = false;
  for (double w = 0.1; w <= kPi / T; w *= 1.3) {
    EXPECT_GE(sampled_margin(Port::kOrgan, g, with_emf, norm, s.inertia(), w), 1.0 - 1e-9) << "omega = " << w;
    // H D_v by hand: e^{−j1.5ωT} sinc(ωT/2) · α/(1 − (1−α)e^{−jωT}) · e^{−jωT/2} sinc(ωT/2).
    const Cx z_inv = std::exp(Cx(0.0, -w * T));
    const Cx hd = std::exp(Cx(0.0, -2.0 * w * T)) * sinc(w * T / 2.0) * sinc(w * T / 2.0) * alpha /
                  (1.0 - (1.0 - alpha) * z_inv);
    const double mu = sampled_margin(Port::kOrgan, g, torque_source, norm, s.inertia(), w);
    EXPECT_NEAR(mu, hd.real(), 1e-9) << "omega = " << w;
    negative_somewhere = negative_somewhere || mu < 0.0;
  }
  EXPECT_TRUE(negative_somewhere);
}

// The inertia the lag adds. With H D_v ≈ e^{−jωτ}, τ = ((1−α)/α + ½ + d + ½) T (the filter's
// delay, the difference's half period, the computation delay, the hold's half period), at low ω
//   W_d = jωM + b_e + H D_v (B − b_e)  ⇒  Im W_d ≈ ω [M + (b_e − B) τ]:
// the back-EMF cancelled through the lagged estimate adds +b_e τ (a positive inertia: the
// residue b_e(q̇_est − q̇) ≈ −b_e τ q̈ opposes the acceleration), the damping injected through it
// adds −B τ (a negative inertia). Reference revolute joint: b_e = (100 · 0.02)²/4 = 1, τ ≈ 1.21 ms.
TEST(PassivitySampled, LaggedBackEmfCompensationIsAPositiveInertia) {
  const double T = 1e-4, M = 0.05, w = 0.5;
  const SampledLoop<1, double> sd = loop(T, 150.0, 1.0);
  const double a = sd.velocity_alpha;
  const double tau = ((1.0 - a) / a + 0.5 + 1.0 + 0.5) * T;
  EXPECT_NEAR(tau, 1.2128e-3, 1e-6);
  const RealMatrix<1, double> Mm = RealMatrix<1, double>::Constant(M);
  for (const double B : {0.0, 0.5, 1.0, 2.0}) {
    const RealMatrix<1, double> Bm = RealMatrix<1, double>::Constant(B);
    const double m_eff = sampled_w<1, double>(Mm, Bm, sd, w)(0, 0).imag() / w;
    EXPECT_NEAR(m_eff, M + (1.0 - B) * tau, 1e-6) << "B = " << B;
  }
}

// Delay against K_p, closed form. With b_e = B (so W_d = jωM + B exactly) and K_i = 0,
// H = e^{−j1.5ωT} sinc(ωT/2):
//   μ_e(ω) = 1 + K_p sinc(ωT/2) [cos(1.5ωT) − (ωM/B) sin(1.5ωT)],
// positive at low ω and negative from about ω ≈ √((1+K_p)B / (1.5 K_p M T)) = 115.5 rad/s
// (M = 1, B = 1, K_p = 1, T = 1e-4): the delayed force feedback generates energy, however passive
// the continuous loop (μ_e = 1 + K_p = 2 here).
TEST(PassivitySampled, DelayedProportionalGainErodesTheOrganPort) {
  const Scalar s{1.0, 1.0, 1.0, 0.0, 0.5, 10.0};
  const double T = 1e-4;
  const SampledLoop<1, double> sd = loop(T, 150.0, 1.0);
  const LoopGains<1, double> g = s.gains();
  const Normaliser<1, double> norm(g.damping);
  auto closed = [&](double w) {
    return 1.0 + sinc(w * T / 2.0) * (std::cos(1.5 * w * T) - w * std::sin(1.5 * w * T));
  };
  for (double w = 0.1; w < kPi / T; w *= 1.5)
    EXPECT_NEAR(sampled_margin(Port::kOrgan, g, sd, norm, s.inertia(), w), closed(w), 1e-9 * (1.0 + std::fabs(closed(w))));
  double lo = 10.0, hi = 1000.0;  // closed(lo) > 0 > closed(hi)
  for (int i = 0; i < 60; ++i) (closed(0.5 * (lo + hi)) < 0.0 ? hi : lo) = 0.5 * (lo + hi);
  EXPECT_NEAR(lo, std::sqrt(2.0 / (1.5 * T)), 3.0);
  CheckOptions<1, double> o = one_point_options<1>();
  o.sampled = true;
  o.refine_iterations = 40;
  const Report<1, double> r = check<1, double>(g, ConstantInertia<1>{s.inertia()}, o, &sd);
  EXPECT_TRUE(r.organ.passive);
  EXPECT_NEAR(r.organ.margin, 2.0, 1e-9);
  ASSERT_TRUE(r.sampled_organ.evaluated);
  EXPECT_LT(r.sampled_organ.margin, 0.0);
  EXPECT_NEAR(r.sampled_organ.passive_below_rad_s, lo, 3e-4 * lo);  // 10 halvings of a 10^(1/12) bracket
  EXPECT_NEAR(r.sampled_organ.nyquist_rad_s, kPi / T, 1e-9);
}
