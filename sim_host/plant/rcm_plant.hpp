#pragma once
// The simulator's plant (docs/simulation.md): the 4-joint RCM arm as a rigid serial chain, its four
// drives (H-bridge, DC motor with inductance, gear, friction, reflected rotor inertia), mechanical
// end stops, two 6-axis F/T sensors, encoders, the organ and the surgeon's hand. It produces the
// raw sample the board's drivers would (RawSample) and takes the PWM duties; time is the caller's
// (lockstep). Its figures are its own: the controller's estimates may differ on purpose.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <random>

#include "firmware/arm/rcm_arm_params.hpp"
#include "firmware/law/law_io.hpp"
#include "sim_host/plant/ft_sensor_device.hpp"
#include "sim_host/plant/gaussian_noise.hpp"
#include "sim_host/plant/joint_drive.hpp"
#include "sim_host/plant/organ.hpp"
#include "sim_host/plant/rcm_arm_chain.hpp"
#include "sim_host/plant/surgeon_hand.hpp"

namespace comanip::sim {

struct RcmPlantParams {
  arm::RcmArmParams<double> arm{};
  std::array<JointDriveParams, 4> drives{};
  // Mechanical end stops (a stiff spring-damper beyond the range).
  Eigen::Vector4d joint_min = Eigen::Vector4d(-0.8, -0.4, -3.3, 0.01);
  Eigen::Vector4d joint_max = Eigen::Vector4d(0.8, 1.0, 3.3, 0.22);
  Eigen::Vector4d stop_stiffness = Eigen::Vector4d(200.0, 200.0, 20.0, 2.0e4);
  Eigen::Vector4d stop_damping = Eigen::Vector4d(5.0, 5.0, 0.5, 200.0);
  double bus_V = 24.0;
  double bus_volts_per_count = 3.3 * 11.0 / 4096.0;
  FtSensorDeviceParams sensor1{}, sensor2{};
  OrganParams organ{};  // the initial organ (RcmPlant::organ() changes it during a run)
  SurgeonParams surgeon{};
  std::uint64_t seed = 1;
  double max_substep_s = 1e-4;  // the integrator's step is at most this
  // The holding brake (engaged when the board's brake output says so): each joint held to where
  // it was when the brake engaged by a stiff spring-damper, slipping beyond its holding torque.
  Eigen::Vector4d brake_holding = Eigen::Vector4d(5.0, 5.0, 1.0, 50.0);       // N·m, N
  // Stiff enough that gravity's sag on the brake is a few µrad (the tare is taken on the brake).
  Eigen::Vector4d brake_stiffness = Eigen::Vector4d(1.0e5, 1.0e5, 1.0e4, 1.0e6);
  Eigen::Vector4d brake_damping = Eigen::Vector4d(50.0, 50.0, 5.0, 1000.0);
  double start_time_s = 0.0;  // the plant's clock at construction (the surgeon's and organ's time)
};

// What really acts on the instrument (F_r), for logs and tests.
struct PlantTruth {
  Eigen::Vector3d organ_force_N = Eigen::Vector3d::Zero();    // organ on instrument at O1 (−w_e)
  Eigen::Vector3d surgeon_force_N = Eigen::Vector3d::Zero();  // hand on handle at O2 (−w_s)
  Eigen::Vector4d tau_s = Eigen::Vector4d::Zero();  // J_O2ᵀ(−w_s): the surgeon's joint torque
  Eigen::Vector4d tau_e = Eigen::Vector4d::Zero();  // J_O1ᵀ w_e: the instrument's on the organ
  double indentation_m = 0.0;
  bool in_contact = false;
};

// Energy bookkeeping (J), integrated over the run.
struct PlantEnergy {
  double electrical_in = 0.0;  // Σ ∫ V i dt from the bus
  double drive_work = 0.0;     // Σ ∫ τ_drive q̇ dt, friction included (what the drives did on the arm)
  double organ_work = 0.0;     // ∫ f_organᵀ v_O1 dt (negative: the organ takes energy)
  double surgeon_work = 0.0;   // ∫ f_handᵀ v_O2 dt
  double stored = 0.0;         // kinetic + potential now (arm and hand mass)
};

class RcmPlant {
 public:
  RcmPlant(const RcmPlantParams& p, const Eigen::Vector4d& q0);

  void step(const std::array<float, 4>& duty, double dt_s);
  // The board's digital outputs: bridges open (coasting: no current can flow), and the brake.
  void set_bridges_open(bool open) { bridges_open_ = open; }
  void set_brake(bool engaged);
  bool brake_engaged() const { return brake_engaged_; }
  law::RawSample<4> sample(std::uint32_t tick);

