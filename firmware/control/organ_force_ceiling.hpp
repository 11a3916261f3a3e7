#pragma once
// The organ-force ceiling (docs/control-law.md "Organ-force ceiling"): τ_d is limited so that the force it commands on the
// organ never exceeds a set bound. At equilibrium τ_e = τ_d with τ_e = Jᵀ w_e, so the commanded tip
// force is the f that best explains τ_d through the translational Jacobian:
//   f_d = argmin |J_vᵀ f − τ_d| = (J_v J_vᵀ)⁻¹ J_v τ_d.
// If |f_d| exceeds the bound, τ_d is scaled as a whole (its direction is kept). Where J_v J_vᵀ is
// singular the commanded force cannot be known, and τ_d is set to zero: the robot stops pushing.
#include <Eigen/Core>
#include <Eigen/LU>

namespace comanip::control {

struct CeilingResult {
  float scale;          // multiply τ_d by this (1: not active)
  float tip_force_N;    // |f_d| before scaling
  bool singular;
};

template <int n>
CeilingResult organ_force_ceiling(const Eigen::Matrix<float, 3, n>& Jv,
                                  const Eigen::Matrix<float, n, 1>& tau_d, float limit_N) {
  const Eigen::Matrix3f A = Jv * Jv.transpose();
  Eigen::Matrix3f A_inv;
  bool invertible = false;
  A.computeInverseWithCheck(A_inv, invertible, 1e-12f);
  if (!invertible) return {0.0f, 0.0f, true};
  const Eigen::Vector3f f = A_inv * (Jv * tau_d);
  const float norm = f.norm();
  if (!(norm == norm)) return {0.0f, 0.0f, true};
  return {norm > limit_N ? limit_N / norm : 1.0f, norm, false};
}

}  // namespace comanip::control
