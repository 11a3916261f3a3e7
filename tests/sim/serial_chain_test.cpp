// The plant's rigid-body dynamics (sim_host/plant/serial_chain.hpp) against physics: energy is
// conserved without friction or input, M(q) is the Hessian of the kinetic energy, and — two
// independent implementations of the same arm — it agrees with the controller's closed-form model.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>

#include "firmware/arm/rcm_arm.hpp"
#include "sim_host/plant/rcm_arm_chain.hpp"

using comanip::sim::RcmChain;
using Vec4 = Eigen::Vector4d;

namespace {
comanip::arm::RcmArmParams<double> params() { return comanip::arm::RcmArmParams<double>{}; }
const Vec4 kPoses[] = {Vec4(0.1, 0.2, 0.05, 0.08), Vec4(-0.4, 0.8, 2.0, 0.15), Vec4(0.5, -0.25, -1.0, 0.03)};
}  // namespace

// The chain's frames place the tip where the controller's forward kinematics does.
TEST(SerialChain, KinematicsMatchTheControllersModel) {
  const RcmChain chain = comanip::sim::rcm_chain(params());
  const comanip::arm::RcmArm4<double> model(params());
  for (const Vec4& q : kPoses) {
    const auto f = chain.frames(q);
    const auto k = model.kinematics(q);
    EXPECT_LT((f.origin[3] - k.tip_m).norm(), 1e-12);
    EXPECT_LT((f.R[3] - k.R_instrument).norm(), 1e-12);
    EXPECT_LT((chain.point_jacobian(f, 3, f.origin[3]) - k.jacobian).norm(), 1e-12);
  }
}

// Recursive Newton–Euler (the plant) against the closed form (the controller): with the same
// parameters, M(q), Ĉ(q, q̇)q̇ and Ĝ_g(q) agree to rounding.
TEST(SerialChain, DynamicsMatchTheControllersModel) {
  const RcmChain chain = comanip::sim::rcm_chain(params());
  const comanip::arm::RcmArm4<double> model(params());
  const Vec4 qd(0.7, -0.4, 1.3, 0.05);
  for (const Vec4& q : kPoses) {
    const auto f = chain.frames(q);
    const auto k = model.kinematics(q);
    EXPECT_LT((chain.inertia(f) - model.inertia(q)).norm(), 1e-12);
    const Vec4 h = chain.inverse_dynamics(f, qd, Vec4::Zero(), true);
    EXPECT_LT((h - model.gravity_torque(k) - model.coriolis_torque(k, qd)).norm(), 1e-12);
  }
}

// Inverse dynamics is linear in q̈ with slope M(q).
TEST(SerialChain, InverseDynamicsSlopeIsTheInertia) {
  const RcmChain chain = comanip::sim::rcm_chain(params());
  const auto f = chain.frames(kPoses[1]);
  const Vec4 qd(0.3, 0.2, -0.5, 0.02);
  const Vec4 h = chain.inverse_dynamics(f, qd, Vec4::Zero(), true);
  for (int j = 0; j < 4; ++j) {
    const Vec4 e = Vec4::Unit(j);
    EXPECT_LT((chain.inverse_dynamics(f, qd, e, true) - h - chain.inertia(f).col(j)).norm(), 1e-12);
  }
}

