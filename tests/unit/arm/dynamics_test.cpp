// RcmArm4 rigid-body model against energy: Ĝ_g is the gradient of the potential energy, M(q) gives
// the kinetic energy of the bodies computed from their own motion, and Ĉq̇ is the Christoffel form
// of M. Every reference is built from finite differences of body_centres / the body rotations /
// inertia(q), never from the model's closed forms.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <cmath>

#include "tests/unit/arm/arm_test_support.hpp"

using namespace arm_test;

namespace {

using ParamsD = comanip::arm::RcmArmParams<double>;

// U(q) = −Σ m_b gᵀ p_b over the bodies with a COM off the yaw axis (body 1's is on it, so its
// height never changes).
double potential_energy(const ArmD& arm, const Vec4d& q) {
  const ParamsD& p = arm.params();
  const auto c = arm.body_centres(q);
  const Vec3d& g = p.gravity_mps2;
  return -(p.pitch_mass_kg * g.dot(c.pitch) + p.roll_mass_kg * g.dot(c.roll) +
           p.insertion_mass_kg * g.dot(c.insertion));
}

// Kinetic energy from each body's own motion: v_b by finite differences of its COM along q̇, ω_b by
// finite differences of its rotation (yaw link: ω = q̇1 z; cradle: R_pitch; roll carriage and
// instrument: R_ins), inertia expressed in F_r as R diag(I) Rᵀ.
double kinetic_energy(const ArmD& arm, const Vec4d& q, const Vec4d& qd) {
  const ParamsD& p = arm.params();
  constexpr double h = 1e-6;
  const auto pitch_c = [&arm](const Vec4d& x) -> Vec3d { return arm.body_centres(x).pitch; };
  const auto roll_c = [&arm](const Vec4d& x) -> Vec3d { return arm.body_centres(x).roll; };
  const auto ins_c = [&arm](const Vec4d& x) -> Vec3d { return arm.body_centres(x).insertion; };
  const auto R2 = [&arm](const Vec4d& x) -> Mat3d { return arm.kinematics(x).R_pitch; };
  const auto Rins = [&arm](const Vec4d& x) -> Mat3d { return arm.kinematics(x).R_instrument; };

  // Body 1: pure rotation about z.
  double T = 0.5 * p.yaw_inertia_kgm2 * qd(0) * qd(0);
  // Body 2: principal inertias in the cradle frame.
  {
    const Vec3d v = central_difference(pitch_c, q, qd, h);
    const Vec3d w = angular_velocity_fd(R2, q, qd, h);
    const Mat3d R = R2(q);
    const Mat3d I = R * p.pitch_inertia_kgm2.asDiagonal() * R.transpose();
    T += 0.5 * p.pitch_mass_kg * v.squaredNorm() + 0.5 * w.dot(I * w);
  }
  // Bodies 3 and 4: axisymmetric about the instrument's z axis.
  const Vec3d w_ins = angular_velocity_fd(Rins, q, qd, h);
  const Mat3d R = Rins(q);
  {
    const Vec3d v = central_difference(roll_c, q, qd, h);
    const Mat3d I =
        R *
        Vec3d(p.roll_inertia_perp_kgm2, p.roll_inertia_perp_kgm2, p.roll_inertia_axial_kgm2)
            .asDiagonal() *
        R.transpose();
    T += 0.5 * p.roll_mass_kg * v.squaredNorm() + 0.5 * w_ins.dot(I * w_ins);
  }
  {
    const Vec3d v = central_difference(ins_c, q, qd, h);
    const Mat3d I = R *
                    Vec3d(p.insertion_inertia_perp_kgm2, p.insertion_inertia_perp_kgm2,
                          p.insertion_inertia_axial_kgm2)
                        .asDiagonal() *
                    R.transpose();
    T += 0.5 * p.insertion_mass_kg * v.squaredNorm() + 0.5 * w_ins.dot(I * w_ins);
  }
  return T;
}

// ∂M/∂q_k by central differences.
std::array<Mat4d, 4> inertia_gradient(const ArmD& arm, const Vec4d& q) {
  constexpr double h = 1e-5;
  const auto M = [&arm](const Vec4d& x) -> Mat4d { return arm.inertia(x); };
  std::array<Mat4d, 4> dM;
  for (int k = 0; k < 4; ++k)
    dM[static_cast<std::size_t>(k)] = central_difference(M, q, unit_joint(k), h);
  return dM;
}

// c_k = Σ_ij Γ_kij q̇_i q̇_j, Γ_kij = ½(∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k).
Vec4d christoffel_coriolis(const ArmD& arm, const Vec4d& q, const Vec4d& qd) {
  const auto dM = inertia_gradient(arm, q);
  const auto d = [&dM](int n) -> const Mat4d& { return dM[static_cast<std::size_t>(n)]; };
  Vec4d c = Vec4d::Zero();
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        c(k) += 0.5 * (d(i)(k, j) + d(j)(k, i) - d(k)(i, j)) * qd(i) * qd(j);
  return c;
}

}  // namespace

// Ĝ_g(q) = ∂U/∂q with U = −Σ m_b gᵀ p_b, by central differences of U built from body_centres and
// the masses; default parameters and a generic set with a tilted gravity and an off-axis cradle
// COM.
TEST(RcmArmDynamics, GravityTorqueIsGradientOfPotentialEnergy) {
  for (const ArmD& arm : {ArmD(), ArmD(generic_params<double>())}) {
    for (std::size_t n = 0; n < kPoseCount; ++n) {
      const Vec4d q = poses()[n];
      const Vec4d G = arm.gravity_torque(arm.kinematics(q));
      const auto U = [&arm](const Vec4d& x) -> double { return potential_energy(arm, x); };
      for (int j = 0; j < 4; ++j) {
        const double dU = central_difference(U, q, unit_joint(j), 1e-6);
        EXPECT_NEAR(G(j), dU, 1e-7) << "joint " << j << " pose " << n;
      }
    }
  }
}

