#pragma once
// One joint's drive as the plant sees it: an H-bridge averaging the PWM duty into a voltage, a DC
// motor with winding inductance (L di/dt = V − R i − k_e ω_m), a gear of ratio N (motor rad per
// joint unit) and efficiency η, joint friction (viscous + Coulomb), the reflected rotor inertia
// N² J_r, a current sensor and a quadrature encoder on the motor shaft.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "sim_host/plant/fast_tanh.hpp"

namespace comanip::sim {

struct JointDriveParams {
  double resistance_ohm = 4.0;
  double inductance_H = 0.5e-3;
  double torque_constant_NmA = 0.02;  // = back-EMF constant in SI
  double gear_ratio = 100.0;          // motor rad per joint rad (or m)
  double gear_efficiency = 1.0;
  double rotor_inertia_kgm2 = 1.0e-6;
  double viscous_friction = 0.02;     // N·m·s/rad (N·s/m) at the joint
  double coulomb_friction = 0.01;     // N·m (N) at the joint
  double coulomb_speed = 1e-3;        // below this speed Coulomb friction ramps (tanh) through zero
  // Current sense: counts = zero + i / amps_per_count (+ noise), 12-bit.
  double amps_per_count = 10.0 / 4096.0;
  double current_zero_counts = 2048.0;
  double current_noise_A_rms = 0.0;
  // Encoder on the motor shaft.
  double counts_per_motor_rev = 4096.0;
  std::uint8_t counter_bits = 32;
};

struct JointDriveState {
  double current_A = 0.0;
};

// e^{−R dt/L}: how much of the current's distance to its steady value is left after dt (0 without
// inductance). Depends on dt only, so the plant computes it once per substep length.
inline double current_decay(const JointDriveParams& p, double dt) {
  return p.inductance_H <= 0.0 ? 0.0 : std::exp(-p.resistance_ohm * dt / p.inductance_H);
}

// The winding current after dt under voltage V at joint speed qd: the exact solution of the first
// order electrical equation with ω constant over dt (the mechanical time constants are far longer),
// i(dt) = i_ss + (i0 − i_ss) e^{−R dt/L}, i_ss = (V − k_e N q̇)/R; `decay` = current_decay(p, dt).
inline double advance_current_with_decay(const JointDriveParams& p, double current_A, double V, double qd, double decay) {
  const double back_emf = p.torque_constant_NmA * p.gear_ratio * qd;
  const double i_ss = (V - back_emf) / p.resistance_ohm;
  if (decay == 0.0) return i_ss;
  return i_ss + (current_A - i_ss) * decay;
}
inline double advance_current(const JointDriveParams& p, double current_A, double V, double qd, double dt) {
  return advance_current_with_decay(p, current_A, V, qd, current_decay(p, dt));
}

// The torque the drive puts on the joint (N·m or N): through the gear, less friction.
inline double joint_drive_torque(const JointDriveParams& p, double current_A, double qd) {
  const double motor = p.gear_ratio * p.torque_constant_NmA * current_A * p.gear_efficiency;
  // tanh to within 4.5e-16 (sim_host/plant/fast_tanh.hpp), without libm's two calls.
  const double friction = p.viscous_friction * qd + p.coulomb_friction * fast_tanh(qd / p.coulomb_speed);
  return motor - friction;
}

inline double reflected_inertia(const JointDriveParams& p) { return p.gear_ratio * p.gear_ratio * p.rotor_inertia_kgm2; }

// The raw encoder counter value for joint position q (wraps at counter_bits).
inline std::uint32_t encoder_counter(const JointDriveParams& p, double q, std::int64_t origin_counts) {
  constexpr double kTwoPi = 6.28318530717958647692;
  const auto counts = static_cast<std::int64_t>(std::floor(q * p.gear_ratio * p.counts_per_motor_rev / kTwoPi));
  const std::uint64_t mask = p.counter_bits >= 32 ? 0xFFFFFFFFull : ((std::uint64_t{1} << p.counter_bits) - 1u);
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(origin_counts + counts) & mask);
}

}  // namespace comanip::sim