// Energy: integrated with no input and no friction, T + U stays constant. RK4 at 0.1 ms over 5 s
// from a fast start (the integrator's error is O(dt⁴): 1e-9 of the energy).
TEST(SerialChain, FreeMotionConservesEnergy) {
  const RcmChain chain = comanip::sim::rcm_chain(params());
  Vec4 q(0.1, 0.2, 0.0, 0.1), qd(1.0, -0.8, 3.0, 0.2);
  auto energy = [&](const Vec4& qq, const Vec4& vv) {
    const auto f = chain.frames(qq);
    return chain.kinetic_energy(f, vv) + chain.potential_energy(f);
  };
  auto accel = [&](const Vec4& qq, const Vec4& vv) { return chain.forward_dynamics(chain.frames(qq), vv, Vec4::Zero()); };
  const double E0 = energy(q, qd);
  const double dt = 1e-4;
  double worst = 0.0;
  for (int k = 0; k < 50000; ++k) {
    const Vec4 k1v = accel(q, qd), k1q = qd;
    const Vec4 k2v = accel(q + 0.5 * dt * k1q, qd + 0.5 * dt * k1v), k2q = qd + 0.5 * dt * k1v;
    const Vec4 k3v = accel(q + 0.5 * dt * k2q, qd + 0.5 * dt * k2v), k3q = qd + 0.5 * dt * k2v;
    const Vec4 k4v = accel(q + dt * k3q, qd + dt * k3v), k4q = qd + dt * k3v;
    q += dt / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
    qd += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    worst = std::fmax(worst, std::fabs(energy(q, qd) - E0));
  }
  EXPECT_GT(E0, 0.1);
  EXPECT_LT(worst, 1e-8 * E0 + 1e-10);
}

// M(q) is the Hessian of T = ½ q̇ᵀ M q̇ in q̇ — and T computed body by body from finite differences
// of the body frames equals ½ q̇ᵀ M q̇ (the bodies' own velocities, not the Jacobians).
TEST(SerialChain, KineticEnergyFromBodyMotion) {
  const RcmChain chain = comanip::sim::rcm_chain(params());
  const Vec4 q = kPoses[0], qd(0.4, -0.3, 0.9, 0.03);
  const double h = 1e-6;
  const auto fp = chain.frames(q + h * qd), fm = chain.frames(q - h * qd), f = chain.frames(q);
  double T = 0.0;
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& b = chain.bodies()[k];
    const Eigen::Vector3d v = ((fp.origin[k] + fp.R[k] * b.com_m) - (fm.origin[k] + fm.R[k] * b.com_m)) / (2 * h);
    const Eigen::Matrix3d W = (fp.R[k] - fm.R[k]) / (2 * h) * f.R[k].transpose();
    const Eigen::Vector3d w(W(2, 1), W(0, 2), W(1, 0));
    T += 0.5 * b.mass_kg * v.squaredNorm() + 0.5 * w.dot(f.R[k] * b.inertia_kgm2 * f.R[k].transpose() * w);
  }
  EXPECT_NEAR(T, chain.kinetic_energy(f, qd), 1e-9);
}

