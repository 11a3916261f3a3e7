// The per-joint path (control/joint_channel.hpp): PI with τ_d feedforward (eq. 4, docs/control-law.md
// step 6), −B q̇ and feedforward (eq. 2), limits and anti-windup; and the fixed-point build against
// the float one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "firmware/control/joint_channel.hpp"
#include "firmware/control/low_pass.hpp"
#include "firmware/math/fixed_point.hpp"

using comanip::control::JointChannel;
using comanip::control::JointCoefficients;
using comanip::math::Q7_24;

namespace {
JointCoefficients<float> coefficients(float beta, float kp, float ki, float damping, float T = 1e-4f) {
  return {beta, comanip::control::low_pass_alpha(5.0f, T), kp, ki * T, damping, 3.0f};
}
}  // namespace

// τ_d = β G τ_s: after k steps of a constant τ_s the filter has reached 1 − (1−α)^k of it.
TEST(JointChannel, DesiredTorqueIsBetaTimesFilteredSurgeonTorque) {
  const auto c = coefficients(0.5f, 1.0f, 5.0f, 1.0f);
  JointChannel<float> ch;
  float tau_d = 0.0f;
  for (int k = 1; k <= 1000; ++k) tau_d = ch.desired(2.0f, c);
  const double filtered = 2.0 * (1.0 - std::pow(1.0 - static_cast<double>(c.alpha_G), 1000.0));
  EXPECT_NEAR(static_cast<double>(tau_d), 0.5 * filtered, 1e-5);
}

// With constant ε the integral grows by K_i T ε a step, and τ = ff − B q̇ + τ_d + K_p ε + I.
TEST(JointChannel, CommandIsFeedforwardPlusPi) {
  const auto c = coefficients(1.0f, 2.0f, 10.0f, 0.5f);
  JointChannel<float> ch;
  const float tau_d = 0.3f, tau_e = 0.1f, qd = 0.2f, ff = -0.05f;
  for (int k = 1; k <= 100; ++k) {
    const auto cmd = ch.command(tau_d, tau_e, qd, ff, -3.0f, 3.0f, c);
    const double eps = 0.2, integral = k * 10.0 * 1e-4 * eps;
    EXPECT_NEAR(static_cast<double>(cmd.eps), eps, 1e-6);
    EXPECT_NEAR(static_cast<double>(cmd.tau), -0.05 - 0.5 * 0.2 + 0.3 + 2.0 * eps + integral, 1e-5);
    EXPECT_NEAR(static_cast<double>(cmd.tau_c), 0.3 + 2.0 * eps + integral, 1e-5);
    EXPECT_FALSE(cmd.limited);
  }
}

// Anti-windup: at the upper limit with ε > 0 the integral freezes where the command first met the
// limit (the command rests within one increment below it, reported as limited); the moment ε
// changes sign the command leaves the limit at once (a wound-up integrator would hold it there).
TEST(JointChannel, AntiWindupFreezesTheIntegralAtTheLimit) {
  const auto c = coefficients(1.0f, 0.0f, 100.0f, 0.0f);
  JointChannel<float> ch;
  const float increment = 100.0f * 1e-4f * 0.5f;  // K_i T ε
  int steps_limited = 0;
  float tau = 0.0f;
  for (int k = 0; k < 20000; ++k) {
    const auto cmd = ch.command(0.5f, 0.0f, 0.0f, 0.0f, -1.0f, 1.0f, c);
    if (cmd.limited) ++steps_limited;
    tau = cmd.tau;
    ASSERT_LE(cmd.tau, 1.0f);
  }
  // Unlimited, I would have reached 100 · 0.5 · 2 s = 100 N·m.
  EXPECT_GT(steps_limited, 19000);
  EXPECT_GE(tau, 1.0f - increment - 1e-6f);
  EXPECT_LE(ch.integral(), 0.5f + 1e-6f);
  // Reverse the error: ε = 0.5 − 1.0 < 0. The command leaves the limit on the first step and after
  // 100 steps has come down by 100 K_i T |ε| = 0.5 (a wound-up I = 100 would hold it at the limit
  // for another 2 s).
  const auto back = ch.command(0.5f, 1.0f, 0.0f, 0.0f, -1.0f, 1.0f, c);
  EXPECT_LT(back.tau, tau);
  EXPECT_FALSE(back.limited);
  float later = back.tau;
  for (int k = 1; k < 100; ++k) later = ch.command(0.5f, 1.0f, 0.0f, 0.0f, -1.0f, 1.0f, c).tau;
  EXPECT_NEAR(later, tau - 0.5f, 2.0f * increment);
}