// M(q) is symmetric positive definite at every test pose.
TEST(RcmArmDynamics, InertiaIsSymmetricPositiveDefinite) {
  for (const ArmD& arm : {ArmD(), ArmD(generic_params<double>())}) {
    for (std::size_t n = 0; n < kPoseCount; ++n) {
      const Vec4d q = poses()[n];
      const Mat4d M = arm.inertia(q);
      EXPECT_LT(max_abs(M - M.transpose()), 1e-15) << "pose " << n;
      const Eigen::LLT<Mat4d> llt(M);
      EXPECT_EQ(llt.info(), Eigen::Success) << "pose " << n;
      EXPECT_GT(M.diagonal().minCoeff(), 0.0);
    }
  }
}

// ½ q̇ᵀ M q̇ equals the kinetic energy Σ ½ m_b |v_b|² + ½ ω_bᵀ I_b ω_b of the four bodies, each
// computed from its own motion by finite differences.
TEST(RcmArmDynamics, InertiaGivesKineticEnergy) {
  for (const ArmD& arm : {ArmD(), ArmD(generic_params<double>())}) {
    for (std::size_t n = 0; n < kPoseCount; ++n) {
      const Vec4d q = poses()[n];
      for (std::size_t iv = 0; iv < kVelocityCount; ++iv) {
        const Vec4d qd = velocities()[iv];
        const double T_model = 0.5 * qd.dot(arm.inertia(q) * qd);
        EXPECT_NEAR(T_model, kinetic_energy(arm, q, qd), 1e-9)
            << "pose " << n << " velocity " << iv;
      }
      // Each joint alone, so a wrong diagonal term cannot hide behind another.
      for (int j = 0; j < 4; ++j) {
        const Vec4d e = unit_joint(j);
        EXPECT_NEAR(0.5 * arm.inertia(q)(j, j), kinetic_energy(arm, q, e), 1e-9)
            << "joint " << j << " pose " << n;
      }
    }
  }
}

// Ĉ(q, q̇)q̇ equals the Christoffel form of M, Σ_ij Γ_kij q̇_i q̇_j, with ∂M from central
// differences of inertia(q).
TEST(RcmArmDynamics, CoriolisMatchesChristoffelFormOfInertia) {
  for (const ArmD& arm : {ArmD(), ArmD(generic_params<double>())}) {
    for (std::size_t n = 0; n < kPoseCount; ++n) {
      const Vec4d q = poses()[n];
      for (std::size_t iv = 0; iv < kVelocityCount; ++iv) {
        const Vec4d qd = velocities()[iv];
        const Vec4d c = arm.coriolis_torque(arm.kinematics(q), qd);
        const Vec4d c_ref = christoffel_coriolis(arm, q, qd);
        for (int k = 0; k < 4; ++k) {
          EXPECT_NEAR(c(k), c_ref(k), 1e-8)
              << "joint " << k << " pose " << n << " qd = " << qd.transpose();
        }
      }
    }
  }
}

// Ṁ − 2C is skew-symmetric, so the velocity-product torques do no net work beyond ½ q̇ᵀṀq̇:
// q̇ᵀ(Ṁ q̇ − 2 Ĉq̇) = 0, with Ṁ the finite difference of M along q̇.
TEST(RcmArmDynamics, CoriolisPowerBalance) {
  for (const ArmD& arm : {ArmD(), ArmD(generic_params<double>())}) {
    const auto M = [&arm](const Vec4d& x) -> Mat4d { return arm.inertia(x); };
    for (std::size_t n = 0; n < kPoseCount; ++n) {
      const Vec4d q = poses()[n];
      for (std::size_t iv = 0; iv < kVelocityCount; ++iv) {
        const Vec4d qd = velocities()[iv];
        const Mat4d Mdot = central_difference(M, q, qd, 1e-5);
        const Vec4d c = arm.coriolis_torque(arm.kinematics(q), qd);
        const double scale = std::fabs(qd.dot(Mdot * qd)) + 1e-3;
        EXPECT_NEAR(qd.dot(Mdot * qd - 2.0 * c), 0.0, 1e-8 * scale)
            << "pose " << n << " velocity " << iv;
      }
    }
  }
}

// Ĉ is quadratic in q̇: Ĉ(q, 0) = 0 and Ĉ(q, 2 q̇) = 4 Ĉ(q, q̇).
TEST(RcmArmDynamics, CoriolisIsQuadraticInVelocity) {
  const ArmD arm(generic_params<double>());
  for (std::size_t n = 0; n < kPoseCount; ++n) {
    const Vec4d q = poses()[n];
    const auto k = arm.kinematics(q);
    EXPECT_LT(max_abs(arm.coriolis_torque(k, Vec4d::Zero())), 1e-300);
    for (std::size_t iv = 0; iv < kVelocityCount; ++iv) {
      const Vec4d qd = velocities()[iv];
      const Vec4d c1 = arm.coriolis_torque(k, qd);
      const Vec4d c2 = arm.coriolis_torque(k, 2.0 * qd);
      EXPECT_LT(max_abs(c2 - 4.0 * c1), 1e-12);
    }
  }
}
