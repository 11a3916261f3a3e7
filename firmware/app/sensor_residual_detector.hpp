#pragma once
// The two F/T sensors against the arm's dynamics (docs/safety.md, "The two sensors disagreeing"):
// a sensor that stays live and inside its rails but reads wrong (an offset or gain drift, a wrong
// calibration, a loosened mount) is caught by the torque it adds that the arm's motion does not
// show.
//
// A generalized-momentum observer (De Luca and Mattone, ICRA 2003) on the arm's joint dynamics
//     M(q) q̈ + C(q, q̇) q̇ + G(q) = τ_m + τ_ext − τ_f
// with M the arm's model (RcmArm4::inertia) plus the reflected rotor inertias N² J_r, τ_m = N k_t i
// the drives' torque from the measured currents, τ_ext = τ_s − τ_e what the two sensors say acts
// on the instrument (the law's τ_s = Jᵀ(−w_u) and τ_e = Jᵀ w_e, so the organ pushes with −τ_e), and
// τ_f the joints' friction, which no model here knows. With p = M q̇ the momentum,
//     ṗ = τ_m + τ_ext − τ_f − G + n,   n_i = ½ q̇ᵀ (∂M/∂q_i) q̇   (Ṁ = C + Cᵀ)
// so the observer needs neither q̈ nor C: its state p̃ follows
//     p̃̇ = τ_m + τ_ext − Ĝ + n̂ + r,   r = K_O (M̂ q̇ − p̃)
// and its residual r obeys ṙ = K_O (d − r) for the torque d the model leaves out: r is d through a
// first-order low-pass of time constant 1/K_O. Fault-free, d is the friction and the model's
// errors (masses, inertias, the current's quantisation and noise, the velocity estimate's noise);
// a sensor reading ΔF too much (a force offset at its point) adds d = −J_vᵀ ΔF, seen on the joints
// it loads: on the insertion 1 N a newton along the instrument, on the rotations q4 times the
// force across it (the organ sensor) or |O2O1| − q4 times it (the handle's).
//
// The rule: joint j's |r_j| above its threshold θ_j for `persistence_steps` consecutive steps,
// checked only while `check` (the board armed and homed: the law drives, the encoders are
// referenced and the velocity estimate has been running). The observer starts (r = 0) at the first
// checked step, so each arming starts it afresh. The thresholds and their derivation are in
// docs/safety.md; AppConfig::residual_threshold holds them.
//
// M depends on φ = q2 + θ0 and ρ = q4 + d4 only (RcmArm4::inertia's closed form), so n has two
// non-zero entries:
//     n2 = ½ ∂M11/∂φ q̇1² + ∂M12/∂φ q̇1 q̇2 + ∂M13/∂φ q̇1 q̇3,   n4 = m4 ρ (sin²φ q̇1² + q̇2²)
// with ∂M11/∂φ = 2 (A_s − A_c) s c + A_sc (c² − s²), ∂M12/∂φ = m2 p_x (p_y c − p_z s),
// ∂M13/∂φ = I∥ s: M and these from RcmArm4::inertia's closed form, written out here from the arm's
// parameters (the arm keeps its coefficients private, and inertia() would take φ's sin/cos a
// second time); SensorResidual.MomentumTermsAreHalfTheInertiasGradient checks M q̇ against
// inertia() and n against its finite differences.
//
// Constant time (a fixed sequence of float operations: one pose, i.e. three sin/cos pairs, Ĝ, M's
// closed form, four joints), no allocation; called from the control interrupt every step.
#include <array>
#include <cmath>
#include <cstdint>

#include "firmware/control/motor_model.hpp"
#include "firmware/law/rcm_law.hpp"

namespace comanip::app {

class SensorResidualDetector {
 public:
  static constexpr int n = 4;
  using Arm = law::RcmArm;
  using JointVector = Arm::JointVector;
  using Joints = std::array<float, static_cast<std::size_t>(n)>;
  using Motors = std::array<control::MotorConfig, static_cast<std::size_t>(n)>;

  struct Inputs {
    const Joints* q;          // rad, m (the law's record)
    const Joints* qd;         // rad/s, m/s (the law's estimate)
    const Joints* current_A;  // measured motor currents
    const Joints* tau_s;      // Jᵀ(−w_u): the surgeon's, through sensor 2
    const Joints* tau_e;      // Jᵀ w_e: the instrument's on the organ, through sensor 1
  };

