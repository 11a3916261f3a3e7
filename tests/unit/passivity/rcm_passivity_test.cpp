// The gate on the firmware's parameter set of the RCM arm (passivity/rcm_passivity.hpp): the
// reflected rotor inertia and the electrical damping of the reference motors, what M(q) depends
// on, the reference set's verdict and margins against hand values (M(q) from its closed form with
// the reference figures written out here), the certified bound against a much denser grid, K_p
// unequal on yaw and roll (refused, with the frequency where Y_e stops being passive, by hand),
// the joint ranges as input, float against double, and the bounded work.
#include <gtest/gtest.h>

#include <cstring>

#include "firmware/law/rcm_law.hpp"
#include "firmware/passivity/rcm_passivity.hpp"

using namespace comanip;
using namespace comanip::passivity;

namespace {
constexpr double kPi = 3.14159265358979323846;

// The reference arm's M(q) by hand (arm::RcmArmParams' defaults, the rotors' N²J_r = 0.01 kg·m² on
// the rotations and 0.25 kg on the insertion), at φ = q2 + θ0 (θ0 = 0.6), ρ = q4 − 0.20 (the
// instrument's COM 0.20 m above the tip); docs/passivity.md §3.5 gives the formulas:
//   M11 = J1 + m2 (c p_y − s p_z)² + I_y s² + I_z c² + I⊥ + (I∥ − I⊥) c² + (m3 d3² + m4 ρ²) s² + 0.01
//   M22 = m2 (p_y² + p_z²) + I_x + m3 d3² + I⊥ + m4 ρ² + 0.01,  M33 = I∥ + 0.01,  M44 = m4 + 0.25
//   M13 = −I∥ c, with J1 = 0.03, m2 = 1.2, p = (0, 0.03, −0.06), I = (0.012, 0.010, 0.006),
//   m3 = 0.5, d3 = −0.12, m4 = 0.35, I⊥ = 0.002 + 0.004, I∥ = 0.0004 + 0.0001.
struct HandInertia {
  double m11, m13, m22, m33, m44;
};
HandInertia hand_inertia(double q2, double q4) {
  const double phi = q2 + 0.6, s = std::sin(phi), c = std::cos(phi), rho = q4 - 0.20;
  const double perp = 0.006, axial = 0.0005;
  HandInertia h;
  h.m11 = 0.03 + 1.2 * (c * 0.03 + s * 0.06) * (c * 0.03 + s * 0.06) + 0.010 * s * s + 0.006 * c * c + perp +
          (axial - perp) * c * c + (0.5 * 0.0144 + 0.35 * rho * rho) * s * s + 0.01;
  h.m22 = 1.2 * (0.0009 + 0.0036) + 0.012 + 0.5 * 0.0144 + perp + 0.35 * rho * rho + 0.01;
  h.m33 = axial + 0.01;
  h.m44 = 0.35 + 0.25;
  h.m13 = -axial * c;
  return h;
}

// λ_max of the symmetric 2×2 [[a, b], [b, d]].
double lambda_max2(double a, double b, double d) {
  return 0.5 * (a + d) + std::sqrt(0.25 * (a - d) * (a - d) + b * b);
}
}  // namespace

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
  WorkspaceGrid<4, double> w = rcm_options<double>(law::reference_rcm_params().config.arm, GridPreset::kFine).workspace;
  w.count = {7, 7, 9, 5};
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

