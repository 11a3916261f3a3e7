// The pose calibration's plan and verdict (firmware/app/pose_calibration.hpp): the poses as
// docs/calibration.md lists them, clamped into the joint ranges and reported; the ramp's bounded
// speed; the residual limit against the residuals of least-squares fits of pure noise (a Monte
// Carlo over the design the twelve poses make, built here in double).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "firmware/app/pose_calibration.hpp"
#include "firmware/law/rcm_law.hpp"

namespace comanip::app {
namespace {

TEST(PoseCalibrationPlan, TwelvePosesPitchByRollThenTheStart) {
  const CalibrationJoints start{0.1f, 0.2f, 0.0f, 0.08f};
  const CalibrationJoints lo{-0.6f, -0.3f, -3.14f, 0.02f}, hi{0.6f, 0.9f, 3.14f, 0.2f};
  const CalibrationPlan plan = plan_calibration(start, lo, hi);
  const float pitch[3] = {-0.2f, 0.3f, 0.8f};
  const float roll_up[4] = {-2.0f, -0.7f, 0.6f, 1.9f};
  const float roll_down[4] = {1.9f, 0.6f, -0.7f, -2.0f};
  for (int p = 0; p < 12; ++p) {
    const auto& q = plan.target[static_cast<std::size_t>(p)];
    EXPECT_EQ(q[0], 0.1f) << p;  // yaw held
    EXPECT_EQ(q[1], pitch[p / 4]) << p;
    EXPECT_EQ(q[2], (p / 4 == 1 ? roll_down : roll_up)[p % 4]) << p;
    EXPECT_EQ(q[3], 0.08f) << p;  // insertion held
  }
  EXPECT_EQ(plan.target[12], start);
  EXPECT_EQ(plan.clamped_poses, 0u);
}

TEST(PoseCalibrationPlan, PosesOutsideTheRangesAreClampedAndReported) {
  const CalibrationJoints start{0.1f, 0.2f, 0.0f, 0.08f};
  // A pitch range that ends at 0.7 rad and a roll range of ±1.8 rad.
  const CalibrationJoints lo{-0.6f, -0.3f, -1.8f, 0.02f}, hi{0.6f, 0.7f, 1.8f, 0.2f};
  const CalibrationPlan plan = plan_calibration(start, lo, hi);
  std::uint16_t want = 0;
  for (int p = 0; p < 12; ++p) {
    const auto& q = plan.target[static_cast<std::size_t>(p)];
    const bool rolled_out = std::fabs(q[2]) == 1.8f;  // −2.0 and 1.9 clamped to ±1.8
    if (p >= 8 || rolled_out) want = static_cast<std::uint16_t>(want | (1u << p));
    EXPECT_LE(q[1], 0.7f);
    EXPECT_LE(std::fabs(q[2]), 1.8f);
  }
  EXPECT_EQ(plan.target[8][1], 0.7f);
  EXPECT_EQ(plan.clamped_poses, want);
  // Every row has its two outer rolls clamped, and the last row all four (the pitch): 2 + 2 + 4.
  int n = 0;
  for (int p = 0; p < 12; ++p) n += (plan.clamped_poses >> p) & 1;
  EXPECT_EQ(n, 8);
}

TEST(PoseCalibrationPlan, TheReferenceMovesAtItsSpeedAndStopsOnTheTarget) {
  CalibrationJoints ref{0.0f, 0.0f, 0.0f, 0.08f};
  const CalibrationJoints target{0.0f, -0.4f, 2.0f, 0.08f};
  const CalibrationJoints step{0.5e-4f, 0.5e-4f, 1.0e-4f, 1.0e-6f};  // 0.5, 0.5, 1 rad/s, 10 mm/s at 10 kHz
  // The roll's 2.0 rad at 1 rad/s: 20000 steps (the pitch's 0.4 rad at 0.5 rad/s: 8000).
  EXPECT_EQ(ramp_steps(ref, target, step), 20001u);
  int steps = 0;
  float prev = ref[2];
  while (!advance_reference(ref, target, step) && steps < 30000) {
    ++steps;
    EXPECT_LE(ref[2] - prev, 1.0e-4f + 2.5e-7f);  // two float ulps at 2 rad
    prev = ref[2];
  }
  EXPECT_NEAR(steps, 20000, 20);  // float's accumulated rounding: within 0.1 %
  EXPECT_EQ(ref, target);
}

// With nothing touching, the residual of the fit is the noise's: over many draws of white noise of
// σ on the 36 equations of the twelve poses, the RMS residual's mean square is σ² dof/36, the
// limit at z = 5 is never exceeded, and at z = 3 it is exceeded as often as a one-sided Gaussian
// 3 σ tail says (1.35e-3): the limit is the χ²(dof) quantile it claims to be.
TEST(PoseCalibrationVerdict, TheResidualLimitIsTheChiSquareQuantile) {
  const law::RcmParams p = law::reference_rcm_params();
  const law::RcmArm arm(p.config.arm);
  const CalibrationPlan plan =
      plan_calibration({0.1f, 0.2f, 0.0f, 0.08f}, {-0.6f, -0.3f, -3.14f, 0.02f}, {0.6f, 0.9f, 3.14f, 0.2f});
  Eigen::Matrix<double, 36, 4> Af;
  Eigen::Matrix<double, 36, 6> Am;
  const Eigen::Vector3d g = p.config.arm.gravity_mps2.cast<double>().normalized();
  for (int k = 0; k < 12; ++k) {
    const auto& t = plan.target[static_cast<std::size_t>(k)];
    const Eigen::Matrix3d R = arm.kinematics(law::RcmLaw::JointVector(t[0], t[1], t[2], t[3])).R_sensor1.cast<double>();
    const Eigen::Vector3d u = R.transpose() * g;
    Eigen::Matrix3d ux;
    ux << 0, -u(2), u(1), u(2), 0, -u(0), -u(1), u(0), 0;
    Af.block<3, 3>(3 * k, 0).setIdentity();
    Af.block<3, 1>(3 * k, 3) = u;
    Am.block<3, 3>(3 * k, 0).setIdentity();
    Am.block<3, 3>(3 * k, 3) = -ux;
  }
  // The residual maker I − A (AᵀA)⁻¹ Aᵀ of each block.
  const Eigen::Matrix<double, 36, 36> I = Eigen::Matrix<double, 36, 36>::Identity();
  const Eigen::Matrix<double, 36, 36> Pf = I - Af * (Af.transpose() * Af).inverse() * Af.transpose();
  const Eigen::Matrix<double, 36, 36> Pm = I - Am * (Am.transpose() * Am).inverse() * Am.transpose();
  const double limit_f = static_cast<double>(calibration_residual_limit(1.0f, 36, 4, 5.0f));
  const double limit_m = static_cast<double>(calibration_residual_limit(1.0f, 36, 6, 5.0f));
  const double limit3_f = static_cast<double>(calibration_residual_limit(1.0f, 36, 4, 3.0f));
  const double limit3_m = static_cast<double>(calibration_residual_limit(1.0f, 36, 6, 3.0f));
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  constexpr int kDraws = 40000;
  double sum_sq_f = 0.0, sum_sq_m = 0.0, worst_f = 0.0, worst_m = 0.0;
  int over3_f = 0, over3_m = 0;
  for (int d = 0; d < kDraws; ++d) {
    Eigen::Matrix<double, 36, 1> e;
    for (int i = 0; i < 36; ++i) e(i) = n(rng);
    const double rf = std::sqrt((Pf * e).squaredNorm() / 36.0), rm = std::sqrt((Pm * e).squaredNorm() / 36.0);
    sum_sq_f += rf * rf;
    sum_sq_m += rm * rm;
    worst_f = std::max(worst_f, rf);
    worst_m = std::max(worst_m, rm);
    over3_f += rf > limit3_f ? 1 : 0;
    over3_m += rm > limit3_m ? 1 : 0;
  }
  std::printf("limits (z = 5) %.3f %.3f sigma; over %d draws the worst RMS residual %.3f %.3f sigma; beyond z = 3: "
              "%d %d (expected %.0f)\n",
              limit_f, limit_m, kDraws, worst_f, worst_m, over3_f, over3_m, 1.35e-3 * kDraws);
  EXPECT_NEAR(sum_sq_f / kDraws, 32.0 / 36.0, 0.01);  // E[RSS] = σ² dof
  EXPECT_NEAR(sum_sq_m / kDraws, 30.0 / 36.0, 0.01);
  EXPECT_LT(worst_f, limit_f);
  EXPECT_LT(worst_m, limit_m);
  // 54 expected, binomial σ 7.3: within 4 σ.
  EXPECT_NEAR(over3_f, 54, 30);
  EXPECT_NEAR(over3_m, 54, 30);
}

}  // namespace
}  // namespace comanip::app
