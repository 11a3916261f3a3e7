#pragma once
// The MC²E-like RCM arm as a serial chain for the plant: yaw about z_r; pitch about the yawed x
// axis, the cradle mounted Rx(θ0 + π) so that the instrument points down at q = 0; roll about the
// instrument axis; insertion along it, body 4's origin at the tip O1. Same structure as the
// controller's model (firmware/arm/rcm_arm_params.hpp), built from the plant's own figures.
#include "firmware/arm/rcm_arm_params.hpp"
#include "sim_host/plant/serial_chain.hpp"

namespace comanip::sim {

using RcmChain = SerialChain<4>;

// A chain from RCM parameters in the controller's layout. The plant passes its own figures; the
// tests pass the controller's to compare two independent implementations of the same physics.
inline RcmChain rcm_chain(const arm::RcmArmParams<double>& p) {
  std::array<ChainJoint, 4> j{};
  j[0] = {JointType::kRevolute, Mat3::Identity(), Vec3::Zero(), Vec3::UnitZ()};
  j[1] = {JointType::kRevolute, Eigen::AngleAxisd(p.pitch_tilt_rad + 3.14159265358979323846, Vec3::UnitX()).toRotationMatrix(),
          Vec3::Zero(), Vec3::UnitX()};
  j[2] = {JointType::kRevolute, Mat3::Identity(), Vec3::Zero(), Vec3::UnitZ()};
  j[3] = {JointType::kPrismatic, Mat3::Identity(), Vec3::Zero(), Vec3::UnitZ()};
  std::array<ChainBody, 4> b{};
  b[0].inertia_kgm2 = Vec3(0.0, 0.0, p.yaw_inertia_kgm2).asDiagonal();
  b[1] = {p.pitch_mass_kg, p.pitch_com_m, p.pitch_inertia_kgm2.asDiagonal()};
  b[2] = {p.roll_mass_kg, Vec3(0.0, 0.0, p.roll_com_on_axis_m),
          Vec3(p.roll_inertia_perp_kgm2, p.roll_inertia_perp_kgm2, p.roll_inertia_axial_kgm2).asDiagonal()};
  b[3] = {p.insertion_mass_kg, Vec3(0.0, 0.0, p.insertion_com_from_tip_m),
          Vec3(p.insertion_inertia_perp_kgm2, p.insertion_inertia_perp_kgm2, p.insertion_inertia_axial_kgm2).asDiagonal()};
  return RcmChain(j, b, p.gravity_mps2);
}

}  // namespace comanip::sim
