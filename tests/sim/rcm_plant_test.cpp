// The simulator's plant (sim_host/plant/): its parts against their equations, and the whole
// against energy balance and determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "firmware/sensing/ft_sensor.hpp"
#include "sim_host/plant/adc.hpp"
#include "sim_host/plant/fast_tanh.hpp"
#include "sim_host/plant/rcm_plant.hpp"

using namespace comanip::sim;

namespace {
RcmPlantParams quiet_params() {
  RcmPlantParams p;
  p.organ.stiffness = 0.0;
  p.surgeon.stiffness_N_per_m = 0.0;
  p.surgeon.damping_Ns_per_m = 0.0;
  return p;
}
}  // namespace

// The winding current follows i(t) = i_ss + (i0 − i_ss) e^{−t R/L}, i_ss = (V − k_e N q̇)/R.
TEST(JointDrive, CurrentFollowsTheFirstOrderSolution) {
  JointDriveParams d;
  double i = 0.0;
  for (int k = 1; k <= 20; ++k) {
    i = advance_current(d, i, 12.0, 0.5, 1e-4);
    const double i_ss = (12.0 - 0.02 * 100.0 * 0.5) / 4.0;
    EXPECT_NEAR(i, i_ss * (1.0 - std::exp(-k * 1e-4 * 4.0 / 0.5e-3)), 1e-12);
  }
}

TEST(JointDrive, TorqueThroughTheGearLessFriction) {
  JointDriveParams d;
  d.coulomb_friction = 0.05;
  // 0.5 A through k_t 0.02 and 1:100 → 1 N·m; at 1 rad/s friction takes 0.02 + 0.05.
  EXPECT_NEAR(joint_drive_torque(d, 0.5, 1.0), 1.0 - 0.02 - 0.05, 1e-9);
  EXPECT_NEAR(joint_drive_torque(d, 0.0, 0.0), 0.0, 1e-12);
  EXPECT_NEAR(reflected_inertia(d), 0.01, 1e-15);
}

// The friction's tanh (sim_host/plant/fast_tanh.hpp) against libm's: to a few units in the last
// place over the whole range, exactly odd, exactly ±1 where tanh rounds to 1, and tiny
// arguments keep their relative accuracy (tanh x ≈ x).
TEST(JointDrive, FastTanhIsTanh) {
  double worst_abs = 0.0, worst_rel = 0.0;
  for (double x = -25.0; x <= 25.0; x += 1.0e-4 * std::sqrt(2.0)) {
    const double f = fast_tanh(x), ref = std::tanh(x);
    worst_abs = std::max(worst_abs, std::fabs(f - ref));
    if (ref != 0.0) worst_rel = std::max(worst_rel, std::fabs(f - ref) / std::fabs(ref));
    EXPECT_EQ(fast_tanh(-x), -f);
  }
  EXPECT_LT(worst_abs, 5e-16);
  EXPECT_LT(worst_rel, 1e-15);
  for (double x = 1e-300; x < 1e-2; x *= 1.7) EXPECT_NEAR(fast_tanh(x) / std::tanh(x), 1.0, 1e-15) << x;
  EXPECT_EQ(fast_tanh(0.0), 0.0);
  EXPECT_EQ(fast_tanh(19.5), 1.0);
  EXPECT_EQ(fast_tanh(1e300), 1.0);
  EXPECT_EQ(fast_tanh(-std::numeric_limits<double>::infinity()), -1.0);
  EXPECT_TRUE(std::isnan(fast_tanh(std::nan(""))));
}

TEST(JointDrive, EncoderCountsAndWraps) {
  JointDriveParams d;
  d.counter_bits = 16;
  // 2π/409600 rad a count: q = 1000 counts' worth from an origin 10 below the wrap.
  const double q = 1000.5 * 6.28318530717958647692 / 409600.0;
  EXPECT_EQ(encoder_counter(d, q, 65526), 990u);  // 65526 + 1000 − 65536
}

