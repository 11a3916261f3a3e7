#pragma once
// A minimal plant for the law's first closed-loop tests and the core demo: the arm as constant,
// diagonal joint inertias with viscous friction, the gravity of a rigid-body model, DC motors
// driven by the duty, a spring organ at O1 and a surgeon at O2 (a constant wrench, or a hand spring
// holding a target point). It shares the controller's kinematics (RcmArm4, itself checked against
// finite differences): it exists to test the law's composition, not the arm model. The full
// plant of the Host-simulation issue has its own dynamics.
#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "firmware/arm/rcm_arm.hpp"
#include "firmware/control/motor_model.hpp"
#include "firmware/encoders/joint_encoder.hpp"
#include "firmware/law/law_io.hpp"
#include "sim_host/minimal_plant/sensor_model.hpp"

namespace comanip::sim {

using Vec4d = Eigen::Vector4d;
using Vec6d = Eigen::Matrix<double, 6, 1>;

struct MinimalPlantParams {
  arm::RcmArmParams<double> arm;     // geometry, and the masses the gravity comes from
  // About the controller model's M(q) diagonal near the reference pose plus the rotors' N² J_r.
  Vec4d joint_inertia = Vec4d(0.07, 0.05, 0.0105, 0.6);      // kg·m² ×3, kg
  Vec4d viscous_friction = Vec4d(0.02, 0.02, 0.002, 0.5);     // N·m·s/rad ×3, N·s/m
  std::array<control::MotorConfig, 4> motors{};
  std::array<encoders::EncoderConfig, 4> encoders{};
  double bus_V = 24.0;
  float bus_volts_per_count = 3.3f * 11.0f / 4096.0f;
  SensorTruth sensor1{}, sensor2{};

  // Organ: a spring-damper tying O1 to a rest point, plus a torsion spring about the axis.
  Eigen::Vector3d organ_rest_point_m = Eigen::Vector3d::Zero();
  double organ_stiffness_N_per_m = 500.0;
  double organ_damping_Ns_per_m = 2.0;
  double organ_torsion_Nm_per_rad = 0.05;

  // Surgeon: the wrench applied on the handle at O2, in F_r ...
  Vec6d surgeon_wrench = Vec6d::Zero();
  // ... plus, if hand_stiffness > 0, a hand spring-damper pulling O2 toward hand_point_m.
  double hand_stiffness_N_per_m = 0.0;
  double hand_damping_Ns_per_m = 0.0;
  Eigen::Vector3d hand_point_m = Eigen::Vector3d::Zero();
};

// The wrenches acting on the instrument at one instant, in F_r.
struct ContactWrenches {
  Vec6d organ_on_instrument_O1;    // −w_e
  Vec6d surgeon_on_instrument_O2;  // −w_s
};

class MinimalPlant {
 public:
  MinimalPlant(const MinimalPlantParams& p, const Vec4d& q0);

  // Advances by dt_s under the duties held constant (semi-implicit Euler).
  void step(const std::array<float, 4>& duty, double dt_s);
  // The raw sample the board's drivers would deliver now.
  law::RawSample<4> sample(std::uint32_t tick) const;

  ContactWrenches wrenches() const;
  // True joint torques: τ_s = J_O2ᵀ(−w_s) (the surgeon's) and τ_e = J_O1ᵀ w_e (on the organ).
  Vec4d true_tau_s() const;
  Vec4d true_tau_e() const;

  const Vec4d& q() const { return q_; }
  const Vec4d& qd() const { return qd_; }
  double time_s() const { return t_; }
  const MinimalPlantParams& params() const { return p_; }
  MinimalPlantParams& params() { return p_; }
  // Energy the motors have put in, ∫ τ_mᵀ q̇ dt (J).
  double motor_work_J() const { return motor_work_J_; }

 private:
  Eigen::Matrix<double, 6, 4> jacobian_o2(const arm::RcmKinematics<double>& k) const;
  Vec4d motor_torque(const std::array<float, 4>& duty, Vec4d* current_A) const;

  MinimalPlantParams p_;
  arm::RcmArm4<double> arm_;
  Eigen::Matrix3d R_instrument_rest_;
  Vec4d q_, qd_;
  Vec4d current_A_ = Vec4d::Zero();
  std::array<std::int64_t, 4> encoder_origin_{};
  double t_ = 0.0;
  double motor_work_J_ = 0.0;
};

}  // namespace comanip::sim
