// The control step's quick per-joint path (firmware/law/joint_quick_path.hpp): on the Cortex-M4F an
// assembly block, elsewhere the reference form. Three things are checked, on the host and on the
// emulated target:
//   - the block against the reference, bit for bit, on random inputs that reach every branch
//     (the integral's clamp either way, the torque limit, the duty bound, NaN, undervoltage) — on
//     the target; on the host the block is the reference, so there this one holds trivially;
//   - the reference against the law's equations in double (eq. 4 and 2, the motor model): ε_τ, τ,
//     the duty and the currents, and that a joint it accepts is inside its reachable torque, one it
//     refuses leaves its integral as it was and its feedforward for the exact path;
//   - the over-current sign bit against |amps| > limit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "firmware/control/motor_model.hpp"
#include "firmware/law/joint_quick_path.hpp"

using namespace comanip;
using law::QuickJointScalars;
using law::QuickJointTable;

namespace {

constexpr int n = 4;

std::uint32_t bits_of(float x) {
  std::uint32_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

// A small deterministic generator (the same sequence on the host and the target).
struct Lcg {
  std::uint32_t state;
  std::uint32_t next() {
    state = state * 1664525u + 1013904223u;
    return state;
  }
  float uniform(float lo, float hi) {
    return lo + (hi - lo) * static_cast<float>(next() >> 8) * (1.0f / 16777216.0f);
  }
};

struct Case {
  QuickJointTable<n> table{};
  QuickJointScalars scalars{};
  std::array<float, n> ff{}, integral{};
  std::array<std::uint16_t, n> counts{};
  law::Telemetry<n> t{};
};

// Coefficients in the ranges the parameter checks allow, motors as control::motor_coefficients
// forms them, the bus at 12–48 V; inputs spread so that some commands pass the quick test and some
// do not.
Case random_case(Lcg& g) {
  Case c;
  const float bus_V = g.uniform(12.0f, 48.0f);
  const float duty_limit = g.uniform(0.5f, 0.98f);
  c.scalars = {1.0f / bus_V, control::kDutyTestMargin / bus_V, control::duty_test_bound(duty_limit, 10.0f, 60.0f, true)};
  for (std::size_t j = 0; j < n; ++j) {
    control::MotorConfig m;
    m.resistance_ohm = g.uniform(0.5f, 8.0f);
    m.torque_constant_NmA = g.uniform(0.01f, 0.1f);
    m.gear_ratio = (g.next() & 1u) != 0u ? g.uniform(20.0f, 200.0f) : -g.uniform(20.0f, 200.0f);
    const control::MotorCoefficients k = control::motor_coefficients(m);
    const float limit = g.uniform(0.5f, 5.0f);
    c.table.joint[j] = {g.uniform(0.0f, 3.0f), g.uniform(0.0f, 0.01f), g.uniform(0.0f, 2.0f), limit,
                        k.volts_per_torque, k.back_emf_per_speed, limit};
    c.table.current[j] = {2048.0f + g.uniform(-20.0f, 20.0f), g.uniform(1e-3f, 5e-3f), g.uniform(1.0f, 6.0f)};
    c.t.qd[j] = g.uniform(-1.5f, 1.5f);
    c.t.tau_d[j] = g.uniform(-3.0f, 3.0f);
    c.t.tau_e[j] = g.uniform(-3.0f, 3.0f);
    c.ff[j] = g.uniform(-1.0f, 1.0f);
    // Integrals near the bound now and then, so that the clamp runs both ways.
    c.integral[j] = (g.next() & 3u) == 0u ? ((g.next() & 1u) != 0u ? limit : -limit) : g.uniform(-limit, limit);
    c.counts[j] = static_cast<std::uint16_t>(g.next() >> 20);  // 0..4095
  }
  return c;
}

struct PathRun {
  law::QuickJointResult r{};
  law::Telemetry<n> t{};
  std::array<float, n> duty{}, integral{}, slow_ff{};
};

template <bool kBlock>
PathRun run(const Case& c) {
  PathRun out;
  out.t = c.t;
  std::array<control::JointChannel<float>, n> channels{};
  for (std::size_t j = 0; j < n; ++j) *channels[j].integral_storage() = c.integral[j];
  out.slow_ff.fill(-7.0f);  // what a joint the path accepts leaves as it was
  if constexpr (kBlock) {
    out.r = law::quick_joint_path(c.table, c.scalars, c.ff, channels, c.counts, out.t, out.duty, out.slow_ff);
  } else {
    out.r = law::quick_joint_path_reference<n>(c.table, c.scalars, c.ff, channels, c.counts, out.t, out.duty,
                                               out.slow_ff);
  }
  for (std::size_t j = 0; j < n; ++j) out.integral[j] = channels[j].integral();
  return out;
}

void expect_same_bits(const PathRun& a, const PathRun& b) {
  EXPECT_EQ(a.r.slow, b.r.slow);
  EXPECT_EQ(a.r.current_excess_bits >> 31, b.r.current_excess_bits >> 31);
  for (std::size_t j = 0; j < n; ++j) {
    EXPECT_EQ(bits_of(a.t.eps[j]), bits_of(b.t.eps[j])) << j;
    EXPECT_EQ(bits_of(a.t.tau[j]), bits_of(b.t.tau[j])) << j;
    EXPECT_EQ(bits_of(a.t.duty[j]), bits_of(b.t.duty[j])) << j;
    EXPECT_EQ(bits_of(a.duty[j]), bits_of(b.duty[j])) << j;
    EXPECT_EQ(bits_of(a.t.current_A[j]), bits_of(b.t.current_A[j])) << j;
    EXPECT_EQ(bits_of(a.integral[j]), bits_of(b.integral[j])) << j;
    EXPECT_EQ(bits_of(a.slow_ff[j]), bits_of(b.slow_ff[j])) << j;
  }
}

}  // namespace

// The block (on the target; the reference itself elsewhere) against the reference, bit for bit.
TEST(JointQuickPath, BlockMatchesTheReferenceBitForBit) {
  Lcg g{12345u};
  std::uint32_t slow_seen = 0, fast_seen = 0;
  for (int i = 0; i < 2000; ++i) {
    Case c = random_case(g);
    if (i % 97 == 0) c.t.tau_d[static_cast<std::size_t>(i / 97) % n] = std::nanf("");
    if (i % 89 == 0) c.scalars = {0.0f, 0.0f, 0.0f};  // undervoltage: nothing passes
    const PathRun a = run<true>(c), b = run<false>(c);
    expect_same_bits(a, b);
    slow_seen |= b.r.slow;
    fast_seen |= ~b.r.slow & 0xfu;
  }
  // Every joint took both ways somewhere in the sample.
  EXPECT_EQ(slow_seen, 0xfu);
  EXPECT_EQ(fast_seen, 0xfu);
}

// The reference against eq. 4 and 2 and the motor model, in double: what it writes for every
// joint, what it accepts, and what it leaves for the exact path.
TEST(JointQuickPath, ReferenceFollowsTheLawsEquations) {
  Lcg g{777u};
  int accepted = 0, refused = 0;
  for (int i = 0; i < 2000; ++i) {
    const Case c = random_case(g);
    const PathRun r = run<false>(c);
    const double bus_V = 1.0 / static_cast<double>(c.scalars.inv_bus_V);
    for (std::size_t j = 0; j < n; ++j) {
      const law::QuickJointCoefficients& k = c.table.joint[j];
      const double kp = k.kp, kiT = k.ki_T, B = k.damping, bound = k.integral_bound;
      const double qd = c.t.qd[j], tau_d = c.t.tau_d[j], tau_e = c.t.tau_e[j];
      const double eps = tau_d - tau_e;
      const double I_new = std::fmax(-bound, std::fmin(bound, static_cast<double>(c.integral[j]) + kiT * eps));
      const double ff = c.ff[j];
      const double L = k.torque_limit;
      const double tau = ff - B * qd + tau_d + kp * eps + I_new;
      const double emf_V = static_cast<double>(k.back_emf_per_speed) * qd;
      const double duty = (static_cast<double>(k.volts_per_torque) * tau + emf_V) / bus_V;
      // float rounding: a few ulp of the largest term summed
      const double tau_scale = std::fabs(ff) + std::fabs(B * qd) + std::fabs(tau_d) + std::fabs(kp * eps) +
                               std::fabs(I_new) + std::fabs(eps);
      EXPECT_NEAR(r.t.eps[j], eps, 1e-6 * (std::fabs(tau_d) + std::fabs(tau_e)) + 1e-9);
      EXPECT_NEAR(r.t.tau[j], tau, 1e-6 * tau_scale + 1e-9);
      EXPECT_NEAR(r.t.duty[j], duty,
                  (1e-6 * (std::fabs(static_cast<double>(k.volts_per_torque)) * (std::fabs(tau) + tau_scale) +
                           std::fabs(emf_V))) / bus_V + 1e-9);
      EXPECT_EQ(bits_of(r.duty[j]), bits_of(r.t.duty[j]));
      // The range the bus allows at this speed, with the duty limit D (1 − 2^-18)·... as
      // duty_test_bound gave it: |R/(N k_t) τ + e_V| ≤ D V_bus, and |τ| ≤ L.
      const double D = static_cast<double>(c.scalars.duty_test_bound) / (1.0 - 0x1p-18);
      const bool inside = std::fabs(tau) <= L && std::fabs(duty) <= D;
      if ((r.r.slow & (1u << j)) == 0u) {
        ++accepted;
        EXPECT_TRUE(inside) << j;
        EXPECT_NEAR(r.integral[j], I_new, 1e-6);
        EXPECT_EQ(r.slow_ff[j], -7.0f);
      } else {
        ++refused;
        EXPECT_EQ(bits_of(r.integral[j]), bits_of(c.integral[j])) << j;  // state untouched
        EXPECT_EQ(bits_of(r.slow_ff[j]), bits_of(c.ff[j])) << j;        // kept for the exact path
        // Refused only outside the range or within a few millionths of its ends.
        const bool near_end = std::fabs(std::fabs(tau) - L) < 1e-4 ||
                              std::fabs(std::fabs(duty) - D) < 1e-4;
        EXPECT_TRUE(!inside || near_end) << j;
      }
    }
  }
  EXPECT_GT(accepted, 1000);
  EXPECT_GT(refused, 100);
}

// Undervoltage (bound 0) and a NaN command: nothing is accepted, nothing stored.
TEST(JointQuickPath, UndervoltageAndNaNGoToTheExactPath) {
  Lcg g{99u};
  Case c = random_case(g);
  c.scalars = {0.0f, 0.0f, 0.0f};
  const PathRun r = run<true>(c);
  EXPECT_EQ(r.r.slow, 0xfu);
  for (std::size_t j = 0; j < n; ++j) EXPECT_EQ(bits_of(r.integral[j]), bits_of(c.integral[j]));
  Case d = random_case(g);
  for (std::size_t j = 0; j < n; ++j) {
    d.t.tau_d[j] = 0.0f;
    d.t.tau_e[j] = 0.0f;
    d.t.qd[j] = 0.0f;
    d.ff[j] = 0.0f;
    d.integral[j] = 0.0f;
  }
  d.ff[2] = std::nanf("");
  const PathRun s = run<true>(d);
  EXPECT_EQ(s.r.slow, 0x4u);
  EXPECT_TRUE(std::isnan(s.slow_ff[2]));
}

// The currents: (count − zero) · amps per count, and bit 31 of the OR of limit − |amps| set exactly
// when some motor is over its limit (here 2 A at 1/400 A a count: over beyond 800 counts from zero).
TEST(JointQuickPath, CurrentsAndTheOverCurrentBit) {
  Lcg g{5u};
  Case c = random_case(g);
  for (std::size_t j = 0; j < n; ++j) c.table.current[j] = {2048.0f, 1.0f / 400.0f, 2.0f};
  for (const std::uint16_t over : {std::uint16_t{0}, std::uint16_t{1247}, std::uint16_t{1248}, std::uint16_t{2048},
                                   std::uint16_t{2848}, std::uint16_t{2849}, std::uint16_t{4095}}) {
    for (std::size_t k = 0; k < n; ++k) {
      c.counts = {2048, 2048, 2048, 2048};
      c.counts[k] = over;
      const PathRun r = run<true>(c);
      const double amps = (static_cast<double>(over) - 2048.0) / 400.0;
      EXPECT_NEAR(r.t.current_A[k], amps, 1e-6);
      EXPECT_EQ((r.r.current_excess_bits >> 31) != 0u, std::fabs(amps) > 2.0) << over << " " << k;
      for (std::size_t j = 0; j < n; ++j) {
        if (j != k) {
          EXPECT_EQ(r.t.current_A[j], 0.0f);
        }
      }
    }
  }
}
