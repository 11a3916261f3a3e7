#pragma once
// The controller's model of an MC²E-like remote-centre-of-motion (RCM) arm: what it believes about
// the geometry and the inertia. The simulator's plant has its own, deliberately different, figures.
//
// Structure (docs/control-law.md "The reference arm"): the fulcrum (trocar point) is the origin of F_r, z up. Three rotations
// about axes through the fulcrum and one insertion:
//   q1  yaw    about u1 = z_r                                (rad)
//   q2  pitch  about u2 = Rz(q1) x_r                        (rad)
//   q3  roll   about the instrument axis a                   (rad)
//   q4  insertion of the tip O1 beyond the fulcrum along a   (m)
// The instrument frame is R_ins = Rz(q1) Rx(q2 + θ0) Rx(π) Rz(q3), with a = R_ins z. At q = 0 the
// instrument points down, tilted by θ0 (pitch_tilt_rad) from the vertical: the structure is singular
// where a ∥ u1 (q2 = −θ0: yaw and roll turn about one axis), and at q4 = 0 yaw and pitch no longer
// move the tip O1 (J_v drops to rank 1, the commanded tip force is undefined): the joint ranges
// exclude both.
#include <cmath>

#include "firmware/math/geometry.hpp"

namespace comanip::arm {

template <class S>
struct RcmArmParams {
  // --- geometry -----------------------------------------------------------------------------
  S pitch_tilt_rad = S(0.6);    // θ0
  S handle_to_tip_m = S(0.25);  // |O2O1|: the handle (sensor 2's point O2) is this far up the axis
  // Orientation of sensor i's frame F_i in the instrument frame (both ride on the holder).
  math::Mat3<S> sensor1_in_instrument = math::Mat3<S>::Identity();
  math::Mat3<S> sensor2_in_instrument = math::Mat3<S>::Identity();
  math::Vec3<S> gravity_mps2 = math::Vec3<S>(S(0), S(0), S(-9.81));

  // --- inertia ------------------------------------------------------------------------------
  // Body 1, yaw link: rotates about u1 only; its inertia about u1.
  S yaw_inertia_kgm2 = S(0.03);
  // Body 2, pitch cradle: rotates with R2 = Rz(q1) Rx(q2 + θ0) Rx(π); COM and principal inertias
  // in that frame.
  S pitch_mass_kg = S(1.2);
  math::Vec3<S> pitch_com_m = math::Vec3<S>(S(0.0), S(0.03), S(-0.06));
  math::Vec3<S> pitch_inertia_kgm2 = math::Vec3<S>(S(0.012), S(0.010), S(0.006));
  // Body 3, roll carriage: rotates with R_ins, does not translate; COM on the axis (negative:
  // outside the patient, above the fulcrum); axisymmetric inertia.
  S roll_mass_kg = S(0.5);
  S roll_com_on_axis_m = S(-0.12);
  S roll_inertia_perp_kgm2 = S(0.002);
  S roll_inertia_axial_kgm2 = S(0.0004);
  // Body 4, instrument with both sensors and the handle: rotates with R_ins and translates with
  // q4; its COM lies this far from the tip O1 along the axis (negative: above the tip).
  S insertion_mass_kg = S(0.35);
  S insertion_com_from_tip_m = S(-0.20);
  S insertion_inertia_perp_kgm2 = S(0.004);
  S insertion_inertia_axial_kgm2 = S(0.0001);

  // --- workspace ----------------------------------------------------------------------------
  // The joint ranges (rad ×3, m): what the arm may reach, and the workspace the passivity gate
  // sweeps M(q) over (firmware/passivity/rcm_passivity.hpp). They must exclude both structural
  // singularities: q4 = 0 (the tip at the fulcrum) and q2 + θ0 ∈ {0, π} (a ∥ u1: yaw and roll turn
  // about one axis). See joint_range_error().
  Eigen::Matrix<S, 4, 1> joint_min = Eigen::Matrix<S, 4, 1>(S(-0.6), S(-0.3), S(-3.14159265358979323846), S(0.02));
  Eigen::Matrix<S, 4, 1> joint_max = Eigen::Matrix<S, 4, 1>(S(0.6), S(0.9), S(3.14159265358979323846), S(0.2));
};

}  // namespace comanip::arm

