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
// β may be ramped: a set staged with a BetaRampSpec of non-zero time does not step β at the swap
// but moves it from the β in force to the set's, linearly over that time or as fast as the force
// loop follows within an error bound (firmware/law/beta_ramp.hpp has the rule and the reason; the
// paper's experiment is a step; the CAN handler ramps by default, docs/can-protocol.md). Only β is
// ramped: the passivity gate's binding condition on β, B ≥ β(1 + K_p)ω_c M, is monotone in β, so a
// ramp between two accepted sets passes only through accepted values.
//
// The step evaluates these in forms prepared at stage() (docs/control-law.md "How the step
// evaluates it", docs/target-benchmarks.md): each sensor chain folded into one 6×9 map of the
// centred counts and R_insᵀg (sensing::fold_sensor), the arm's closed forms of Jᵀ, the tip force
// and Ĝ_g + Ĉq̇ (RcmArm4::pose/joint_torques/commanded_tip_force/feedforward_torque), the motor
// model's divisions taken once. The same law up to float rounding (the tests compare each form
// with the general one).
//
// JointScalar is the per-joint path's scalar (steps 4–7 but the ceiling): float, or fixed point for
// a core without an FPU. The arm model and the sensor pipelines run in float.
#include <Eigen/Core>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "firmware/control/joint_channel.hpp"
#include "firmware/control/motor_model.hpp"
#include "firmware/control/organ_force_ceiling.hpp"
#include "firmware/encoders/joint_encoder.hpp"
#include "firmware/law/beta_ramp.hpp"
#include "firmware/law/joint_quick_path.hpp"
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
  ParamError stage(const Params& p, float beta_ramp_s = 0.0f) { return stage(p, BetaRampSpec{beta_ramp_s, 0.0f}); }
  ParamError stage(const Params& p, const BetaRampSpec& beta_ramp) {
    if (pending_.load(std::memory_order_acquire)) return {ParamErrorCode::kBusy, "", -1};
    if (const ParamError e = validate(p)) return e;
    Compiled& c = sets_[1u - active_.load(std::memory_order_relaxed)];
    c.params = p;
    c.arm = Arm(p.config.arm);
    c.period_s = 1.0f / p.config.control_rate_Hz;
    c.tick_period_s = 1.0f / p.config.tick_rate_Hz;
    c.ticks_per_step = static_cast<std::uint32_t>(p.config.tick_rate_Hz / p.config.control_rate_Hz + 0.5f);
    c.beta_ramp = BetaRamp<n>::plan(beta_ramp, p.config.control_rate_Hz, p.gains);
    c.velocity_alpha = control::low_pass_alpha(p.config.velocity_cutoff_Hz, c.period_s);
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
      c.encoder[j] = {32u - p.config.encoders[j].counter_bits, p.config.encoders[j].position_per_count};
    }
    c.inv_period_s = 1.0f / c.period_s;
    c.bus_volts_per_count = p.config.bus_volts_per_count;
    c.bus_undervoltage_V = p.config.bus_undervoltage_V;
    c.duty_limit = p.config.duty_limit;
    c.organ_force_limit_N = p.gains.organ_force_limit_N;
    c.inv_step_s = 1.0f / (static_cast<float>(c.ticks_per_step) * c.tick_period_s);
    c.sensor1 = sensing::fold_sensor(p.config.sensor1, p.config.arm.sensor1_in_instrument);
    c.sensor2 = sensing::fold_sensor(p.config.sensor2, p.config.arm.sensor2_in_instrument);
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
      const auto& g = p.gains;
      const control::MotorConfig& m = p.config.motors[j];
      c.joint[j] = {{math::from_float<S>(g.beta),
                     math::from_float<S>(control::low_pass_alpha(g.filter_cutoff_Hz[j], c.period_s)),
                     math::from_float<S>(g.kp[j]),
                     math::from_float<S>(g.ki_per_s[j] * c.period_s),
                     math::from_float<S>(g.damping[j]),
                     math::from_float<S>(g.torque_limit[j])},
                    control::motor_coefficients(m),
                    g.torque_limit[j]};
      const JointPath& jp = c.joint[j];
      c.quick.joint[j] = {math::to_float(jp.gains.kp), math::to_float(jp.gains.ki_T), math::to_float(jp.gains.damping),
                          math::to_float(jp.gains.integral_bound), jp.motor.volts_per_torque,
                          jp.motor.back_emf_per_speed, jp.torque_limit};
      c.quick.current[j] = {m.current_zero_counts, m.amps_per_count, m.current_limit_A};
    }
    bool duty_test_applies = true;
    for (const JointPath& jp : c.joint) duty_test_applies = duty_test_applies && control::duty_test_applies(jp.motor);
    c.duty_test_bound = control::duty_test_bound(p.config.duty_limit, p.config.bus_undervoltage_V,
                                                 65535.0f * p.config.bus_volts_per_count, duty_test_applies);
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
    beta_ramp_.reset_statistics();
    last_tick_ = s.tick;
    referenced_ = true;
    ready_ = configured_;
  }

  // β as the step uses it (the ramped value while a ramp runs), and whether a ramp runs.
  float beta_now() const { return beta_ramp_.beta(); }
  bool beta_ramping() const { return beta_ramp_.running(); }
  // The ramp's state: its governor's rate, ε_τ's noise RMS as it measures it (reports, tests).
  const BetaRamp<n>& beta_ramp() const { return beta_ramp_; }

  // One control period: writes every field of `out` (the caller's record: nothing is zeroed first
  // or copied after; the control interrupt passes its own). `out` must not alias the law.
  void step(const Sample& s, Out& __restrict out) {
    Telemetry<n>& t = out.telemetry;
    if (pending_.load(std::memory_order_acquire)) {
      active_.store(1u - active_.load(std::memory_order_relaxed), std::memory_order_relaxed);
      const Compiled& next = sets_[active_.load(std::memory_order_relaxed)];
      in_force_ = &next;
      beta_ramp_.start(next.params.gains.beta, next.beta_ramp, !configured_);
      beta_S_ = math::from_float<S>(beta_ramp_.beta());
      configured_ = true;
      ready_ = referenced_;
      pending_.store(false, std::memory_order_release);
    }
    if (beta_ramp_.running()) {
      beta_ramp_.advance();
      beta_S_ = math::from_float<S>(beta_ramp_.beta());
    }
    if (!ready_) {  // configured_ && referenced_, kept as one flag (one load and test)
      out = Out{};
      t.tick = s.tick;
      t.status = configured_ ? kNotReset : kNotConfigured;
      return;
    }
    const Compiled& c = *in_force_;
    std::uint32_t status = 0;
    t.tick = s.tick;  // written here: the tick is not kept in a register (or on the stack) to the end

    // Time since the previous sample, from the tick (wraps safely as unsigned arithmetic); its
    // reciprocal, precomputed for the regular interval.
    const std::uint32_t dticks = s.tick - last_tick_;
    last_tick_ = s.tick;
    float inv_dt_s = c.inv_step_s;
    if (dticks != c.ticks_per_step) {
      status |= kTickIrregular;
      inv_dt_s = dticks == 0 ? c.inv_period_s : 1.0f / (static_cast<float>(dticks) * c.tick_period_s);
    }

    // Joint positions and velocities (α read once: the encoders' stores could alias it).
    JointVector q, qd;
    const float velocity_alpha = c.velocity_alpha;
#pragma GCC unroll 6
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      const encoders::JointEncoder::Reading e =
          encoders_[j].step(s.encoder_counts[j], c.encoder[j].shift, c.encoder[j].per_count, inv_dt_s, velocity_alpha);
      q(i) = e.position;
      qd(i) = e.velocity;
      t.q[j] = e.position;
      t.qd[j] = e.velocity;
    }
    const auto pose = c.arm.pose(q);
    const sensing::Mat3f& R = pose.R_instrument;

    // Steps 1–3, with the constant parts of the sensor chains folded in at stage().
    const sensing::Vec3f& g = c.arm.params().gravity_mps2;
    const sensing::Vec3f gravity_ins(R(0, 0) * g(0) + R(1, 0) * g(1) + R(2, 0) * g(2),
                                     R(0, 1) * g(0) + R(1, 1) * g(1) + R(2, 1) * g(2),
                                     R(0, 2) * g(0) + R(1, 2) * g(1) + R(2, 2) * g(2));
    // Both readings go straight into the record (−w_e, and −w_s at O2 whose moment T12 then
    // replaces with that of −w_u at O1: the one field written twice, cheaper than a copy).
    float* const organ = t.organ_on_instrument.data();
    float* const surgeon = t.surgeon_on_instrument.data();
    const sensing::FoldedPairSaturation saturated =
        sensing::read_folded_pair(c.sensor1, s.sensor1_counts, c.sensor2, s.sensor2_counts, R, gravity_ins, organ, surgeon);
    if ((saturated.sensor1 | saturated.sensor2) != 0u) {  // rare: one test on the way
      if (saturated.sensor1 != 0u) status |= kSensor1Saturated;
      if (saturated.sensor2 != 0u) status |= kSensor2Saturated;
    }
    // The rest of the step reads of the pose only c1, s1, cφ, sφ, q4, R2's second column and the
    // axis a: those two formed again from the four (RcmArm4::pitch_axes, the same products, so
    // the same bits), hidden behind math::opaque so that the compiler does not keep the first ones.
    // R_ins and g_ins then die with the sensor blocks, and five values instead of about ten stay
    // live across them (fewer stored to the stack and reloaded: docs/target-benchmarks.md).
    auto k = pose;
    math::opaque(k.c1, k.s1, k.cp, k.sp, k.q4);
    Arm::pitch_axes(k);
    const sensing::Vec3f a = k.R_instrument.col(2);
    // T12: −w_u = [f; m − O2O1 × f] with O2O1 = |O2O1| a.
    const sensing::Vec3f f_u(surgeon[0], surgeon[1], surgeon[2]);
    const sensing::Vec3f m_u =
        sensing::Vec3f(surgeon[3], surgeon[4], surgeon[5]) - (c.arm.params().handle_to_tip_m * a).cross(f_u);
    const JointVector tau_s = c.arm.joint_torques(k, f_u, m_u);
    // τ_e = Jᵀ w_e of w_e = −(−w_e): Jᵀ is linear and a negation exact, so the same bits as
    // −Jᵀ(−w_e), with the negations where the compiler folds them into the products.
    const JointVector tau_e = c.arm.joint_torques(k, sensing::Vec3f(-organ[0], -organ[1], -organ[2]),
                                                  sensing::Vec3f(-organ[3], -organ[4], -organ[5]));
    for (std::size_t r = 0; r < 3; ++r) t.surgeon_on_instrument[3 + r] = m_u(static_cast<Eigen::Index>(r));

    // Step 4: τ_d = β G τ_s per joint, then the organ-force ceiling on the vector.
    JointVector tau_d;
    const S beta = beta_S_;  // read once (the filters' stores could alias it)
