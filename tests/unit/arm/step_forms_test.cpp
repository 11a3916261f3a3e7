// The control step's closed forms of RcmArm4 (pose, joint_torques, commanded_tip_force,
// feedforward_torque) against the general forms they replace: kinematics() and J(q), the
// organ-force ceiling's 3×3 inverse, gravity_torque() + coriolis_torque() (themselves checked
// against energy and finite differences in dynamics_test and kinematics_test). In double they agree
// to rounding; in float to the stated tolerances.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "firmware/control/organ_force_ceiling.hpp"
#include "firmware/math/scalar.hpp"
#include "tests/unit/arm/arm_test_support.hpp"

using namespace arm_test;

namespace {

template <class Arm>
void check_arm(const Arm& arm, double tol) {
  using S = typename Arm::Scalar;
  using V4 = Eigen::Matrix<S, 4, 1>;
  using V3 = Eigen::Matrix<S, 3, 1>;
  for (const Vec4d& qd_ : poses()) {
    const V4 q = qd_.cast<S>();
    const auto k = arm.kinematics(q);
    const auto p = arm.pose(q);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(static_cast<double>(p.R_instrument(r, c)), static_cast<double>(k.R_instrument(r, c)), tol);
    EXPECT_NEAR(static_cast<double>(p.c1), static_cast<double>(k.u2(0)), tol);
    EXPECT_NEAR(static_cast<double>(p.s1), static_cast<double>(k.u2(1)), tol);
    EXPECT_NEAR(static_cast<double>(p.c3), std::cos(static_cast<double>(q(2))), tol);
    EXPECT_NEAR(static_cast<double>(p.s3), std::sin(static_cast<double>(q(2))), tol);
    for (int r = 0; r < 3; ++r)
      EXPECT_NEAR(static_cast<double>(p.r2_col1(r)), static_cast<double>(k.R_pitch(r, 1)), tol);

    // Jᵀ w against the Jacobian (in F_r), for a wrench with every component given to
    // joint_torques in the instrument frame, R_insᵀ [f; m].
    const V3 f(S(3.0), S(-4.5), S(7.0)), m(S(0.2), S(-0.35), S(0.15));
    Eigen::Matrix<S, 6, 1> w;
    w << f, m;
    const V4 expected = k.jacobian.transpose() * w;
    const V4 got = arm.joint_torques(p, k.R_instrument.transpose() * f, k.R_instrument.transpose() * m);
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(static_cast<double>(got(j)), static_cast<double>(expected(j)), 10 * tol) << j;

    // Gravity + Coriolis, at every test velocity.
    for (const Vec4d& v : velocities()) {
      const V4 qdot = v.cast<S>();
      const V4 ff_expected = arm.gravity_torque(k) + arm.coriolis_torque(k, qdot);
      const V4 ff = arm.feedforward_torque(p, qdot);
      for (int j = 0; j < 4; ++j)
        EXPECT_NEAR(static_cast<double>(ff(j)), static_cast<double>(ff_expected(j)),
                    10 * tol * (1.0 + std::fabs(static_cast<double>(ff_expected(j)))))
            << j;
    }
  }
}

}  // namespace

TEST(RcmArmStepForms, AgreeWithTheGeneralFormsInDouble) {
  check_arm(ArmD(), 1e-12);
  check_arm(ArmD(generic_params<double>()), 1e-12);
}

TEST(RcmArmStepForms, AgreeWithTheGeneralFormsInFloat) {
  check_arm(ArmF(), 2e-6);
  check_arm(ArmF(generic_params<float>()), 2e-6);
}

// |f_d| in closed form against (J_v J_vᵀ)⁻¹ J_v τ evaluated in double (the float 3×3 inverse of
// organ_force_ceiling() is itself off by up to ~0.5 % at the short insertions, where J_v J_vᵀ has
// a condition number of ~10⁴: the closed form is the more accurate of the two), on torques of mixed
// signs, and the same singular verdict at the fulcrum.
TEST(RcmArmStepForms, TipForceAgreesWithTheInverse) {
  for (const bool generic : {false, true}) {
    const ArmF arm = generic ? ArmF(generic_params<float>()) : ArmF();
    const ArmD arm_d = generic ? ArmD(generic_params<double>()) : ArmD();
    for (const Vec4d& q_d : poses()) {
      const Eigen::Vector4f q = q_d.cast<float>();
      const auto k = arm_d.kinematics(q.cast<double>());
      const auto p = arm.pose(q);
      for (const Eigen::Vector4f& tau : {Eigen::Vector4f(0.3f, -0.2f, 0.05f, 4.0f), Eigen::Vector4f(-1.5f, 0.9f, 0.0f, -12.0f),
                                         Eigen::Vector4f(0.01f, 0.02f, -0.3f, 0.5f)}) {
        const Eigen::Matrix<double, 3, 4> Jv = k.jacobian.topRows<3>();
        const Eigen::Matrix3d A = Jv * Jv.transpose();
        const double expected = (A.inverse() * (Jv * tau.cast<double>())).norm();
        const auto got = arm.commanded_tip_force(p, tau);
        EXPECT_FALSE(got.singular);
        EXPECT_NEAR(static_cast<double>(got.norm), expected, 2e-6 * (1.0 + expected));
      }
    }
  }
  const ArmF arm;
  const auto p = arm.pose(Eigen::Vector4f(0.0f, 0.2f, 0.0f, 0.0f));
  EXPECT_TRUE(arm.commanded_tip_force(p, Eigen::Vector4f(0.1f, 0.1f, 0.0f, 1.0f)).singular);
}