TEST(Organ, ContactLossAndRegain) {
  OrganParams o;
  o.stiffness = 800.0;
  o.damping = 0.0;
  o.surface_point_m = Eigen::Vector3d(0, 0, -0.05);
  EXPECT_FALSE(organ_contact(o, Eigen::Vector3d(0, 0, -0.049), Eigen::Vector3d::Zero()).in_contact);
  const auto c = organ_contact(o, Eigen::Vector3d(0.01, 0, -0.053), Eigen::Vector3d::Zero());
  EXPECT_TRUE(c.in_contact);
  EXPECT_NEAR(c.force_on_instrument_N.z(), 800.0 * 0.003, 1e-9);
  EXPECT_NEAR(c.force_on_instrument_N.head<2>().norm(), 0.0, 1e-12);
  // A fast withdrawal: Kelvin–Voigt damping would pull; the tissue only pushes.
  o.damping = 100.0;
  const auto r = organ_contact(o, Eigen::Vector3d(0, 0, -0.051), Eigen::Vector3d(0, 0, 1.0));
  EXPECT_EQ(r.force_on_instrument_N.z(), 0.0);
}

// Tangentially the tissue holds where contact began, until the force would exceed μ F_n.
TEST(Organ, TangentialHoldAndSlip) {
  OrganParams o;
  o.stiffness = 1000.0;
  o.damping = 0.0;
  o.tangential_stiffness = 500.0;
  o.friction_coefficient = 0.5;
  Organ organ(o);
  organ.advance(Eigen::Vector3d(0, 0, -0.002));  // contact begins: anchor here, F_n = 2 N
  auto c = organ.contact(Eigen::Vector3d(0.001, 0, -0.002), Eigen::Vector3d::Zero());
  EXPECT_NEAR(c.force_on_instrument_N.x(), -0.5, 1e-12);  // 500 N/m · 1 mm, under μ F_n = 1 N
  c = organ.contact(Eigen::Vector3d(0.004, 0, -0.002), Eigen::Vector3d::Zero());
  EXPECT_NEAR(c.force_on_instrument_N.x(), -1.0, 1e-12);  // capped at μ F_n
  organ.advance(Eigen::Vector3d(0.004, 0, -0.002));        // slip: the anchor follows to 2 mm behind
  c = organ.contact(Eigen::Vector3d(0.004, 0, -0.002), Eigen::Vector3d::Zero());
  EXPECT_NEAR(c.force_on_instrument_N.x(), -1.0, 1e-12);
  c = organ.contact(Eigen::Vector3d(0.003, 0, -0.002), Eigen::Vector3d::Zero());
  EXPECT_NEAR(c.force_on_instrument_N.x(), -0.5, 1e-12);   // coming back: the spring from the new anchor
  organ.advance(Eigen::Vector3d(0.003, 0, 0.001));         // lift off: contact and anchor lost
  EXPECT_FALSE(organ.contact(Eigen::Vector3d(0.003, 0, 0.001), Eigen::Vector3d::Zero()).in_contact);
}

TEST(Organ, HuntCrossleyIsPowerLaw) {
  OrganParams o;
  o.law = ContactLaw::kHuntCrossley;
  o.stiffness = 2.0e4;  // N/m^1.5
  o.damping = 0.0;
  const auto c = organ_contact(o, Eigen::Vector3d(0, 0, -0.004), Eigen::Vector3d::Zero());
  EXPECT_NEAR(c.force_on_instrument_N.z(), 2.0e4 * std::pow(0.004, 1.5), 1e-9);  // 5.06 N
}