#pragma GCC unroll 6
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      tau_d(i) = math::to_float(
          channels_[j].desired(math::from_float<S>(tau_s(i)), beta, c.joint[j].gains.alpha_G));
      t.tau_s[j] = tau_s(i);
      t.tau_e[j] = tau_e(i);
    }
    const auto tip = c.arm.commanded_tip_force(k, tau_d);
    const float force_limit = c.organ_force_limit_N;
    // The scale limit/|f_d| (0 where singular) is below 1 exactly when |f_d| > limit: the limit is a
    // validated 0.1–40 N, the nearest float above it lies at least 2^-24 of it away, so the quotient
    // rounds to 1 − 2^-24 at most (and an infinite |f_d| gives 0). The comparison decides alone.
    if (tip.singular || tip.norm > force_limit) {
      if (tip.singular) status |= kKinematicSingular;
      status |= kForceCeiling;
      tau_d *= tip.singular ? 0.0f : force_limit / tip.norm;
    }
    // The record's copy is what the joint path reads (law/joint_quick_path.hpp).
#pragma GCC unroll 6
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) t.tau_d[j] = tau_d(static_cast<Eigen::Index>(j));

    // Steps 5–7 (out of line: joint_commands()).
    t.tip_force_command_N = tip.norm;
    status |= joint_commands(s, out, k.c1, k.s1, k.cp, k.sp, k.q4);
    t.status = status;
    t.beta = beta_ramp_.beta();
    beta_ramp_.observe(t.eps, c.beta_ramp);  // ε_τ's statistics, or the ramp's rate for the next step
  }

  // step(s, out) into a new record (the simulator, the tests; the interrupt uses the form above).
  Out step(const Sample& s) {
    Out out;
    step(s, out);
    return out;
  }

  // The arm model in force (for tare and homing, outside the interrupt).
  const Arm& arm() const { return sets_[active_.load(std::memory_order_relaxed)].arm; }

 private:
  // Steps 5–7 of the step for every joint, from the record's q̇, τ_d and τ_e and the pose's five
  // scalars: the feedforward Ĝ_g + Ĉq̇, the bus voltage, the commands and duties into the record
  // and `out`, the currents; returns the status bits it finds (kBusUndervoltage, kTorqueLimited,
  // kOverCurrent, kNonFinite). A function of its own (out of line, rcm_law.cpp) so that GCC
  // allocates its registers apart from the first half's: the quick path's assembly block uses 25
  // of the FPU's 32 registers, and inline in step() it spoils the allocation of the whole step
  // (values spilled to the stack around the sensor blocks, the joint vectors kept in memory:
  // docs/target-benchmarks.md has the counts). The call costs ≈10 instructions.
  //
  // The quick path first, for every joint (law/joint_quick_path.hpp: one assembly block on the
  // Cortex-M4F): the PI's tentative command and its duty, accepted as they are where the command
  // lies inside the joint's reachable torque (its limit, and what the bus gives at this speed) —
  // the duty tells, with a margin of a few millionths (control::duty_certainly_reachable) — and the
  // motor currents. A joint it does not accept (rare: a limit near, undervoltage, a NaN; and every
  // joint of the fixed-point path) comes back in `slow`, its state untouched; the exact path then
  // forms the range and lets the anti-windup decide, and only it can limit, so the flag is set
  // there. The same command and duty bit for bit as forming the range every step (the quick test
  // never passes a command outside it, and inside it limit() accepts it as it is and the duty
  // clamp is idle).
  [[gnu::noinline]] std::uint32_t joint_commands(const Sample& s, Out& __restrict out, float c1, float s1, float cp,
                                                 float sp, float q4) {
    const Compiled& c = *in_force_;
    Telemetry<n>& t = out.telemetry;
    std::uint32_t status = 0;
    typename Arm::Pose k;
    k.c1 = c1;
    k.s1 = s1;
    k.cp = cp;
    k.sp = sp;
    k.q4 = q4;
    // R2's second column and the axis formed again from the four (the same products as pose(), so
    // the same bits): passing them as six more arguments measured the same count and 24 B more.
    Arm::pitch_axes(k);
    const JointVector feedforward =
        c.arm.feedforward_torque(k, Eigen::Map<const JointVector>(t.qd.data()), c.arm.loaded_step_constants());
    std::array<float, static_cast<std::size_t>(n)> ff;
#pragma GCC unroll 6
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) ff[j] = feedforward(static_cast<Eigen::Index>(j));
    const float bus_V = static_cast<float>(s.bus_voltage_counts) * c.bus_volts_per_count;
    t.bus_V = bus_V;
    const bool undervoltage = !(bus_V >= c.bus_undervoltage_V);
    if (undervoltage) status |= kBusUndervoltage;
    const float inv_bus_V = undervoltage ? 0.0f : 1.0f / bus_V;
    // The quick test's bound (0 in undervoltage: never passes) and its back-EMF weight 2^-18/V_bus.
    const QuickJointScalars scalars{inv_bus_V, control::kDutyTestMargin * inv_bus_V,
                                    undervoltage ? 0.0f : c.duty_test_bound};
    std::uint32_t slow = (1u << n) - 1u;
    // The over-current test as one sign test: limit − |i| is negative exactly where |i| > limit
    // (|i| = limit gives +0, not over), and i is finite (a count times finite validated
    // coefficients), so the sign bits OR-ed over the joints say whether any joint is over.
    std::uint32_t current_excess_bits = 0;
    if constexpr (std::is_same_v<S, float>) {
      QuickJointResult r;
      if constexpr (n == 4) {
        r = quick_joint_path(c.quick, scalars, ff, channels_, s.motor_current_counts, t, out.duty, slow_ff_);
      } else {
        r = quick_joint_path_reference<n>(c.quick, scalars, ff, channels_, s.motor_current_counts, t, out.duty,
                                          slow_ff_);
      }
      slow = r.slow;
      current_excess_bits = r.current_excess_bits;
    } else {
      slow_ff_ = ff;
      current_excess_bits = motor_currents<n>(c.quick, s.motor_current_counts, t);
    }
    // The undervoltage flag again, through math::opaque: GCC would otherwise duplicate everything
    // from its first test to the ones below (the quick path's block, which it counts as one
    // statement, included) to know it along each path: 700 B of flash for nothing.
    std::uint32_t undervoltage_again = undervoltage ? 1u : 0u;
    math::opaque(undervoltage_again);
    // The exact path's commands, summed: τ is finite and within the joint's range, or NaN (the
    // limits pass a NaN on and clamp anything else, ±Inf included), so the sum is NaN exactly where
    // a τ is; then x − x is +0 for a finite x and NaN otherwise: one comparison for all joints. The
    // quick path's need no term (it accepts only a finite τ and d), nor do the duties: d is NaN
    // exactly where τ is (q̇ and 1/V_bus are finite) and never infinite (clamped).
    float nonfinite_probe = 0.0f;
    // The exact path reads its inputs from the record and slow_ff_ (where the quick path left
    // them), not from values kept in registers across the block.
    if (slow != 0u) {
      const float bus_for_range = undervoltage_again != 0u ? 0.0f : bus_V;
      // One copy of the exact path for all joints (rare; unrolled it would be four).
#pragma GCC unroll 1
      for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
        if ((slow & (1u << j)) == 0u) continue;
        const JointPath& jp = c.joint[j];
        const float qd_j = t.qd[j];
        const typename control::JointChannel<S>::Tentative tent = channels_[j].tentative(
            math::from_float<S>(t.tau_d[j]), math::from_float<S>(t.tau_e[j]), math::from_float<S>(qd_j),
            math::from_float<S>(slow_ff_[j]), jp.gains);
        const control::TorqueRange range =
            control::reachable_torque(jp.motor, qd_j, bus_for_range, c.duty_limit, jp.torque_limit);
        const control::JointCommand<S> cmd =
            channels_[j].limit(tent, math::from_float<S>(range.lo), math::from_float<S>(range.hi), jp.gains);
        if (cmd.limited) status |= kTorqueLimited;
        const float tau = math::to_float(cmd.tau);
        const float emf_V = jp.motor.back_emf_per_speed * qd_j;
        // Under undervoltage inv_bus_V = 0 makes d ±0 (q̇ is finite, so NaN only where τ is not,
        // which the probe catches): the duties are then written +0 below.
        const float d =
            math::clamp_abs(control::duty_for_torque_emf(jp.motor, tau, emf_V, scalars.inv_bus_V), c.duty_limit);
        nonfinite_probe += tau;
        out.duty[j] = d;
        t.duty[j] = d;
        t.tau[j] = tau;
        t.eps[j] = math::to_float(cmd.eps);
      }
    }
    if ((current_excess_bits >> 31) != 0u) status |= kOverCurrent;
    const bool nonfinite = !(nonfinite_probe - nonfinite_probe == 0.0f);
    if (nonfinite) status |= kNonFinite;
    if (nonfinite || undervoltage_again != 0u) {
      out.duty.fill(0.0f);
      t.duty.fill(0.0f);
    }
    return status;
  }

  // Everything the exact per-joint path of a step reads, in one record a joint (the quick path's
  // share is packed again in Compiled::quick).
  struct JointPath {
    control::JointCoefficients<S> gains;
    control::MotorCoefficients motor;
    float torque_limit;
  };
  // A joint's encoder as the step reads it: the wrap shift 32 − counter_bits, and position_per_count.
  struct EncoderPath {
    std::uint32_t shift;
    float per_count;
  };
  // The step's fields first: VLDR reaches 1,020 bytes from a base, so what the step reads sits
  // within that of the set's start (the arm's step constants, the per-joint records, the scalars),
  // the folded sensors (read through their own base) after, the full parameter set last.
  struct Compiled {
    Arm arm{};
    std::array<EncoderPath, static_cast<std::size_t>(n)> encoder{};
    std::array<JointPath, static_cast<std::size_t>(n)> joint{};
    QuickJointTable<n> quick{};  // the quick path's coefficients and the current sense, packed
    float inv_period_s = 0.0f;  // 1/period_s
    float inv_step_s = 0.0f;    // 1/(ticks_per_step · tick_period_s): the regular interval's
    float period_s = 0.0f;
    float tick_period_s = 0.0f;
    float velocity_alpha = 0.0f;
    std::uint32_t ticks_per_step = 1;
    // Copies of params' bus and ceiling fields, for the same reason.
    float bus_volts_per_count = 0.0f, bus_undervoltage_V = 0.0f, duty_limit = 0.0f, organ_force_limit_N = 0.0f;
    float duty_test_bound = 0.0f;  // control::duty_test_bound: D (1 − 2^-18), or 0 outside its envelope
    sensing::FoldedSensor sensor1{}, sensor2{};
    BetaRampPlan<n> beta_ramp{};  // how β reaches this set's at the swap
    Params params{};
  };

  // The interrupt's state first, the two parameter sets (≈2.4 KB each) last: the step's loads and
  // stores of its state then reach it from `this` with an immediate offset (below 4 KB).
  std::atomic<std::uint32_t> active_{0};
  // &sets_[active_], the step's own copy: one load where GCC otherwise re-forms this + active_ ×
  // sizeof(Compiled) (four instructions) after each register spill. (The law is neither copied
  // nor moved: its atomics forbid both, so the pointer stays into this object.)
  const Compiled* in_force_ = &sets_[0];
  std::atomic<bool> pending_{false};
  bool staged_ = false;
  bool configured_ = false;
  bool referenced_ = false;
  // configured_ && referenced_, for the step's one test: set where either is (the swap in step(),
  // and reset(), which runs in the step's context as it rewrites the encoders and channels).
  bool ready_ = false;
  std::uint32_t last_tick_ = 0;
  BetaRamp<n> beta_ramp_;                    // β in force and its ramp (interrupt-owned)
  S beta_S_ = math::from_float<S>(1.0f);     // beta_ramp_.beta() in the joint path's scalar
  std::array<encoders::JointEncoder, static_cast<std::size_t>(n)> encoders_{};
  std::array<control::JointChannel<S>, static_cast<std::size_t>(n)> channels_{};
  // The feedforward of the joints the quick path leaves to the exact path (it stores them only for
  // those, out of its way: joint_commands() keeps the feedforward in registers).
  std::array<float, static_cast<std::size_t>(n)> slow_ff_{};
  std::array<Compiled, 2> sets_{};
};

}  // namespace comanip::law
