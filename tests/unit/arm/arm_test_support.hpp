#pragma once
// Helpers shared by the arm tests: test poses, a parameter set with no zero or symmetric figure
// (so that a term dropped by the model cannot hide behind a default), and finite differences.
// Plain functions only (the same sources run under a minimal runner on the target).
#include <Eigen/Core>
#include <array>
#include <cstddef>

#include "firmware/arm/rcm_arm.hpp"
#include "firmware/math/geometry.hpp"

namespace arm_test {

using ArmD = comanip::arm::RcmArm4<double>;
using ArmF = comanip::arm::RcmArm4<float>;
using Vec3d = Eigen::Vector3d;
using Mat3d = Eigen::Matrix3d;
using Vec4d = Eigen::Vector4d;
using Mat4d = Eigen::Matrix4d;

// Poses inside the joint ranges q2 ∈ [−0.35, 0.9], q4 ∈ [0.03, 0.2], with q1 and q3 of both signs.
inline constexpr std::size_t kPoseCount = 6;
inline std::array<Vec4d, kPoseCount> poses() {
  return {Vec4d(0.3, 0.5, 0.7, 0.10), Vec4d(-1.2, -0.30, -2.0, 0.05), Vec4d(2.5, 0.85, 1.3, 0.19),
          Vec4d(0.0, 0.0, 0.0, 0.12), Vec4d(-0.4, 0.2, 3.0, 0.03),    Vec4d(1.0, -0.35, -0.6, 0.2)};
}

// Joint velocities of mixed sizes and signs (rad/s, rad/s, rad/s, m/s).
// The last two isolate the gyroscopic pitch–roll coupling and the yaw centrifugal terms.
inline constexpr std::size_t kVelocityCount = 4;
inline std::array<Vec4d, kVelocityCount> velocities() {
  return {Vec4d(0.4, -0.9, 1.7, 0.05), Vec4d(-1.1, 0.3, -0.5, -0.08), Vec4d(0.0, 1.2, -2.0, 0.1),
          Vec4d(0.9, 0.0, 0.0, 0.0)};
}

// Every COM off every axis, distinct principal inertias, a tilted gravity (table tilt) and
// sensors turned in the holder.
template <class S>
comanip::arm::RcmArmParams<S> generic_params() {
  using comanip::math::rot_x;
  using comanip::math::rot_z;
  comanip::arm::RcmArmParams<S> p;
  p.pitch_tilt_rad = S(0.45);
  p.handle_to_tip_m = S(0.22);
  p.sensor1_in_instrument = rot_x(S(0.2)) * rot_z(S(0.7));
  p.sensor2_in_instrument = rot_z(S(-1.1)) * rot_x(S(0.35));
  p.gravity_mps2 = comanip::math::Vec3<S>(S(0.8), S(-0.5), S(-9.76));
  p.yaw_inertia_kgm2 = S(0.025);
  p.pitch_mass_kg = S(1.1);
  p.pitch_com_m = comanip::math::Vec3<S>(S(0.015), S(0.035), S(-0.055));
  p.pitch_inertia_kgm2 = comanip::math::Vec3<S>(S(0.013), S(0.009), S(0.005));
  p.roll_mass_kg = S(0.45);
  p.roll_com_on_axis_m = S(-0.11);
  p.roll_inertia_perp_kgm2 = S(0.0021);
  p.roll_inertia_axial_kgm2 = S(0.00045);
  p.insertion_mass_kg = S(0.33);
  p.insertion_com_from_tip_m = S(-0.19);
  p.insertion_inertia_perp_kgm2 = S(0.0042);
  p.insertion_inertia_axial_kgm2 = S(0.00012);
  return p;
}

// The axial vector of the skew-symmetric part of A: for A = Ṙ Rᵀ, the angular velocity.
inline Vec3d vee(const Mat3d& A) {
  return Vec3d(0.5 * (A(2, 1) - A(1, 2)), 0.5 * (A(0, 2) - A(2, 0)), 0.5 * (A(1, 0) - A(0, 1)));
}

// Central difference of a matrix- or vector-valued f(q) along dir: ≈ d/dt f(q + t dir) at t = 0.
template <class F>
auto central_difference(const F& f, const Vec4d& q, const Vec4d& dir, double h) {
  using R = decltype(f(q));
  const R plus = f(q + h * dir);
  const R minus = f(q - h * dir);
  const R d = (plus - minus) / (2.0 * h);
  return d;
}

// Angular velocity of a body whose orientation is R(q), moving along q̇ = dir: vee(Ṙ Rᵀ).
template <class F>
Vec3d angular_velocity_fd(const F& rotation, const Vec4d& q, const Vec4d& dir, double h) {
  const Mat3d Rdot = central_difference(rotation, q, dir, h);
  return vee(Rdot * rotation(q).transpose());
}

inline Vec4d unit_joint(int i) {
  Vec4d e = Vec4d::Zero();
  e(i) = 1.0;
  return e;
}

// Largest absolute entry of a matrix or vector.
template <class M>
double max_abs(const M& m) {
  return m.cwiseAbs().maxCoeff();
}

}  // namespace arm_test