  const Eigen::Vector4d& q() const { return q_; }
  const Eigen::Vector4d& qd() const { return qd_; }
  double time_s() const { return t_; }
  PlantTruth truth() const;
  PlantEnergy energy() const;
  // The kinetic energy now (J): the arm's, the rotors' and the hand's mass.
  double kinetic_energy_J() const;
  const Eigen::Vector4d& current_A() const { return current_A_; }
  // Where the hand took the handle (the surgeon's waypoints are offsets from it; before the grasp,
  // where the handle was at the start) and the tip's position.
  const Eigen::Vector3d& handle_start_m() const { return handle_start_; }
  Eigen::Vector3d tip_m() const;
  const RcmPlantParams& params() const { return p_; }
  RcmPlantParams& params() {
    forces_valid_ = false;
    sensor_mounts_known_ = false;
    decay_dt_s_ = -1.0;  // a drive's R or L may change (an injected winding short)
    return p_;
  }
  // Injected faults (sim_host/runner/fault_injection.hpp). A load on the joints from outside the
  // arm's model (N·m, N), e.g. a cable snagging or an assistant leaning on the arm; not counted in
  // energy(). And joint j's counter jumping by `counts` (noise on the encoder lines, a slipped
  // disc): every later reading is shifted, as a real counter's would be.
  void set_external_joint_load(const Eigen::Vector4d& load) { external_load_ = load; }
  const Eigen::Vector4d& external_joint_load() const { return external_load_; }
  void shift_encoder(std::size_t j, std::int64_t counts) { encoder_origin_[j] += counts; }
  // Sensor `i` (0: organ side, 1: handle) reads gain × its wrench + offset (FtSensorDevice::
  // set_reading_error): a drift or a loosened mount; the sensor stays live and inside its rails.
  void set_sensor_reading_error(std::size_t i, double gain, const Eigen::Matrix<double, 6, 1>& offset) {
    (i == 0 ? sensor1_ : sensor2_).set_reading_error(gain, offset);
  }
  Organ& organ() {
    forces_valid_ = false;
    return organ_;
  }

 private:
  // What depends on q only, computed once per pose (after each integration step) and shared by
  // the dynamics, the sensors, the truth and the energy.
  struct Kinematics {
    RcmChain::Frames frames;
    Eigen::Matrix<double, 3, 4> Jv1, Jv2;  // linear-velocity Jacobians at O1 and O2 (forces act there)
    Eigen::Vector3d tip, handle;
  };
  struct Forces {
    OrganContact organ;
    Eigen::Vector3d hand_N;
    // The tip's and the handle's velocities the forces were evaluated at (J_v q̇): the step's
    // power bookkeeping needs the same products, taken from here instead of computed again.
    Eigen::Vector3d v1, v2;
  };
  void update_kinematics();
  bool hand_on() const { return t_ >= p_.surgeon.grasp_time_s; }
  double hand_mass_kg() const { return hand_on() ? p_.surgeon.mass_kg : 0.0; }
  // The hand's pure moment on the handle now (N·m, F_r): zero before the grasp.
  Eigen::Vector3d hand_moment_Nm() const { return hand_on() ? p_.surgeon.moment_Nm : Eigen::Vector3d::Zero(); }
  // J_ω of the instrument (the body that carries the handle): the revolute joints' axes, 0 for the
  // insertion. A moment m on it loads the joints with J_ωᵀ m.
  Eigen::Matrix<double, 3, 4> angular_jacobian() const {
    return chain_.point_jacobian(kin_.frames, 3, kin_.handle).bottomRows<3>();
  }
  // The organ's and the hand's forces at the present state. Evaluated once per state and kept:
  // the sample (through truth()) and the integration step that follows both need them, and the
  // state does not change in between. The cache is dropped when the state moves
  // (update_kinematics) and whenever organ() or params() hands out a mutable reference (the
  // runner moves the organ between steps), so a caller must not keep such a reference across
  // a step.
  const Forces& forces() const;
  Eigen::Vector3d surgeon_force_N(const Forces& F) const;
  void substep(const std::array<float, 4>& duty, double dt);

  RcmPlantParams p_;
  RcmChain chain_;
  FtSensorDevice sensor1_, sensor2_;
  Organ organ_;
  Eigen::Vector4d q_, qd_;
  Kinematics kin_;
  Eigen::Vector4d current_A_ = Eigen::Vector4d::Zero();
  Eigen::Vector3d handle_start_;
  bool grasped_ = false;  // handle_start_ is where the hand took the handle
  Eigen::Vector3d handle_accel_ = Eigen::Vector3d::Zero();  // last step's, for the hand's inertia
  std::array<std::int64_t, 4> encoder_origin_{};
  Eigen::Vector4d external_load_ = Eigen::Vector4d::Zero();
  GaussianNoise rng_;
  double t_ = 0.0;
  PlantEnergy energy_{};
  bool bridges_open_ = false;
  bool brake_engaged_ = false;
  Eigen::Vector4d brake_anchor_ = Eigen::Vector4d::Zero();
  mutable Forces forces_{};
  mutable bool forces_valid_ = false;
  // exp(−R dt / L) per drive for the last substep length (constant in a run: one exp per drive
  // per run instead of per step).
  std::array<double, 4> current_decay_{};
  double decay_dt_s_ = -1.0;
  // Whether the sensors' mounting rotations in the instrument's frame are the identity (the
  // default): R_ins · 1 is R_ins exactly, so the sample skips the product. Found at the first
  // sample and again after params() has handed out a mutable reference.
  bool sensor1_mount_identity_ = false, sensor2_mount_identity_ = false;
  bool sensor_mounts_known_ = false;
};

}  // namespace comanip::sim
