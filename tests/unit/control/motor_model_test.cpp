// The motor model of docs/control-law.md step 7: V = R τ/(N k_t) + k_e N q̇, duty = V / V_bus, against the
// DC motor's equations solved the other way (torque from voltage), and the reachable-torque range.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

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

// The reachable range against its definition in double: the torques whose duty
// d = (R τ/(N k_t) + k_t N q̇)/V_bus lies within ±D, intersected with ±L; where the two do not meet
// (the joint driven faster than the bus holds), the reachable torque nearest zero. At each end of
// the float range that is not ±L the duty is ±D to float rounding; both gear signs, speeds on both
// sides of the one the bus holds.
TEST(MotorModel, ReachableRangeIsTheDutyLimitInDouble) {
  for (const float gear : {100.0f, -100.0f, 2500.0f}) {
    comanip::control::MotorConfig m;
    m.gear_ratio = gear;
    const auto k = comanip::control::motor_coefficients(m);
    const double R = m.resistance_ohm, kt = m.torque_constant_NmA, N = gear;
    for (const float bus : {12.0f, 24.0f}) {
      for (const float D : {0.95f, 0.5f}) {
        const double v_d = static_cast<double>(D) * static_cast<double>(bus);
        const double qd_hold = v_d / std::fabs(kt * N);
        for (const double f : {-2.0, -1.01, -0.5, 0.0, 0.3, 0.99, 1.5}) {
          const float qd = static_cast<float>(f * qd_hold);
          const float L = 3.0f;
          const double e = kt * N * static_cast<double>(qd);
          double a = (-v_d - e) * N * kt / R, b = (v_d - e) * N * kt / R;
          if (b < a) std::swap(a, b);
          double lo = std::fmax(a, -static_cast<double>(L)), hi = std::fmin(b, static_cast<double>(L));
          if (hi < lo) lo = hi = lo > 0.0 ? lo : hi;
          const auto r = comanip::control::reachable_torque(k, qd, bus, D, L);
          const double tol = 1e-5 * (std::fabs(a) + std::fabs(b) + static_cast<double>(L));
          EXPECT_NEAR(static_cast<double>(r.lo), lo, tol) << gear << " " << bus << " " << D << " " << f;
          EXPECT_NEAR(static_cast<double>(r.hi), hi, tol) << gear << " " << bus << " " << D << " " << f;
          for (const float end : {r.lo, r.hi}) {
            if (std::fabs(end) == L) continue;
            const double duty = (R * static_cast<double>(end) / (N * kt) + e) / static_cast<double>(bus);
            EXPECT_NEAR(std::fabs(duty), static_cast<double>(D), 1e-5) << gear << " " << f;
          }
        }
      }
    }
  }
}
