// RcmArm4 kinematics against facts that do not use the model's own formulas: finite differences of
// the forward kinematics, the power balance between joint and task space, the structure's
// elementary rotations, and hand-derived values.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <cstddef>

#include "firmware/math/geometry.hpp"
#include "tests/unit/arm/arm_test_support.hpp"

using namespace arm_test;
using comanip::math::rot_x;
using comanip::math::rot_z;

namespace {

constexpr double kStep = 1e-6;
constexpr double kFdTol = 1e-7;
constexpr double kPi = 3.14159265358979323846;

// Checks J against finite differences of tip_m (linear rows) and R_instrument (angular rows),
// one joint at a time.
void expect_jacobian_matches_fd(const ArmD& arm, const Vec4d& q, std::size_t pose) {
  const auto J = arm.kinematics(q).jacobian;
  const auto tip = [&arm](const Vec4d& x) -> Vec3d { return arm.kinematics(x).tip_m; };
  const auto rot = [&arm](const Vec4d& x) -> Mat3d { return arm.kinematics(x).R_instrument; };
  for (int j = 0; j < 4; ++j) {
    const Vec4d e = unit_joint(j);
    const Vec3d v = central_difference(tip, q, e, kStep);
    const Vec3d w = angular_velocity_fd(rot, q, e, kStep);
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(J(r, j), v(r), kFdTol)
          << "pose " << pose << " linear row " << r << " joint " << j;
      EXPECT_NEAR(J(3 + r, j), w(r), kFdTol)
          << "pose " << pose << " angular row " << r << " joint " << j;
    }
  }
}

}  // namespace

// J's linear rows are ∂O1/∂q and its angular rows are vee(∂R_ins/∂q R_insᵀ), by central
// differences of the forward kinematics, at poses with q3 ≠ 0 and q2 of both signs.
TEST(RcmArmKinematics, JacobianMatchesFiniteDifferences) {
  const ArmD arm;
  for (std::size_t n = 0; n < kPoseCount; ++n) {
    expect_jacobian_matches_fd(arm, poses()[n], n);
  }
}

// Same with a non-default geometry (different tilt), so the check does not rest on defaults.
TEST(RcmArmKinematics, JacobianMatchesFiniteDifferencesGenericParams) {
  const ArmD arm(generic_params<double>());
  for (std::size_t n = 0; n < kPoseCount; ++n) {
    expect_jacobian_matches_fd(arm, poses()[n], n);
  }
}

// Power balance (docs/control-law.md, w = [f; m] paired with X = [v; ω]): for any wrench w at O1 and any
// q̇, wᵀX = τᵀq̇ with τ = Jᵀw, where the twist X is obtained from finite differences of the forward
// kinematics along q̇ (not from J q̇).
TEST(RcmArmKinematics, PowerMatchesInJointAndTaskSpace) {
  const ArmD arm;
  const auto tip = [&arm](const Vec4d& x) -> Vec3d { return arm.kinematics(x).tip_m; };
  const auto rot = [&arm](const Vec4d& x) -> Mat3d { return arm.kinematics(x).R_instrument; };
  const Eigen::Matrix<double, 6, 1> wrenches[] = {
      (Eigen::Matrix<double, 6, 1>() << 1.3, -0.7, 2.1, 0.05, -0.12, 0.08).finished(),
      (Eigen::Matrix<double, 6, 1>() << -4.0, 0.5, -1.5, -0.09, 0.02, 0.11).finished()};
  for (std::size_t n = 0; n < kPoseCount; ++n) {
    const Vec4d q = poses()[n];
    for (std::size_t iv = 0; iv < kVelocityCount; ++iv) {
      const Vec4d qd = velocities()[iv];
      const Vec3d v = central_difference(tip, q, qd, kStep);
      const Vec3d w_ang = angular_velocity_fd(rot, q, qd, kStep);
      const auto J = arm.kinematics(q).jacobian;
      for (const auto& w : wrenches) {
        const double task_power = w.head<3>().dot(v) + w.tail<3>().dot(w_ang);
        const Vec4d tau = J.transpose() * w;
        EXPECT_NEAR(tau.dot(qd), task_power, 1e-7) << "pose " << n;
      }
    }
  }
}

