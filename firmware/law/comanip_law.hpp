#pragma once
// The augmented-comanipulation law of Cagneau et al. (ICINCO 2008), as written out in DESIGN.md §2:
// one stateful object whose step() the board's control interrupt and the simulator both call.
//
//   1. sensors:   counts → volts → − bias → calibration → − carried weight → F_r   (sensing/)
//                 sensor 1 → −w_e at O1, sensor 2 → −w_s at O2
//   2. transport: −w_u = T12 (−w_s)                                               (paper §2.1)
//   3. torques:   τ_s = Jᵀ(q)(−w_u),  τ_e = Jᵀ(q) w_e                             (eq. 1)
//   4. τ_d = β G(s) τ_s, then the organ-force ceiling                              (eq. 5–7)
//   5. ε_τ = τ_d − τ_e
//   6. τ_c = τ_d + C_τ(s) ε_τ,  C_τ = K_p + K_i/s, anti-windup                       (eq. 4)
//   7. τ = −B q̇ + Ĝ_g(q) + Ĉ(q, q̇)q̇ + τ_c, limited, → motor voltage → duty          (eq. 2)
//
// Parameters change only between steps: stage() validates a whole set and compiles it into the
// inactive half of a double buffer (outside the interrupt); commit() asks the next step() to swap
// it in. The step allocates nothing, calls nothing virtual and runs in constant time.
//
// JointScalar is the per-joint path's scalar (steps 4–7 but the ceiling): float, or fixed point for
// a core without an FPU. The arm model and the sensor pipelines run in float.
#include <Eigen/Core>
#include <array>
#include <atomic>
#include <cstdint>

#include "firmware/control/joint_channel.hpp"
#include "firmware/control/motor_model.hpp"
#include "firmware/control/organ_force_ceiling.hpp"
#include "firmware/encoders/joint_encoder.hpp"
#include "firmware/law/law_io.hpp"
#include "firmware/law/law_params.hpp"
#include "firmware/math/scalar.hpp"
#include "firmware/sensing/ft_sensor.hpp"
#include "firmware/sensing/wrench_transport.hpp"

namespace comanip::law {

template <class Arm, class JointScalar = float>
class ComanipLaw {
 public:
  static constexpr int n = Arm::kJoints;
  static_assert(n >= 1 && n <= 6, "the law is written for 1..6 joints");
  using Params = LawParams<n, typename Arm::Params>;
  using Sample = RawSample<n>;
  using Out = Outputs<n>;
  using JointVector = Eigen::Matrix<float, n, 1>;
  using S = JointScalar;

  // Validates `p` as a whole and prepares it; the active set is untouched whatever the outcome.
  // Not for the interrupt (it computes exponentials and a determinant).
  ParamError stage(const Params& p) {
    if (pending_.load(std::memory_order_acquire)) return {ParamErrorCode::kBusy, "", -1};
    if (const ParamError e = validate(p)) return e;
    Compiled& c = sets_[1u - active_.load(std::memory_order_relaxed)];
    c.params = p;
    c.arm = Arm(p.config.arm);
    c.period_s = 1.0f / p.config.control_rate_Hz;
    c.tick_period_s = 1.0f / p.config.tick_rate_Hz;
    c.ticks_per_step = static_cast<std::uint32_t>(p.config.tick_rate_Hz / p.config.control_rate_Hz + 0.5f);
    c.velocity_alpha = control::low_pass_alpha(p.config.velocity_cutoff_Hz, c.period_s);
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
      const auto& g = p.gains;
      c.joint[j] = {math::from_float<S>(g.beta),
                    math::from_float<S>(control::low_pass_alpha(g.filter_cutoff_Hz[j], c.period_s)),
                    math::from_float<S>(g.kp[j]),
                    math::from_float<S>(g.ki_per_s[j] * c.period_s),
                    math::from_float<S>(g.damping[j]),
                    math::from_float<S>(g.torque_limit[j])};
    }
    staged_ = true;
    return {};
  }

  // Swap the staged set in at the start of the next step. False if nothing is staged.
  bool commit() {
    if (!staged_) return false;
    staged_ = false;
    pending_.store(true, std::memory_order_release);
    return true;
  }
  bool commit_pending() const { return pending_.load(std::memory_order_acquire); }
  bool configured() const { return configured_; }
  // The set in force (read it outside the interrupt only).
  const Params& active_params() const { return sets_[active_.load(std::memory_order_relaxed)].params; }