// A chain with none of the RCM arm's special structure, to check the generic code paths: axes
// off the coordinate axes, joint offsets, fixed rotations, a prismatic joint in the middle, full
// (non-diagonal) body inertias, a massless body.
namespace {
using Chain5 = comanip::sim::SerialChain<5>;
using Vec5 = Chain5::Vector;
Chain5 generic_chain() {
  using comanip::sim::ChainBody;
  using comanip::sim::ChainJoint;
  using comanip::sim::JointType;
  using Eigen::Matrix3d;
  using Eigen::Vector3d;
  const auto rot = [](double a, const Vector3d& axis) { return Eigen::AngleAxisd(a, axis.normalized()).toRotationMatrix(); };
  std::array<ChainJoint, 5> j{};
  j[0] = {JointType::kRevolute, Matrix3d::Identity(), Vector3d(0.0, 0.0, 0.1), Vector3d(1.0, 2.0, 3.0).normalized()};
  j[1] = {JointType::kRevolute, rot(0.4, Vector3d(1, 0, 1)), Vector3d(0.2, 0.0, 0.0), Vector3d::UnitY()};
  j[2] = {JointType::kPrismatic, Matrix3d::Identity(), Vector3d(0.0, 0.05, 0.0), Vector3d(0.0, 0.6, 0.8)};
  j[3] = {JointType::kRevolute, rot(-0.7, Vector3d(0, 1, 0)), Vector3d(0.0, 0.0, 0.15), Vector3d::UnitX()};
  j[4] = {JointType::kRevolute, Matrix3d::Identity(), Vector3d(0.03, 0.02, 0.01), Vector3d::UnitZ()};
  std::array<ChainBody, 5> b{};
  const auto inertia = [](double a, double c, double d, double xy, double xz, double yz) {
    Matrix3d I;
    I << a, xy, xz, xy, c, yz, xz, yz, d;
    return I;
  };
  b[0] = {0.0, Vector3d::Zero(), inertia(0.01, 0.02, 0.015, 0.0, 0.0, 0.0)};
  b[1] = {1.2, Vector3d(0.05, -0.02, 0.1), inertia(0.02, 0.03, 0.01, 0.002, -0.001, 0.0015)};
  b[2] = {0.7, Vector3d(0.0, 0.01, -0.04), inertia(0.004, 0.005, 0.002, -0.0005, 0.0003, 0.0001)};
  b[3] = {0.4, Vector3d(0.02, 0.0, 0.03), inertia(0.001, 0.0015, 0.0008, 0.0001, 0.0, -0.0002)};
  b[4] = {0.25, Vector3d(-0.01, 0.015, 0.05), inertia(0.0006, 0.0004, 0.0005, 0.0, 0.00005, 0.0)};
  return Chain5(j, b, Eigen::Vector3d(0.3, -0.5, -9.81));
}
const Vec5 kGenericPoses[] = {(Vec5() << 0.1, 0.2, 0.05, -0.3, 0.4).finished(),
                              (Vec5() << -1.2, 0.9, 0.12, 2.1, -2.5).finished(),
                              (Vec5() << 2.8, -0.6, -0.04, 0.0, 1.0).finished()};
}  // namespace

// The body frames the chain computes (the coordinate-axis rotations mixed column by column)
// against the product of the joint transforms written out with Eigen's angle-axis rotations.
TEST(SerialChain, FramesAreTheProductOfTheJointTransforms) {
  const Chain5 chain = generic_chain();
  for (const Vec5& q : kGenericPoses) {
    const auto f = chain.frames(q);
    // The joints of generic_chain(), composed by hand.
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d o = Eigen::Vector3d::Zero();
    const auto rot = [](double a, const Eigen::Vector3d& axis) { return Eigen::AngleAxisd(a, axis.normalized()).toRotationMatrix(); };
    o += R * Eigen::Vector3d(0.0, 0.0, 0.1);
    R = R * rot(q(0), Eigen::Vector3d(1.0, 2.0, 3.0));
    EXPECT_LT((f.R[0] - R).norm(), 1e-14);
    o += R * Eigen::Vector3d(0.2, 0.0, 0.0);
    R = R * rot(0.4, Eigen::Vector3d(1, 0, 1)) * rot(q(1), Eigen::Vector3d::UnitY());
    EXPECT_LT((f.R[1] - R).norm(), 1e-14);
    EXPECT_LT((f.origin[1] - o).norm(), 1e-14);
    o += R * Eigen::Vector3d(0.0, 0.05, 0.0) + q(2) * (R * Eigen::Vector3d(0.0, 0.6, 0.8));
    EXPECT_LT((f.R[2] - R).norm(), 1e-14);
    EXPECT_LT((f.origin[2] - o).norm(), 1e-14);
    o += R * Eigen::Vector3d(0.0, 0.0, 0.15);
    R = R * rot(-0.7, Eigen::Vector3d(0, 1, 0)) * rot(q(3), Eigen::Vector3d::UnitX());
    EXPECT_LT((f.R[3] - R).norm(), 1e-14);
    EXPECT_LT((f.axis[3] - R.col(0)).norm(), 1e-14);
    o += R * Eigen::Vector3d(0.03, 0.02, 0.01);
    R = R * rot(q(4), Eigen::Vector3d::UnitZ());
    EXPECT_LT((f.R[4] - R).norm(), 1e-14);
    EXPECT_LT((f.origin[4] - o).norm(), 1e-14);
    for (std::size_t k = 0; k < 5; ++k) {
      const auto& b = chain.bodies()[k];
      EXPECT_LT((f.inertia_world[k] - f.R[k] * b.inertia_kgm2 * f.R[k].transpose()).norm(), 1e-15);
      EXPECT_LT((f.com_offset[k] - f.R[k] * b.com_m).norm(), 1e-15);
    }
  }
}

