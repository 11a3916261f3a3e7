#include "sim_host/minimal_plant/minimal_plant.hpp"

#include <algorithm>
#include <cmath>

namespace comanip::sim {

MinimalPlant::MinimalPlant(const MinimalPlantParams& p, const Vec4d& q0)
    : p_(p), arm_(p.arm), q_(q0), qd_(Vec4d::Zero()) {
  R_instrument_rest_ = arm_.kinematics(q0).R_instrument;
  // Counters start at an arbitrary value near their wrap so that the tests cross a wrap.
  for (std::size_t j = 0; j < 4; ++j) {
    const std::uint8_t bits = p_.encoders[j].counter_bits;
    const std::int64_t range = std::int64_t{1} << bits;
    encoder_origin_[j] = range - 50;
  }
}

Eigen::Matrix<double, 6, 4> MinimalPlant::jacobian_o2(const arm::RcmKinematics<double>& k) const {
  // v_O2 = v_O1 + ω × (O2 − O1) = v_O1 − ω × O2O1, the same ω.
  Eigen::Matrix<double, 6, 4> J = k.jacobian;
  for (int j = 0; j < 4; ++j) {
    const Eigen::Vector3d w = k.jacobian.col(j).tail<3>();
    J.col(j).head<3>() -= w.cross(k.o2_to_o1_m);
  }
  return J;
}

ContactWrenches MinimalPlant::wrenches() const {
  const auto k = arm_.kinematics(q_);
  const Eigen::Matrix<double, 6, 1> X1 = k.jacobian * qd_;
  const Eigen::Matrix<double, 6, 1> X2 = jacobian_o2(k) * qd_;
  ContactWrenches w;
  // Organ: pulls O1 back toward its rest point; resists the roll about the axis.
  w.organ_on_instrument_O1.head<3>() =
      -p_.organ_stiffness_N_per_m * (k.tip_m - p_.organ_rest_point_m) - p_.organ_damping_Ns_per_m * X1.head<3>();
  const Eigen::Matrix3d dR = k.R_instrument * R_instrument_rest_.transpose();
  const Eigen::Vector3d rot(dR(2, 1) - dR(1, 2), dR(0, 2) - dR(2, 0), dR(1, 0) - dR(0, 1));
  w.organ_on_instrument_O1.tail<3>() = -p_.organ_torsion_Nm_per_rad * 0.5 * k.axis.dot(rot) * k.axis;
  // Surgeon.
  w.surgeon_on_instrument_O2 = p_.surgeon_wrench;
  if (p_.hand_stiffness_N_per_m > 0.0) {
    const Eigen::Vector3d o2 = k.tip_m - k.o2_to_o1_m;
    w.surgeon_on_instrument_O2.head<3>() +=
        p_.hand_stiffness_N_per_m * (p_.hand_point_m - o2) - p_.hand_damping_Ns_per_m * X2.head<3>();
  }
  return w;
}

Vec4d MinimalPlant::true_tau_s() const {
  const auto k = arm_.kinematics(q_);
  return jacobian_o2(k).transpose() * wrenches().surgeon_on_instrument_O2;
}

Vec4d MinimalPlant::true_tau_e() const {
  const auto k = arm_.kinematics(q_);
  return -(k.jacobian.transpose() * wrenches().organ_on_instrument_O1);
}

Vec4d MinimalPlant::motor_torque(const std::array<float, 4>& duty, Vec4d* current_A) const {
  Vec4d tau;
  for (std::size_t j = 0; j < 4; ++j) {
    const auto& m = p_.motors[j];
    const double N = static_cast<double>(m.gear_ratio), kt = static_cast<double>(m.torque_constant_NmA);
    const double V = static_cast<double>(duty[j]) * p_.bus_V;
    const double i = (V - kt * N * qd_(static_cast<Eigen::Index>(j))) / static_cast<double>(m.resistance_ohm);
    (*current_A)(static_cast<Eigen::Index>(j)) = i;
    tau(static_cast<Eigen::Index>(j)) = N * kt * i;
  }
  return tau;
}

void MinimalPlant::step(const std::array<float, 4>& duty, double dt_s) {
  const auto k = arm_.kinematics(q_);
  const ContactWrenches w = wrenches();
  const Vec4d tau_m = motor_torque(duty, &current_A_);
  const Vec4d external = k.jacobian.transpose() * w.organ_on_instrument_O1 +
                         jacobian_o2(k).transpose() * w.surgeon_on_instrument_O2;
  const Vec4d qdd = (tau_m - p_.viscous_friction.cwiseProduct(qd_) - arm_.gravity_torque(k) + external)
                        .cwiseQuotient(p_.joint_inertia);
  motor_work_J_ += tau_m.dot(qd_) * dt_s;
  qd_ += dt_s * qdd;
  q_ += dt_s * qd_;
  t_ += dt_s;
}

law::RawSample<4> MinimalPlant::sample(std::uint32_t tick) const {
  law::RawSample<4> s;
  s.tick = tick;
  const auto k = arm_.kinematics(q_);
  const ContactWrenches w = wrenches();
  const Eigen::Vector3d g = p_.arm.gravity_mps2;
  s.sensor1_counts = sensor_counts(p_.sensor1, w.organ_on_instrument_O1, k.R_sensor1, g);
  s.sensor2_counts = sensor_counts(p_.sensor2, w.surgeon_on_instrument_O2, k.R_sensor2, g);
  for (std::size_t j = 0; j < 4; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    const std::int64_t counts =
        encoder_origin_[j] + std::llround(q_(i) / static_cast<double>(p_.encoders[j].position_per_count));
    const std::uint8_t bits = p_.encoders[j].counter_bits;
    const std::uint64_t mask = bits >= 32 ? 0xFFFFFFFFull : ((std::uint64_t{1} << bits) - 1u);
    s.encoder_counts[j] = static_cast<std::uint32_t>(static_cast<std::uint64_t>(counts) & mask);
    const auto& m = p_.motors[j];
    const double c = std::round(current_A_(i) / static_cast<double>(m.amps_per_count) +
                                static_cast<double>(m.current_zero_counts));
    s.motor_current_counts[j] = static_cast<std::uint16_t>(std::clamp(c, 0.0, 4095.0));
  }
  s.bus_voltage_counts = static_cast<std::uint16_t>(std::lround(p_.bus_V / static_cast<double>(p_.bus_volts_per_count)));
  return s;
}

}  // namespace comanip::sim
