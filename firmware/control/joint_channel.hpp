#pragma once
// The per-joint path of the law (DESIGN.md §2 steps 4–7), templated on the scalar: float on the
// Cortex-M4F and the host, fixed point on an FPU-less Cortex-M3. Everything here is per joint and
// needs no trigonometry or division, which is what makes a fixed-point version cheap.
#include "firmware/control/low_pass.hpp"
#include "firmware/control/pi_compensator.hpp"
#include "firmware/math/scalar.hpp"

namespace comanip::control {

// Discrete coefficients, computed from the gains when a parameter set is staged.
template <class S>
struct JointCoefficients {
  S beta;            // β
  S alpha_G;         // G(s): 1 − exp(−ω_c T)
  S kp;              // K_p
  S ki_T;            // K_i · T
  S damping;         // B
  S integral_bound;  // |I| ≤ this
};

template <class S>
struct JointCommand {
  S tau;       // the joint's command after limits (N·m or N)
  S eps;       // ε_τ = τ_d − τ_e
  S tau_c;     // τ_c = τ_d + C_τ ε (eq. 2's new command)
  bool limited;
};

template <class S>
class JointChannel {
 public:
  void reset() {
    filter_.reset(S{});
    pi_.reset(S{});
  }

  // Step 4: τ_d = β G(s) τ_s. (The filter state is the surgeon's filtered torque, independent of β.)
  S desired(S tau_s, const JointCoefficients<S>& c) { return desired(tau_s, c.beta, c.alpha_G); }
  // The same with β given apart: while β is ramped (ComanipLaw) it is not the set's.
  S desired(S tau_s, S beta, S alpha_G) { return beta * filter_.step(tau_s, alpha_G); }

  // Steps 5–7: ε = τ_d − τ_e; τ_c = τ_d + K_p ε + K_i ∫ε; τ = −B q̇ + feedforward + τ_c, limited to
  // [lo, hi]. `feedforward` is Ĝ_g(q) + Ĉ(q, q̇)q̇ of eq. 2. The same as tentative() then limit().
  JointCommand<S> command(S tau_d, S tau_e, S qd, S feedforward, S lo, S hi,
                          const JointCoefficients<S>& c) {
    return limit(tentative(tau_d, tau_e, qd, feedforward, c), lo, hi, c);
  }

  // command() in two halves, so that the control step can test the unlimited command against the
  // joint's limits before it computes them exactly (ComanipLaw::step): tentative() is the PI with
  // this sample's error integrated (the integral bounded on its own), nothing stored yet.
  struct Tentative {
    S tau_d, eps, without_integral, integral, tau;
  };
  Tentative tentative(S tau_d, S tau_e, S qd, S feedforward, const JointCoefficients<S>& c) const {
    return tentative(tau_d, tau_e, qd, feedforward, c.kp, c.ki_T, c.damping, c.integral_bound);
  }
  // The same with the four gains it reads given apart (the law's quick path keeps them packed:
  // law/joint_quick_path.hpp).
  Tentative tentative(S tau_d, S tau_e, S qd, S feedforward, S kp, S ki_T, S damping, S integral_bound) const {
    const S eps = tau_d - tau_e;
    const S without_integral = feedforward - damping * qd + tau_d + kp * eps;
    const S integral = pi_.tentative(eps, ki_T, integral_bound);
    return {tau_d, eps, without_integral, integral, without_integral + integral};
  }
  // The tentative integral accepted (what accept() stores; the quick path forms the rest itself).
  void accept_integral(const Tentative& t) { pi_.accept(t.integral); }
  // The tentative command inside [lo, hi]: accepted as it is (what limit() does then).
  JointCommand<S> accept(const Tentative& t, const JointCoefficients<S>& c) {
    pi_.accept(t.integral);
    return {t.tau, t.eps, t.tau_d + c.kp * t.eps + t.integral, false};
  }
  // Anti-windup: when the command would pass a limit and ε pushes further into it, the integral
  // keeps its value; the command is then clamped to [lo, hi].
  JointCommand<S> limit(const Tentative& t, S lo, S hi, const JointCoefficients<S>& c) {
    if (!(hi < t.tau || t.tau < lo)) return accept(t, c);  // inside (or NaN: passed on as it is)
    const S zero{};
    S integral = t.integral;
    S tau = t.tau;
    if ((hi < tau && zero < t.eps) || (tau < lo && t.eps < zero)) {
      integral = pi_.integral();  // do not integrate further into the limit
      tau = t.without_integral + integral;
    }
    pi_.accept(integral);
    return {math::clamp(tau, lo, hi), t.eps, t.tau_d + c.kp * t.eps + integral, true};
  }

  // The integral's storage, for the law's quick path on the Cortex-M4F, whose assembly block reads
  // it and stores the accepted value (law/joint_quick_path.hpp).
  S* integral_storage() { return pi_.storage(); }

  S filtered_tau_s() const { return filter_.value(); }
  S integral() const { return pi_.integral(); }

 private:
  LowPass<S> filter_;
  PiCompensator<S> pi_;
};

}  // namespace comanip::control