TEST(SurgeonHand, WaypointsAndTremor) {
  SurgeonParams s;
  s.waypoints = {{1.0, Eigen::Vector3d::Zero()}, {3.0, Eigen::Vector3d(0.0, 0.0, -0.01)}};
  const Eigen::Vector3d start(0.1, 0.0, 0.2);
  EXPECT_NEAR((hand_target(s, start, 2.0).position_m - Eigen::Vector3d(0.1, 0.0, 0.195)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(hand_target(s, start, 2.0).velocity_mps.z(), -0.005, 1e-12);
  EXPECT_NEAR((hand_target(s, start, 5.0).position_m - Eigen::Vector3d(0.1, 0.0, 0.19)).norm(), 0.0, 1e-12);
  // Tremor of 100 µm RMS at 10 Hz: the RMS over a whole period is 100 µm.
  s.tremor_rms_m = 100e-6;
  double sq = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double d = (hand_target(s, start, 5.0 + k * 1e-4).position_m - Eigen::Vector3d(0.1, 0.0, 0.19)).norm();
    sq += d * d;
  }
  EXPECT_NEAR(std::sqrt(sq / 1000.0), 100e-6, 1e-7);
}

// A sine on the intended motion: nothing before its start, then A sin(2π f (t − start)) along its
// direction, on top of the waypoints: a quarter period in, A along the direction at rest; at the
// start, at the zero crossing, the speed A 2π f.
TEST(SurgeonHand, SinesOnTopOfTheWaypoints) {
  SurgeonParams s;
  s.waypoints = {{0.0, Eigen::Vector3d::Zero()}, {1.0, Eigen::Vector3d(0.0, 0.0, -0.01)}};
  const Eigen::Vector3d d = Eigen::Vector3d(1.0, 2.0, 2.0) / 3.0;
  s.sines = {{0.5e-3, 0.5, 4.0, d}, {0.3e-3, 1.5, 4.0, Eigen::Vector3d::UnitZ()}};
  const Eigen::Vector3d start(0.1, 0.0, 0.2), held = start + Eigen::Vector3d(0.0, 0.0, -0.01);
  EXPECT_LT((hand_target(s, start, 3.9).position_m - held).norm(), 1e-15);
  EXPECT_LT(hand_target(s, start, 3.9).velocity_mps.norm(), 1e-15);
  constexpr double kPi = 3.14159265358979323846;
  const HandTarget at_start = hand_target(s, start, 4.0);
  EXPECT_LT((at_start.position_m - held).norm(), 1e-15);
  EXPECT_LT((at_start.velocity_mps - (0.5e-3 * kPi * d + 0.3e-3 * 3.0 * kPi * Eigen::Vector3d::UnitZ())).norm(), 1e-15);
  // At 4.5 s: the 0.5 Hz sine a quarter period in (its crest), the 1.5 Hz one three quarters in
  // (its trough), both at rest.
  const HandTarget later = hand_target(s, start, 4.5);
  EXPECT_LT((later.position_m - (held + 0.5e-3 * d - 0.3e-3 * Eigen::Vector3d::UnitZ())).norm(), 1e-15);
  EXPECT_LT(later.velocity_mps.norm(), 1e-15);
}

// The ADC's rounding (written out to avoid a libm call) is std::round clipped to the range:
// halves away from zero, on exact halves, around them, below zero and at the top.
TEST(Adc, CountsAreRoundedAndClipped) {
  const auto reference = [](double x, int top) {
    return static_cast<std::uint16_t>(std::clamp(std::round(x), 0.0, static_cast<double>(top)));
  };
  const double cases[] = {-3.0, -0.5, -0.49999999999999994, -0.0, 0.0, 0.25, 0.49999999999999994, 0.5, 1.5, 2.5,
                          2047.4999999999998, 2047.5, 4094.5, 4094.9, 4095.0, 4095.5, 1e9};
  for (const double x : cases) EXPECT_EQ(adc_counts(x, 4095), reference(x, 4095)) << x;
  for (int i = -20000; i <= 4200000; ++i) {
    const double x = i * 1e-3;
    ASSERT_EQ(adc_counts(x, 4095), reference(x, 4095)) << x;
    ASSERT_EQ(adc_counts(std::nextafter(x, 1e300), 4095), reference(std::nextafter(x, 1e300), 4095)) << x;
    ASSERT_EQ(adc_counts(std::nextafter(x, -1e300), 4095), reference(std::nextafter(x, -1e300), 4095)) << x;
  }
  EXPECT_EQ(adc_counts(std::nan(""), 4095), 0);
}

// The sensor device inverts what the firmware's pipeline computes: its counts, read back with the
// same calibration and offsets, give the wrench to a count's resolution.
TEST(FtSensorDevice, FirmwarePipelineReadsItBack) {
  FtSensorDeviceParams d;
  d.calibration = Eigen::Matrix<double, 6, 6>::Identity() * 12.0;
  d.calibration(0, 1) = 0.8;
  d.carried_mass_kg = 0.05;
  d.carried_com_m = Eigen::Vector3d(0, 0, -0.1);
  const FtSensorDevice dev(d);
  comanip::sim::GaussianNoise rng(1);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::Matrix<double, 6, 1> w;
  w << 1.5, -2.0, 3.0, 0.01, -0.02, 0.005;
  const auto counts = dev.counts(w, R, Eigen::Vector3d(0, 0, -9.81), rng);
  comanip::sensing::FtSensorConfig fw;
  fw.calibration = d.calibration.cast<float>();
  fw.bias_V = d.offset_V.cast<float>();
  fw.volts_per_count = static_cast<float>(d.volts_per_count);
  fw.carried_mass_kg = 0.05f;
  fw.carried_com_m = Eigen::Vector3f(0, 0, -0.1f);
  const auto r = comanip::sensing::read_wrench(fw, counts, R.cast<float>(), Eigen::Vector3f(0, 0, -9.81f));
  EXPECT_FALSE(r.saturated);
  EXPECT_LT((r.wrench_r.cast<double>() - w).head<3>().norm(), 0.03);  // ≈ 12 N/V · 0.8 mV · √3
  EXPECT_LT((r.wrench_r.cast<double>() - w).tail<3>().norm(), 0.03);
}

// Energy balance of the whole plant under drive, organ contact and a hand: the change of stored
// energy equals the work of the drives, the organ and the hand (what is not conserved is the
// integrator's O(dt) error, bounded here to 1 % of the work that flowed).
TEST(RcmPlant, EnergyBalance) {
  RcmPlantParams p;
  p.drives[0].coulomb_friction = 0.0;
  const Eigen::Vector4d q0(0.1, 0.2, 0.0, 0.08);
  p.organ.stiffness = 600.0;
  p.organ.damping = 3.0;
  p.surgeon.stiffness_N_per_m = 2000.0;
  p.surgeon.damping_Ns_per_m = 10.0;
  p.surgeon.waypoints = {{0.0, Eigen::Vector3d::Zero()}, {1.0, Eigen::Vector3d(0.004, 0.0, -0.006)}};
  RcmPlant plant(p, q0);
  plant.organ().params().surface_point_m = plant.tip_m() + Eigen::Vector3d(0, 0, -0.001);
  plant.organ().params().tangential_stiffness = 300.0;
  const double E0 = plant.energy().stored;
  double flow = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * 1e-4;
    const float d = static_cast<float>(0.05 * std::sin(6.0 * t));
    plant.step({d, -d, 0.5f * d, 0.2f * d}, 1e-4);
  }
  const PlantEnergy e = plant.energy();
  flow = std::fabs(e.drive_work) + std::fabs(e.organ_work) + std::fabs(e.surgeon_work);
  const double balance = (e.stored - E0) - (e.drive_work + e.organ_work + e.surgeon_work);
  EXPECT_GT(flow, 0.01);
  EXPECT_LT(std::fabs(balance), 0.01 * flow) << "stored " << e.stored - E0 << " flow " << flow;
  // The drives cannot give more than the bus: the copper loss is the difference.
  EXPECT_GE(e.electrical_in, e.drive_work - 1e-9);
}

