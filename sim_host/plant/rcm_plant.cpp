#include "sim_host/plant/rcm_plant.hpp"

#include "sim_host/plant/adc.hpp"

#include <algorithm>
#include <cmath>

namespace comanip::sim {

RcmPlant::RcmPlant(const RcmPlantParams& p, const Eigen::Vector4d& q0)
    : p_(p), chain_(rcm_chain(p.arm)), sensor1_(p.sensor1), sensor2_(p.sensor2), organ_(p.organ), q_(q0), qd_(Eigen::Vector4d::Zero()),
      rng_(p.seed), t_(p.start_time_s) {
  update_kinematics();
  handle_start_ = kin_.handle;
  grasped_ = hand_on();
  // Counters start near their wrap, so a run crosses it.
  for (std::size_t j = 0; j < 4; ++j) {
    const std::uint8_t bits = p_.drives[j].counter_bits;
    encoder_origin_[j] = (bits >= 32 ? (std::int64_t{1} << 32) : (std::int64_t{1} << bits)) - 100;
  }
}

Eigen::Vector3d RcmPlant::tip_m() const { return kin_.tip; }

void RcmPlant::set_brake(bool engaged) {
  if (engaged && !brake_engaged_) brake_anchor_ = q_;
  brake_engaged_ = engaged;
}

void RcmPlant::update_kinematics() {
  chain_.frames(q_, kin_.frames);
  kin_.tip = kin_.frames.origin[3];
  kin_.handle = kin_.tip - p_.arm.handle_to_tip_m * kin_.frames.axis[3];
  kin_.Jv1 = chain_.point_velocity_jacobian(kin_.frames, 3, kin_.tip);
  kin_.Jv2 = chain_.point_velocity_jacobian(kin_.frames, 3, kin_.handle);
  forces_valid_ = false;
}

const RcmPlant::Forces& RcmPlant::forces() const {
  if (forces_valid_) return forces_;
  forces_.v1 = kin_.Jv1 * qd_;
  forces_.v2 = kin_.Jv2 * qd_;
  forces_.organ = organ_.contact(kin_.tip, forces_.v1);
  forces_.hand_N = hand_on() ? hand_force(p_.surgeon, hand_target(p_.surgeon, handle_start_, t_), kin_.handle, forces_.v2)
                             : Eigen::Vector3d::Zero();
  forces_valid_ = true;
  return forces_;
}

void RcmPlant::substep(const std::array<float, 4>& duty, double dt) {
  const Forces F = forces();  // a copy: update_kinematics below drops the cache
  const Kinematics& K = kin_;
  if (dt != decay_dt_s_) {
    for (std::size_t j = 0; j < 4; ++j) current_decay_[j] = current_decay(p_.drives[j], dt);
    decay_dt_s_ = dt;
  }
  Eigen::Vector4d tau_drive, V;
  for (int j = 0; j < 4; ++j) {
    const auto u = static_cast<std::size_t>(j);
    const auto& d = p_.drives[u];
    V(j) = std::clamp(static_cast<double>(duty[u]), -1.0, 1.0) * p_.bus_V;
    // Open bridges: the winding is disconnected, its current decays through the freewheel diodes
    // into the bus within microseconds; modelled as gone at once.
    current_A_(j) = bridges_open_ ? 0.0 : advance_current_with_decay(d, current_A_(j), V(j), qd_(j), current_decay_[u]);
    if (bridges_open_) V(j) = 0.0;
    tau_drive(j) = joint_drive_torque(d, current_A_(j), qd_(j));
  }
  Eigen::Vector4d tau_stop = Eigen::Vector4d::Zero();
  for (int j = 0; j < 4; ++j) {
    const double below = p_.joint_min(j) - q_(j), above = q_(j) - p_.joint_max(j);
    if (below > 0.0) tau_stop(j) = std::fmax(0.0, p_.stop_stiffness(j) * below - p_.stop_damping(j) * qd_(j));
    if (above > 0.0) tau_stop(j) = -std::fmax(0.0, p_.stop_stiffness(j) * above + p_.stop_damping(j) * qd_(j));
  }
  if (brake_engaged_) {
    for (int j = 0; j < 4; ++j) {
      double hold = -p_.brake_stiffness(j) * (q_(j) - brake_anchor_(j)) - p_.brake_damping(j) * qd_(j);
      if (std::fabs(hold) > p_.brake_holding(j)) {
        hold = std::copysign(p_.brake_holding(j), hold);
        // Slipping: the anchor follows so that the spring carries the holding torque.
        brake_anchor_(j) = q_(j) + (hold + p_.brake_damping(j) * qd_(j)) / p_.brake_stiffness(j);
      }
      tau_stop(j) += hold;
    }
  }
  Eigen::Matrix4d M = chain_.inertia(K.frames);
  for (int j = 0; j < 4; ++j) M(j, j) += reflected_inertia(p_.drives[static_cast<std::size_t>(j)]);
  const Eigen::Matrix<double, 3, 4>& J2v = K.Jv2;
  M.noalias() += hand_mass_kg() * (J2v.transpose() * J2v);
  const Eigen::Vector4d h = chain_.inverse_dynamics(K.frames, qd_, Eigen::Vector4d::Zero(), true);
  // Forces at O1 and O2: τ = J_vᵀ f; the hand's pure moment, if any: J_ωᵀ m.
  Eigen::Vector4d tau_ext = K.Jv1.transpose() * F.organ.force_on_instrument_N + J2v.transpose() * F.hand_N;
  tau_ext += external_load_;
  const Eigen::Vector3d hand_moment = hand_moment_Nm();
  const bool twisting = !hand_moment.isZero(0.0);
  Eigen::Matrix<double, 3, 4> Jw = Eigen::Matrix<double, 3, 4>::Zero();
  if (twisting) {
    Jw = angular_jacobian();
    tau_ext.noalias() += Jw.transpose() * hand_moment;
  }
  // M is symmetric positive definite (a physical inertia plus the rotors' and the hand's).
  const Eigen::Vector4d qdd = RcmChain::solve_spd(M, tau_drive + tau_stop + tau_ext - h);
  handle_accel_ = J2v * qdd;

  energy_.electrical_in += V.dot(current_A_) * dt;
  energy_.drive_work += tau_drive.dot(qd_) * dt;
  energy_.organ_work += F.organ.force_on_instrument_N.dot(F.v1) * dt;
  energy_.surgeon_work += F.hand_N.dot(F.v2) * dt;
  if (twisting) energy_.surgeon_work += hand_moment.dot(Jw * qd_) * dt;

  // Semi-implicit (symplectic) Euler: velocity first, then position with the new velocity.
  qd_ += dt * qdd;
  q_ += dt * qd_;
  t_ += dt;
  update_kinematics();
  organ_.advance(kin_.tip);
  if (!grasped_ && hand_on()) {
    // The hand takes the handle where it is (the arm has moved since the start, e.g. settled
    // under gravity during the board's bring-up): its intended motion starts there, so the grasp
    // itself pulls on nothing.
    handle_start_ = kin_.handle;
    grasped_ = true;
  }
}

void RcmPlant::step(const std::array<float, 4>& duty, double dt_s) {
  const int n = std::max(1, static_cast<int>(std::ceil(dt_s / p_.max_substep_s - 1e-9)));
  for (int k = 0; k < n; ++k) substep(duty, dt_s / n);
}

Eigen::Vector3d RcmPlant::surgeon_force_N(const Forces& F) const {
  // What sensor 2 feels: the hand's force less what accelerates the hand's own mass.
  return F.hand_N - hand_mass_kg() * handle_accel_;
}

PlantTruth RcmPlant::truth() const {
  const Forces& F = forces();
  PlantTruth t;
  t.organ_force_N = F.organ.force_on_instrument_N;
  t.surgeon_force_N = surgeon_force_N(F);
  t.tau_s = kin_.Jv2.transpose() * t.surgeon_force_N;
  if (const Eigen::Vector3d m = hand_moment_Nm(); !m.isZero(0.0)) t.tau_s += angular_jacobian().transpose() * m;
  t.tau_e = -(kin_.Jv1.transpose() * t.organ_force_N);
  t.indentation_m = F.organ.indentation_m;
  t.in_contact = F.organ.in_contact;
  return t;
}

double RcmPlant::kinetic_energy_J() const {
  double T = chain_.kinetic_energy(kin_.frames, qd_);
  for (int j = 0; j < 4; ++j) T += 0.5 * reflected_inertia(p_.drives[static_cast<std::size_t>(j)]) * qd_(j) * qd_(j);
  const Eigen::Vector3d v2 = kin_.Jv2 * qd_;
  return T + 0.5 * hand_mass_kg() * v2.squaredNorm();
}

PlantEnergy RcmPlant::energy() const {
  PlantEnergy e = energy_;
  e.stored = kinetic_energy_J() + chain_.potential_energy(kin_.frames);
  return e;
}

law::RawSample<4> RcmPlant::sample(std::uint32_t tick) {
  law::RawSample<4> s;
  s.tick = tick;
  // The forces truth() reports, without its joint torques (not needed here).
  const Forces& F = forces();
  if (!sensor_mounts_known_) {
    sensor1_mount_identity_ = p_.arm.sensor1_in_instrument.isIdentity(0.0);
    sensor2_mount_identity_ = p_.arm.sensor2_in_instrument.isIdentity(0.0);
    sensor_mounts_known_ = true;
  }
  const Eigen::Matrix3d& R_ins = kin_.frames.R[3];
  Eigen::Matrix3d R1, R2;
  const Eigen::Matrix3d& R1_ref = sensor1_mount_identity_ ? R_ins : (R1 = R_ins * p_.arm.sensor1_in_instrument);
  const Eigen::Matrix3d& R2_ref = sensor2_mount_identity_ ? R_ins : (R2 = R_ins * p_.arm.sensor2_in_instrument);
  // Pure forces at O1 and O2, and the hand's moment, if any, at O2 (a couple: the same about O2).
  s.sensor1_counts = sensor1_.counts_of_force(F.organ.force_on_instrument_N, R1_ref, p_.arm.gravity_mps2, rng_);
  if (const Eigen::Vector3d m = hand_moment_Nm(); !m.isZero(0.0)) {
    Eigen::Matrix<double, 6, 1> w;
    w << surgeon_force_N(F), m;
    s.sensor2_counts = sensor2_.counts(w, R2_ref, p_.arm.gravity_mps2, rng_);
  } else {
    s.sensor2_counts = sensor2_.counts_of_force(surgeon_force_N(F), R2_ref, p_.arm.gravity_mps2, rng_);
  }
  for (std::size_t j = 0; j < 4; ++j) {
    const auto& d = p_.drives[j];
    const auto i = static_cast<Eigen::Index>(j);
    s.encoder_counts[j] = encoder_counter(d, q_(i), encoder_origin_[j]);
    double amps = current_A_(i);
    if (d.current_noise_A_rms > 0.0) amps += rng_(d.current_noise_A_rms);
    s.motor_current_counts[j] = adc_counts(amps / d.amps_per_count + d.current_zero_counts, 4095);
  }
  s.bus_voltage_counts = adc_counts(p_.bus_V / p_.bus_volts_per_count, 4095);
  return s;
}

}  // namespace comanip::sim
