// The organ-force ceiling: f_d = (J_v J_vᵀ)⁻¹ J_v τ_d recovers the tip force that produced τ_d.
#include <gtest/gtest.h>

#include "firmware/arm/rcm_arm.hpp"
#include "firmware/control/organ_force_ceiling.hpp"

using comanip::control::organ_force_ceiling;

// For a known tip force f (no moment), τ_d = J_vᵀ f: the ceiling must report |f| and scale by
// limit/|f| when |f| is above the limit.
TEST(OrganForceCeiling, RecoversTheTipForceOfATorque) {
  const comanip::arm::RcmArm4<float> arm;
  Eigen::Vector4f q(0.1f, 0.3f, -0.2f, 0.09f);
  const auto k = arm.kinematics(q);
  const Eigen::Vector3f f(3.0f, -4.0f, 12.0f);  // |f| = 13 N
  const Eigen::Matrix<float, 3, 4> Jv = k.jacobian.topRows<3>();
  const Eigen::Vector4f tau_d = Jv.transpose() * f;
  auto r = organ_force_ceiling<4>(Jv, tau_d, 20.0f);
  EXPECT_NEAR(r.tip_force_N, 13.0f, 1e-3f);
  EXPECT_FLOAT_EQ(r.scale, 1.0f);
  EXPECT_FALSE(r.singular);
  r = organ_force_ceiling<4>(Jv, tau_d, 6.5f);
  EXPECT_NEAR(r.scale, 0.5f, 1e-4f);
}

// At the fulcrum (q4 = 0) the tip force is undefined: the ceiling says so and scales to zero.
TEST(OrganForceCeiling, SingularPoseStopsPushing) {
  const comanip::arm::RcmArm4<float> arm;
  const auto k = arm.kinematics(Eigen::Vector4f(0.0f, 0.2f, 0.0f, 0.0f));
  const auto r = organ_force_ceiling<4>(k.jacobian.topRows<3>(), Eigen::Vector4f(0.1f, 0.1f, 0.0f, 1.0f), 10.0f);
  EXPECT_TRUE(r.singular);
  EXPECT_EQ(r.scale, 0.0f);
}
