// The gate on the firmware's parameter set of the RCM arm (passivity/rcm_passivity.hpp): the
// reflected rotor inertia and the electrical damping of the reference motors, what M(q) depends
// on (which justifies the board grid), the reference set's verdict against hand values, the
// board grid against a fine one, float against double, and the bounded work.
#include <gtest/gtest.h>

#include "firmware/law/rcm_law.hpp"
#include "firmware/passivity/rcm_passivity.hpp"

using namespace comanip;
using namespace comanip::passivity;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

// N² J_r with J_r = 1e-6 kg·m²: 100² · 1e-6 = 0.01 kg·m² (revolute), 500² · 1e-6 = 0.25 kg
// (insertion), to float's rounding of 1e-6. b_e = (N k_t)²/R = (100 · 0.02)²/4 = 1 N·m·s/rad, (500 · 0.02)²/4 = 25 N·s/m.
TEST(PassivityRcm, ReflectedRotorInertiaAndElectricalDamping) {
  const auto p = law::reference_rcm_params();
  const RealVector<4, double> r = reflected_rotor_inertia<double>(p.config.motors);
  const RealVector<4, double> b = electrical_damping<double>(p.config.motors);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(r(j), 0.01, 1e-9);
    EXPECT_NEAR(b(j), 1.0, 1e-6);
  }
  EXPECT_NEAR(r(3), 0.25, 1e-8);
  EXPECT_NEAR(b(3), 25.0, 1e-5);
  const RcmInertia<double> inertia(p);
  const RealVector<4, double> q(0.1, 0.2, 0.3, 0.1);
  const RealMatrix<4, double> bare = arm::RcmArm4<double>(arm::cast_params<double>(p.config.arm)).inertia(q);
  EXPECT_NEAR((inertia(q) - bare).diagonal()(3), 0.25, 1e-8);
  EXPECT_NEAR((inertia(q) - bare - RealMatrix<4, double>(r.asDiagonal())).cwiseAbs().maxCoeff(), 0.0, 1e-15);
}

