#pragma once
// Joint torque → motor voltage → PWM duty (docs/control-law.md step 7), through a DC motor and a gear:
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
// step's form, docs/control-law.md): per_volt = N k_t / R, volts_per_torque = R/(N k_t),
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

inline float motor_current_A(const MotorConfig& m, std::uint16_t counts) {
  return (static_cast<float>(counts) - m.current_zero_counts) * m.amps_per_count;
}

}  // namespace comanip::control
