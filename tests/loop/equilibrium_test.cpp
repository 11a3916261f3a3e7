// The paper's equilibrium (eq. 5–6): with the integrator of C_τ, ε_τ → 0, hence
//   Jᵀ(q) (β(−w_u) − w_e) = 0,   i.e. τ_e = β τ_s in joint space,
// whatever the environment's stiffness. Checked on the true wrenches of the plant (not the law's
// estimates): a constant surgeon wrench at O2 against a spring organ at O1, for β ∈ {1, 0.5, 0.2}.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "firmware/law/rcm_law.hpp"
#include "sim_host/minimal_plant/loop_rig.hpp"

namespace {

using comanip::law::RcmLaw;
using comanip::sim::LoopRig;
using comanip::sim::Vec4d;

struct Settled {
  Vec4d tau_s, tau_e;
  Vec4d drift;  // q over the last second: a settled arm has stopped (to encoder dither)
};

Settled settle(float beta, double seconds) {
  auto params = comanip::law::reference_rcm_params();
  params.gains.beta = beta;
  auto plant = comanip::sim::plant_for(params);
  const Vec4d q0(0.1, 0.2, 0.0, 0.08);
  plant.organ_rest_point_m = comanip::arm::RcmArm4<double>(plant.arm).kinematics(q0).tip_m;
  plant.organ_stiffness_N_per_m = 1000.0;
  plant.organ_torsion_Nm_per_rad = 0.5;
  // Surgeon pushes down and sideways, with a small moment (some of it about the axis).
  plant.surgeon_wrench << 0.4, -0.3, -1.5, 0.01, 0.004, 0.006;
  LoopRig<RcmLaw> rig(params, plant, q0);
  rig.run(seconds - 1.0);
  const Vec4d q_before = rig.plant().q();
  rig.run(1.0);
  return {rig.plant().true_tau_s(), rig.plant().true_tau_e(), rig.plant().q() - q_before};
}

// Tolerance per joint: 2 % of that joint's |τ_s|, plus a floor for what the sensors resolve
// (a 12-bit ADC over ±20 N is ~10 mN a count; through a 0.1 m lever, ~1 mN·m).
void expect_equilibrium(float beta) {
  const Settled s = settle(beta, 12.0);
  ASSERT_GT(s.tau_s.cwiseAbs().maxCoeff(), 0.1);
  const double floor = 2e-3;
  for (int j = 0; j < 4; ++j) {
    const double residual = s.tau_e(j) - static_cast<double>(beta) * s.tau_s(j);
    std::printf("beta %.1f joint %d: tau_s %+.4f tau_e %+.4f residual %+.2e (%.3f %% of |tau_s|)\n",
                static_cast<double>(beta), j, s.tau_s(j), s.tau_e(j), residual,
                100.0 * std::fabs(residual) / std::fabs(s.tau_s(j)));
    EXPECT_LT(std::fabs(residual), 0.02 * std::fabs(s.tau_s(j)) + floor) << "joint " << j;
    EXPECT_LT(std::fabs(s.drift(j)), 1e-4) << "joint " << j << " still moving";
  }
}

}  // namespace

TEST(LoopEquilibrium, OrganGetsTheSurgeonsTorqueAtBetaOne) { expect_equilibrium(1.0f); }
TEST(LoopEquilibrium, OrganGetsHalfAtBetaHalf) { expect_equilibrium(0.5f); }
TEST(LoopEquilibrium, OrganGetsAFifthAtBetaPointTwo) { expect_equilibrium(0.2f); }
