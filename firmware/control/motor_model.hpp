#pragma once
// Joint torque → motor voltage → PWM duty (DESIGN.md §2 step 7), through a DC motor and a gear:
//   i = τ / (N k_t),   V = R i + k_e N q̇  (k_e = k_t in SI units),   duty = V / V_bus.
// N is the transmission ratio, motor radians per joint unit (rad, or m for the insertion's screw).
// Inductance is neglected: its time constant (tens of µs) is below the control period. The
// reachable joint torque at speed q̇ is bounded by the duty limit; the law limits the command there
// so the PI's anti-windup sees the real limit rather than a clipped duty it does not know of.
#include <cmath>
#include <cstdint>

namespace comanip::control {

struct MotorConfig {
  float resistance_ohm = 2.0f;
  float torque_constant_NmA = 0.03f;
  float gear_ratio = 100.0f;  // motor rad per joint unit, signed
  float current_limit_A = 3.0f;
  // Current-sense ADC: amps = (counts − zero) · amps_per_count.
  float amps_per_count = 10.0f / 4096.0f;
  float current_zero_counts = 2048.0f;
  // Rotor (and first gear stage) inertia: the joint sees N² times it, which adds to M(q).
  float rotor_inertia_kgm2 = 1.0e-6f;
};

inline float duty_for_torque(const MotorConfig& m, float tau, float qd, float bus_V) {
  const float motor_torque = tau / m.gear_ratio;
  const float V = m.resistance_ohm * motor_torque / m.torque_constant_NmA +
                  m.torque_constant_NmA * m.gear_ratio * qd;
  return V / bus_V;
}

struct TorqueRange {
  float lo, hi;
};

// Joint torques reachable with |duty| ≤ duty_limit at joint speed qd, intersected with ±limit.
inline TorqueRange reachable_torque(const MotorConfig& m, float qd, float bus_V, float duty_limit,
                                    float torque_limit) {
  const float back_emf_V = m.torque_constant_NmA * m.gear_ratio * qd;
  const float per_volt = m.gear_ratio * m.torque_constant_NmA / m.resistance_ohm;  // joint τ per V
  float a = (-duty_limit * bus_V - back_emf_V) * per_volt;
  float b = (duty_limit * bus_V - back_emf_V) * per_volt;
  if (b < a) {  // negative gear ratio
    const float t = a;
    a = b;
    b = t;
  }
  float lo = a > -torque_limit ? a : -torque_limit;
  float hi = b < torque_limit ? b : torque_limit;
  if (hi < lo) {  // driven faster than the bus can hold: take the reachable torque nearest zero
    lo = hi = (lo > 0.0f) ? lo : hi;
  }
  return {lo, hi};
}

// The same two functions with the divisions taken when a parameter set is staged (the control
// step's form, docs/target-benchmarks.md): per_volt = N k_t / R, volts_per_torque = R/(N k_t),
// back_emf_per_speed = k_t N, and the bus voltage's reciprocal taken once a step.
struct MotorCoefficients {
  float per_volt;            // joint torque per volt across the winding, N k_t / R
  float volts_per_torque;    // winding volts per joint torque, R/(N k_t)
  float back_emf_per_speed;  // volts per joint speed, k_t N
  float abs_per_volt;        // |per_volt|
  float signed_back_emf;     // back_emf_per_speed · sign(per_volt)
};

inline MotorCoefficients motor_coefficients(const MotorConfig& m) {
  const float per_volt = m.gear_ratio * m.torque_constant_NmA / m.resistance_ohm;
  const float emf = m.torque_constant_NmA * m.gear_ratio;
  return {per_volt, m.resistance_ohm / (m.gear_ratio * m.torque_constant_NmA), emf,
          per_volt < 0.0f ? -per_volt : per_volt, per_volt < 0.0f ? -emf : emf};
}

inline float duty_for_torque(const MotorCoefficients& k, float tau, float qd, float inv_bus_V) {
  return (k.volts_per_torque * tau + k.back_emf_per_speed * qd) * inv_bus_V;
}
// The same with the back-EMF voltage e_V = back_emf_per_speed · q̇ given (the step keeps it for
// duty_certainly_reachable): the same expression, so the same bits.
inline float duty_for_torque_emf(float volts_per_torque, float tau, float emf_V, float inv_bus_V) {
  return (volts_per_torque * tau + emf_V) * inv_bus_V;
}
inline float duty_for_torque_emf(const MotorCoefficients& k, float tau, float emf_V, float inv_bus_V) {
  return duty_for_torque_emf(k.volts_per_torque, tau, emf_V, inv_bus_V);
}

// reachable_torque(MotorConfig) without its ordering test: with p = per_volt, the two ends
// (±V_d − e)·p are ordered by the sign of p, and (−V_d − e)·p = (−V_d + e)·|p| for p < 0 exactly
// (a negation is exact), so lo = (−V_d − σe)|p|, hi = (V_d − σe)|p| with σ = sign p: the same bits.
inline TorqueRange reachable_torque(const MotorCoefficients& k, float qd, float bus_V, float duty_limit,
                                    float torque_limit) {
  const float emf = k.signed_back_emf * qd;
  const float v_d = duty_limit * bus_V;
  float lo = (-v_d - emf) * k.abs_per_volt;
  float hi = (v_d - emf) * k.abs_per_volt;
  lo = lo > -torque_limit ? lo : -torque_limit;
  hi = hi < torque_limit ? hi : torque_limit;
  if (hi < lo) lo = hi = (lo > 0.0f) ? lo : hi;
  return {lo, hi};
}

// ---- the control step's quick test, in duty space (docs/target-benchmarks.md) ------------------
// The step accepts the PI's tentative command τ as it is when τ lies inside the range
// reachable_torque(k, q̇, V_bus, D, L) forms; it finds that out from the duty it computes anyway,
//   e_V = back_emf_per_speed · q̇,   d = (volts_per_torque · τ + e_V) · (1/V_bus)   (duty_for_torque_emf),
// without forming the range: τ is taken as inside when
//   |τ| ≤ L   and   |d| + 2^-18 |e_V| / V_bus < D (1 − 2^-18)       (duty_certainly_reachable).
// Why this is safe (u = 2^-24, p = per_volt, σ = sign p, X = τ/p + e q̇, V_d = D V_bus): in exact
// arithmetic τ lies between (±V_d − σ e q̇)|p| iff |X| ≤ V_d. reachable_torque's float ends are
// within |p| (3u V_d + 4u |e q̇|) of the exact ones, so |X| ≤ V_d (1 − 3u) − 4u |e q̇| puts τ inside
// them. The test's own arithmetic (its roundings, each at its worst, and volts_per_torque · p = 1
// within 4u, checked at stage time) gives |X| < V_d (1 − 53u) − 57u |e q̇| where it passes: inside,
// with about 50u to spare on either term. Fused or separate multiply-adds alike (the bound takes
// every operation as rounded), on the host and the target. The test fails only within a few
// millionths of a range end or of D (the exact path then decides) and for a NaN or ±Inf (the exact
// path passes a NaN on, as limit() does). The bound counts relative errors only: duty_test_bound()
// returns 0 (the test never passes) outside D ≥ 2^-20, 2^-20 V ≤ V_bus ≤ 2^40 V,
// 2^-40 ≤ |p| ≤ 2^40, which keeps underflow's absolute errors (≤ 2^-150 an operation, ≤ 2^-110
// in volts) below 2^-50 of the margin.
inline constexpr float kDutyTestMargin = 0x1p-18f;  // 64u

// Whether the test's bound holds for this joint's coefficients (stage time). In float only (a
// double here is soft-float on the board: 4 KB of libgcc): volts_per_torque · p − 1 through one
// fused multiply-add, i.e. the exact product minus 1 rounded once, so within 2^-46 of the exact
// difference near 2^-22 — far inside the bound's 50u of spare; the other tests are exact in float
// (a negation and |·| are exact).
inline bool duty_test_applies(const MotorCoefficients& k) {
  const float p = k.per_volt;
  const float abs_p = std::fabs(p);
  return abs_p >= 0x1p-40f && abs_p <= 0x1p40f && std::fabs(std::fma(k.volts_per_torque, p, -1.0f)) <= 0x1p-22f &&
         k.abs_per_volt == abs_p && k.signed_back_emf == (p < 0.0f ? -k.back_emf_per_speed : k.back_emf_per_speed);
}
// The bound the test compares with, D (1 − 2^-18), when every joint passes duty_test_applies()
// and D, the bus's lowest voltage that forms a duty (bus_min_V) and its highest reading
// (bus_max_V) are inside the envelope above; 0 otherwise (stage time).
inline float duty_test_bound(float duty_limit, float bus_min_V, float bus_max_V, bool all_joints_apply) {
  const bool applies = all_joints_apply && duty_limit >= 0x1p-20f && duty_limit <= 1.0f && bus_min_V >= 0x1p-20f &&
                       bus_max_V <= 0x1p40f;
  return applies ? duty_limit - duty_limit * kDutyTestMargin : 0.0f;
}
// The test, given e_V and d as above, 2^-18/V_bus as `emf_weight` (per step) and the bound (0 in
// undervoltage: never passes). |τ| ≤ L is the caller's other half.
inline bool duty_certainly_reachable(float d, float emf_V, float emf_weight, float bound) {
  return std::fabs(emf_V) * emf_weight + std::fabs(d) < bound;
}

inline float motor_current_A(const MotorConfig& m, std::uint16_t counts) {
  return (static_cast<float>(counts) - m.current_zero_counts) * m.amps_per_count;
}

}  // namespace comanip::control
