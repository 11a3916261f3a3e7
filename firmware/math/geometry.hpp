#pragma once
// Geometry shared by the arm model and the sensor pipelines.
//
// Ordering, fixed for the whole product (docs/control-law.md "Conventions"): a wrench is w = [f; m] (force in N, then
// moment in N·m about the point it is given at) and it pairs with the twist X = [v; ω] (linear
// velocity of that point in m/s, then angular velocity in rad/s), so the power is wᵀX = f·v + m·ω.
// J(q) maps q̇ to X at O1 in this order: J = [J_v; J_ω].
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()
#include <cmath>

namespace comanip::math {

template <class S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S>
using Mat3 = Eigen::Matrix<S, 3, 3>;
template <class S>
using Vec6 = Eigen::Matrix<S, 6, 1>;
template <class S>
using Mat6 = Eigen::Matrix<S, 6, 6>;

// [v]× such that [v]× u = v × u.
template <class S>
Mat3<S> skew(const Vec3<S>& v) {
  Mat3<S> m;
  m << S(0), -v.z(), v.y(), v.z(), S(0), -v.x(), -v.y(), v.x(), S(0);
  return m;
}

template <class S>
Mat3<S> rot_x(S angle_rad) {
  using std::cos;
  using std::sin;
  const S c = cos(angle_rad), s = sin(angle_rad);
  Mat3<S> m;
  m << S(1), S(0), S(0), S(0), c, -s, S(0), s, c;
  return m;
}

template <class S>
Mat3<S> rot_z(S angle_rad) {
  using std::cos;
  using std::sin;
  const S c = cos(angle_rad), s = sin(angle_rad);
  Mat3<S> m;
  m << c, -s, S(0), s, c, S(0), S(0), S(0), S(1);
  return m;
}

// A wrench given in a frame whose orientation in F_r is R, re-expressed in F_r (same point).
template <class S>
Vec6<S> rotate_wrench(const Mat3<S>& R, const Vec6<S>& w) {
  Vec6<S> out;
  out.template head<3>() = R * w.template head<3>();
  out.template tail<3>() = R * w.template tail<3>();
  return out;
}

}  // namespace comanip::math