// The reference set (β = 1, K_p = 0.5, K_i = 5, B = 2/2/0.3/20, f_c = 2 Hz, ω_c = 4π). With
// diagonal gains the normalised Hermitian part splits into the coupled yaw–roll block and the
// pitch and insertion joints; with the gains equal on yaw and roll (K′ = 1.5):
//   Y_u at ω → ∞: Q = I − βK′ω_c N, N = [[M11/B1, M13/√(B1B3)], [·, M33/B3]] → μ = 1 − βK′ω_c λ_max(N);
//     per joint: pitch 1 − 18.85·0.05194/2 = 0.5105, insertion 1 − 18.85·0.6/20 = 0.4345, and the
//     yaw–roll block is worst where M11 is largest, q2 = 0.9, q4 = 0.02: 1 − 18.85·0.039505 = 0.2554;
//     at ω → 0⁺ it is 1 + βK′ − βK_i/ω_c − βK_i λ_max(N) = 1.90 (μ is monotone between, per joint);
//   Y_e at every ω: μ = 1 + K_p − K_i λ_max(N) = 1.3025.
// The certified bound: the board grid's q2 step is h = 1.2/8, so M11 and M13 may differ from the
// interpolation of the grid by e11 = h²/8 · 0.063154 and e13 = h²/8 · 0.0005 (the curvatures of
// tests/unit/arm); at ω → ∞ Q_11 moves by βK′ω_c e11/B1 and Q_13 by βK′ω_c e13/√(B1B3), so
// δ = βK′ω_c (e11/B1 + e13/√(B1B3)) (Gershgorin on ΔQ), and for Y_e δ_e = K_i (e11/B1 + e13/√(B1B3)).
TEST(PassivityRcm, ReferenceSetPassesWithTheHandMargins) {
  const auto p = law::reference_rcm_params();
  ASSERT_FLOAT_EQ(p.gains.beta, 1.0f);
  ASSERT_FLOAT_EQ(p.gains.kp[0], 0.5f);
  ASSERT_FLOAT_EQ(p.gains.kp[2], 0.5f);
  ASSERT_FLOAT_EQ(p.gains.ki_per_s[0], 5.0f);
  ASSERT_FLOAT_EQ(p.gains.damping[0], 2.0f);
  ASSERT_FLOAT_EQ(p.gains.damping[2], 0.3f);
  ASSERT_FLOAT_EQ(p.gains.filter_cutoff_Hz[0], 2.0f);
  const HandInertia m = hand_inertia(0.9, 0.02);
  EXPECT_NEAR(m.m11, 0.079008, 1e-6);
  // The model agrees with the hand figures (to the float rounding of the parameters it holds).
  const RealMatrix<4, double> Mm = RcmInertia<double>(p)(RealVector<4, double>(0.0, 0.9, 0.0, 0.02));
  EXPECT_NEAR(Mm(0, 0), m.m11, 1e-7 * m.m11);
  EXPECT_NEAR(Mm(0, 2), m.m13, 1e-6 * std::fabs(m.m13));
  EXPECT_NEAR(Mm(1, 1), m.m22, 1e-7 * m.m22);
  EXPECT_NEAR(Mm(2, 2), m.m33, 1e-7 * m.m33);
  EXPECT_NEAR(Mm(3, 3), m.m44, 1e-7 * m.m44);
  const double B1 = 2.0, B3 = 0.3, k1wc = 1.5 * 4.0 * kPi, Ki = 5.0;
  const double lmax = lambda_max2(m.m11 / B1, m.m13 / std::sqrt(B1 * B3), m.m33 / B3);
  const double mu_u = 1.0 - k1wc * lmax;
  const double mu_e = 1.5 - Ki * lmax;
  EXPECT_NEAR(mu_u, 0.2554, 5e-5);
  const double h = 1.2 / 8.0, e11 = h * h / 8.0 * 0.063154, e13 = h * h / 8.0 * 0.0005;
  const double spread = e11 / B1 + e13 / std::sqrt(B1 * B3);

  const Report<4, double> r = check_rcm<double>(p);
  ASSERT_FALSE(r.error);
  EXPECT_TRUE(r.passive());
  EXPECT_NEAR(r.surgeon.margin, mu_u, 1e-6);
  EXPECT_NEAR(r.surgeon.margin_bound, mu_u - k1wc * spread, 1e-6);
  EXPECT_EQ(r.surgeon.binding, Condition::kHighFrequencyLimit);
  EXPECT_EQ(r.surgeon.joint, 0);
  EXPECT_NEAR(r.surgeon.q(1), 0.9, 1e-6);
  EXPECT_NEAR(r.surgeon.q(3), 0.02, 1e-6);
  const HandInertia m0 = hand_inertia(0.9, 0.02);
  EXPECT_NEAR(r.surgeon.low_limit,
              2.5 - 5.0 / (4.0 * kPi) - Ki * lambda_max2(m0.m11 / B1, m0.m13 / std::sqrt(B1 * B3), m0.m33 / B3), 1e-6);
  EXPECT_NEAR(r.organ.margin, mu_e, 1e-6);
  EXPECT_NEAR(r.organ.margin_bound, mu_e - Ki * spread, 1e-6);
  EXPECT_EQ(r.organ.binding, Condition::kAllFrequencies);
  EXPECT_EQ(r.organ.joint, 0);
  // The sampled-data model is eroded (K_p > 0 and a delay), reported as a warning only.
  ASSERT_TRUE(r.sampled_surgeon.evaluated);
  EXPECT_LT(r.sampled_organ.margin, r.organ.margin);
  EXPECT_LT(r.sampled_surgeon.margin, r.surgeon.margin);
  EXPECT_GT(r.sampled_organ.passive_below_rad_s, 4.0 * kPi);
  EXPECT_LT(r.sampled_organ.passive_below_rad_s, r.sampled_organ.nyquist_rad_s);
}

