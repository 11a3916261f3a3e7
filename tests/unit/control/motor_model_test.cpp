// The motor model of DESIGN.md §2 step 7: V = R τ/(N k_t) + k_e N q̇, duty = V / V_bus, against the
// DC motor's equations solved the other way (torque from voltage), and the reachable-torque range.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/control/motor_model.hpp"

using comanip::control::MotorConfig;

namespace {
// The physics, written forward: the joint torque a voltage produces at speed q̇.
double joint_torque_for_voltage(const MotorConfig& m, double V, double qd) {
  const double N = m.gear_ratio, kt = m.torque_constant_NmA, R = m.resistance_ohm;
  return N * kt * (V - kt * N * qd) / R;
}
}  // namespace

TEST(MotorModel, DutyProducesTheRequestedTorque) {
  const MotorConfig m{4.0f, 0.02f, 100.0f, 3.0f, 10.0f / 4096.0f, 2048.0f};
  for (const float tau : {-2.0f, -0.3f, 0.0f, 0.7f, 2.5f}) {
    for (const float qd : {-1.0f, 0.0f, 0.4f}) {
      const float duty = comanip::control::duty_for_torque(m, tau, qd, 24.0f);
      EXPECT_NEAR(joint_torque_for_voltage(m, static_cast<double>(duty) * 24.0, static_cast<double>(qd)),
                  static_cast<double>(tau), 1e-5);
    }
  }
}

// Hand numbers: τ = 1 N·m at rest through 1:100 with k_t = 0.02 → 0.5 A → 2 V on 4 Ω → 2/24.
TEST(MotorModel, HandComputedDuty) {
  const MotorConfig m{4.0f, 0.02f, 100.0f, 3.0f, 10.0f / 4096.0f, 2048.0f};
  EXPECT_NEAR(comanip::control::duty_for_torque(m, 1.0f, 0.0f, 24.0f), 2.0f / 24.0f, 1e-6f);
  // Back-EMF at 1 rad/s joint speed: k_e N = 2 V.
  EXPECT_NEAR(comanip::control::duty_for_torque(m, 0.0f, 1.0f, 24.0f), 2.0f / 24.0f, 1e-6f);
}

// The reachable range: its ends are exactly the torques at ±duty_limit, or the torque limit.
TEST(MotorModel, ReachableTorqueRange) {
  const MotorConfig m{4.0f, 0.02f, 100.0f, 3.0f, 10.0f / 4096.0f, 2048.0f};
  // At rest: ±0.95·24 V → ±0.95·24·100·0.02/4 = ±11.4 N·m, cut at the 3 N·m limit.
  auto r = comanip::control::reachable_torque(m, 0.0f, 24.0f, 0.95f, 3.0f);
  EXPECT_FLOAT_EQ(r.lo, -3.0f);
  EXPECT_FLOAT_EQ(r.hi, 3.0f);
  // At 10 rad/s: back-EMF 20 V; the most positive torque is (22.8 − 20)·0.5 = 1.4 N·m.
  r = comanip::control::reachable_torque(m, 10.0f, 24.0f, 0.95f, 3.0f);
  EXPECT_NEAR(r.hi, 1.4f, 1e-4f);
  EXPECT_FLOAT_EQ(r.lo, -3.0f);
  // Faster than the bus can drive (back-EMF 40 V > 22.8 V): only braking torques are reachable;
  // the one nearest zero is (22.8 − 40)·0.5 = −8.6 N·m.
  r = comanip::control::reachable_torque(m, 20.0f, 24.0f, 0.95f, 3.0f);
  EXPECT_NEAR(r.hi, -8.6f, 1e-3f);
  EXPECT_EQ(r.lo, r.hi);
  // A negative gear ratio (motor mounted the other way) gives the same joint-torque range.
  const MotorConfig flipped{4.0f, 0.02f, -100.0f, 3.0f, 10.0f / 4096.0f, 2048.0f};
  r = comanip::control::reachable_torque(flipped, 0.0f, 24.0f, 0.95f, 3.0f);
  EXPECT_FLOAT_EQ(r.lo, -3.0f);
  EXPECT_FLOAT_EQ(r.hi, 3.0f);
}

