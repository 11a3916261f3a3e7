#pragma once
// How β moves from the value in force to a newly committed set's (law::ComanipLaw calls this at
// the swap and in every step). Four kinds, chosen by BetaRampSpec:
//
//   - a step (time 0): β jumps at the swap, as in the paper's experiment (its Figures 5–7);
//   - linear (error_bound 0, transfer 0): β = from + (to − from)·k/N over N = time·f_control steps,
//     exactly `to` at the last one;
//   - bumpless (error_bound 0, transfer c > 0; the board's default over CAN): the same line, and
//     during it and kTransferHold_s after it the PI's integral takes over c times each step's change
//     of the surgeon's filtered torque G τ_s (ComanipLaw::step: I ← I − c·Δ(G τ_s)). Why: at rest
//     the integral holds −τ_s (τ = τ_d + I = τ_e − τ_s, τ_d = β G τ_s = τ_e), i.e. I = −G τ_s for
//     every β and every hand. What a β change moves is τ_s: with the hand holding its position
//     (τ_e kept) by τ_e·(1/β₁ − 1/β₀), with the hand holding its force not at all. The integral
//     would follow at the rate K_i·ε_τ — seconds (the loop's slow mode, 2.3 s at β = 0.1 with the
//     reference gains); coupled to G τ_s it follows as fast as G does, and it needs no model of the
//     hand: whatever τ_s does, I moves with it. c < 1 because the coupled loop, with the hand
//     between the two extremes, overshoots at c = 1 (docs/control-law.md "β changes" has the
//     measurements); the rest, (1 − c) of the move, is the integral's own;
//   - error-bounded (error_bound > 0): the line, travelled at a rate the force loop can follow.
//     During a change the integral moves by τ_e·|1/β₁ − 1/β₀| with the hand holding its position,
//     at K_i·ε_τ, so a ramp over T costs an error of about τ_e·|1/β₁ − 1/β₀|/(K_i·T). The ramp
//     advances at the full rate 1/N per step while the low-passed ε_τ stays near its mean, slows in
//     proportion as it approaches `error_bound` × the noise RMS of ε_τ measured before the change,
//     and never goes slower than kSlowestRate of the full rate (so it always ends: within
//     time/kSlowestRate). It keeps ε_τ small at the price of tens of seconds.
//
// The passivity gate's binding condition, B ≥ β(1 + K_p)ω_c M, is monotone in β, so any path
// between two accepted values stays accepted (docs/passivity.md): the rate does not matter to it.
// The bumpless kind also changes the loop while it runs: for about 3 s the feedforward of G τ_s
// falls from β(1 + K_p) to β(1 + K_p) − c. The gate does not analyse that window (docs/control-law.md
// "β changes": what holds, and what is open).
//
// Cost in the interrupt: out of a ramp, a step keeps one joint's sample or updates one joint's
// running mean and noise of ε_τ (round robin, each joint every kStatsEvery-th step: a few
// multiply-adds); during an error-bounded ramp, a one-pole filter and a comparison a
// joint, and at its start one square root and division a joint; during a bumpless transfer a
// multiply-add and a clamp a joint (in the law). Nothing else, no allocation.
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>

#include "firmware/math/static_for.hpp"