// The certified bound is a bound: a grid 7 times denser in q2 (57 points, which contain the
// board's 9), 9 points in q4 over its whole range and 3 in q3, with the board's frequencies
// and no bound of its own, finds margins between the board's margin (taken at a subset of its
// configurations) and the board's margin_bound — on the reference set, on sets where other
// conditions bind, and on an arm whose cradle COM off the pitch plane couples yaw and pitch too.
TEST(PassivityRcm, CertifiedBoundHoldsOnADenseGrid) {
  auto check_set = [](const law::LawParams<4, arm::RcmArmParams<float>>& set, const char* what) {
    const Report<4, double> board = check_rcm<double>(set, GridPreset::kBoard);
    CheckOptions<4, double> dense = rcm_options<double>(set.config.arm, GridPreset::kBoard);
    dense.workspace.lo = set.config.arm.joint_min.cast<double>();
    dense.workspace.hi = set.config.arm.joint_max.cast<double>();
    dense.workspace.count = {1, 57, 3, 9};
    dense.inertia_error.setZero();
    dense.sampled = false;
    dense.exact_sweep_minimum = true;
    const Report<4, double> fine = check_rcm<double>(set, dense);
    ASSERT_FALSE(board.error) << what;
    ASSERT_FALSE(fine.error) << what << ": " << fine.error.what << " " << describe(fine.error.code);
    for (const auto& [b, f, port] : {std::tuple{board.surgeon, fine.surgeon, "Y_u"}, std::tuple{board.organ, fine.organ, "Y_e"}}) {
      if (std::isinf(b.margin)) {
        EXPECT_TRUE(std::isinf(f.margin)) << what << " " << port;
        continue;
      }
      EXPECT_LE(f.margin, b.margin + 1e-9 * (1.0 + std::fabs(b.margin))) << what << " " << port;
      EXPECT_GE(f.margin, b.margin_bound - 1e-9 * (1.0 + std::fabs(b.margin))) << what << " " << port;
      EXPECT_LT(b.margin - b.margin_bound, 0.01 * (1.0 + std::fabs(b.margin))) << what << " " << port;
    }
  };
  auto p = law::reference_rcm_params();
  check_set(p, "reference");
  p.gains.beta = 0.5f;
  p.gains.kp = {1.0f, 1.0f, 1.0f, 1.0f};
  p.gains.filter_cutoff_Hz = {5.0f, 5.0f, 5.0f, 5.0f};
  check_set(p, "beta 0.5, kp 1, 5 Hz (Y_u fails at omega -> inf)");
  p = law::reference_rcm_params();
  p.gains.ki_per_s = {30.0f, 30.0f, 30.0f, 30.0f};
  p.gains.filter_cutoff_Hz = {0.5f, 0.5f, 0.5f, 0.5f};
  check_set(p, "ki 30, 0.5 Hz (Y_u fails at omega -> 0+)");
  p = law::reference_rcm_params();
  p.config.arm.pitch_com_m.x() = 0.015f;
  check_set(p, "cradle COM off the pitch plane (M12 != 0)");
  p.gains.kp = {1.0f, 1.0f, 1.0f, 1.0f};
  p.gains.damping = {1.0f, 1.0f, 0.1f, 10.0f};
  check_set(p, "the same arm, kp 1, B 1/1/0.1/10");
  // With the pitch range up to q2 = 1.2, M11 peaks inside a cell of the board's grid (at
  // φ = ½ atan2(A_sc, A_s − A_c) + π/2 ≈ 1.50, q2 ≈ 0.90, between the nodes 0.825 and 1.0125): the
  // dense grid finds a lower margin than the board's nodes, still above the board's bound.
  p = law::reference_rcm_params();
  p.config.arm.joint_max(1) = 1.2f;
  check_set(p, "pitch range up to 1.2 (M11's maximum inside a cell)");
  const Report<4, double> board = check_rcm<double>(p, GridPreset::kBoard);
  CheckOptions<4, double> dense = rcm_options<double>(p.config.arm, GridPreset::kBoard);
  dense.workspace.count = {1, 57, 1, 2};
  dense.inertia_error.setZero();
  const Report<4, double> fine = check_rcm<double>(p, dense);
  EXPECT_LT(fine.surgeon.margin, board.surgeon.margin - 1e-4);
  EXPECT_GT(fine.surgeon.margin, board.surgeon.margin_bound);
}

