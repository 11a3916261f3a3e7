// The law as a whole (law/comanip_law.hpp): parameter staging and swapping, what one step computes
// from raw samples, its status reports and safe outputs, and the fixed-point build against float.
// The samples come from the simulator's device models (sim_host/plant: the sensors' physics,
// written apart from the firmware's pipeline), which is why this test lives with the simulator's.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "firmware/law/rcm_law.hpp"
#include "sim_host/plant/ft_sensor_device.hpp"
#include "sim_host/plant/rcm_plant.hpp"
#include "sim_host/plant/reference_plant.hpp"

using namespace comanip;
using law::RcmLaw;
using law::RcmParams;

namespace {

const Eigen::Vector4f kQ0(0.1f, 0.2f, 0.05f, 0.08f);

// A massless arm with weightless sensor loads: at rest the law's only torques come from the
// wrenches, which keeps the hand computations short.
RcmParams massless_params() {
  auto p = law::reference_rcm_params();
  auto& a = p.config.arm;
  a.pitch_mass_kg = a.roll_mass_kg = a.insertion_mass_kg = 0.0f;
  p.config.sensor1.carried_mass_kg = p.config.sensor2.carried_mass_kg = 0.0f;
  return p;
}

// The physical sensor the configuration describes, noiseless: the simulator's device model,
// written from the physics (weight of the carried body, inverse calibration, ADC), not from the
// firmware's pipeline.
sensing::GaugeCounts sensor_counts(const sensing::FtSensorConfig& c, const Eigen::Matrix<double, 6, 1>& external_r,
                                   const Eigen::Matrix3d& R, const Eigen::Vector3d& g) {
  sim::GaussianNoise unused(1);
  return sim::FtSensorDevice(sim::sensor_device_for(c)).counts(external_r, R, g, unused);
}

// A sample at pose kQ0 (encoders at zero counts), the given wrenches on the instrument (in F_r:
// organ's at O1, surgeon's at O2), motors at rest and a 24 V bus.
law::RawSample<4> sample_with(const RcmParams& p, const Eigen::Matrix<double, 6, 1>& organ_O1,
                              const Eigen::Matrix<double, 6, 1>& surgeon_O2, std::uint32_t tick) {
  const arm::RcmArm4<double> arm(arm::cast_params<double>(p.config.arm));
  const auto k = arm.kinematics(kQ0.cast<double>());
  const Eigen::Vector3d g = p.config.arm.gravity_mps2.cast<double>();
  law::RawSample<4> s;
  s.sensor1_counts = sensor_counts(p.config.sensor1, organ_O1, k.R_sensor1, g);
  s.sensor2_counts = sensor_counts(p.config.sensor2, surgeon_O2, k.R_sensor2, g);
  s.motor_current_counts.fill(2048);
  s.bus_voltage_counts = static_cast<std::uint16_t>(std::lround(24.0 / static_cast<double>(p.config.bus_volts_per_count)));
  s.tick = tick;
  return s;
}

Eigen::Matrix<double, 6, 1> wrench(double fx, double fy, double fz, double mx, double my, double mz) {
  Eigen::Matrix<double, 6, 1> w;
  w << fx, fy, fz, mx, my, mz;
  return w;
}

void configure(RcmLaw& law, const RcmParams& p, const law::RawSample<4>& first) {
  ASSERT_FALSE(static_cast<bool>(law.stage(p)));
  ASSERT_TRUE(law.commit());
  law.reset(first, kQ0);
}

}  // namespace

TEST(ComanipLaw, UnconfiguredLawCommandsNothing) {
  RcmLaw law;
  const auto p = law::reference_rcm_params();
  const auto s = sample_with(p, wrench(0, 0, 0, 0, 0, 0), wrench(0, 0, -3, 0, 0, 0), 1);
  auto out = law.step(s);
  EXPECT_EQ(out.telemetry.status, law::kNotConfigured);
  for (const float d : out.duty) EXPECT_EQ(d, 0.0f);
  // Staged but not committed: still nothing.
  ASSERT_FALSE(static_cast<bool>(law.stage(p)));
  out = law.step(s);
  EXPECT_EQ(out.telemetry.status, law::kNotConfigured);
  // Committed but the encoders not referenced: nothing either.
  ASSERT_TRUE(law.commit());
  out = law.step(s);
  EXPECT_EQ(out.telemetry.status, law::kNotReset);
  for (const float d : out.duty) EXPECT_EQ(d, 0.0f);
}

