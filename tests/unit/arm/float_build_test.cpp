// The firmware runs RcmArm4<float>; the finite-difference checks run RcmArm4<double>. This checks
// that the two instantiations agree, so the double checks speak for the float build: every output
// within 1e-5 of the double one, relative to the size of that output (float carries ~6e-8 per
// operation; a few dozen operations deep, 1e-5 leaves a wide margin yet catches a wrong float
// path).
#include <gtest/gtest.h>

#include <Eigen/Core>

#include "tests/unit/arm/arm_test_support.hpp"

using namespace arm_test;

namespace {

constexpr double kRel = 1e-5;

template <class A, class B>
void expect_close(const A& single, const B& dbl, const char* what, std::size_t pose) {
  const auto as_double = single.template cast<double>().eval();
  const double scale = max_abs(dbl);
  EXPECT_LE(max_abs(as_double - dbl), kRel * scale + 1e-12) << what << " at pose " << pose;
}

void compare_instantiations(const ArmF& arm_f, const ArmD& arm_d) {
  for (std::size_t n = 0; n < kPoseCount; ++n) {
    const Vec4d q = poses()[n];
    const Eigen::Vector4f qf = q.cast<float>();
    const auto kf = arm_f.kinematics(qf);
    const auto kd = arm_d.kinematics(q);
    expect_close(kf.R_pitch, kd.R_pitch, "R_pitch", n);
    expect_close(kf.R_instrument, kd.R_instrument, "R_instrument", n);
    expect_close(kf.axis, kd.axis, "axis", n);
    expect_close(kf.tip_m, kd.tip_m, "tip_m", n);
    expect_close(kf.o2_to_o1_m, kd.o2_to_o1_m, "o2_to_o1_m", n);
    expect_close(kf.R_sensor1, kd.R_sensor1, "R_sensor1", n);
    expect_close(kf.R_sensor2, kd.R_sensor2, "R_sensor2", n);
    expect_close(kf.jacobian, kd.jacobian, "jacobian", n);
    expect_close(arm_f.gravity_torque(kf), arm_d.gravity_torque(kd), "gravity_torque", n);
    expect_close(arm_f.inertia(qf), arm_d.inertia(q), "inertia", n);
    for (std::size_t iv = 0; iv < kVelocityCount; ++iv) {
      const Vec4d qd = velocities()[iv];
      expect_close(arm_f.coriolis_torque(kf, qd.cast<float>()), arm_d.coriolis_torque(kd, qd),
                   "coriolis_torque", n);
    }
  }
}

}  // namespace

// Default parameters: float and double instantiations agree to 1e-5 relative.
TEST(RcmArmFloat, AgreesWithDoubleDefaultParams) {
  compare_instantiations(ArmF(), ArmD());
}

// Generic parameters (tilted gravity, turned sensors, off-axis cradle COM): same agreement.
TEST(RcmArmFloat, AgreesWithDoubleGenericParams) {
  compare_instantiations(ArmF(generic_params<float>()), ArmD(generic_params<double>()));
}
