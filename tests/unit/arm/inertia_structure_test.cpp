// The structure of RcmArm4::inertia that the passivity gate relies on (docs/passivity.md §3.5):
// the closed form against the sum over the bodies built from the kinematics, its exact zeros, its
// independence of q1 and q3, its affine dependence on ρ² = (q4 + d4)², the bounds on its second
// derivatives and what they give for the interpolation between grid configurations; and the
// validation of the joint ranges (RcmArmParams::joint_min/max).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstring>

#include "tests/unit/arm/arm_test_support.hpp"

using namespace arm_test;

namespace {

using ParamsD = comanip::arm::RcmArmParams<double>;

// M = Σ_b m_b J_vbᵀ J_vb + J_ωbᵀ I_b J_ωb from the kinematics (the model's Jacobians of each body,
// written here again, independently of the closed form).
Mat4d body_sum(const ArmD& arm, const Vec4d& q) {
  const ParamsD& p = arm.params();
  const auto k = arm.kinematics(q);
  const Vec3d& a = k.axis;
  using Jac3 = Eigen::Matrix<double, 3, 4>;
  Mat4d M = Mat4d::Zero();
  M(0, 0) += p.yaw_inertia_kgm2;
  auto add = [&M](double m, const Jac3& Jv, const Mat3d& I, const Jac3& Jw) {
    M += m * Jv.transpose() * Jv + Jw.transpose() * I * Jw;
  };
  auto axisymmetric = [&a](double perp, double axial) -> Mat3d {
    return perp * Mat3d::Identity() + (axial - perp) * a * a.transpose();
  };
  {
    const Vec3d p2 = k.R_pitch * p.pitch_com_m;
    Jac3 Jv, Jw;
    Jv << k.u1.cross(p2), k.u2.cross(p2), Vec3d::Zero(), Vec3d::Zero();
    Jw << k.u1, k.u2, Vec3d::Zero(), Vec3d::Zero();
    add(p.pitch_mass_kg, Jv, k.R_pitch * p.pitch_inertia_kgm2.asDiagonal() * k.R_pitch.transpose(), Jw);
  }
  {
    const Vec3d p3 = p.roll_com_on_axis_m * a;
    Jac3 Jv, Jw;
    Jv << k.u1.cross(p3), k.u2.cross(p3), Vec3d::Zero(), Vec3d::Zero();
    Jw << k.u1, k.u2, a, Vec3d::Zero();
    add(p.roll_mass_kg, Jv, axisymmetric(p.roll_inertia_perp_kgm2, p.roll_inertia_axial_kgm2), Jw);
  }
  {
    const Vec3d p4 = (q(3) + p.insertion_com_from_tip_m) * a;
    Jac3 Jv, Jw;
    Jv << k.u1.cross(p4), k.u2.cross(p4), Vec3d::Zero(), a;
    Jw << k.u1, k.u2, a, Vec3d::Zero();
    add(p.insertion_mass_kg, Jv, axisymmetric(p.insertion_inertia_perp_kgm2, p.insertion_inertia_axial_kgm2), Jw);
  }
  return M;
}

// Points spread over the default workspace (joint_min/max) with q1 and q3 of both signs.
Vec4d workspace_point(const ParamsD& p, int i, int count) {
  const double t = (static_cast<double>(i) + 0.5) / static_cast<double>(count);
  const double u = std::fmod(0.618034 * static_cast<double>(i) + 0.1, 1.0);
  const Vec4d lo = p.joint_min, hi = p.joint_max;
  return Vec4d(lo(0) + (hi(0) - lo(0)) * u, lo(1) + (hi(1) - lo(1)) * t, lo(2) + (hi(2) - lo(2)) * (1.0 - u),
               lo(3) + (hi(3) - lo(3)) * u);
}

}  // namespace