// The hand's pure moment m (a couple) loads each joint with the power it does per unit joint rate:
// m·z_i for a revolute joint of axis z_i, nothing on the insertion (τ = J_ωᵀ m). The chain's axes
// by hand (sim_host/plant/rcm_arm_chain.hpp): yaw z_r = (0, 0, 1); pitch the yawed x axis
// (cos q1, sin q1, 0); roll the instrument axis a = Rz(q1) Rx(φ + π) z = (−sin q1 sin φ,
// cos q1 sin φ, −cos φ), φ = θ0 + q2. So, with |m| = M:
//   about the instrument axis (m = M a): τ = M (−cos φ, 0, 1, 0) — the roll joint's M and the
//     yaw's share, the vertical yaw axis's projection on the tilted instrument (none on the
//     pitch axis, which is perpendicular to both);
//   about the yaw axis (m = M z_r):      τ = M (1, 0, −cos φ, 0);
//   about the pitch axis:                τ = M (0, 1, 0, 0).
// The hand's force is zero here (no stiffness, damping, mass or push), so τ_s is the moment's alone.
TEST(RcmPlant, AHandsPureMomentLoadsEachJointAlongItsAxis) {
  RcmPlantParams p = quiet_params();
  p.surgeon.mass_kg = 0.0;
  const Eigen::Vector4d q(0.1, 0.2, 0.3, 0.08);
  const double M = 0.05, phi = p.arm.pitch_tilt_rad + q(1);
  const Eigen::Vector3d yaw_axis(0.0, 0.0, 1.0), pitch_axis(std::cos(q(0)), std::sin(q(0)), 0.0);
  const Eigen::Vector3d instrument(-std::sin(q(0)) * std::sin(phi), std::cos(q(0)) * std::sin(phi), -std::cos(phi));
  const auto tau_of = [&](const Eigen::Vector3d& moment) {
    RcmPlantParams pm = p;
    pm.surgeon.moment_Nm = moment;
    return RcmPlant(pm, q).truth().tau_s;
  };
  const Eigen::Vector4d about_axis = tau_of(M * instrument);
  EXPECT_NEAR(about_axis(0), -M * std::cos(phi), 1e-12);
  EXPECT_NEAR(about_axis(1), 0.0, 1e-12);
  EXPECT_NEAR(about_axis(2), M, 1e-12);
  EXPECT_EQ(about_axis(3), 0.0);
  const Eigen::Vector4d about_yaw = tau_of(M * yaw_axis);
  EXPECT_NEAR(about_yaw(0), M, 1e-12);
  EXPECT_NEAR(about_yaw(1), 0.0, 1e-12);
  EXPECT_NEAR(about_yaw(2), -M * std::cos(phi), 1e-12);
  EXPECT_EQ(about_yaw(3), 0.0);
  const Eigen::Vector4d about_pitch = tau_of(M * pitch_axis);
  EXPECT_NEAR(about_pitch(0), 0.0, 1e-12);
  EXPECT_NEAR(about_pitch(1), M, 1e-12);
  EXPECT_NEAR(about_pitch(2), 0.0, 1e-12);
  EXPECT_EQ(about_pitch(3), 0.0);
  // No moment, no torque: the hand's force alone (here zero).
  EXPECT_EQ(tau_of(Eigen::Vector3d::Zero()), Eigen::Vector4d::Zero());
}

