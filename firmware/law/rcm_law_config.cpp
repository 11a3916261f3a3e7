// The float law's main-loop side (rcm_law.cpp has the list of what is where, and why) and the
// reference parameter set.
#include "firmware/law/rcm_law.hpp"

namespace comanip::law {

template ParamError RcmLaw::stage(const RcmLaw::Params&, float);
template ParamError RcmLaw::stage(const RcmLaw::Params&, const BetaRampSpec&);
template bool RcmLaw::commit();
template bool RcmLaw::commit_pending() const;
template bool RcmLaw::configured() const;
template const RcmLaw::Params& RcmLaw::active_params() const;
template float RcmLaw::beta_now() const;
template bool RcmLaw::beta_ramping() const;
template const BetaRamp<RcmLaw::n>& RcmLaw::beta_ramp() const;
template const RcmArm& RcmLaw::arm() const;

namespace {

// A Nano17-class sensor behind a 12-bit ADC: ±1.65 V of gauge signal spans ±20 N and ±0.12 N·m.
// Real gauges are coupled (the calibration matrix is dense); a fixed ±8 % cross-coupling stands for
// that here so that no test can pass by treating the matrix as diagonal.
sensing::FtSensorConfig nano17_class_sensor(float carried_mass_kg, const sensing::Vec3f& com_m) {
  sensing::FtSensorConfig s;
  const float force_per_V = 20.0f / 1.65f;
  const float moment_per_V = 0.12f / 1.65f;
  // Row by row; a table rather than Eigen's comma initialiser, which the board builds as 36 calls.
  static constexpr float kCoupling[36] = {
      1.00f,  0.05f,  -0.03f, 0.02f,  0.00f,  -0.04f,  //
      -0.04f, 1.00f,  0.06f,  0.00f,  -0.02f, 0.03f,   //
      0.02f,  -0.05f, 1.00f,  0.04f,  0.03f,  0.00f,   //
      0.00f,  0.03f,  -0.02f, 1.00f,  0.08f,  -0.01f,  //
      0.03f,  0.00f,  0.04f,  -0.06f, 1.00f,  0.02f,   //
      -0.02f, 0.04f,  0.00f,  0.01f,  -0.03f, 1.00f};
  const sensing::Mat6f coupling = Eigen::Map<const Eigen::Matrix<float, 6, 6, Eigen::RowMajor>>(kCoupling);
  sensing::Vec6f scale;
  scale << force_per_V, force_per_V, force_per_V, moment_per_V, moment_per_V, moment_per_V;
  s.calibration = scale.asDiagonal() * coupling;
  s.volts_per_count = 3.3f / 4096.0f;
  s.bias_V = sensing::Vec6f::Constant(1.65f);
  s.carried_mass_kg = carried_mass_kg;
  s.carried_com_m = com_m;
  return s;
}

}  // namespace

RcmParams reference_rcm_params() {
  RcmParams p;
  auto& c = p.config;
  c.control_rate_Hz = 10000.0f;
  c.tick_rate_Hz = 10000.0f;
  c.arm = arm::RcmArmParams<float>{};
  // Sensor 1 carries the instrument's distal part (its COM 12 cm up the axis from the tip O1);
  // sensor 2 the handle (COM 2 cm off O2). The instrument frame's z is the axis, tip-ward.
  c.sensor1 = nano17_class_sensor(0.05f, sensing::Vec3f(0.0f, 0.0f, -0.12f));
  c.sensor2 = nano17_class_sensor(0.08f, sensing::Vec3f(0.02f, 0.0f, 0.0f));
  // Motors: k_t 20 mN·m/A, 4 Ω, 1:100 gears on the rotations; the insertion through a 1:10 gear
  // and a 20 mm capstan (500 motor rad per m). Encoders: 1024 lines ×4 on the motor shaft.
  // The transmissions are chosen so that the electrical damping (N k_t)²/R stays modest (1 N·m·s/rad,
  // 25 N·s/m): the law cancels it with the estimated q̇, whose lag τ leaves an inertia (N k_t)²τ/R
  // that must stay far below the joint's own (docs/control-law.md).
  constexpr float kTwoPi = 6.28318530717958647692f;
  const float counts_per_motor_rev = 4096.0f;
  for (std::size_t j = 0; j < 3; ++j) {
    c.motors[j] = control::MotorConfig{4.0f, 0.02f, 100.0f, 3.0f, 10.0f / 4096.0f, 2048.0f, 1.0e-6f};
    // TIM2 (32-bit) serves joint 1, TIM3/TIM4 (16-bit) joints 2 and 3, TIM5 (32-bit) joint 4.
    c.encoders[j] = encoders::EncoderConfig{j == 0 ? std::uint8_t{32} : std::uint8_t{16},
                                            kTwoPi / (counts_per_motor_rev * 100.0f)};
  }
  const float capstan_rad_per_m = 500.0f;
  c.motors[3] = control::MotorConfig{4.0f, 0.02f, capstan_rad_per_m, 3.0f, 10.0f / 4096.0f, 2048.0f, 1.0e-6f};
  c.encoders[3] = encoders::EncoderConfig{32, kTwoPi / (counts_per_motor_rev * capstan_rad_per_m)};

  // Gains chosen to pass the passivity conditions with G(s) in the loop (docs/passivity.md) for every
  // β in range, with margin, over the workspace: Y_e needs (1 + K_p) B ≥ K_i M; Y_u, with the
  // low-pass G of cutoff ω_c, needs about B ≥ β (1 + K_p) ω_c M, which is what limits K_p and the
  // cutoff (M: ≈0.08 / 0.06 / 0.0105 kg·m² and 0.6 kg, rotors included). A 2 Hz cutoff also takes
  // 8–12 Hz tremor down by 4–6×.
  auto& g = p.gains;
  g.beta = 1.0f;
  g.kp = {0.5f, 0.5f, 0.5f, 0.5f};
  g.ki_per_s = {5.0f, 5.0f, 5.0f, 5.0f};
  g.damping = {2.0f, 2.0f, 0.3f, 20.0f};  // N·m·s/rad ×3, N·s/m
  g.filter_cutoff_Hz = {2.0f, 2.0f, 2.0f, 2.0f};
  g.torque_limit = {3.0f, 3.0f, 0.5f, 20.0f};  // N·m ×3, N
  g.organ_force_limit_N = 10.0f;
  return p;
}

}  // namespace comanip::law
