// The paper's equilibrium (eq. 5–6) on the simulator's plant: the arm is not the controller's model
// (masses and COMs off, friction, inductance), the surgeon pushes on the handle, the organ is a
// Kelvin–Voigt tissue that holds the contact point tangentially. The integrator of C_τ must still
// bring τ_e to β τ_s, per joint within 2 % of |τ_s| (true plant torques), for β ∈ {1, 0.5, 0.2}.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "firmware/law/rcm_law.hpp"
#include "sim_host/lockstep/lockstep_rig.hpp"
#include "sim_host/plant/reference_plant.hpp"

namespace {

using comanip::law::RcmLaw;
using comanip::sim::LockstepRig;
using comanip::sim::RcmPlant;

void expect_equilibrium(float beta) {
  auto params = comanip::law::reference_rcm_params();
  params.gains.beta = beta;
  auto pp = comanip::sim::reference_plant(params);
  const Eigen::Vector4d q0(0.1, 0.2, 0.0, 0.08);
  pp.surgeon.stiffness_N_per_m = 0.0;  // a force-controlled surgeon: a push on the handle
  pp.surgeon.damping_Ns_per_m = 0.0;
  pp.surgeon.mass_kg = 0.0;
  // 2 N along the instrument, into the organ, and 0.3 N aside.
  const auto k0 = comanip::arm::RcmArm4<double>(pp.arm).kinematics(q0);
  pp.surgeon.push_N = 2.0 * k0.axis + Eigen::Vector3d(0.3, 0.0, 0.0);
  pp.organ.stiffness = 1000.0;
  pp.organ.damping = 5.0;
  pp.organ.tangential_stiffness = 500.0;
  pp.organ.friction_coefficient = 20.0;
  RcmPlant plant(pp, q0);
  plant.organ().params().surface_point_m = plant.tip_m() + Eigen::Vector3d(0.0, 0.0, 0.0005);
  LockstepRig<RcmLaw, RcmPlant> rig(params, plant, q0);
  ASSERT_TRUE(rig.configured());
  rig.run(34.0);  // the yaw joint, held by 500 N/m of tissue through a 8 cm lever and Coulomb
                  // friction, creeps in for ~30 s at β = 1
  // Over the last second: the range of motion (friction and sensor quantisation leave the arm
  // hunting by a few encoder counts around its equilibrium, as a real one would).
  Eigen::Vector4d q_min = rig.plant().q(), q_max = rig.plant().q();
  rig.run(1.0, [&](const RcmLaw::Out&) {
    q_min = q_min.cwiseMin(rig.plant().q());
    q_max = q_max.cwiseMax(rig.plant().q());
  });
  const auto t = rig.plant().truth();
  ASSERT_TRUE(t.in_contact);
  for (int j = 0; j < 4; ++j) {
    const double residual = t.tau_e(j) - static_cast<double>(beta) * t.tau_s(j);
    std::printf("beta %.1f joint %d: tau_s %+.4f tau_e %+.4f residual %+.2e\n", static_cast<double>(beta), j,
                t.tau_s(j), t.tau_e(j), residual);
    // The roll joint carries no surgeon torque here (a pure force at O2 has no moment about the
    // axis): it is held to the sensor floor, 2 mN·m.
    EXPECT_LT(std::fabs(residual), 0.02 * std::fabs(t.tau_s(j)) + 2e-3) << "joint " << j;
    std::printf("   range of motion over the last second: %.2e\n", q_max(j) - q_min(j));
    // Nothing holds the roll here (a pure force at O2 has no moment about the axis, the organ's
    // contact none either): it only has the law's damping, and drifts at (torque bias)/B.
    EXPECT_LT(q_max(j) - q_min(j), j == 2 ? 2e-3 : 2e-4) << "joint " << j << " still moving";
  }
}

}  // namespace

TEST(PlantEquilibrium, BetaOne) { expect_equilibrium(1.0f); }
TEST(PlantEquilibrium, BetaHalf) { expect_equilibrium(0.5f); }
TEST(PlantEquilibrium, BetaPointTwo) { expect_equilibrium(0.2f); }