// The closed form equals the body sum to rounding, default and generic parameters (the generic
// cradle COM is off the pitch plane, so M12 ≠ 0 is exercised); the other off-diagonal entries are
// exactly zero, as the closed form writes them.
TEST(RcmArmInertia, ClosedFormEqualsTheBodySum) {
  for (const ArmD& arm : {ArmD(), ArmD(generic_params<double>())}) {
    for (std::size_t n = 0; n < kPoseCount; ++n) {
      const Vec4d q = poses()[n];
      const Mat4d M = arm.inertia(q);
      EXPECT_LT(max_abs(M - body_sum(arm, q)), 1e-15) << "pose " << n;
      EXPECT_EQ(M(0, 3), 0.0);
      EXPECT_EQ(M(1, 2), 0.0);
      EXPECT_EQ(M(1, 3), 0.0);
      EXPECT_EQ(M(2, 3), 0.0);
      EXPECT_EQ(max_abs(M - M.transpose()), 0.0);
    }
  }
  // Default parameters: the cradle COM lies in the pitch plane (p_x = 0), so M12 = 0 exactly.
  EXPECT_EQ(ArmD().inertia(poses()[0])(0, 1), 0.0);
  EXPECT_NE(ArmD(generic_params<double>()).inertia(poses()[0])(0, 1), 0.0);
}

// M depends neither on q1 nor on q3, and on q4 through ρ² only, affinely: with ρ_a, ρ_b at the
// ends of the insertion range, M(q2, q4) = (1 − t) M(q2, a) + t M(q2, b), t = (ρ² − ρ_a²)/(ρ_b² − ρ_a²).
TEST(RcmArmInertia, DependsOnPitchAndOnTheInsertionSquared) {
  for (const ArmD& arm : {ArmD(), ArmD(generic_params<double>())}) {
    const ParamsD& p = arm.params();
    const double d4 = p.insertion_com_from_tip_m;
    const double a = p.joint_min(3), b = p.joint_max(3);
    for (int i = 0; i < 40; ++i) {
      const Vec4d q = workspace_point(p, i, 40);
      const Mat4d M = arm.inertia(q);
      EXPECT_LT(max_abs(M - arm.inertia(Vec4d(0.0, q(1), 0.0, q(3)))), 1e-16);
      const double ra = (a + d4) * (a + d4), rb = (b + d4) * (b + d4), r = (q(3) + d4) * (q(3) + d4);
      const double t = (r - ra) / (rb - ra);
      const Mat4d Mi = (1.0 - t) * arm.inertia(Vec4d(0.0, q(1), 0.0, a)) + t * arm.inertia(Vec4d(0.0, q(1), 0.0, b));
      EXPECT_LT(max_abs(M - Mi), 1e-16) << "q = " << q.transpose();
    }
  }
}

// The insertions where ρ² is smallest and largest: at the ends when ρ keeps its sign over the range
// (the reference arm: ρ ∈ [−0.18, 0]), at ρ = 0 inside it otherwise.
TEST(RcmArmInertia, InsertionExtremesOfRhoSquared) {
  ParamsD p;  // d4 = −0.20, q4 ∈ [0.02, 0.2]: ρ ∈ [−0.18, 0]
  auto x = ArmD(p).insertion_extremes();
  EXPECT_DOUBLE_EQ(x.q4_min_rho2, 0.2);
  EXPECT_DOUBLE_EQ(x.q4_max_rho2, 0.02);
  p.joint_max(3) = 0.3;  // ρ ∈ [−0.18, 0.1]: ρ² = 0 at q4 = 0.2, largest at q4 = 0.02
  x = ArmD(p).insertion_extremes();
  EXPECT_DOUBLE_EQ(x.q4_min_rho2, 0.2);
  EXPECT_DOUBLE_EQ(x.q4_max_rho2, 0.02);
  p.joint_max(3) = 0.5;  // ρ ∈ [−0.18, 0.3]: largest at q4 = 0.5
  x = ArmD(p).insertion_extremes();
  EXPECT_DOUBLE_EQ(x.q4_min_rho2, 0.2);
  EXPECT_DOUBLE_EQ(x.q4_max_rho2, 0.5);
  p.insertion_com_from_tip_m = 0.05;  // ρ ∈ [0.07, 0.55]
  x = ArmD(p).insertion_extremes();
  EXPECT_DOUBLE_EQ(x.q4_min_rho2, 0.02);
  EXPECT_DOUBLE_EQ(x.q4_max_rho2, 0.5);
}