TEST(MotorModel, CurrentFromAdcCounts) {
  const MotorConfig m{4.0f, 0.02f, 100.0f, 3.0f, 10.0f / 4096.0f, 2048.0f};
  EXPECT_FLOAT_EQ(comanip::control::motor_current_A(m, 2048), 0.0f);
  EXPECT_NEAR(comanip::control::motor_current_A(m, 2048 + 410), 410.0f * 10.0f / 4096.0f, 1e-6f);
  EXPECT_NEAR(comanip::control::motor_current_A(m, 0), -5.0f, 1e-6f);
}

// The step's forms with the divisions taken at stage time: the reachable range bit for bit (the
// ordering test replaced by the sign of N k_t / R), the duty to rounding, for both signs of the
// gear ratio and at speed.
TEST(MotorModel, PrecomputedCoefficientsGiveTheSameCommands) {
  for (const float N : {100.0f, -100.0f, 500.0f}) {
    comanip::control::MotorConfig m;
    m.resistance_ohm = 4.0f;
    m.torque_constant_NmA = 0.02f;
    m.gear_ratio = N;
    const auto k = comanip::control::motor_coefficients(m);
    for (const float qd : {-3.0f, -0.2f, 0.0f, 0.7f, 5.0f}) {
      for (const float bus : {0.0f, 12.0f, 24.0f}) {
        const auto a = comanip::control::reachable_torque(m, qd, bus, 0.95f, 3.0f);
        const auto b = comanip::control::reachable_torque(k, qd, bus, 0.95f, 3.0f);
        EXPECT_EQ(a.lo, b.lo) << N << " " << qd << " " << bus;
        EXPECT_EQ(a.hi, b.hi) << N << " " << qd << " " << bus;
        if (bus > 0.0f) {
          for (const float tau : {-2.0f, 0.3f, 2.9f}) {
            const float d0 = comanip::control::duty_for_torque(m, tau, qd, bus);
            const float d1 = comanip::control::duty_for_torque(k, tau, qd, 1.0f / bus);
            EXPECT_NEAR(d1, d0, 1e-6f * (1.0f + std::fabs(d0)));
          }
        }
      }
    }
  }
}

