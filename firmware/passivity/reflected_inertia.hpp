#pragma once
// The inertia the joint sees of its drive: a rotor (and first gear stage) of inertia J_r behind a
// transmission of ratio N (motor rad per joint unit) adds N² J_r to the joint's diagonal of M(q)
// (kinetic energy ½ J_r (N q̇)²). For the reference motors, J_r = 1e-6 kg·m²: 0.01 kg·m² on the
// 1:100 revolute joints, 0.25 kg on the 500 rad/m insertion — a large part of what the law moves.
#include <array>
#include <cstddef>

#include <Eigen/Core>

#include "firmware/control/motor_model.hpp"

namespace comanip::passivity {

// N² J_r per joint (kg·m² for a revolute joint, kg for a prismatic one).
template <class S, std::size_t n>
Eigen::Matrix<S, static_cast<int>(n), 1> reflected_rotor_inertia(
    const std::array<control::MotorConfig, n>& motors) {
  Eigen::Matrix<S, static_cast<int>(n), 1> r;
  for (std::size_t j = 0; j < n; ++j) {
    const S N = static_cast<S>(motors[j].gear_ratio);
    r(static_cast<Eigen::Index>(j)) = N * N * static_cast<S>(motors[j].rotor_inertia_kgm2);
  }
  return r;
}

// b_e = (N k_t)²/R per joint: the damping a voltage-driven motor's back-EMF puts on the joint,
// which the law cancels through the estimated q̇ (control/motor_model.hpp).
template <class S, std::size_t n>
Eigen::Matrix<S, static_cast<int>(n), 1> electrical_damping(
    const std::array<control::MotorConfig, n>& motors) {
  Eigen::Matrix<S, static_cast<int>(n), 1> b;
  for (std::size_t j = 0; j < n; ++j) {
    const S Nk = static_cast<S>(motors[j].gear_ratio) * static_cast<S>(motors[j].torque_constant_NmA);
    b(static_cast<Eigen::Index>(j)) = Nk * Nk / static_cast<S>(motors[j].resistance_ohm);
  }
  return b;
}

}  // namespace comanip::passivity