// The composite-rigid-body inertia against its definition, Σ_k m_k J_vᵀJ_v + J_ωᵀ I_k J_ω with the
// Jacobians at each body's COM, on the RCM arm and on the generic chain.
TEST(SerialChain, CompositeRigidBodyInertiaEqualsTheJacobianSum) {
  const RcmChain rcm = comanip::sim::rcm_chain(params());
  for (const Vec4& q : kPoses) {
    const auto f = rcm.frames(q);
    const Eigen::Matrix4d M = rcm.inertia(f), ref = rcm.inertia_from_jacobians(f);
    EXPECT_LT((M - ref).norm(), 1e-14 * ref.norm()) << M << "\n\n" << ref;
  }
  const Chain5 chain = generic_chain();
  for (const Vec5& q : kGenericPoses) {
    const auto f = chain.frames(q);
    const Chain5::Matrix M = chain.inertia(f), ref = chain.inertia_from_jacobians(f);
    EXPECT_LT((M - ref).norm(), 1e-14 * ref.norm()) << M << "\n\n" << ref;
    EXPECT_TRUE(M == M.transpose());  // filled symmetrically
  }
}

// On the generic chain too: the inverse dynamics' slope in q̈ is the inertia, and the kinetic
// energy from finite differences of the body frames is ½ q̇ᵀ M q̇.
TEST(SerialChain, GenericChainDynamicsAgainstFiniteDifferences) {
  const Chain5 chain = generic_chain();
  const Vec5 qd = (Vec5() << 0.4, -0.3, 0.05, 0.9, -1.1).finished();
  for (const Vec5& q : kGenericPoses) {
    const auto f = chain.frames(q);
    const Vec5 h = chain.inverse_dynamics(f, qd, Vec5::Zero(), true);
    for (int j = 0; j < 5; ++j)
      EXPECT_LT((chain.inverse_dynamics(f, qd, Vec5::Unit(j), true) - h - chain.inertia(f).col(j)).norm(), 1e-12);
    const double step = 1e-6;
    const auto fp = chain.frames(q + step * qd), fm = chain.frames(q - step * qd);
    double T = 0.0;
    for (std::size_t k = 0; k < 5; ++k) {
      const auto& b = chain.bodies()[k];
      const Eigen::Vector3d v = ((fp.origin[k] + fp.R[k] * b.com_m) - (fm.origin[k] + fm.R[k] * b.com_m)) / (2 * step);
      const Eigen::Matrix3d W = (fp.R[k] - fm.R[k]) / (2 * step) * f.R[k].transpose();
      const Eigen::Vector3d w(W(2, 1), W(0, 2), W(1, 0));
      T += 0.5 * b.mass_kg * v.squaredNorm() + 0.5 * w.dot(f.R[k] * b.inertia_kgm2 * f.R[k].transpose() * w);
    }
    EXPECT_NEAR(T, chain.kinetic_energy(f, qd), 1e-9 * T);
  }
}

// The written-out LDLᵀ solve against Eigen's Cholesky, on the inertia of each pose.
TEST(SerialChain, SolveSpdMatchesCholesky) {
  const Chain5 chain = generic_chain();
  const Vec5 b = (Vec5() << 1.0, -2.0, 0.5, 3.0, -0.25).finished();
  for (const Vec5& q : kGenericPoses) {
    const Chain5::Matrix M = chain.inertia(chain.frames(q));
    const Vec5 x = Chain5::solve_spd(M, b);
    const Vec5 ref = M.llt().solve(b);
    EXPECT_LT((x - ref).norm(), 1e-12 * ref.norm());
    EXPECT_LT((M * x - b).norm(), 1e-12 * b.norm());
  }
}