  // One step. `period_s`: the control period; `gain_per_s`: K_O; `threshold`: θ_j (N·m, N; a
  // joint at 0 or below is not checked). Returns the joints over their threshold for
  // `persistence_steps` steps in a row (bit j), 0 while not `check`.
  std::uint8_t update(const Arm& arm, const Motors& motors, const Inputs& in, float period_s, float gain_per_s,
                      const Joints& threshold, std::uint32_t persistence_steps, bool check) noexcept {
    if (!check) {
      running_ = false;
      residual_.fill(0.0f);
      over_steps_.fill(0u);
      return 0u;
    }
    JointVector q, qd;
    for (int j = 0; j < n; ++j) {
      q(j) = (*in.q)[static_cast<std::size_t>(j)];
      qd(j) = (*in.qd)[static_cast<std::size_t>(j)];
    }
    const Terms t = terms(arm, motors, q, qd);
    if (!running_) {
      // r = 0 at the first checked step: the observer's state is the momentum it sees.
      for (int j = 0; j < n; ++j) p_tilde_[static_cast<std::size_t>(j)] = t.momentum(j);
      running_ = true;
    }
    std::uint8_t over = 0;
    for (int j = 0; j < n; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const float r = gain_per_s * (t.momentum(j) - p_tilde_[u]);
      residual_[u] = r;
      const float drive = motors[u].torque_constant_NmA * motors[u].gear_ratio * (*in.current_A)[u];
      const float external = (*in.tau_s)[u] - (*in.tau_e)[u];
      // Forward Euler on p̃ with this step's r (p̃ stays near the momentum, so its increments are
      // never lost in float rounding, as an integral of the torques over a long run would be).
      p_tilde_[u] += period_s * (drive + external - t.gravity(j) + t.velocity_product(j) + r);
      // Written so that a NaN residual counts as over.
      const bool beyond = threshold[u] > 0.0f && !(std::fabs(r) <= threshold[u]);
      over_steps_[u] = beyond ? (over_steps_[u] < 0xFFFFFFFFu ? over_steps_[u] + 1u : over_steps_[u]) : 0u;
      if (beyond && over_steps_[u] >= persistence_steps) over = static_cast<std::uint8_t>(over | (1u << j));
    }
    return over;
  }

  // r at the last step (0 while not checked): N·m on the rotations, N on the insertion.
  const Joints& residual() const noexcept { return residual_; }

  // The model's terms at (q, q̇): M̂ q̇ (the rotors included), Ĝ, and n̂ = ½ q̇ᵀ ∂M̂/∂q q̇.
  struct Terms {
    JointVector momentum, gravity, velocity_product;
  };
  static Terms terms(const Arm& arm, const Motors& motors, const JointVector& q, const JointVector& qd) noexcept {
    const auto& p = arm.params();
    JointVector reflected;
    for (int j = 0; j < n; ++j) {
      const control::MotorConfig& m = motors[static_cast<std::size_t>(j)];
      reflected(j) = m.gear_ratio * m.gear_ratio * m.rotor_inertia_kgm2;
    }
    // One pose (three sin/cos pairs) serves Ĝ and M: φ's pair is the pose's (cp, sp).
    const Arm::Pose pose = arm.pose(q);
    Terms t;
    // Ĝ: the feedforward at q̇ = 0 is Ĝ_g(q) alone.
    t.gravity = arm.feedforward_torque(pose, JointVector::Zero());
    // M and ∂M/∂q2, ∂M/∂q4 from RcmArm4::inertia's closed form (its comment has the terms).
    const float s = pose.sp, c = pose.cp;
    const float rho = q(3) + p.insertion_com_from_tip_m;
    const auto& pc = p.pitch_com_m;
    const auto& pi = p.pitch_inertia_kgm2;
    const float m2 = p.pitch_mass_kg, m3 = p.roll_mass_kg, m4 = p.insertion_mass_kg;
    const float d3 = p.roll_com_on_axis_m;
    const float perp = p.roll_inertia_perp_kgm2 + p.insertion_inertia_perp_kgm2;
    const float axial = p.roll_inertia_axial_kgm2 + p.insertion_inertia_axial_kgm2;
    const float a_s = m2 * pc(2) * pc(2) + pi(1) + m3 * d3 * d3 + m4 * rho * rho;
    const float a_c = m2 * pc(1) * pc(1) + pi(2) + axial - perp;
    const float a_sc = -2.0f * m2 * pc(1) * pc(2);
    const float m11 = p.yaw_inertia_kgm2 + m2 * pc(0) * pc(0) + perp + a_s * s * s + a_c * c * c + a_sc * s * c;
    const float m22 = m2 * (pc(1) * pc(1) + pc(2) * pc(2)) + pi(0) + m3 * d3 * d3 + m4 * rho * rho + perp;
    const float m12 = m2 * pc(0) * (pc(1) * s + pc(2) * c);
    const float m13 = -axial * c;
    const float v1 = qd(0), v2 = qd(1), v3 = qd(2), v4 = qd(3);
    t.momentum << (m11 + reflected(0)) * v1 + m12 * v2 + m13 * v3, m12 * v1 + (m22 + reflected(1)) * v2,
        m13 * v1 + (axial + reflected(2)) * v3, (m4 + reflected(3)) * v4;
    const float dM11 = 2.0f * (a_s - a_c) * s * c + a_sc * (c * c - s * s);
    const float dM12 = m2 * pc(0) * (pc(1) * c - pc(2) * s);
    const float dM13 = axial * s;
    t.velocity_product << 0.0f, 0.5f * dM11 * v1 * v1 + dM12 * v1 * v2 + dM13 * v1 * v3, 0.0f,
        m4 * rho * (s * s * v1 * v1 + v2 * v2);
    return t;
  }

 private:
  Joints p_tilde_{};
  Joints residual_{};
  std::array<std::uint32_t, static_cast<std::size_t>(n)> over_steps_{};
  bool running_ = false;
};

}  // namespace comanip::app