// Steps 5–7 against the equations evaluated independently in double, on 4 s of inputs that drive
// the command into both limits and out again (a limit range that moves, as the reachable range does
// with q̇): ε = τ_d − τ_e; I_new = clamp(I + K_i T ε, ±bound); τ = ff − B q̇ + τ_d + K_p ε + I_new;
// outside [lo, hi] with ε pushing outwards the integral keeps its old value and τ is formed with
// it; τ is then clamped to [lo, hi] (eq. 4 and eq. 2, docs/control-law.md).
TEST(JointChannel, CommandFollowsTheEquationsInDoubleThroughBothLimits) {
  constexpr double kPi = 3.14159265358979323846;
  const auto c = coefficients(1.0f, 0.8f, 40.0f, 0.3f);
  JointChannel<float> ch;
  double integral = 0.0;
  int upper = 0, lower = 0, frozen = 0;
  for (int k = 0; k < 40000; ++k) {
    const double t = k * 1e-4;
    const float tau_d = static_cast<float>(2.5 * std::sin(2 * kPi * 0.5 * t));
    const float tau_e = static_cast<float>(0.4 * std::sin(2 * kPi * 3.0 * t));
    const float qd = static_cast<float>(0.5 * std::cos(2 * kPi * 1.0 * t));
    const float ff = 0.1f;
    const float hi = static_cast<float>(1.5 + 0.5 * std::sin(2 * kPi * 2.0 * t));
    const float lo = -static_cast<float>(1.2 + 0.3 * std::cos(2 * kPi * 1.5 * t));
    const auto cmd = ch.command(tau_d, tau_e, qd, ff, lo, hi, c);
    // The reference, in double.
    const double eps = static_cast<double>(tau_d) - static_cast<double>(tau_e);
    const double bound = static_cast<double>(c.integral_bound);
    const double tentative = std::fmax(-bound, std::fmin(bound, integral + static_cast<double>(c.ki_T) * eps));
    const double without = static_cast<double>(ff) - static_cast<double>(c.damping) * static_cast<double>(qd) +
                           static_cast<double>(tau_d) + static_cast<double>(c.kp) * eps;
    double tau = without + tentative;
    double next = tentative;
    const bool above = tau > static_cast<double>(hi), below = tau < static_cast<double>(lo);
    if ((above && eps > 0.0) || (below && eps < 0.0)) {
      next = integral;
      tau = without + integral;
      ++frozen;
    }
    tau = std::fmax(static_cast<double>(lo), std::fmin(static_cast<double>(hi), tau));
    integral = next;
    upper += above ? 1 : 0;
    lower += below ? 1 : 0;
    ASSERT_NEAR(static_cast<double>(cmd.tau), tau, 1e-4) << "step " << k;
    ASSERT_NEAR(static_cast<double>(ch.integral()), integral, 1e-4) << "step " << k;
    ASSERT_EQ(cmd.limited, above || below) << "step " << k;
    ASSERT_GE(cmd.tau, lo);
    ASSERT_LE(cmd.tau, hi);
  }
  // Both limits were reached, and the integral was held there.
  EXPECT_GT(upper, 1000);
  EXPECT_GT(lower, 1000);
  EXPECT_GT(frozen, 1000);
}

// The integral is bounded on its own as well (integral_bound), whatever the limits.
TEST(JointChannel, IntegralIsBounded) {
  auto c = coefficients(1.0f, 0.0f, 1000.0f, 0.0f);
  c.integral_bound = 0.25f;
  JointChannel<float> ch;
  for (int k = 0; k < 10000; ++k) (void)ch.command(0.0f, -1.0f, 0.0f, 0.0f, -100.0f, 100.0f, c);
  EXPECT_NEAR(ch.integral(), 0.25f, 1e-6f);
}

// Damping alone: τ = −B q̇ exactly when everything else is zero.
TEST(JointChannel, DampingOpposesVelocity) {
  const auto c = coefficients(1.0f, 1.0f, 5.0f, 0.8f);
  JointChannel<float> ch;
  EXPECT_NEAR(ch.command(0.0f, 0.0f, 1.5f, 0.0f, -3.0f, 3.0f, c).tau, -1.2f, 1e-6f);
  EXPECT_NEAR(ch.command(0.0f, 0.0f, -0.5f, 0.0f, -3.0f, 3.0f, c).tau, 0.4f, 1e-6f);
}

// Fixed point against float, on the same 2 s of inputs (surgeon and organ torques with steps, a
// 10 Hz tremor, motion). Bound 2e-4 N·m (a fifth of what one sensor count resolves), from: the
// quantisation of the coefficients to ½ LSB (6e-8 abs., i.e. 6e-5 relative on K_i·T = 5e-4 and
// 2e-5 on α), which shifts the transients by that fraction of their ~1 N·m size; the float
// filter's own dead band ulp/(2α) ≈ 2e-5; rounding of the products, a random walk of ~4e-6.
TEST(JointChannel, FixedPointTracksFloat) {
  constexpr double kPi = 3.14159265358979323846;
  const auto cf = coefficients(0.5f, 1.0f, 5.0f, 1.0f);
  const JointCoefficients<Q7_24> cq{Q7_24::from_float(cf.beta), Q7_24::from_float(cf.alpha_G),
                                    Q7_24::from_float(cf.kp), Q7_24::from_float(cf.ki_T),
                                    Q7_24::from_float(cf.damping), Q7_24::from_float(cf.integral_bound)};
  JointChannel<float> chf;
  JointChannel<Q7_24> chq;
  float worst = 0.0f;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * 1e-4;
    const float tau_s = static_cast<float>((t > 0.2 ? 1.2 : 0.0) + 0.1 * std::sin(2 * kPi * 10 * t));
    const float tau_e = static_cast<float>((t > 0.5 ? 0.4 : 0.0) + 0.05 * std::sin(2 * kPi * 3 * t));
    const float qd = static_cast<float>(0.3 * std::sin(2 * kPi * 1.5 * t));
    const float ff = static_cast<float>(0.2 * std::cos(2 * kPi * 0.5 * t));
    const float tau_d_f = chf.desired(tau_s, cf);
    const Q7_24 tau_d_q = chq.desired(Q7_24::from_float(tau_s), cq);
    const auto a = chf.command(tau_d_f, tau_e, qd, ff, -3.0f, 3.0f, cf);
    const auto b = chq.command(tau_d_q, Q7_24::from_float(tau_e), Q7_24::from_float(qd),
                               Q7_24::from_float(ff), Q7_24::from_float(-3.0f), Q7_24::from_float(3.0f), cq);
    worst = std::fmax(worst, std::fabs(a.tau - b.tau.to_float()));
  }
  std::printf("fixed vs float, worst |Δτ| over 2 s: %.3g N·m\n", static_cast<double>(worst));
  EXPECT_LT(worst, 2e-4f);
}