// The moment does work on the arm: the energy balance holds with a twisting, levering hand (the
// moment's power m·ω counted as the surgeon's), as it does with forces alone (EnergyBalance's
// run, with a moment added). The moment's work is more than the balance's tolerance, so leaving
// it out of the bookkeeping, or out of the dynamics, would fail the balance.
TEST(RcmPlant, EnergyBalanceWithAHandMoment) {
  const auto run = [](const Eigen::Vector3d& moment) {
    RcmPlantParams p;
    p.drives[0].coulomb_friction = 0.0;
    p.organ.stiffness = 0.0;
    p.surgeon.stiffness_N_per_m = 2000.0;
    p.surgeon.damping_Ns_per_m = 10.0;
    p.surgeon.waypoints = {{0.0, Eigen::Vector3d::Zero()}, {1.0, Eigen::Vector3d(0.004, 0.0, -0.006)}};
    p.surgeon.moment_Nm = moment;
    RcmPlant plant(p, Eigen::Vector4d(0.1, 0.2, 0.0, 0.08));
    const double E0 = plant.energy().stored;
    for (int k = 0; k < 20000; ++k) {
      const float d = static_cast<float>(0.05 * std::sin(6.0 * k * 1e-4));
      plant.step({d, -d, 0.5f * d, 0.2f * d}, 1e-4);
    }
    PlantEnergy e = plant.energy();
    e.stored -= E0;
    return e;
  };
  const PlantEnergy with = run(Eigen::Vector3d(0.2, -0.1, 0.3)), without = run(Eigen::Vector3d::Zero());
  const double flow = std::fabs(with.drive_work) + std::fabs(with.surgeon_work);
  const double balance = with.stored - (with.drive_work + with.organ_work + with.surgeon_work);
  EXPECT_LT(std::fabs(balance), 0.01 * flow) << "stored " << with.stored << " flow " << flow;
  EXPECT_GT(std::fabs(with.surgeon_work - without.surgeon_work), 0.05 * flow)
      << with.surgeon_work << " vs " << without.surgeon_work;
}