// M(q) does not depend on q1 (everything turns about the fixed yaw axis) nor on q3 (the bodies
// the roll carries are axisymmetric about the instrument axis): checked over the workspace, which
// is why the board grid takes one point in each.
TEST(PassivityRcm, InertiaDependsOnPitchAndInsertionOnly) {
  const RcmInertia<double> inertia(law::reference_rcm_params());
  const WorkspaceGrid<4, double> w = rcm_workspace<double>({7, 7, 9, 5});
  double worst = 0.0;
  for (int c = 0; c < w.configurations(); ++c) {
    RealVector<4, double> q = w.point(c);
    const RealMatrix<4, double> M = inertia(q);
    q(0) = 0.0;
    q(2) = 0.0;
    worst = std::fmax(worst, (M - inertia(q)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-15);
}

// The reference set (β = 1, K_p = 0.5, K_i = 5, B = 2/2/0.3/20, f_c = 2 Hz) with the reference
// arm. M is nearly diagonal (couplings < 5e-4), so per joint, with ω_c = 4π:
//   Y_u at ω → ∞: μ = 1 − β(1+K_p)ω_c M_jj/B_j: yaw 1 − 1.5·4π·M11/2, largest M11 at q2 = 0.9,
//     q4 = 0.02; pitch 1 − 1.5·4π·0.05194/2 = 0.5105; roll 1 − 1.5·4π·0.0105/0.3 = 0.3403;
//     insertion 1 − 1.5·4π·0.6/20 = 0.4345 → the yaw joint binds.
//   Y_e at every ω: μ = 1 + K_p − K_i M_jj/B_j, again the yaw joint at its largest M11.
TEST(PassivityRcm, ReferenceSetPassesWithTheHandMargins) {
  const auto p = law::reference_rcm_params();
  ASSERT_FLOAT_EQ(p.gains.beta, 1.0f);
  ASSERT_FLOAT_EQ(p.gains.kp[0], 0.5f);
  ASSERT_FLOAT_EQ(p.gains.filter_cutoff_Hz[0], 2.0f);
  const RcmInertia<double> inertia(p);
  const double m11 = inertia(RealVector<4, double>(0.0, 0.9, 0.0, 0.02))(0, 0);
  const double B1 = static_cast<double>(p.gains.damping[0]);
  const double Ki = static_cast<double>(p.gains.ki_per_s[0]);
  const Report<4, double> r = check_rcm<double>(p);
  ASSERT_FALSE(r.error);
  EXPECT_TRUE(r.passive());
  EXPECT_NEAR(r.surgeon.margin, 1.0 - 1.5 * 4.0 * kPi * m11 / B1, 1e-5);
  EXPECT_EQ(r.surgeon.binding, Condition::kHighFrequencyLimit);
  EXPECT_EQ(r.surgeon.joint, 0);
  EXPECT_NEAR(r.surgeon.q(1), 0.9, 1e-12);
  EXPECT_NEAR(r.surgeon.q(3), 0.02, 1e-12);
  EXPECT_NEAR(r.organ.margin, 1.5 - Ki * m11 / B1, 1e-5);
  EXPECT_EQ(r.organ.binding, Condition::kAllFrequencies);
  EXPECT_EQ(r.organ.joint, 0);
  // The sampled-data model is eroded (K_p > 0 and a delay), reported as a warning only.
  ASSERT_TRUE(r.sampled_surgeon.evaluated);
  EXPECT_LT(r.sampled_organ.margin, r.organ.margin);
  EXPECT_LT(r.sampled_surgeon.margin, r.surgeon.margin);
  EXPECT_GT(r.sampled_organ.passive_below_rad_s, 4.0 * kPi);
  EXPECT_LT(r.sampled_organ.passive_below_rad_s, r.sampled_organ.nyquist_rad_s);
}

// The board's grid finds what a denser one finds (μ is concave in M, so the worst case sits at
// extreme inertias, which the board grid's ends contain), on the reference set and on variants
// where other conditions bind; the same for the sampled-data warning, which the board evaluates
// at the four corners of (q2, q4) only. The dense grid: 17 × 9 points in (q2, q4) — q1 and q3 do not
// matter (test above) — and 18 frequencies a decade from 1e-3 to 1e6 rad/s: ten times the
// board's configurations and three times its frequencies, still cheap enough for the emulated
// target. (GridPreset::kFine, 1365 configurations including q1 and q3, agrees as well:
// comanip-passivity --grid fine.)
TEST(PassivityRcm, BoardGridAgreesWithADenseGrid) {
  auto p = law::reference_rcm_params();
  CheckOptions<4, double> dense = rcm_options<double>(GridPreset::kBoard);
  dense.workspace = rcm_workspace<double>({1, 17, 1, 9});
  dense.frequencies = FrequencyGrid<double>{1e-3, 1e6, 18};
  dense.refine_iterations = 30;
  dense.sampled_corners_only = false;  // the board evaluates the sampled model at the corners only
  auto compare = [&dense](const law::LawParams<4, arm::RcmArmParams<float>>& set, const char* what) {
    const Report<4, double> board = check_rcm<double>(set, GridPreset::kBoard);
    const Report<4, double> fine = check_rcm<double>(set, dense);
    ASSERT_FALSE(board.error) << what;
    EXPECT_EQ(board.surgeon.passive, fine.surgeon.passive) << what;
    EXPECT_EQ(board.organ.passive, fine.organ.passive) << what;
    EXPECT_NEAR(board.surgeon.margin, fine.surgeon.margin, 1e-3 * (1.0 + std::fabs(fine.surgeon.margin))) << what;
    EXPECT_NEAR(board.organ.margin, fine.organ.margin, 1e-3 * (1.0 + std::fabs(fine.organ.margin))) << what;
    EXPECT_EQ(board.surgeon.binding, fine.surgeon.binding) << what;
    EXPECT_EQ(board.surgeon.joint, fine.surgeon.joint) << what;
    EXPECT_NEAR(board.sampled_surgeon.margin, fine.sampled_surgeon.margin,
                2e-2 * (1.0 + std::fabs(fine.sampled_surgeon.margin)))
        << what;
    EXPECT_NEAR(board.sampled_organ.passive_below_rad_s, fine.sampled_organ.passive_below_rad_s,
                1e-3 * fine.sampled_organ.passive_below_rad_s)
        << what;
  };
  compare(p, "reference");
  p.gains.beta = 0.5f;
  p.gains.kp = {1.0f, 1.0f, 1.0f, 1.0f};
  p.gains.filter_cutoff_Hz = {5.0f, 5.0f, 5.0f, 5.0f};
  compare(p, "beta 0.5, kp 1, 5 Hz (Y_u fails at omega -> inf)");
  p = law::reference_rcm_params();
  p.gains.ki_per_s = {30.0f, 30.0f, 30.0f, 30.0f};
  p.gains.filter_cutoff_Hz = {0.5f, 0.5f, 0.5f, 0.5f};
  compare(p, "ki 30, 0.5 Hz (Y_u fails at omega -> 0+, Y_e fails)");
}

// What the board computes (float) is what the host computes (double), to a tolerance.
TEST(PassivityRcm, FloatAgreesWithDouble) {
  const auto p = law::reference_rcm_params();
  const Report<4, double> d = check_rcm<double>(p);
  const Report<4, float> f = check_rcm<float>(p);
  ASSERT_FALSE(f.error);
  EXPECT_EQ(f.passive(), d.passive());
  EXPECT_NEAR(static_cast<double>(f.surgeon.margin), d.surgeon.margin, 1e-4);
  EXPECT_NEAR(static_cast<double>(f.organ.margin), d.organ.margin, 1e-4);
  EXPECT_EQ(f.surgeon.binding, d.surgeon.binding);
  EXPECT_EQ(f.organ.binding, d.organ.binding);
  EXPECT_NEAR(static_cast<double>(f.sampled_surgeon.margin), d.sampled_surgeon.margin,
              1e-3 * (1.0 + std::fabs(d.sampled_surgeon.margin)));
  EXPECT_NEAR(static_cast<double>(f.sampled_organ.passive_below_rad_s), d.sampled_organ.passive_below_rad_s,
              1e-3 * d.sampled_organ.passive_below_rad_s);
}

// The budget of docs/passivity.md §6: 15 M(q) evaluations and at most 2000 4×4 Hermitian
// matrices formed and bounded (15 × 43 for Y_u — Y_e's Hermitian part is provably constant here,
// so it is not swept —, 2 × 4 × ≤ 41 sampled at the corners, the refinements and the crossings),
// of which only those that could move the result get their eigenvalue solved; 48 real symmetric
// eigenvalue problems (the limits); the two-port is off on the board.
TEST(PassivityRcm, BoardWorkIsBounded) {
  const Report<4, float> r = check_rcm<float>(law::reference_rcm_params());
  EXPECT_EQ(r.work.inertia, 15);
  EXPECT_LE(r.work.points, 2000);
  EXPECT_GE(r.work.points, 15 * 43);
  EXPECT_LE(r.work.hermitian, r.work.points);
  EXPECT_LE(r.work.real_symmetric, 64);
  EXPECT_EQ(r.work.hermitian_2n, 0);
}

// The shortcuts change nothing: with every sweep point solved by the reference (general,
// unpruned) functions, the sweep minima are what the exact mode reports, and the board mode
// (pruned by the Gershgorin bound and by the limits, Y_e not swept) gives the same verdicts,
// margins, bindings and places.
TEST(PassivityRcm, ShortcutsDoNotChangeTheResult) {
  auto p = law::reference_rcm_params();
  for (int variant = 0; variant < 3; ++variant) {
    if (variant == 1) {  // Y_u fails at ω → ∞
      p.gains.kp = {1.0f, 1.0f, 1.0f, 1.0f};
      p.gains.filter_cutoff_Hz = {5.0f, 5.0f, 5.0f, 5.0f};
    } else if (variant == 2) {  // Y_u fails at ω → 0⁺, Y_e fails
      p = law::reference_rcm_params();
      p.gains.ki_per_s = {30.0f, 30.0f, 30.0f, 30.0f};
      p.gains.filter_cutoff_Hz = {0.5f, 0.5f, 0.5f, 0.5f};
    }
    const LoopGains<4, double> g = loop_gains<4, double>(p.gains);
    const SampledLoop<4, double> sd = sampled_loop<4, double>(p.config);
    CheckOptions<4, double> exact = rcm_options<double>(GridPreset::kBoard);
    exact.exact_sweep_minimum = true;
    exact.sampled_corners_only = false;
    const Report<4, double> e = check<4, double>(g, RcmInertia<double>(p), exact, &sd);
    const Report<4, double> b = check_rcm<double>(p, GridPreset::kBoard);
    double worst_u = 1e300, worst_e = 1e300;
    const Normaliser<4, double> norm(g.damping);
    const RcmInertia<double> inertia(p);
    for (int c = 0; c < exact.workspace.configurations(); ++c) {
      const RealMatrix<4, double> M = inertia(exact.workspace.point(c));
      for (int k = 0; k < exact.frequencies.count(); ++k) {
        worst_u = std::fmin(worst_u, continuous_margin(Port::kSurgeon, g, norm, M, exact.frequencies.at(k)));
        worst_e = std::fmin(worst_e, continuous_margin(Port::kOrgan, g, norm, M, exact.frequencies.at(k)));
      }
    }
    EXPECT_NEAR(e.surgeon.sweep_min, worst_u, 1e-9 * (1.0 + std::fabs(worst_u))) << variant;
    EXPECT_NEAR(e.organ.sweep_min, worst_e, 1e-9 * (1.0 + std::fabs(worst_e))) << variant;
    EXPECT_LT(e.work.hermitian, e.work.points) << variant;
    EXPECT_EQ(b.surgeon.passive, e.surgeon.passive) << variant;
    EXPECT_EQ(b.organ.passive, e.organ.passive) << variant;
    EXPECT_NEAR(b.surgeon.margin, e.surgeon.margin, 1e-12 * (1.0 + std::fabs(e.surgeon.margin))) << variant;
    EXPECT_NEAR(b.organ.margin, e.organ.margin, 1e-12 * (1.0 + std::fabs(e.organ.margin))) << variant;
    EXPECT_EQ(b.surgeon.binding, e.surgeon.binding) << variant;
    EXPECT_EQ(b.organ.binding, e.organ.binding) << variant;
    EXPECT_EQ(b.surgeon.joint, e.surgeon.joint) << variant;
    EXPECT_EQ(b.surgeon.omega_rad_s, e.surgeon.omega_rad_s) << variant;
    EXPECT_LT(b.work.points, e.work.points) << variant;
  }
}
