#pragma once
// The pose calibration's motion and its verdict (docs/calibration.md, "The pose calibration"): the
// arm visits, by itself, the poses of the pose fit (sensing/payload_fit.hpp) so that the carried
// weight turns in each sensor's frame, and the fit's bias, mass and centre of mass replace the
// configured ones. JointController runs it in State::kCalibrate: this file holds the parts that
// know nothing of the controller's state machine.
//
//   - the plan: the twelve poses, pitch {−0.2, 0.3, 0.8} rad × roll {−2.0, −0.7, 0.6, 1.9} rad
//     (the RCM arm's yaw turns nothing: its axis is vertical), yaw and insertion held where the
//     arm was, each pose clamped into the joint ranges (the clamped ones are reported), then the
//     start pose again; the rolls are visited in alternate directions at successive pitches, so
//     that the roll never travels back across its range between two rows;
//   - the reference: a joint-space reference moved towards the target at a bounded speed per
//     joint (a ramp: q_ref += clamp(target − q_ref, ±v dt)), and the servo
//     τ = Ĝ(q) + K_p (q_ref − q) − K_d q̇ (Ĝ the arm's feedforward at q̇ = 0);
//   - the time bounds: a target not reached within its ramp's own time plus `settle_s` (and a
//     pose's window not complete within `settle_s` plus the window) is a failure;
//   - the residual test: the fit's residual RMS against what the windows' noise explains.
// Constant time per step (four joints, no loop on the poses), no heap, no virtual.
#include <array>
#include <cmath>
#include <cstdint>

#include "firmware/sensing/payload_fit.hpp"