// K_p unequal on yaw and roll (0.5, 1): M couples them (M13 = −I∥ cos φ), so Y_e's Hermitian part
// has the term jω M13 (K_p3 − K_p1) in its yaw–roll entry and is indefinite above some ω*: refused
// (M K_p ≠ K_p M), whatever the other gains. Normalised, that block is
//   [[Q11, z], [z*, Q33]],  Q11 = 1 + K_p1 − K_i M11/B1,  Q33 = 1 + K_p3 − K_i M33/B3,
//   |z|² = M13² (ω²(K_p3 − K_p1)² + (2K_i)²)/(4 B1 B3),
// PSD iff Q11 Q33 ≥ |z|²: ω*² = (4 B1 B3 Q11 Q33/M13² − 4K_i²)/(K_p3 − K_p1)². |M13| is largest at
// the bottom of the pitch range (q2 = −0.3) and M11 there at q4 = 0.02, which gives the lowest ω*:
// 1.03·10⁴ rad/s (1.6 kHz). Y_u is still checked (G removes that term from it).
TEST(PassivityRcm, UnequalYawAndRollGainsAreRefusedWithTheOnsetByHand) {
  auto p = law::reference_rcm_params();
  p.gains.kp = {0.5f, 0.5f, 1.0f, 0.5f};
  const HandInertia m = hand_inertia(-0.3, 0.02);
  const double B1 = 2.0, B3 = 0.3, Ki = 5.0, dkp = 0.5;
  const double q11 = 1.5 - Ki * m.m11 / B1, q33 = 2.0 - Ki * m.m33 / B3;
  const double onset = std::sqrt((4.0 * B1 * B3 * q11 * q33 / (m.m13 * m.m13) - 4.0 * Ki * Ki) / (dkp * dkp));
  EXPECT_NEAR(onset, 1.026e4, 0.01e4);
  for (const GridPreset preset : {GridPreset::kBoard, GridPreset::kFine}) {
    const Report<4, double> r = check_rcm<double>(p, preset);
    ASSERT_FALSE(r.error);
    EXPECT_FALSE(r.organ.passive);
    EXPECT_EQ(r.organ.binding, Condition::kHighFrequencyGrowth);
    EXPECT_TRUE(std::isinf(r.organ.margin) && r.organ.margin < 0.0);
    EXPECT_NEAR(r.organ.growth_onset_rad_s, onset, 1e-6 * onset);
    EXPECT_NEAR(r.organ.q(1), -0.3, 1e-6);
    // Y_u: at ω → ∞ the yaw–roll block is [[x, z], [z, y]], x = 1 − βK′1ω_c M11/B1,
    // y = 1 − βK′3ω_c M33/B3, z = −β(K′1 + K′3)ω_c M13/(2√(B1B3)) (K′1 = 1.5, K′3 = 2): the roll
    // joint binds, worst where |M13| is largest (q2 = −0.3), its coupling to yaw lowering it by 5e-4.
    const double wc = 4.0 * kPi;
    const double x = 1.0 - 1.5 * wc * m.m11 / B1, y = 1.0 - 2.0 * wc * m.m33 / B3;
    const double z = -3.5 * wc * m.m13 / (2.0 * std::sqrt(B1 * B3));
    const double lam = 0.5 * (x + y) - std::sqrt(0.25 * (x - y) * (x - y) + z * z);
    EXPECT_TRUE(r.surgeon.passive);
    EXPECT_NEAR(r.surgeon.margin, lam, 1e-6);
    EXPECT_LT(lam, y - 4e-4);
    EXPECT_EQ(r.surgeon.joint, 2);
  }
  // Equal gains pass again.
  p.gains.kp = {0.5f, 0.5f, 0.5f, 0.5f};
  EXPECT_TRUE(check_rcm<double>(p).passive());
}