TEST(ComanipLaw, RefusedSetLeavesThePreviousInForce) {
  RcmLaw law;
  auto p = law::reference_rcm_params();
  p.gains.beta = 0.5f;
  const auto s = sample_with(p, wrench(0, 0, 0, 0, 0, 0), wrench(0, 0, 0, 0, 0, 0), 1);
  configure(law, p, s);
  (void)law.step(s);
  auto bad = p;
  bad.gains.beta = 2.0f;
  const auto e = law.stage(bad);
  EXPECT_EQ(e.code, law::ParamErrorCode::kOutOfRange);
  EXPECT_STREQ(e.name, "beta");
  EXPECT_FALSE(law.commit());  // nothing staged
  EXPECT_EQ(law.active_params().gains.beta, 0.5f);
  auto s2 = s;
  s2.tick = 2;
  EXPECT_EQ(law.step(s2).telemetry.beta, 0.5f);
}

TEST(ComanipLaw, StagingWhileASwapIsPendingIsRefused) {
  RcmLaw law;
  auto p = law::reference_rcm_params();
  ASSERT_FALSE(static_cast<bool>(law.stage(p)));
  ASSERT_TRUE(law.commit());
  EXPECT_EQ(law.stage(p).code, law::ParamErrorCode::kBusy);
  (void)law.step(sample_with(p, wrench(0, 0, 0, 0, 0, 0), wrench(0, 0, 0, 0, 0, 0), 1));
  EXPECT_FALSE(static_cast<bool>(law.stage(p)));
}

// One step from rest, a massless arm, the surgeon's wrench w at O2 and no organ contact:
//   τ_s = Jᵀ T12 w,  τ_d = β α τ_s,  ε = τ_d,  τ = τ_d + K_p ε + K_i T ε = (1 + K_p + K_i T) β α τ_s,
//   duty = R τ / (N k_t V_bus).
// τ_s is computed here from J and the transport written out by hand (m_O1 = m_O2 − O2O1 × f).
TEST(ComanipLaw, OneStepComposesTheLaw) {
  auto p = massless_params();
  p.gains.beta = 0.5f;
  const auto w_s = wrench(1.0, -2.0, -6.0, 0.02, 0.01, -0.01);
  RcmLaw law;
  configure(law, p, sample_with(p, wrench(0, 0, 0, 0, 0, 0), wrench(0, 0, 0, 0, 0, 0), 0));
  const auto out = law.step(sample_with(p, wrench(0, 0, 0, 0, 0, 0), w_s, 1));
  EXPECT_EQ(out.telemetry.status, 0u);

  const arm::RcmArm4<double> arm(arm::cast_params<double>(p.config.arm));
  const auto k = arm.kinematics(kQ0.cast<double>());
  Eigen::Matrix<double, 6, 1> w_u = w_s;
  w_u.tail<3>() -= k.o2_to_o1_m.cross(w_s.head<3>());
  const Eigen::Vector4d tau_s = k.jacobian.transpose() * w_u;
  const double alpha = 1.0 - std::exp(-2.0 * 3.14159265358979 * static_cast<double>(p.gains.filter_cutoff_Hz[0]) * 1e-4);
  for (int j = 0; j < 4; ++j) {
    const auto i = static_cast<std::size_t>(j);
    // Sensor quantisation: ~10 mN and ~0.06 mN·m a count through J: 1 % plus a floor.
    const double tol = 0.01 * std::fabs(tau_s(j)) + 2e-3;
    EXPECT_NEAR(static_cast<double>(out.telemetry.tau_s[i]), tau_s(j), tol) << j;
    const double expected_tau =
        (1.0 + static_cast<double>(p.gains.kp[i]) + static_cast<double>(p.gains.ki_per_s[i]) * 1e-4) *
        0.5 * alpha * tau_s(j);
    EXPECT_NEAR(static_cast<double>(out.telemetry.tau[i]), expected_tau, alpha * tol * 2.0) << j;
    const auto& m = p.config.motors[i];
    const double bus_V = static_cast<double>(out.telemetry.bus_V);
    EXPECT_NEAR(static_cast<double>(out.duty[i]),
                static_cast<double>(m.resistance_ohm) * static_cast<double>(out.telemetry.tau[i]) /
                    (static_cast<double>(m.gear_ratio) * static_cast<double>(m.torque_constant_NmA) * bus_V),
                1e-6)
        << j;
  }
  EXPECT_NEAR(static_cast<double>(out.telemetry.bus_V), 24.0, 0.02);
}

