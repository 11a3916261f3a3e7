// The plant's rigid-body dynamics (sim_host/plant/serial_chain.hpp) against physics: energy is
// conserved without friction or input, M(q) is the Hessian of the kinetic energy, and — two
// independent implementations of the same arm — it agrees with the controller's closed-form model.
#include <gtest/gtest.h>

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