// The curvature bounds hold (second differences over the workspace never exceed them), and are
// not vacuous: M11's is reached within a factor 2 for the generic arm, and M13's (I∥ cos φ) within
// the cosine's range. The reference arm's M11 bound by hand: A_s − A_c at ρ² = 0.0324 is
// (1.2·0.06² + 0.010 + 0.5·0.12² + 0.35·0.0324) − (1.2·0.03² + 0.006 + 0.0005 − 0.006) = 0.03286 −
// 0.00158 = 0.03128, A_sc = −2·1.2·0.03·(−0.06) = 0.00432: 2√(0.03128² + 0.00432²) = 0.063154.
TEST(RcmArmInertia, CurvatureBoundsHold) {
  const ArmD ref;
  const auto kr = ref.inertia_curvature();
  EXPECT_NEAR(kr.pitch(0, 0), 2.0 * std::sqrt(0.03128 * 0.03128 + 0.00432 * 0.00432), 1e-6);
  EXPECT_DOUBLE_EQ(kr.pitch(0, 1), 0.0);
  EXPECT_NEAR(kr.pitch(0, 2), 0.0005, 1e-15);
  EXPECT_NEAR(kr.insertion(0, 0), 0.7, 1e-15);
  EXPECT_NEAR(kr.insertion(1, 1), 0.7, 1e-15);
  for (const ArmD& arm : {ArmD(), ArmD(generic_params<double>())}) {
    const auto k = arm.inertia_curvature();
    const double h = 1e-3;
    Mat4d seen_pitch = Mat4d::Zero(), seen_insertion = Mat4d::Zero();
    for (int i = 0; i < 200; ++i) {
      const Vec4d q = workspace_point(arm.params(), i, 200);
      const Vec4d e2(0.0, h, 0.0, 0.0), e4(0.0, 0.0, 0.0, h);
      const Mat4d d2 = (arm.inertia(q + e2) - 2.0 * arm.inertia(q) + arm.inertia(q - e2)) / (h * h);
      const Mat4d d4 = (arm.inertia(q + e4) - 2.0 * arm.inertia(q) + arm.inertia(q - e4)) / (h * h);
      seen_pitch = seen_pitch.cwiseMax(d2.cwiseAbs());
      seen_insertion = seen_insertion.cwiseMax(d4.cwiseAbs());
    }
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        EXPECT_LE(seen_pitch(r, c), k.pitch(r, c) + 1e-6) << r << c;
        EXPECT_LE(seen_insertion(r, c), k.insertion(r, c) + 1e-6) << r << c;
      }
    EXPECT_GT(seen_pitch(0, 0), 0.5 * k.pitch(0, 0));
    EXPECT_GT(seen_insertion(1, 1), 0.99 * k.insertion(1, 1));
  }
}