// A β change between steps scales τ_d at once and keeps the filter's state (no reset, no jump
// of the filtered surgeon torque).
TEST(ComanipLaw, BetaSwapKeepsFilterState) {
  auto p = massless_params();
  const auto w_s = wrench(0.0, 0.0, -4.0, 0.0, 0.0, 0.0);
  RcmLaw law;
  configure(law, p, sample_with(p, wrench(0, 0, 0, 0, 0, 0), wrench(0, 0, 0, 0, 0, 0), 0));
  std::uint32_t tick = 0;
  law::Telemetry<4> before{};
  for (int k = 0; k < 300; ++k) before = law.step(sample_with(p, wrench(0, 0, 0, 0, 0, 0), w_s, ++tick)).telemetry;
  p.gains.beta = 0.5f;
  ASSERT_FALSE(static_cast<bool>(law.stage(p)));
  ASSERT_TRUE(law.commit());
  const auto after = law.step(sample_with(p, wrench(0, 0, 0, 0, 0, 0), w_s, ++tick)).telemetry;
  const double alpha = 1.0 - std::exp(-2.0 * 3.14159265358979 * static_cast<double>(p.gains.filter_cutoff_Hz[0]) * 1e-4);
  for (std::size_t j = 0; j < 4; ++j) {
    // filtered[k+1] = filtered[k] + α(τ_s − filtered[k]), with filtered[k] = τ_d[k]/1.
    const double f_next = static_cast<double>(before.tau_d[j]) +
                          alpha * (static_cast<double>(after.tau_s[j]) - static_cast<double>(before.tau_d[j]));
    EXPECT_NEAR(static_cast<double>(after.tau_d[j]), 0.5 * f_next, 1e-6) << j;
  }
}

// A set staged with a β ramp moves β linearly over the ramp's steps, from the β in force to the
// set's: β_k = β_0 + (β_1 − β_0)·k/N, exactly β_1 at step N; τ_d = β_k·(the filtered surgeon
// torque) at every step; a gain change during the ramp to the same β lets the ramp run on.
TEST(ComanipLaw, BetaRampIsLinearOverItsSteps) {
  auto p = massless_params();
  const auto w_s = wrench(0.0, 0.0, -4.0, 0.0, 0.0, 0.0);
  RcmLaw law;
  configure(law, p, sample_with(p, wrench(0, 0, 0, 0, 0, 0), wrench(0, 0, 0, 0, 0, 0), 0));
  std::uint32_t tick = 0;
  const auto sample = [&] { return sample_with(p, wrench(0, 0, 0, 0, 0, 0), w_s, ++tick); };
  law::Telemetry<4> prev{};
  for (int k = 0; k < 300; ++k) prev = law.step(sample()).telemetry;
  EXPECT_FLOAT_EQ(law.beta_now(), 1.0f);

  const int N = 100;  // 10 ms at 10 kHz
  p.gains.beta = 0.25f;
  ASSERT_FALSE(static_cast<bool>(law.stage(p, 0.01f)));
  ASSERT_TRUE(law.commit());
  const double alpha = 1.0 - std::exp(-2.0 * 3.14159265358979 * static_cast<double>(p.gains.filter_cutoff_Hz[0]) * 1e-4);
  // The filtered surgeon torque, from the first step's τ_d at β = 1 (τ_d = filtered).
  std::array<double, 4> filtered{};
  for (std::size_t j = 0; j < 4; ++j) filtered[j] = static_cast<double>(prev.tau_d[j]);
  for (int k = 1; k <= N + 5; ++k) {
    if (k == N / 2) {  // K_p changes half-way; β's ramp must not restart or jump
      p.gains.kp[0] = 0.6f;
      ASSERT_FALSE(static_cast<bool>(law.stage(p)));
      ASSERT_TRUE(law.commit());
    }
    const auto t = law.step(sample()).telemetry;
    const double beta = k >= N ? 0.25 : 1.0 + (0.25 - 1.0) * k / static_cast<double>(N);
    ASSERT_NEAR(static_cast<double>(t.beta), beta, 1e-6) << k;
    EXPECT_EQ(law.beta_ramping(), k < N) << k;
    for (std::size_t j = 0; j < 4; ++j) {
      filtered[j] += alpha * (static_cast<double>(t.tau_s[j]) - filtered[j]);
      EXPECT_NEAR(static_cast<double>(t.tau_d[j]), beta * filtered[j], 1e-5 + 1e-5 * std::fabs(filtered[j])) << k << " " << j;
    }
  }
  EXPECT_EQ(law.beta_now(), 0.25f);

  // A ramp of zero steps is the paper's step.
  p.gains.beta = 0.5f;
  ASSERT_FALSE(static_cast<bool>(law.stage(p, 0.0f)));
  ASSERT_TRUE(law.commit());
  EXPECT_FLOAT_EQ(law.step(sample()).telemetry.beta, 0.5f);
  EXPECT_FALSE(law.beta_ramping());
}

