// The sweep's building block against closed forms, for one joint (n = 1): the normalised margin
// μ(ω) = Re Y(jω)/Re Y_r(jω), computed three ways — the congruence P = (W+Wᴴ) + EWᴴ + (EWᴴ)ᴴ of
// admittance.hpp, the transfer functions in complex arithmetic, and the hand-derived rational
// function of docs/passivity.md §3 — and the limits and the check's verdict against the hand values.
#include <gtest/gtest.h>

#include "tests/unit/passivity/passivity_test_support.hpp"

using namespace passivity_test;

namespace {
// A yaw-like joint of the reference set: M = 0.08 kg·m², B = 2, K_p = 0.5, K_i = 5, β = 1,
// f_c = 2 Hz.
const Scalar kYaw{0.08, 2.0, 0.5, 5.0, 1.0, 4.0 * kPi};
}  // namespace

TEST(PassivityScalar, SurgeonMarginMatchesTheClosedFormAtEveryFrequency) {
  const LoopGains<1, double> g = kYaw.gains();
  const Normaliser<1, double> norm(g.damping);
  for (double w = 1e-3; w < 1e6; w *= 1.7) {
    const double mu = continuous_margin(Port::kSurgeon, g, norm, kYaw.inertia(), w);
    EXPECT_NEAR(mu, kYaw.mu_u(w), 1e-9 * (1.0 + std::fabs(mu))) << "omega = " << w;
    EXPECT_NEAR(mu, kYaw.re_yu(w) / kYaw.re_yr(w), 1e-7 * (1.0 + std::fabs(mu))) << "omega = " << w;
  }
}

TEST(PassivityScalar, OrganMarginIsConstantAndMatchesTheClosedForm) {
  const LoopGains<1, double> g = kYaw.gains();
  const Normaliser<1, double> norm(g.damping);
  // μ_e = 1 + 0.5 − 5 · 0.08/2 = 1.3
  EXPECT_NEAR(kYaw.mu_e(), 1.3, 1e-12);
  for (double w = 1e-3; w < 1e6; w *= 1.7) {
    const double mu = continuous_margin(Port::kOrgan, g, norm, kYaw.inertia(), w);
    EXPECT_NEAR(mu, 1.3, 1e-9) << "omega = " << w;
    EXPECT_NEAR(mu, kYaw.re_ye(w) / kYaw.re_yr(w), 1e-7) << "omega = " << w;
  }
}

// The limits in closed form (admittance.hpp) against the scalar's: μ_u(0⁺) = 1 + β(1+K_p)
// − βK_i(1/ω_c + M/B) = 2.5 − 5(1/(4π) + 0.04) = 1.902113; μ_u(∞) = 1 − βω_c(1+K_p)M/B
// = 1 − 4π · 1.5 · 0.04 = 0.246018; and the sweep tends to them.
TEST(PassivityScalar, LimitsMatchTheClosedFormAndTheSweepEnds) {
  const LoopGains<1, double> g = kYaw.gains();
  const Normaliser<1, double> norm(g.damping);
  const RealMatrix<1, double> M = kYaw.inertia();
  const double lo = min_eigenvalue(norm.apply(low_frequency_limit(Port::kSurgeon, g, M)));
  const double hi = min_eigenvalue(norm.apply(high_frequency_limit(Port::kSurgeon, g, M)));
  EXPECT_NEAR(lo, 2.5 - 5.0 * (1.0 / (4.0 * kPi) + 0.04), 1e-12);
  EXPECT_NEAR(hi, 1.0 - 4.0 * kPi * 1.5 * 0.04, 1e-12);
  EXPECT_NEAR(lo, kYaw.mu_u_low(), 1e-12);
  EXPECT_NEAR(hi, kYaw.mu_u_high(), 1e-12);
  EXPECT_NEAR(continuous_margin(Port::kSurgeon, g, norm, M, 1e-6), lo, 1e-9);
  EXPECT_NEAR(continuous_margin(Port::kSurgeon, g, norm, M, 1e9), hi, 1e-9);
  const double e = min_eigenvalue(norm.apply(low_frequency_limit(Port::kOrgan, g, M)));
  EXPECT_NEAR(e, 1.3, 1e-12);
}

// The numerator of μ_u is affine in ω², the denominator positive and affine in ω²: μ_u is
// monotone in ω, so the worst case is at an end, here ω → ∞ (0.246 < 1.902). The check must
// report exactly that, and call the organ port constant in ω.
TEST(PassivityScalar, CheckReportsTheWorstEndAndAFlatOrganPort) {
  const Report<1, double> r = check_constant<1>(kYaw.gains(), kYaw.inertia());
  ASSERT_FALSE(r.error);
  EXPECT_TRUE(r.passive());
  EXPECT_TRUE(r.surgeon.passive);
  EXPECT_NEAR(r.surgeon.margin, kYaw.mu_u_high(), 1e-12);
  EXPECT_EQ(r.surgeon.binding, Condition::kHighFrequencyLimit);
  EXPECT_TRUE(std::isinf(r.surgeon.omega_rad_s));
  EXPECT_EQ(r.surgeon.joint, 0);
  EXPECT_NEAR(r.surgeon.low_limit, kYaw.mu_u_low(), 1e-12);
  // The sweep (up to 1e6 rad/s) stays above the limit it tends to.
  EXPECT_GE(r.surgeon.sweep_min, r.surgeon.high_limit - 1e-12);
  EXPECT_NEAR(r.surgeon.sweep_min, kYaw.mu_u(1e6), 1e-9);
  EXPECT_TRUE(r.organ.passive);
  EXPECT_NEAR(r.organ.margin, 1.3, 1e-9);
  EXPECT_EQ(r.organ.binding, Condition::kAllFrequencies);
}

// A case where the end ω → 0⁺ binds: K_i large against a slow filter. M = 1, B = 1, K_p = 1,
// K_i = 1.5, β = 1, ω_c = 0.25: μ_u(0⁺) = 1 + 2 − 1.5(4 + 1) = −4.5; μ_u(∞) = 1 − 0.25·2 = 0.5.
TEST(PassivityScalar, LowFrequencyEndCanBind) {
  const Scalar s{1.0, 1.0, 1.0, 1.5, 1.0, 0.25};
  EXPECT_NEAR(s.mu_u_low(), -4.5, 1e-12);
  EXPECT_NEAR(s.mu_u_high(), 0.5, 1e-12);
  const Report<1, double> r = check_constant<1>(s.gains(), s.inertia());
  EXPECT_FALSE(r.surgeon.passive);
  EXPECT_NEAR(r.surgeon.margin, -4.5, 1e-12);
  EXPECT_EQ(r.surgeon.binding, Condition::kLowFrequencyLimit);
  EXPECT_EQ(r.surgeon.omega_rad_s, 0.0);
}