// The step's quick test in duty space (duty_certainly_reachable, the step's expressions for e_V and
// d): it never passes a torque outside the range reachable_torque() forms (the step then takes the
// exact path), across both gear signs, two motors, two duty limits, three buses, speeds up to
// beyond what the bus holds, on a grid of torques across both ends and on the 300 floats on either
// side of each end; and it passes every torque of the grid inside a non-degenerate range but those
// within 1e-4 of an end (its margin is 64u ≈ 4e-6 of V_d + |e q̇|, in volts).
TEST(MotorModel, DutyTestNeverAcceptsOutsideTheRange) {
  using comanip::control::duty_certainly_reachable;
  const float L = 3.0f;
  int inside_accepted = 0, near_end_checked = 0;
  struct Winding {
    float R, kt;
  };
  for (const float N : {100.0f, -100.0f, 500.0f, -0.7f}) {
    for (const Winding w : {Winding{4.0f, 0.02f}, Winding{0.37f, 0.11f}}) {
      comanip::control::MotorConfig m;
      m.resistance_ohm = w.R;
      m.torque_constant_NmA = w.kt;
      m.gear_ratio = N;
      const auto k = comanip::control::motor_coefficients(m);
      ASSERT_TRUE(comanip::control::duty_test_applies(k)) << N << " " << w.R;
      for (const float D : {0.95f, 1.0f}) {
        const float bound = comanip::control::duty_test_bound(D, 10.0f, 60.0f, true);
        ASSERT_GT(bound, 0.0f);
        ASSERT_LT(bound, D);
        for (const float bus : {10.0f, 24.0f, 48.3f}) {
          const float inv_bus = 1.0f / bus;
          const float emf_weight = comanip::control::kDutyTestMargin * inv_bus;
          for (const float qd : {-30.0f, -3.0f, -0.2f, 0.0f, 0.7f, 5.0f, 30.0f}) {
            const auto r = comanip::control::reachable_torque(k, qd, bus, D, L);
            const float emf = k.back_emf_per_speed * qd;
            // the margin in torque: 1e-4 of (V_d + |e q̇|) through |p|
            const float band = 1e-4f * k.abs_per_volt * (D * bus + std::fabs(emf));
            const auto quick = [&](float tau) {
              const float d = comanip::control::duty_for_torque_emf(k, tau, emf, inv_bus);
              return !(L < std::fabs(tau)) && duty_certainly_reachable(d, emf, emf_weight, bound);
            };
            const auto inside = [&](float tau) { return !(r.hi < tau || tau < r.lo); };
            for (int i = -400; i <= 400; ++i) {
              const float tau = 0.01f * static_cast<float>(i);
              const bool q = quick(tau);
              EXPECT_TRUE(!q || inside(tau)) << N << " " << w.R << " " << D << " " << bus << " " << qd << " " << tau;
              if (r.lo < r.hi && tau > r.lo + band && tau < r.hi - band) {
                EXPECT_TRUE(q) << N << " " << w.R << " " << D << " " << bus << " " << qd << " " << tau;
                ++inside_accepted;
              }
            }
            for (const float end : {r.lo, r.hi}) {
              float up = end, down = end;
              for (int i = 0; i < 300; ++i) {
                EXPECT_TRUE(!quick(up) || inside(up)) << N << " " << D << " " << bus << " " << qd << " " << up;
                EXPECT_TRUE(!quick(down) || inside(down)) << N << " " << D << " " << bus << " " << qd << " " << down;
                up = std::nextafter(up, 1e30f);
                down = std::nextafter(down, -1e30f);
                near_end_checked += 2;
              }
            }
          }
        }
      }
    }
  }
  EXPECT_GT(inside_accepted, 10000);
  EXPECT_EQ(near_end_checked, 4 * 2 * 2 * 3 * 7 * 2 * 600);
}

// Where the test's bound is not proven it never passes: the bound is 0 in undervoltage (the step
// passes 0) and outside the envelope; coefficients not from motor_coefficients() are refused.
TEST(MotorModel, DutyTestOutsideItsEnvelopeNeverPasses) {
  using comanip::control::duty_test_bound;
  EXPECT_FALSE(comanip::control::duty_certainly_reachable(0.0f, 0.0f, 0.0f, 0.0f));
  EXPECT_FALSE(comanip::control::duty_certainly_reachable(std::nanf(""), 0.0f, 0.0f, 0.9f));
  EXPECT_FALSE(comanip::control::duty_certainly_reachable(0.0f, INFINITY, 1e-6f, 0.9f));
  EXPECT_EQ(duty_test_bound(0.95f, 10.0f, 60.0f, false), 0.0f);
  EXPECT_EQ(duty_test_bound(1e-7f, 10.0f, 60.0f, true), 0.0f);
  EXPECT_EQ(duty_test_bound(0.95f, 1e-7f, 60.0f, true), 0.0f);
  EXPECT_EQ(duty_test_bound(0.95f, 10.0f, 1e13f, true), 0.0f);
  EXPECT_FLOAT_EQ(duty_test_bound(0.95f, 10.0f, 60.0f, true), 0.95f * (1.0f - 0x1p-18f));
  comanip::control::MotorConfig m;
  auto k = comanip::control::motor_coefficients(m);
  EXPECT_TRUE(comanip::control::duty_test_applies(k));
  k.volts_per_torque *= 1.00001f;  // not the reciprocal of per_volt within 4u
  EXPECT_FALSE(comanip::control::duty_test_applies(k));
  k = comanip::control::motor_coefficients(m);
  k.signed_back_emf = -k.signed_back_emf;
  EXPECT_FALSE(comanip::control::duty_test_applies(k));
}