// What the gate uses: on the board's grid (q2 at 9 points, q4 at the two extremes of ρ²), M at any
// q of the workspace is the convex combination of its cell's four corners plus an error within
// h²/8 · curvature entrywise (h the q2 step).
TEST(RcmArmInertia, BetweenGridConfigurationsWithinTheInterpolationBound) {
  for (const ArmD& arm : {ArmD(), ArmD(generic_params<double>())}) {
    const ParamsD& p = arm.params();
    const auto k = arm.inertia_curvature();
    const auto x = arm.insertion_extremes();
    constexpr int kPitch = 9;
    const double lo = p.joint_min(1), hi = p.joint_max(1), h = (hi - lo) / (kPitch - 1);
    const Mat4d bound = (h * h / 8.0) * k.pitch;
    const double d4 = p.insertion_com_from_tip_m;
    const double ra = (x.q4_min_rho2 + d4) * (x.q4_min_rho2 + d4), rb = (x.q4_max_rho2 + d4) * (x.q4_max_rho2 + d4);
    double used = 0.0;  // largest share of the bound met
    for (int i = 0; i < 400; ++i) {
      const Vec4d q = workspace_point(p, i, 400);
      const int cell = std::min(kPitch - 2, static_cast<int>((q(1) - lo) / h));
      const double s = (q(1) - (lo + cell * h)) / h;
      const double r = (q(3) + d4) * (q(3) + d4), t = (r - ra) / (rb - ra);
      ASSERT_GE(t, -1e-12);
      ASSERT_LE(t, 1.0 + 1e-12);
      auto at = [&](int c, double q4) { return arm.inertia(Vec4d(0.0, lo + c * h, 0.0, q4)); };
      const Mat4d Mi = (1.0 - t) * ((1.0 - s) * at(cell, x.q4_min_rho2) + s * at(cell + 1, x.q4_min_rho2)) +
                       t * ((1.0 - s) * at(cell, x.q4_max_rho2) + s * at(cell + 1, x.q4_max_rho2));
      const Mat4d err = (arm.inertia(q) - Mi).cwiseAbs();
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) {
          EXPECT_LE(err(a, b), bound(a, b) + 1e-15) << "q = " << q.transpose() << " entry " << a << b;
          if (bound(a, b) > 0.0) used = std::fmax(used, err(a, b) / bound(a, b));
        }
    }
    EXPECT_GT(used, 0.3);  // the bound is not loose by orders of magnitude
  }
}

// The joint ranges: the defaults are valid; NaN, an empty range, an insertion down to the fulcrum
// or a pitch range reaching the yaw/roll singularity (q2 + θ0 ∈ {0, π}) are refused, by name and
// joint, also through params_error (which the law's validate calls); cast_params carries them.
TEST(RcmArmParams, JointRangesAreValidated) {
  using comanip::arm::joint_range_error;
  using comanip::arm::params_error;
  ParamsD p;
  EXPECT_FALSE(joint_range_error(p));
  EXPECT_EQ(params_error(p), nullptr);
  auto refused = [](const ParamsD& x, const char* what, int joint) {
    const auto e = joint_range_error(x);
    return e && std::strcmp(e.what, what) == 0 && e.joint == joint && params_error(x) != nullptr &&
           std::strcmp(params_error(x), what) == 0;
  };
  ParamsD b = p;
  b.joint_min(0) = std::nan("");
  EXPECT_TRUE(refused(b, "arm.joint_min", 0));
  b = p;
  b.joint_max(2) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(refused(b, "arm.joint_max", 2));
  b = p;
  b.joint_min(1) = b.joint_max(1);
  EXPECT_TRUE(refused(b, "arm.joint_range", 1));
  b = p;
  b.joint_min(3) = 0.0;
  EXPECT_TRUE(refused(b, "arm.joint_min", 3));
  b.joint_min(3) = -0.01;
  EXPECT_TRUE(refused(b, "arm.joint_min", 3));
  b = p;
  b.joint_min(1) = -p.pitch_tilt_rad;  // q2 + θ0 = 0: instrument axis along the yaw axis
  EXPECT_TRUE(refused(b, "arm.joint_min", 1));
  b.joint_min(1) = -p.pitch_tilt_rad + 1e-3;
  EXPECT_FALSE(joint_range_error(b));
  b = p;
  b.joint_max(1) = 3.14159265358979323846 - p.pitch_tilt_rad;
  EXPECT_TRUE(refused(b, "arm.joint_max", 1));
  const auto f = comanip::arm::cast_params<float>(p);
  EXPECT_FLOAT_EQ(f.joint_min(1), -0.3f);
  EXPECT_FLOAT_EQ(f.joint_max(3), 0.2f);
  EXPECT_FLOAT_EQ(f.joint_max(2), static_cast<float>(3.14159265358979323846));
}