TEST(ComanipLaw, ReportsSaturatedSensors) {
  const auto p = law::reference_rcm_params();
  RcmLaw law;
  auto s = sample_with(p, wrench(0, 0, 0, 0, 0, 0), wrench(0, 0, 0, 0, 0, 0), 0);
  configure(law, p, s);
  s.tick = 1;
  s.sensor1_counts[2] = 4095;  // a gauge at the top rail (overload, or a broken wire pulled up)
  EXPECT_TRUE(law.step(s).telemetry.status & law::kSensor1Saturated);
  s.tick = 2;
  s.sensor1_counts[2] = 2048;
  s.sensor2_counts[5] = 0;  // cable off: pulled to ground
  const auto st = law.step(s).telemetry.status;
  EXPECT_TRUE(st & law::kSensor2Saturated);
  EXPECT_FALSE(st & law::kSensor1Saturated);
}

TEST(ComanipLaw, UndervoltageCommandsNothing) {
  const auto p = law::reference_rcm_params();
  RcmLaw law;
  auto s = sample_with(p, wrench(0, 0, 0, 0, 0, 0), wrench(0, 0, -5, 0, 0, 0), 0);
  configure(law, p, s);
  s.tick = 1;
  s.bus_voltage_counts = 100;  // ~0.9 V: the bus is gone
  // ... while the joints move both ways (the torque range then sits at each joint's back-EMF torque)
  const std::array<std::int32_t, 4> moved{40, -777, 1234, -95};
  for (std::size_t j = 0; j < 4; ++j) s.encoder_counts[j] += static_cast<std::uint32_t>(moved[j]);
  const auto out = law.step(s);
  EXPECT_TRUE(out.telemetry.status & law::kBusUndervoltage);
  for (const float d : out.duty) {
    EXPECT_EQ(d, 0.0f);
    EXPECT_FALSE(std::signbit(d));  // +0, in the record as in the outputs
  }
  for (const float d : out.telemetry.duty) {
    EXPECT_EQ(d, 0.0f);
    EXPECT_FALSE(std::signbit(d));
  }
}

TEST(ComanipLaw, ReportsOverCurrentAndIrregularTicks) {
  const auto p = law::reference_rcm_params();
  RcmLaw law;
  auto s = sample_with(p, wrench(0, 0, 0, 0, 0, 0), wrench(0, 0, 0, 0, 0, 0), 0);
  configure(law, p, s);
  s.tick = 1;
  EXPECT_FALSE(law.step(s).telemetry.status & (law::kOverCurrent | law::kTickIrregular));
  s.tick = 3;  // a period was missed
  s.motor_current_counts[1] = 2048 + 1400;  // 3.4 A > 3 A
  const auto st = law.step(s).telemetry.status;
  EXPECT_TRUE(st & law::kTickIrregular);
  EXPECT_TRUE(st & law::kOverCurrent);
}