namespace comanip::app {

inline constexpr int kCalibrationJoints = 4;
using CalibrationJoints = std::array<float, static_cast<std::size_t>(kCalibrationJoints)>;

inline constexpr int kCalibrationPitches = 3;
inline constexpr int kCalibrationRolls = 4;
inline constexpr int kCalibrationPoses = kCalibrationPitches * kCalibrationRolls;  // 12
inline constexpr std::array<float, kCalibrationPitches> kCalibrationPitch_rad{-0.2f, 0.3f, 0.8f};
inline constexpr std::array<float, kCalibrationRolls> kCalibrationRoll_rad{-2.0f, -0.7f, 0.6f, 1.9f};

// The targets: the twelve poses, then the start (index kCalibrationPoses).
struct CalibrationPlan {
  std::array<CalibrationJoints, static_cast<std::size_t>(kCalibrationPoses + 1)> target{};
  std::uint16_t clamped_poses = 0;  // bit p: pose p was moved into the joint ranges
};

// Pose p's joints: yaw q[0] and insertion q[3] from `start`, pitch q[1] and roll q[2] from the
// tables (the roll's order reversed on the middle pitch), clamped into [lo, hi].
inline CalibrationPlan plan_calibration(const CalibrationJoints& start, const CalibrationJoints& lo,
                                        const CalibrationJoints& hi) {
  CalibrationPlan plan;
  for (int p = 0; p < kCalibrationPoses; ++p) {
    const int row = p / kCalibrationRolls;
    const int col = (row % 2 == 0) ? p % kCalibrationRolls : kCalibrationRolls - 1 - p % kCalibrationRolls;
    CalibrationJoints q = start;
    q[1] = kCalibrationPitch_rad[static_cast<std::size_t>(row)];
    q[2] = kCalibrationRoll_rad[static_cast<std::size_t>(col)];
    for (std::size_t j = 0; j < q.size(); ++j) {
      const float c = q[j] < lo[j] ? lo[j] : (q[j] > hi[j] ? hi[j] : q[j]);
      if (c != q[j]) plan.clamped_poses = static_cast<std::uint16_t>(plan.clamped_poses | (1u << p));
      q[j] = c;
    }
    plan.target[static_cast<std::size_t>(p)] = q;
  }
  plan.target[static_cast<std::size_t>(kCalibrationPoses)] = start;
  return plan;
}

// One step of the ramp: each joint's reference moves towards its target by at most step_max[j].
// True once every joint's reference is on its target.
inline bool advance_reference(CalibrationJoints& ref, const CalibrationJoints& target, const CalibrationJoints& step_max) {
  bool there = true;
  for (std::size_t j = 0; j < ref.size(); ++j) {
    const float d = target[j] - ref[j];
    if (d > step_max[j]) {
      ref[j] += step_max[j];
      there = false;
    } else if (d < -step_max[j]) {
      ref[j] -= step_max[j];
      there = false;
    } else {
      ref[j] = target[j];
    }
  }
  return there;
}

// Steps the ramp from `from` to `to` takes at `step_max` a step (the slowest joint's).
inline std::uint32_t ramp_steps(const CalibrationJoints& from, const CalibrationJoints& to,
                                const CalibrationJoints& step_max) {
  float steps = 0.0f;
  for (std::size_t j = 0; j < from.size(); ++j) {
    const float s = std::fabs(to[j] - from[j]) / step_max[j];
    steps = s > steps ? s : steps;
  }
  return steps >= 4.0e9f ? 4'000'000'000u : static_cast<std::uint32_t>(steps) + 1u;
}

// What the calibration ended with (JointController::calibration()).
enum class CalibrationOutcome : std::uint8_t {
  kNone = 0,             // none run yet, or one running
  kApplied = 1,          // the fit is in force, the touch check on
  kUnreachable = 2,      // a target not reached (or a window not complete) within its bound
  kIllConditioned = 3,   // a block's cond above sensing::kMaxPayloadFitCondition
  kResidual = 4,         // a residual above what the windows' noise explains (something touched)
  kRefused = 5,          // the fit's figures not finite, or the law refused the set they make
};
const char* calibration_outcome_name(CalibrationOutcome o);

struct CalibrationSensor {
  sensing::PayloadFitResult fit{};
  // The windows' noise on one equation of each block (RMS over the poses and the block's three
  // axes of σ_k = √(Σ_g C_kg² σ_g²/N), σ_g each gauge's RMS over its window), and the residual
  // RMS each block is allowed (calibration_residual_limit).
  float noise_force_N = 0.0f;
  float noise_moment_Nm = 0.0f;
  float residual_limit_force_N = 0.0f;
  float residual_limit_moment_Nm = 0.0f;
};

struct CalibrationResult {
  CalibrationOutcome outcome = CalibrationOutcome::kNone;
  int poses = 0;                    // the windows fitted
  int failed_target = -1;           // kUnreachable: the target (0..11 a pose, 12 the return)
  std::uint16_t clamped_poses = 0;  // CalibrationPlan::clamped_poses
  std::array<CalibrationSensor, 2> sensor{};
};

// The residual RMS a block may show with nothing touching. With white noise of σ on each of the
// block's `equations` (3 a pose), the residual sum of squares of a least-squares fit with
// `unknowns` parameters is σ² χ²(dof), dof = equations − unknowns. Allowed: RSS up to χ²(dof)'s
// quantile at n_σ one-sided Gaussian standard deviations, by Wilson and Hilferty's cube-root
// normal approximation (accurate to a few per cent of the quantile at dof ≈ 30 out to 5 σ):
//   χ²_q = dof (1 − 2/(9 dof) + n_σ √(2/(9 dof)))³,   limit = σ √(χ²_q / equations).
// For 12 poses (36 equations) and n_σ = 5 (a false refusal once in 3.5 million a block): 1.58 σ on
// the forces (dof 32), 1.55 σ on the moments (dof 30). (The mean plus 5 standard deviations of
// χ², dof + 5 √(2 dof), would be only a 3.8 σ tail: χ² is skewed.)
inline float calibration_residual_limit(float sigma, int equations, int unknowns, float n_sigma) {
  const auto dof = static_cast<float>(equations - unknowns);
  if (!(dof > 0.0f) || equations <= 0) return 0.0f;
  const float a = 2.0f / (9.0f * dof);
  const float c = 1.0f - a + n_sigma * std::sqrt(a);
  return sigma * std::sqrt(dof * c * c * c / static_cast<float>(equations));
}

}  // namespace comanip::app