// The organ's and hand's forces are evaluated once per state and kept; moving the organ between
// steps (as the runner does) must still be seen at once, and an integration step moves them on.
TEST(RcmPlant, ForcesFollowTheOrganAndTheState) {
  RcmPlantParams p;
  p.organ.stiffness = 600.0;
  p.surgeon.stiffness_N_per_m = 0.0;
  p.surgeon.damping_Ns_per_m = 0.0;
  RcmPlant plant(p, Eigen::Vector4d(0.1, 0.2, 0.0, 0.08));
  plant.organ().params().outward_normal = Eigen::Vector3d::UnitZ();
  plant.organ().params().surface_point_m = plant.tip_m() + Eigen::Vector3d(0, 0, 0.001);
  const double f1 = plant.truth().organ_force_N.z();
  EXPECT_NEAR(f1, 0.6, 1e-9);  // k δ at rest: 600 N/m × 1 mm
  plant.organ().params().surface_point_m = plant.tip_m() + Eigen::Vector3d(0, 0, 0.002);
  EXPECT_NEAR(plant.truth().organ_force_N.z(), 1.2, 1e-9);
  plant.step({0.0f, 0.0f, 0.0f, 0.0f}, 1e-4);
  const PlantTruth after = plant.truth();
  EXPECT_NE(after.organ_force_N.z(), 1.2);  // the tip has moved (gravity and the push)
  EXPECT_NEAR(after.organ_force_N.z(), 1.2, 0.1);
}

// The hand takes the handle where it is at the grasp, not where it was at the start: an arm that
// has fallen under gravity before the grasp feels no pull at the grasp. With the hand's damping
// and mass at zero its force is K (x_i − x_O2) alone, x_i the grasp point (no waypoints, no
// tremor, no push): exactly zero at the grasp, where an anchor at the start would pull with K times
// the fall; after it, K times the handle's motion since the grasp.
TEST(RcmPlant, HandTakesTheHandleWhereItIs) {
  RcmPlantParams p;
  p.surgeon.grasp_time_s = 0.02;
  p.surgeon.stiffness_N_per_m = 3000.0;
  p.surgeon.damping_Ns_per_m = 0.0;
  p.surgeon.mass_kg = 0.0;
  RcmPlant plant(p, Eigen::Vector4d(0.1, 0.2, 0.0, 0.08));
  const Eigen::Vector3d tip_at_start = plant.tip_m();
  EXPECT_EQ(plant.truth().surgeon_force_N, Eigen::Vector3d::Zero());  // no hand yet
  // Unpowered until the grasp: the arm falls under gravity.
  for (int k = 0; k < 1000 && !(plant.time_s() >= p.surgeon.grasp_time_s); ++k) plant.step({0.0f, 0.0f, 0.0f, 0.0f}, 1e-4);
  const Eigen::Vector3d grasp_point = plant.handle_start_m();
  const double fall_m = (plant.tip_m() - tip_at_start).norm();
  ASSERT_GT(fall_m, 1e-4) << "the test needs the arm to have moved before the grasp";
  EXPECT_LT(plant.truth().surgeon_force_N.norm(), 1e-9) << "fall " << fall_m * 1e3 << " mm";
  // Taken once: the next steps pull the handle back towards the grasp point, with K times the way
  // it has gone since (a step of 0.1 ms at the fall's speed is well under the fall itself).
  plant.step({0.0f, 0.0f, 0.0f, 0.0f}, 1e-4);
  EXPECT_EQ(plant.handle_start_m(), grasp_point);
  const double f = plant.truth().surgeon_force_N.norm();
  EXPECT_GT(f, 0.0);
  EXPECT_LT(f, 0.2 * p.surgeon.stiffness_N_per_m * fall_m);
}

TEST(RcmPlant, SameSeedSameSamples) {
  RcmPlantParams p = quiet_params();
  p.sensor1.noise_V_rms = p.sensor2.noise_V_rms = 2e-3;
  p.drives[1].current_noise_A_rms = 0.01;
  RcmPlant a(p, Eigen::Vector4d(0.1, 0.2, 0.0, 0.08)), b(p, Eigen::Vector4d(0.1, 0.2, 0.0, 0.08));
  p.seed = 2;
  RcmPlant c(p, Eigen::Vector4d(0.1, 0.2, 0.0, 0.08));
  bool differs = false;
  for (std::uint32_t k = 0; k < 100; ++k) {
    const auto sa = a.sample(k), sb = b.sample(k), sc = c.sample(k);
    EXPECT_EQ(sa.sensor1_counts, sb.sensor1_counts);
    EXPECT_EQ(sa.sensor2_counts, sb.sensor2_counts);
    EXPECT_EQ(sa.motor_current_counts, sb.motor_current_counts);
    differs = differs || sa.sensor1_counts != sc.sensor1_counts;
    a.step({0.01f, 0, 0, 0}, 1e-4);
    b.step({0.01f, 0, 0, 0}, 1e-4);
    c.step({0.01f, 0, 0, 0}, 1e-4);
  }
  EXPECT_TRUE(differs);
}