// R_ins is the product the header states, Rz(q1) Rx(q2 + θ0) Rx(π) Rz(q3), built here from the
// elementary rotations; it is orthonormal with det +1; the axis is its z column; O1 = q4 a;
// O2O1 = |O2O1| a; u1 = z; u2 = Rz(q1) x; and the sensor frames are R_ins times their mounting.
TEST(RcmArmKinematics, StructureFacts) {
  const auto p = generic_params<double>();
  const ArmD arm(p);
  for (std::size_t n = 0; n < kPoseCount; ++n) {
    const Vec4d q = poses()[n];
    const auto k = arm.kinematics(q);
    const Mat3d R_expected =
        rot_z(q(0)) * rot_x(q(1) + p.pitch_tilt_rad) * rot_x(kPi) * rot_z(q(2));
    const Mat3d R2_expected = rot_z(q(0)) * rot_x(q(1) + p.pitch_tilt_rad) * rot_x(kPi);
    EXPECT_LT(max_abs(k.R_instrument - R_expected), 1e-14) << "pose " << n;
    EXPECT_LT(max_abs(k.R_pitch - R2_expected), 1e-14) << "pose " << n;
    EXPECT_LT(max_abs(k.R_instrument.transpose() * k.R_instrument - Mat3d::Identity()), 1e-14)
        << "pose " << n;
    EXPECT_NEAR(k.R_instrument.determinant(), 1.0, 1e-14) << "pose " << n;
    EXPECT_LT(max_abs(k.axis - k.R_instrument.col(2)), 1e-15) << "pose " << n;
    EXPECT_NEAR(k.axis.norm(), 1.0, 1e-15) << "pose " << n;
    EXPECT_NEAR(k.insertion_m, q(3), 0.0) << "pose " << n;
    EXPECT_LT(max_abs(k.tip_m - q(3) * k.axis), 1e-15) << "pose " << n;
    EXPECT_LT(max_abs(k.o2_to_o1_m - p.handle_to_tip_m * k.axis), 1e-15) << "pose " << n;
    EXPECT_LT(max_abs(k.u1 - Vec3d(0.0, 0.0, 1.0)), 1e-15) << "pose " << n;
    EXPECT_LT(max_abs(k.u2 - Vec3d(std::cos(q(0)), std::sin(q(0)), 0.0)), 1e-15) << "pose " << n;
    // The pitch axis is perpendicular to the instrument axis (it passes through the fulcrum).
    EXPECT_NEAR(k.u2.dot(k.axis), 0.0, 1e-15) << "pose " << n;
    EXPECT_LT(max_abs(k.R_sensor1 - R_expected * p.sensor1_in_instrument), 1e-14) << "pose " << n;
    EXPECT_LT(max_abs(k.R_sensor2 - R_expected * p.sensor2_in_instrument), 1e-14) << "pose " << n;
  }
}

// At q = 0: R_ins = Rx(θ0) Rx(π), whose z column is Rx(θ0)(0, 0, −1) = (0, sin θ0, −cos θ0). With
// the default θ0 = 0.6: sin 0.6 = 0.5646424733950354, cos 0.6 = 0.8253356149096783. At q4 = 0.1
// the tip is 0.1 a and the handle (|O2O1| = 0.25) is 0.25 a behind it.
TEST(RcmArmKinematics, HomePoseByHand) {
  const ArmD arm;
  const auto k = arm.kinematics(Vec4d(0.0, 0.0, 0.0, 0.1));
  EXPECT_NEAR(k.axis(0), 0.0, 1e-15);
  EXPECT_NEAR(k.axis(1), 0.5646424733950354, 1e-15);
  EXPECT_NEAR(k.axis(2), -0.8253356149096783, 1e-15);
  EXPECT_NEAR(k.tip_m(1), 0.05646424733950354, 1e-15);
  EXPECT_NEAR(k.tip_m(2), -0.08253356149096783, 1e-15);
  EXPECT_NEAR(k.o2_to_o1_m(1), 0.25 * 0.5646424733950354, 1e-15);
  EXPECT_NEAR(k.o2_to_o1_m(2), -0.25 * 0.8253356149096783, 1e-15);
  // R_ins(0) = Rx(θ0 + π): its x column is x_r and its y column is (0, cos(θ0 + π), sin(θ0 + π))
  // = (0, −cos θ0, −sin θ0).
  EXPECT_NEAR(k.R_instrument(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(k.R_instrument(1, 1), -0.8253356149096783, 1e-15);
  EXPECT_NEAR(k.R_instrument(2, 1), -0.5646424733950354, 1e-15);
  // Pitch axis at q1 = 0 is x_r.
  EXPECT_NEAR(k.u2(0), 1.0, 1e-15);
}

// J has rank 4 at regular poses; at q2 = −θ0 the axis is vertical (a = −u1), yaw and roll turn
// the instrument the same way and the rank drops to 3. Near it, with q2 = −θ0 + δ, the joint
// direction x = (1, 0, 1, 0)/√2 gives |J x| = δ·√((1 + q4²)/2) to first order (|u1 × a| and
// |u1 + a| are both ≈ δ), so the smallest singular value is below δ.
TEST(RcmArmKinematics, JacobianRankAndPitchSingularity) {
  const ArmD arm;
  const double theta0 = arm.params().pitch_tilt_rad;
  for (std::size_t n = 0; n < kPoseCount; ++n) {
    const Vec4d q = poses()[n];
    const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 4>> svd(arm.kinematics(q).jacobian);
    EXPECT_GT(svd.singularValues()(3), 1e-2) << "pose " << n;
  }
  for (const double q4 : {0.03, 0.1, 0.2}) {
    const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 4>> at(
        arm.kinematics(Vec4d(0.7, -theta0, 0.4, q4)).jacobian);
    EXPECT_LT(at.singularValues()(3), 1e-12);
    EXPECT_GT(at.singularValues()(2), 1e-2);  // exactly one direction is lost
    const double delta = 1e-4;
    const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 4>> near(
        arm.kinematics(Vec4d(0.7, -theta0 + delta, 0.4, q4)).jacobian);
    EXPECT_LT(near.singularValues()(3), delta);
    EXPECT_GT(near.singularValues()(3), 0.0);
  }
}