  // References the encoders: `s` is taken as the sample at joint position q (after homing), and
  // all filter and integrator state is cleared.
  void reset(const Sample& s, const JointVector& q) {
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
      encoders_[j].reset(s.encoder_counts[j], q(static_cast<Eigen::Index>(j)));
      channels_[j].reset();
    }
    last_tick_ = s.tick;
    referenced_ = true;
  }

  Out step(const Sample& s) {
    if (pending_.load(std::memory_order_acquire)) {
      active_.store(1u - active_.load(std::memory_order_relaxed), std::memory_order_relaxed);
      configured_ = true;
      pending_.store(false, std::memory_order_release);
    }
    Out out{};
    Telemetry<n>& tm = out.telemetry;
    tm.tick = s.tick;
    if (!configured_) {
      tm.status = kNotConfigured;
      return out;
    }
    if (!referenced_) {
      tm.status = kNotReset;
      return out;
    }
    const Compiled& c = sets_[active_.load(std::memory_order_relaxed)];
    const auto& cfg = c.params.config;
    std::uint32_t status = 0;

    // Time since the previous sample, from the tick (wraps safely as unsigned arithmetic).
    const std::uint32_t dticks = s.tick - last_tick_;
    last_tick_ = s.tick;
    if (dticks != c.ticks_per_step) status |= kTickIrregular;
    const float dt_s = dticks == 0 ? c.period_s : static_cast<float>(dticks) * c.tick_period_s;

    // Joint positions and velocities.
    JointVector q, qd;
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      encoders_[j].update(s.encoder_counts[j], cfg.encoders[j], dt_s, c.velocity_alpha);
      q(i) = encoders_[j].position(cfg.encoders[j]);
      qd(i) = encoders_[j].velocity();
    }
    const auto kin = c.arm.kinematics(q);
    const auto& g = cfg.arm.gravity_mps2;

    // Steps 1–3.
    const sensing::FtReading organ = sensing::read_wrench(cfg.sensor1, s.sensor1_counts, kin.R_sensor1, g);
    const sensing::FtReading surgeon = sensing::read_wrench(cfg.sensor2, s.sensor2_counts, kin.R_sensor2, g);
    if (organ.saturated) status |= kSensor1Saturated;
    if (surgeon.saturated) status |= kSensor2Saturated;
    const sensing::Vec6f minus_w_u = sensing::transport_o2_to_o1(surgeon.wrench_r, kin.o2_to_o1_m);
    const JointVector tau_s = kin.jacobian.transpose() * minus_w_u;
    const JointVector tau_e = -(kin.jacobian.transpose() * organ.wrench_r);

    // Step 4: τ_d = β G τ_s per joint, then the organ-force ceiling on the vector.
    JointVector tau_d;
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      tau_d(i) = math::to_float(channels_[j].desired(math::from_float<S>(tau_s(i)), c.joint[j]));
    }
    const control::CeilingResult ceiling = control::organ_force_ceiling<n>(
        kin.jacobian.template topRows<3>(), tau_d, c.params.gains.organ_force_limit_N);
    if (ceiling.singular) status |= kKinematicSingular;
    if (ceiling.scale < 1.0f) {
      status |= kForceCeiling;
      tau_d *= ceiling.scale;
    }

    // Steps 5–7.
    const JointVector feedforward = c.arm.gravity_torque(kin) + c.arm.coriolis_torque(kin, qd);
    const float bus_V = static_cast<float>(s.bus_voltage_counts) * cfg.bus_volts_per_count;
    const bool undervoltage = !(bus_V >= cfg.bus_undervoltage_V);
    if (undervoltage) status |= kBusUndervoltage;
    bool finite = true;
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      const control::MotorConfig& motor = cfg.motors[j];
      const control::TorqueRange range = control::reachable_torque(
          motor, qd(i), undervoltage ? 0.0f : bus_V, cfg.duty_limit, c.params.gains.torque_limit[j]);
      const control::JointCommand<S> cmd = channels_[j].command(
          math::from_float<S>(tau_d(i)), math::from_float<S>(tau_e(i)), math::from_float<S>(qd(i)),
          math::from_float<S>(feedforward(i)), math::from_float<S>(range.lo),
          math::from_float<S>(range.hi), c.joint[j]);
      const float tau = math::to_float(cmd.tau);
      if (cmd.limited) status |= kTorqueLimited;
      float duty = undervoltage ? 0.0f : control::duty_for_torque(motor, tau, qd(i), bus_V);
      duty = math::clamp(duty, -cfg.duty_limit, cfg.duty_limit);
      finite = finite && std::isfinite(duty) && std::isfinite(tau);
      out.duty[j] = duty;

      const float current = control::motor_current_A(motor, s.motor_current_counts[j]);
      if (!(std::fabs(current) <= motor.current_limit_A)) status |= kOverCurrent;

      tm.q[j] = q(i);
      tm.qd[j] = qd(i);
      tm.tau_s[j] = tau_s(i);
      tm.tau_e[j] = tau_e(i);
      tm.tau_d[j] = tau_d(i);
      tm.eps[j] = math::to_float(cmd.eps);
      tm.tau[j] = tau;
      tm.current_A[j] = current;
    }
    if (!finite) {
      status |= kNonFinite;
      out.duty.fill(0.0f);
    }
    tm.duty = out.duty;
    tm.status = status;
    tm.beta = c.params.gains.beta;
    tm.bus_V = bus_V;
    tm.tip_force_command_N = ceiling.tip_force_N;
    for (int k = 0; k < 6; ++k) {
      tm.organ_on_instrument[static_cast<std::size_t>(k)] = organ.wrench_r(k);
      tm.surgeon_on_instrument[static_cast<std::size_t>(k)] = minus_w_u(k);
    }
    return out;
  }

  // The arm model in force (for tare and homing, outside the interrupt).
  const Arm& arm() const { return sets_[active_.load(std::memory_order_relaxed)].arm; }

 private:
  struct Compiled {
    Params params{};
    Arm arm{};
    std::array<control::JointCoefficients<S>, static_cast<std::size_t>(n)> joint{};
    float period_s = 0.0f;
    float tick_period_s = 0.0f;
    float velocity_alpha = 0.0f;
    std::uint32_t ticks_per_step = 1;
  };

  std::array<Compiled, 2> sets_{};
  std::atomic<std::uint32_t> active_{0};
  std::atomic<bool> pending_{false};
  bool staged_ = false;
  bool configured_ = false;
  bool referenced_ = false;
  std::uint32_t last_tick_ = 0;
  std::array<encoders::JointEncoder, static_cast<std::size_t>(n)> encoders_{};
  std::array<control::JointChannel<S>, static_cast<std::size_t>(n)> channels_{};
};

}  // namespace comanip::law