// The organ-force ceiling. A surgeon pushing 12 N on the handle commands, at β = 1, the tip force
// whose joint torques equal those of the handle force: through the fulcrum's lever that is more
// than 12 N. Expected value from the handle's translational Jacobian by finite differences of
// O2(q) = O1 − O2O1 (virtual work: J_v1ᵀ f_tip = J_v2ᵀ f_s), not from T12. With a 4 N ceiling, τ_d
// is scaled so that the commanded tip force is 4 N.
TEST(ComanipLaw, OrganForceCeilingLimitsTheCommandedForce) {
  auto p = massless_params();
  p.gains.organ_force_limit_N = 4.0f;
  p.gains.filter_cutoff_Hz = {200.0f, 200.0f, 200.0f, 200.0f};  // reach steady τ_d quickly
  const auto w_s = wrench(0.0, 0.0, -12.0, 0.0, 0.0, 0.0);
  const arm::RcmArm4<double> arm_d(arm::cast_params<double>(p.config.arm));
  Eigen::Matrix<double, 3, 4> J_o2;
  for (int j = 0; j < 4; ++j) {
    Eigen::Vector4d dq = Eigen::Vector4d::Zero();
    dq(j) = 1e-6;
    const auto kp = arm_d.kinematics(kQ0.cast<double>() + dq), km = arm_d.kinematics(kQ0.cast<double>() - dq);
    J_o2.col(j) = ((kp.tip_m - kp.o2_to_o1_m) - (km.tip_m - km.o2_to_o1_m)) / 2e-6;
  }
  const Eigen::Matrix<double, 3, 4> J_o1 = arm_d.kinematics(kQ0.cast<double>()).jacobian.topRows<3>();
  const Eigen::Vector3d f_tip = (J_o1 * J_o1.transpose()).inverse() * (J_o1 * (J_o2.transpose() * w_s.head<3>()));
  ASSERT_GT(f_tip.norm(), 12.0);
  RcmLaw law;
  configure(law, p, sample_with(p, wrench(0, 0, 0, 0, 0, 0), wrench(0, 0, 0, 0, 0, 0), 0));
  law::Telemetry<4> t{};
  for (std::uint32_t k = 1; k <= 200; ++k) t = law.step(sample_with(p, wrench(0, 0, 0, 0, 0, 0), w_s, k)).telemetry;
  EXPECT_TRUE(t.status & law::kForceCeiling);
  EXPECT_NEAR(static_cast<double>(t.tip_force_command_N), f_tip.norm(), 0.01 * f_tip.norm());
  // The commanded force after scaling, recomputed from τ_d through the tip force definition.
  const arm::RcmArm4<float> arm(p.config.arm);
  const auto k = arm.kinematics(kQ0);
  const Eigen::Matrix<float, 3, 4> Jv = k.jacobian.topRows<3>();
  const Eigen::Vector4f tau_d(t.tau_d[0], t.tau_d[1], t.tau_d[2], t.tau_d[3]);
  const Eigen::Vector3f f = (Jv * Jv.transpose()).inverse() * (Jv * tau_d);
  EXPECT_NEAR(f.norm(), 4.0f, 0.01f);
}

// The fixed-point build of the per-joint path against float, on the same 2 s of samples recorded
// from a closed loop (surgeon pushing into a spring organ, the simulator's plant). Bound on the
// duty: 2e-4, i.e. the 2e-4 N·m of the joint-channel test through R/(N k_t V_bus) ≤ 1.
TEST(ComanipLaw, FixedPointBuildTracksFloat) {
  const auto p = law::reference_rcm_params();
  auto pp = sim::reference_plant(p);
  const Eigen::Vector4d q0 = kQ0.cast<double>();
  pp.surgeon.stiffness_N_per_m = pp.surgeon.damping_Ns_per_m = pp.surgeon.mass_kg = 0.0;
  pp.surgeon.push_N = Eigen::Vector3d(0.4, -0.3, -1.5);
  pp.organ.stiffness = 800.0;
  sim::RcmPlant world(pp, q0);
  world.organ().params().surface_point_m = world.tip_m();
  world.organ().params().outward_normal = (world.handle_start_m() - world.tip_m()).normalized();
  RcmLaw lf;
  law::RcmLawFixed lq;
  const auto first = world.sample(0);
  ASSERT_FALSE(static_cast<bool>(lf.stage(p)));
  ASSERT_FALSE(static_cast<bool>(lq.stage(p)));
  lf.commit();
  lq.commit();
  lf.reset(first, kQ0);
  lq.reset(first, kQ0);
  float worst_duty = 0.0f, worst_tau = 0.0f;
  std::array<float, 4> applied{};
  for (std::uint32_t k = 1; k <= 20000; ++k) {
    const auto s = world.sample(k);
    const auto a = lf.step(s);
    const auto b = lq.step(s);
    for (std::size_t j = 0; j < 4; ++j) {
      worst_duty = std::fmax(worst_duty, std::fabs(a.duty[j] - b.duty[j]));
      worst_tau = std::fmax(worst_tau, std::fabs(a.telemetry.tau[j] - b.telemetry.tau[j]));
    }
    world.step(applied, 1e-4);  // one period of actuation delay, as on the board
    applied = a.duty;
  }
  std::printf("fixed vs float law over 2 s: worst |Δduty| %.3g, worst |Δτ| %.3g\n",
              static_cast<double>(worst_duty), static_cast<double>(worst_tau));
  EXPECT_LT(worst_duty, 2e-4f);
  EXPECT_LT(worst_tau, 2e-3f);
}