namespace comanip::law {

// What a stage() asks of β (docs/can-protocol.md "β ramps").
struct BetaRampSpec {
  float time_s = 0.0f;       // 0: a step; linear and bumpless: the ramp's time; error-bounded: its shortest time
  float error_bound = 0.0f;  // 0: linear or bumpless; > 0: ε_τ kept within this many noise RMS
  float transfer = 0.0f;     // bumpless (with error_bound 0, time > 0): the fraction c of Δ(G τ_s) the integral takes
};

// The bumpless kind's fraction (the board's default over CAN, can::LinkParams::beta_ramp()).
inline constexpr float kBumplessTransfer = 0.5f;
// A bumpless ramp over `time_s`.
constexpr BetaRampSpec bumpless_ramp(float time_s) { return {time_s, 0.0f, kBumplessTransfer}; }

// A spec made ready for the step at stage() (times in steps, filters as coefficients).
template <int n>
struct BetaRampPlan {
  std::uint32_t steps = 0;           // N at the full rate; 0: a step
  float error_bound = 0.0f;          // 0: linear
  float transfer = 0.0f;             // bumpless: c (0: none)
  std::uint32_t transfer_steps = 0;  // bumpless: the steps the integral is coupled (the ramp's and the hold's)
  float eps_alpha = 0.0f;            // the governor's low-pass of ε_τ (kEpsCutoff_Hz)
  float stats_alpha = 0.0f;          // ε_τ's running noise (kStatsTime_s), per update
  float mean_alpha = 0.0f;           // ε_τ's running mean (kMeanTime_s), per update
  std::array<float, static_cast<std::size_t>(n)> noise_floor{};  // the noise RMS is never taken below this (per joint, N·m or N)
};

template <int n>
class BetaRamp {
 public:
  // The governor's filter of ε_τ: fast against the force loop's ≈1 s, slow against the sensors'
  // noise (a 10 Hz one-pole passes 5.6 % of white noise's RMS at 10 kHz).
  static constexpr float kEpsCutoff_Hz = 10.0f;
  // ε_τ's statistics before a change, each joint's sampled every 8th step (and the step before,
  // for the noise): its noise RMS over about a second; its mean over 0.1 s, the level the ramp
  // starts from (longer, and a mean still carries the tail of the last transient: over 1 s it sat
  // 0.9σ off the last second's mean 3.5 s after a push settled; 0.1 s of samples every 8th step
  // leave the mean 6 % of σ of noise). The joints take turns, two steps each (round robin): joint
  // j's pair is steps 2j + 1 and 2j + 2 of each cycle of kStatsEvery, so a step does at most one
  // joint's update (the step's worst case), and kStatsEvery ≥ 2n leaves every joint a turn.
  static constexpr float kStatsTime_s = 1.0f;
  static constexpr float kMeanTime_s = 0.1f;
  static constexpr std::uint32_t kStatsEvery = 2 * n > 8 ? 2 * n : 8;
  // The slowest an error-bounded ramp goes, as a fraction of its full rate.
  static constexpr float kSlowestRate = 0.02f;
  // How long after a bumpless ramp's line ends the integral stays coupled to G τ_s: G τ_s itself
  // still moves then (five of G's time constants at 2 Hz are 0.4 s; the loop's coupled mode with
  // the hand and the organ, ≈ 1 s at β = 0.1, is what this covers).
  static constexpr float kTransferHold_s = 2.5f;
  // A joint's noise floor as a fraction of its torque limit: 3 N·m → 0.3 mN·m, 20 N → 2 mN, below
  // a sensor count's share (≈ 1 mN·m, ≈ 10 mN); a noise-free sensor still lets a ramp advance.
  static constexpr float kNoiseFloorOfLimit = 1e-4f;

  template <class Gains>
  static BetaRampPlan<n> plan(const BetaRampSpec& spec, float control_rate_Hz, const Gains& gains) {
    BetaRampPlan<n> p;
    // A non-finite or negative time is a step; the count is bounded (a ramp of at most a day).
    const float steps = spec.time_s > 0.0f ? spec.time_s * control_rate_Hz + 0.5f : 0.0f;
    p.steps = steps < 8.64e8f ? static_cast<std::uint32_t>(steps) : 864000000u;
    p.error_bound = spec.error_bound > 0.0f && std::isfinite(spec.error_bound) ? spec.error_bound : 0.0f;
    // A transfer only with a linear line (a step is the paper's; an error-bounded ramp measures
    // ε_τ, which the coupling would change under it), and never more than the whole of Δ(G τ_s).
    if (p.steps > 0u && p.error_bound == 0.0f && spec.transfer > 0.0f && std::isfinite(spec.transfer)) {
      p.transfer = spec.transfer < 1.0f ? spec.transfer : 1.0f;
      p.transfer_steps = p.steps + static_cast<std::uint32_t>(kTransferHold_s * control_rate_Hz + 0.5f);
    }
    constexpr float kTwoPi = 6.28318530717958647692f;
    p.eps_alpha = 1.0f - std::exp(-kTwoPi * kEpsCutoff_Hz / control_rate_Hz);
    p.stats_alpha = 1.0f - std::exp(-static_cast<float>(kStatsEvery) / (kStatsTime_s * control_rate_Hz));
    p.mean_alpha = 1.0f - std::exp(-static_cast<float>(kStatsEvery) / (kMeanTime_s * control_rate_Hz));
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j)
      p.noise_floor[j] = kNoiseFloorOfLimit * gains.torque_limit[j];
    return p;
  }