// The joint ranges the grid is built from are checked first: the analysis refuses a range that is
// not finite, empty, reaches the fulcrum or the yaw/roll singularity, naming it.
TEST(PassivityRcm, BadJointRangesAreRefused) {
  auto p = law::reference_rcm_params();
  p.config.arm.joint_max(1) = std::numeric_limits<float>::quiet_NaN();
  Report<4, double> r = check_rcm<double>(p);
  EXPECT_EQ(r.error.code, InputErrorCode::kOutOfRange);
  EXPECT_STREQ(r.error.what, "arm.joint_max");
  EXPECT_EQ(r.error.joint, 1);
  p = law::reference_rcm_params();
  p.config.arm.joint_min(3) = 0.0f;
  r = check_rcm<double>(p);
  EXPECT_STREQ(r.error.what, "arm.joint_min");
  EXPECT_EQ(r.error.joint, 3);
  p = law::reference_rcm_params();
  p.config.arm.joint_min(1) = -0.7f;  // below −θ0 = −0.6
  EXPECT_TRUE(check_rcm<double>(p).error);
  // A narrower range is a different workspace: the grid follows it (q2 up to 0.3 only: M11 smaller,
  // the yaw–roll margin larger than at q2 = 0.9).
  p = law::reference_rcm_params();
  p.config.arm.joint_max(1) = 0.3f;
  r = check_rcm<double>(p);
  ASSERT_FALSE(r.error);
  const HandInertia m = hand_inertia(0.3, 0.02);
  EXPECT_NEAR(r.surgeon.margin, 1.0 - 1.5 * 4.0 * kPi * lambda_max2(m.m11 / 2.0, m.m13 / std::sqrt(0.6), m.m33 / 0.3),
              1e-6);
  EXPECT_NEAR(r.surgeon.q(1), 0.3, 1e-6);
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

// The board's work, for the reference arm (M couples yaw and roll only: 1×1 and 2×2 blocks, every
// point in closed form): 18 M(q) evaluations; 18 × 43 points of Y_u's sweep (Y_e's Hermitian part
// is provably constant here, so it is not swept) plus 3 limits a configuration, 2 × 4 × ≤ 42 sampled
// at the corners, the refinements and the crossings; no general eigenvalue routine in the sweeps
// (only for the reported directions), no two-port.
TEST(PassivityRcm, BoardWorkIsBounded) {
  const Report<4, float> r = check_rcm<float>(law::reference_rcm_params());
  EXPECT_EQ(r.work.inertia, 18);
  EXPECT_GE(r.work.points, 18 * 43 + 18 * 3);
  EXPECT_LE(r.work.points, 18 * 43 + 18 * 3 + 2 * 4 * 42 + 4 * 18 + 2 * 4 * 11);
  EXPECT_EQ(r.work.closed_form, r.work.points);
  EXPECT_LE(r.work.hermitian, 4);
  EXPECT_EQ(r.work.hermitian_2n, 0);
}

// The shortcuts change nothing: with every sweep point solved by the reference (general,
// unpruned) functions, the sweep minima are what the exact mode reports, and the board mode
// (pruned by the Gershgorin bound and by the limits, Y_e not swept) gives the same verdicts,
// margins, bindings and places.
TEST(PassivityRcm, ShortcutsDoNotChangeTheResult) {
  auto p = law::reference_rcm_params();
  for (int variant = 0; variant < 5; ++variant) {
    if (variant == 1) {  // Y_u fails at ω → ∞
      p.gains.kp = {1.0f, 1.0f, 1.0f, 1.0f};
      p.gains.filter_cutoff_Hz = {5.0f, 5.0f, 5.0f, 5.0f};
    } else if (variant == 2) {  // Y_u fails at ω → 0⁺
      p = law::reference_rcm_params();
      p.gains.ki_per_s = {30.0f, 30.0f, 30.0f, 30.0f};
      p.gains.filter_cutoff_Hz = {0.5f, 0.5f, 0.5f, 0.5f};
    } else if (variant == 3) {  // yaw, pitch and roll coupled (M12 ≠ 0): 3×3 blocks
      p = law::reference_rcm_params();
      p.config.arm.pitch_com_m.x() = 0.015f;
    } else if (variant == 4) {  // … and Y_u failing, Y_e swept (K_p unequal on coupled joints)
      p.gains.kp = {1.0f, 0.5f, 1.0f, 1.0f};
      p.gains.filter_cutoff_Hz = {5.0f, 5.0f, 5.0f, 5.0f};
    }
    const LoopGains<4, double> g = loop_gains<4, double>(p.gains);
    const SampledLoop<4, double> sd = sampled_loop<4, double>(p.config);
    CheckOptions<4, double> exact = rcm_options<double>(p.config.arm, GridPreset::kBoard);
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
    EXPECT_NEAR(b.surgeon.margin_bound, e.surgeon.margin_bound, 1e-12 * (1.0 + std::fabs(e.surgeon.margin))) << variant;
    if (std::isinf(e.organ.margin)) {
      EXPECT_EQ(b.organ.margin, e.organ.margin) << variant;
    } else {
      EXPECT_NEAR(b.organ.margin, e.organ.margin, 1e-12 * (1.0 + std::fabs(e.organ.margin))) << variant;
    }
    EXPECT_EQ(b.surgeon.binding, e.surgeon.binding) << variant;
    EXPECT_EQ(b.organ.binding, e.organ.binding) << variant;
    EXPECT_EQ(b.surgeon.joint, e.surgeon.joint) << variant;
    EXPECT_EQ(b.surgeon.omega_rad_s, e.surgeon.omega_rad_s) << variant;
    EXPECT_LT(b.work.points, e.work.points) << variant;
  }
}

// The board's gate takes the verdict alone (check_rcm<S, false>: no sampled-data warning, no
// directions, app/passivity_gate.hpp). It must decide every set as the full report does, with
// the same margins, bounds, bindings and frequencies: the verdict's own path is the same code,
// only what follows it is left out. Passing and failing sets, every binding condition, in the
// board's float and in double.
template <class S>
void expect_verdict_only_decides_as_the_full_report(const law::RcmParams& p, const char* what) {
  const Report<4, S> full = check_rcm<S>(p);
  const Report<4, S> gate = check_rcm<S, /*kDiagnostics=*/false>(p);
  EXPECT_EQ(static_cast<bool>(gate.error), static_cast<bool>(full.error)) << what;
  EXPECT_EQ(gate.passive(), full.passive()) << what;
  const std::pair<const PortResult<4, S>*, const PortResult<4, S>*> ports[] = {{&gate.surgeon, &full.surgeon},
                                                                                {&gate.organ, &full.organ}};
  for (const auto& [g, f] : ports) {
    EXPECT_EQ(g->passive, f->passive) << what;
    EXPECT_EQ(g->binding, f->binding) << what;
    EXPECT_EQ(g->margin, f->margin) << what;
    EXPECT_EQ(g->margin_bound, f->margin_bound) << what;
    EXPECT_EQ(g->omega_rad_s, f->omega_rad_s) << what;
    // A refused port names the same joint (the gate reports it with not_passive); a passing one
    // computes no direction.
    if (!f->passive) {
      EXPECT_EQ(g->joint, f->joint) << what;
    } else {
      EXPECT_EQ(g->joint, -1) << what;
    }
  }
  EXPECT_FALSE(gate.sampled_surgeon.evaluated) << what;
  EXPECT_FALSE(gate.sampled_organ.evaluated) << what;
  EXPECT_TRUE(full.error || full.sampled_surgeon.evaluated) << what;
}

TEST(PassivityRcm, TheBoardsVerdictOnlyGateDecidesAsTheFullReport) {
  struct Case {
    const char* what;
    void (*edit)(law::RcmParams&);
  };
  const Case cases[] = {
      {"reference (passes)", [](law::RcmParams&) {}},
      {"beta 0.5, kp 1, 5 Hz (Y_u fails at omega -> inf)",
       [](law::RcmParams& p) {
         p.gains.beta = 0.5f;
         p.gains.kp = {1.0f, 1.0f, 1.0f, 1.0f};
         p.gains.filter_cutoff_Hz = {5.0f, 5.0f, 5.0f, 5.0f};
       }},
      {"ki 30, 0.5 Hz (Y_u fails at omega -> 0+)",
       [](law::RcmParams& p) {
         p.gains.ki_per_s = {30.0f, 30.0f, 30.0f, 30.0f};
         p.gains.filter_cutoff_Hz = {0.5f, 0.5f, 0.5f, 0.5f};
       }},
      {"kp unequal on yaw and roll (Y_e: high-frequency growth)",
       [](law::RcmParams& p) { p.gains.kp = {0.5f, 0.5f, 1.0f, 0.5f}; }},
      {"cradle COM off the pitch plane, kp 1, B 1/1/0.1/10 (3x3 blocks)",
       [](law::RcmParams& p) {
         p.config.arm.pitch_com_m.x() = 0.015f;
         p.gains.kp = {1.0f, 1.0f, 1.0f, 1.0f};
         p.gains.damping = {1.0f, 1.0f, 0.1f, 10.0f};
       }},
      {"inverted joint range (input error)", [](law::RcmParams& p) { p.config.arm.joint_max(1) = -2.0f; }},
  };
  for (const Case& c : cases) {
    law::RcmParams p = law::reference_rcm_params();
    c.edit(p);
    expect_verdict_only_decides_as_the_full_report<float>(p, c.what);
    expect_verdict_only_decides_as_the_full_report<double>(p, c.what);
  }
}