namespace comanip::arm {

struct JointRangeError {
  const char* what = nullptr;  // "arm.joint_min", "arm.joint_max" or "arm.joint_range"; nullptr: valid
  int joint = -1;              // 0 … 3
  explicit operator bool() const { return what != nullptr; }
};

// The joint ranges: finite, min < max on every joint, the insertion's min > 0 (q4 = 0 puts the tip
// at the fulcrum, where J_v loses rank), and the pitch range inside (−θ0, π − θ0) (at q2 + θ0 = 0
// or π the instrument axis is the yaw axis). Needs a valid pitch_tilt_rad (params_error checks it
// first).
template <class S>
JointRangeError joint_range_error(const RcmArmParams<S>& p) {
  using std::isfinite;
  for (int j = 0; j < 4; ++j) {
    if (!isfinite(p.joint_min(j))) return {"arm.joint_min", j};
    if (!isfinite(p.joint_max(j))) return {"arm.joint_max", j};
    if (!(p.joint_min(j) < p.joint_max(j))) return {"arm.joint_range", j};
  }
  if (!(p.joint_min(3) > S(0))) return {"arm.joint_min", 3};
  const S pi = S(3.14159265358979323846);
  if (!(p.joint_min(1) + p.pitch_tilt_rad > S(0))) return {"arm.joint_min", 1};
  if (!(p.joint_max(1) + p.pitch_tilt_rad < pi)) return {"arm.joint_max", 1};
  return {};
}

// Nullptr if the parameters describe a physical arm, else the name of the first that does not
// (the joint ranges included: joint_range_error() says which joint).
template <class S>
const char* params_error(const RcmArmParams<S>& p) {
  using std::isfinite;
  const S half_pi = S(1.5707963267948966);
  if (!isfinite(p.pitch_tilt_rad) || p.pitch_tilt_rad <= S(0) || p.pitch_tilt_rad >= half_pi)
    return "arm.pitch_tilt_rad";
  if (!isfinite(p.handle_to_tip_m) || p.handle_to_tip_m <= S(0)) return "arm.handle_to_tip_m";
  for (const math::Mat3<S>* R : {&p.sensor1_in_instrument, &p.sensor2_in_instrument}) {
    if (!R->allFinite() || !(R->transpose() * *R).isIdentity(S(1e-4)) || R->determinant() < S(0))
      return R == &p.sensor1_in_instrument ? "arm.sensor1_in_instrument" : "arm.sensor2_in_instrument";
  }
  if (!p.gravity_mps2.allFinite()) return "arm.gravity_mps2";
  const S masses[] = {p.pitch_mass_kg, p.roll_mass_kg, p.insertion_mass_kg, p.yaw_inertia_kgm2,
                      p.roll_inertia_perp_kgm2, p.roll_inertia_axial_kgm2,
                      p.insertion_inertia_perp_kgm2, p.insertion_inertia_axial_kgm2};
  for (const S m : masses)
    if (!isfinite(m) || m < S(0)) return "arm.mass_or_inertia";
  if (!p.pitch_com_m.allFinite() || !p.pitch_inertia_kgm2.allFinite() ||
      (p.pitch_inertia_kgm2.array() < S(0)).any())
    return "arm.pitch_body";
  if (!isfinite(p.roll_com_on_axis_m) || !isfinite(p.insertion_com_from_tip_m)) return "arm.com";
  if (const JointRangeError e = joint_range_error(p)) return e.what;
  return nullptr;
}

}  // namespace comanip::arm

namespace comanip::arm {

// The same arm in another scalar (the firmware holds float; analyses and plants work in double).
template <class To, class From>
RcmArmParams<To> cast_params(const RcmArmParams<From>& p) {
  RcmArmParams<To> o;
  o.pitch_tilt_rad = static_cast<To>(p.pitch_tilt_rad);
  o.handle_to_tip_m = static_cast<To>(p.handle_to_tip_m);
  o.sensor1_in_instrument = p.sensor1_in_instrument.template cast<To>();
  o.sensor2_in_instrument = p.sensor2_in_instrument.template cast<To>();
  o.gravity_mps2 = p.gravity_mps2.template cast<To>();
  o.yaw_inertia_kgm2 = static_cast<To>(p.yaw_inertia_kgm2);
  o.pitch_mass_kg = static_cast<To>(p.pitch_mass_kg);
  o.pitch_com_m = p.pitch_com_m.template cast<To>();
  o.pitch_inertia_kgm2 = p.pitch_inertia_kgm2.template cast<To>();
  o.roll_mass_kg = static_cast<To>(p.roll_mass_kg);
  o.roll_com_on_axis_m = static_cast<To>(p.roll_com_on_axis_m);
  o.roll_inertia_perp_kgm2 = static_cast<To>(p.roll_inertia_perp_kgm2);
  o.roll_inertia_axial_kgm2 = static_cast<To>(p.roll_inertia_axial_kgm2);
  o.insertion_mass_kg = static_cast<To>(p.insertion_mass_kg);
  o.insertion_com_from_tip_m = static_cast<To>(p.insertion_com_from_tip_m);
  o.insertion_inertia_perp_kgm2 = static_cast<To>(p.insertion_inertia_perp_kgm2);
  o.insertion_inertia_axial_kgm2 = static_cast<To>(p.insertion_inertia_axial_kgm2);
  o.joint_min = p.joint_min.template cast<To>();
  o.joint_max = p.joint_max.template cast<To>();
  return o;
}

}  // namespace comanip::arm