  // At a swap: β steps to `to`, or a ramp from the β in force starts. `first`: the first set in
  // force always steps (there is nothing to ramp from). A set that changes other gains during a
  // ramp to its own β lets the ramp run on; a new β starts a new ramp from the β in use.
  void start(float to, const BetaRampPlan<n>& plan, bool first) {
    if (!first && running() && to == to_) return;
    const float from = beta();
    if (first || plan.steps == 0u || from == to) {
      set(to);
      left_.store(0u, std::memory_order_relaxed);
      transfer_left_ = 0u;
      return;
    }
    transfer_ = plan.transfer;
    // advance() takes one at the swap's own step: coupled on transfer_steps steps from that one.
    transfer_left_ = plan.transfer_steps != 0u ? plan.transfer_steps + 1u : 0u;
    from_ = from;
    to_ = to;
    steps_ = plan.steps;
    stats_count_ = 0;  // after the ramp the statistics resume with a fresh pair (none straddles it)
    bounded_ = plan.error_bound > 0.0f;
    if (bounded_) {
      eps_alpha_ = plan.eps_alpha;
      progress_ = 0u;
      increment_ = kFull / plan.steps > 0u ? kFull / plan.steps : 1u;
      for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
        eps_filtered_[j] = eps_mean_[j];
        const float rms = std::sqrt(eps_var_[j] > 0.0f ? eps_var_[j] : 0.0f);
        inv_allowed_[j] = 1.0f / (plan.error_bound * (rms > plan.noise_floor[j] ? rms : plan.noise_floor[j]));
      }
      rate_ = 1.0f;
    }
    left_.store(plan.steps, std::memory_order_relaxed);  // non-zero while running (bounded: a flag)
  }

  // Before a step's torques: β for this step.
  void advance() {
    if (transfer_left_ != 0u) --transfer_left_;
    if (left_.load(std::memory_order_relaxed) == 0u) return;
    if (bounded_) {
      progress_ += static_cast<std::uint32_t>(rate_ * static_cast<float>(increment_));
      if (progress_ >= kFull) return finish();
      set(from_ + (to_ - from_) * (static_cast<float>(progress_) * (1.0f / static_cast<float>(kFull))));
      return;
    }
    const std::uint32_t left = left_.load(std::memory_order_relaxed) - 1u;
    if (left == 0u) return finish();
    left_.store(left, std::memory_order_relaxed);
    const float done = static_cast<float>(steps_ - left) / static_cast<float>(steps_);
    set(from_ + (to_ - from_) * done);
  }

  // After a step, its ε_τ per joint: the statistics out of a ramp, the governor's rate in one.
  void observe(const std::array<float, static_cast<std::size_t>(n)>& eps, const BetaRampPlan<n>& plan) {
    if (left_.load(std::memory_order_relaxed) != 0u) {
      if (!bounded_) return;
      // The worst joint's r = |filtered ε_τ − mean| / allowed; a NaN r anywhere gives the slowest
      // rate: every r is ≥ 0 or NaN, so their sum is NaN exactly when one of them is.
      float worst = 0.0f, sum = 0.0f;
      math::static_for<static_cast<std::size_t>(n)>([&](auto j) {
        eps_filtered_[j] += eps_alpha_ * (eps[j] - eps_filtered_[j]);
        const float r = std::fabs(eps_filtered_[j] - eps_mean_[j]) * inv_allowed_[j];
        worst = r > worst ? r : worst;
        sum += r;
      });
      const float rate = 1.0f - worst;
      rate_ = rate > kSlowestRate && sum == sum ? rate : kSlowestRate;
      return;
    }
    // Each joint every kStatsEvery steps, two consecutive samples: the mean from the second, the
    // noise from their difference. Why the difference: the sensors' noise is white at the control
    // rate, so E[(ε_k − ε_{k−1})²] = 2σ², while the surgeon's motions and the loop's transients
    // (≈ 1 s) barely move ε_τ from one step to the next. A variance about a running mean would
    // instead carry every recent transient for seconds (the first version measured 4.6× the noise
    // 3 s after a push). Noise correlated over steps (hum) is underestimated: the ramp goes slower.
    // The joints in turn (kStatsEvery): phase 2j keeps joint j's first sample, 2j + 1 updates it.
    const std::uint32_t phase = stats_count_;
    stats_count_ = (kStatsEvery & (kStatsEvery - 1u)) == 0u ? (phase + 1u) & (kStatsEvery - 1u)
                                                            : (phase + 1u < kStatsEvery ? phase + 1u : 0u);
    const std::uint32_t j = phase >> 1;
    if constexpr (kStatsEvery > 2u * static_cast<std::uint32_t>(n)) {
      if (j >= static_cast<std::uint32_t>(n)) return;  // the cycle's idle steps
    }
    const float e = eps[j];
    if ((phase & 1u) == 0u) {
      eps_previous_ = e;
      return;
    }
    const float d = e - eps_mean_[j];
    const float step = e - eps_previous_;
    if (!(std::fabs(d) + std::fabs(step) < 1e30f)) return;  // non-finite (or absurd): not noise
    eps_mean_[j] += plan.mean_alpha * d;
    eps_var_[j] += plan.stats_alpha * (0.5f * step * step - eps_var_[j]);
  }

  float beta() const { return beta_.load(std::memory_order_relaxed); }
  // This step's c of a bumpless ramp: the fraction of Δ(G τ_s) the integral takes (0: none).
  float transfer() const { return transfer_left_ != 0u ? transfer_ : 0.0f; }
  bool running() const { return left_.load(std::memory_order_relaxed) != 0u; }
  // The governor's present rate as a fraction of the full one (1 out of an error-bounded ramp).
  float rate() const { return running() && bounded_ ? rate_ : 1.0f; }
  // ε_τ's noise RMS and mean as the ramp measures them (for reports and tests).
  float eps_rms(std::size_t j) const { return std::sqrt(eps_var_[j] > 0.0f ? eps_var_[j] : 0.0f); }
  float eps_mean(std::size_t j) const { return eps_mean_[j]; }
  // Forget the statistics (the law's reset: a new reference, filters cleared).
  void reset_statistics() {
    transfer_left_ = 0u;
    eps_mean_.fill(0.0f);
    eps_var_.fill(0.0f);
    stats_count_ = 0;
  }

 private:
  static constexpr std::uint32_t kFull = 1u << 30;  // an error-bounded ramp's progress, Q30

  void finish() {
    set(to_);
    left_.store(0u, std::memory_order_relaxed);
  }
  void set(float b) { beta_.store(b, std::memory_order_relaxed); }

  // Read by the main loop for reports (beta_, left_); the rest is the interrupt's.
  std::atomic<float> beta_{1.0f};
  std::atomic<std::uint32_t> left_{0};
  float from_ = 1.0f, to_ = 1.0f;
  std::uint32_t steps_ = 0;
  bool bounded_ = false;
  float transfer_ = 0.0f;            // c of the bumpless ramp in force
  std::uint32_t transfer_left_ = 0;  // steps the integral stays coupled (this one included)
  std::uint32_t progress_ = 0, increment_ = 0;
  float rate_ = 1.0f, eps_alpha_ = 0.0f;
  std::array<float, static_cast<std::size_t>(n)> eps_filtered_{}, inv_allowed_{};
  std::array<float, static_cast<std::size_t>(n)> eps_mean_{}, eps_var_{};
  float eps_previous_ = 0.0f;      // the first sample of the joint whose turn it is
  std::uint32_t stats_count_ = 0;  // the phase in the cycle of kStatsEvery steps
};

}  // namespace comanip::law
