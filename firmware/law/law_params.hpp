#pragma once
// The law's parameters, in two groups:
//  - Gains: what an experimenter tunes live (β, C_τ, B, G's cutoff, the limits). Each is defined
//    once in the GainSpec constants below (name, unit, range); the range checks walk them through
//    for_each_gain(), and the CAN protocol, the DBC and the docs are to follow from the same walk.
//  - LawConfig: what describes the hardware (sensor calibration, carried weights, geometry, motors,
//    encoders, rates), loaded from a file and changed rarely.
// A parameter set is validated as a whole (validate()) before it can be committed.
#include <array>
#include <cmath>
#include <cstdint>

#include "firmware/control/motor_model.hpp"
#include "firmware/encoders/joint_encoder.hpp"
#include "firmware/math/near_whole.hpp"
#include "firmware/sensing/ft_sensor.hpp"
#include "firmware/sensing/tare.hpp"

namespace comanip::law {

struct GainSpec {
  const char* name;
  const char* unit;
  float min;
  float max;
  bool per_joint;
};

// Ranges: what a parameter may be set to at all. Whether a whole set is safe is the passivity
// gate's question (the Passivity issue), asked on top of these.
inline constexpr GainSpec kBetaSpec{"beta", "1", 0.01f, 1.0f, false};  // 1/β up to 100
inline constexpr GainSpec kKpSpec{"kp", "1", 0.0f, 50.0f, true};
inline constexpr GainSpec kKiSpec{"ki", "1/s", 0.0f, 2000.0f, true};
inline constexpr GainSpec kDampingSpec{"damping", "N.m.s/rad | N.s/m", 0.001f, 100.0f, true};
inline constexpr GainSpec kCutoffSpec{"filter_cutoff", "Hz", 0.1f, 200.0f, true};
inline constexpr GainSpec kTorqueLimitSpec{"torque_limit", "N.m | N", 0.0f, 100.0f, true};
inline constexpr GainSpec kOrganForceSpec{"organ_force_limit", "N", 0.1f, 40.0f, false};

template <int n>
struct Gains {
  using Joint = std::array<float, static_cast<std::size_t>(n)>;
  static Joint all(float v) {
    Joint j{};
    j.fill(v);
    return j;
  }
  float beta = 1.0f;                   // β ∈ (0, 1]
  Joint kp = all(1.0f);                // K_p (diagonal)
  Joint ki_per_s = all(20.0f);         // K_i (diagonal)
  Joint damping = all(0.5f);           // B (diagonal)
  Joint filter_cutoff_Hz = all(5.0f);  // G(s) = ω_c/(s + ω_c), ω_c = 2π f_c
  Joint torque_limit = all(3.0f);      // |τ| ≤ this, per joint (N·m or N)
  float organ_force_limit_N = 10.0f;   // |commanded tip force| ≤ this
};

// Visits every gain with its spec: f(const GainSpec&, value&, int joint), joint −1 for a scalar
// gain. The one place that names them all.
template <int n, class G, class F>
void for_each_gain(G& g, F&& f) {
  f(kBetaSpec, g.beta, -1);
  for (int j = 0; j < n; ++j) {
    const auto i = static_cast<std::size_t>(j);
    f(kKpSpec, g.kp[i], j);
    f(kKiSpec, g.ki_per_s[i], j);
    f(kDampingSpec, g.damping[i], j);
    f(kCutoffSpec, g.filter_cutoff_Hz[i], j);
    f(kTorqueLimitSpec, g.torque_limit[i], j);
  }
  f(kOrganForceSpec, g.organ_force_limit_N, -1);
}

template <int n, class ArmParams>
struct LawConfig {
  float control_rate_Hz = 10000.0f;  // the step's rate
  float tick_rate_Hz = 10000.0f;     // rate of RawSample::tick; a whole multiple of the control rate
  ArmParams arm{};
  sensing::FtSensorConfig sensor1{};  // organ side, point O1
  sensing::FtSensorConfig sensor2{};  // handle, point O2
  std::array<encoders::EncoderConfig, static_cast<std::size_t>(n)> encoders{};
  std::array<control::MotorConfig, static_cast<std::size_t>(n)> motors{};
  float velocity_cutoff_Hz = 150.0f;                    // q̇ estimate's low-pass
  float bus_volts_per_count = 3.3f * 11.0f / 4096.0f;  // ADC3 behind a 1:11 divider
  float bus_undervoltage_V = 10.0f;                    // below this no duty is computed
  float duty_limit = 0.95f;                            // bootstrap-capacitor headroom
};

template <int n, class ArmParams>
struct LawParams {
  // Out of line: a set's defaults are a few hundred stores, and the board default-constructs
  // four sets before main (the law's two, the application's in-force and staged ones), which GCC
  // otherwise inlines each time (1.9 KB of the board's flash).
  [[gnu::noinline]] LawParams() noexcept {}
  Gains<n> gains{};
  LawConfig<n, ArmParams> config{};
};

enum class ParamErrorCode : std::uint8_t {
  kOk = 0,
  kNotFinite,     // NaN or Inf
  kOutOfRange,    // outside the spec's range
  kInconsistent,  // in range alone, but not with the rest of the set (the error names which)
  kBusy,          // a staged set is still waiting to be swapped in
};

struct ParamError {
  ParamErrorCode code = ParamErrorCode::kOk;
  const char* name = "";  // the offending parameter
  int joint = -1;         // its joint, or −1
  explicit operator bool() const { return code != ParamErrorCode::kOk; }
};

inline const char* describe(ParamErrorCode c) {
  switch (c) {
    case ParamErrorCode::kOk: return "ok";
    case ParamErrorCode::kNotFinite: return "not a finite number";
    case ParamErrorCode::kOutOfRange: return "out of range";
    case ParamErrorCode::kInconsistent: return "inconsistent with the rest of the set";
    case ParamErrorCode::kBusy: return "a staged parameter set is still waiting to be applied";
  }
  return "unknown";
}

template <int n>
ParamError validate_gains(const Gains<n>& g) {
  ParamError err{};
  for_each_gain<n>(g, [&err](const GainSpec& s, const float& v, int joint) {
    if (err) return;
    if (!std::isfinite(v)) {
      err = {ParamErrorCode::kNotFinite, s.name, joint};
    } else if (v < s.min || v > s.max) {
      err = {ParamErrorCode::kOutOfRange, s.name, joint};
    }
  });
  return err;
}

namespace detail {
inline bool finite_positive(float v) { return std::isfinite(v) && v > 0.0f; }

inline ParamError validate_sensor(const sensing::FtSensorConfig& s, const char* name) {
  if (!s.calibration.allFinite() || !s.bias_V.allFinite() || !s.carried_com_m.allFinite() ||
      !std::isfinite(s.carried_mass_kg) || s.carried_mass_kg < 0.0f ||
      !finite_positive(s.volts_per_count) ||
      2u * s.rail_margin_counts >= s.adc_full_scale_counts) {
    return {ParamErrorCode::kOutOfRange, name, -1};
  }
  // A calibration matrix that cannot be inverted cannot be tared against.
  if (!sensing::calibration_invertible(s.calibration)) {
    return {ParamErrorCode::kInconsistent, name, -1};
  }
  return {};
}

inline ParamError validate_joint_hardware(const control::MotorConfig& m,
                                          const encoders::EncoderConfig& e, int j) {
  if (!finite_positive(m.resistance_ohm)) return {ParamErrorCode::kOutOfRange, "motor_resistance_ohm", j};
  if (!finite_positive(m.torque_constant_NmA))
    return {ParamErrorCode::kOutOfRange, "motor_torque_constant_NmA", j};
  if (!std::isfinite(m.gear_ratio) || std::fabs(m.gear_ratio) < 1e-3f)
    return {ParamErrorCode::kOutOfRange, "gear_ratio", j};
  if (!finite_positive(m.current_limit_A)) return {ParamErrorCode::kOutOfRange, "current_limit_A", j};
  if (!std::isfinite(m.rotor_inertia_kgm2) || m.rotor_inertia_kgm2 < 0.0f)
    return {ParamErrorCode::kOutOfRange, "rotor_inertia_kgm2", j};
  if (!std::isfinite(m.amps_per_count) || m.amps_per_count == 0.0f)
    return {ParamErrorCode::kOutOfRange, "amps_per_count", j};
  if (!std::isfinite(m.current_zero_counts)) return {ParamErrorCode::kNotFinite, "current_zero_counts", j};
  if (e.counter_bits < 2 || e.counter_bits > 32)
    return {ParamErrorCode::kOutOfRange, "encoder_counter_bits", j};
  if (!std::isfinite(e.position_per_count) || e.position_per_count == 0.0f)
    return {ParamErrorCode::kOutOfRange, "encoder_position_per_count", j};
  return {};
}
}  // namespace detail

template <int n, class ArmParams>
ParamError validate(const LawParams<n, ArmParams>& p) {
  using detail::finite_positive;
  if (const ParamError e = validate_gains<n>(p.gains)) return e;
  const auto& c = p.config;
  if (!finite_positive(c.control_rate_Hz) || c.control_rate_Hz < 500.0f ||
      c.control_rate_Hz > 40000.0f) {
    return {ParamErrorCode::kOutOfRange, "control_rate_Hz", -1};
  }
  const float ticks_per_step = c.tick_rate_Hz / c.control_rate_Hz;
  if (!std::isfinite(ticks_per_step) || ticks_per_step < 1.0f || ticks_per_step > 1.0e6f ||
      !math::near_whole(ticks_per_step, 1e-3f)) {
    return {ParamErrorCode::kInconsistent, "tick_rate_Hz", -1};
  }
  for (int j = 0; j < n; ++j) {
    const auto i = static_cast<std::size_t>(j);
    // G must stay well below the control rate, so that the discrete filter matches the
    // continuous G(s) the passivity analysis is done with.
    if (p.gains.filter_cutoff_Hz[i] > c.control_rate_Hz / 20.0f)
      return {ParamErrorCode::kInconsistent, kCutoffSpec.name, j};
    if (const ParamError e = detail::validate_joint_hardware(c.motors[i], c.encoders[i], j)) return e;
  }
  if (const ParamError e = detail::validate_sensor(c.sensor1, "sensor1")) return e;
  if (const ParamError e = detail::validate_sensor(c.sensor2, "sensor2")) return e;
  // The arm model's own check, found by argument-dependent lookup in the arm's namespace.
  if (const char* bad = params_error(c.arm)) return {ParamErrorCode::kOutOfRange, bad, -1};
  if (!finite_positive(c.velocity_cutoff_Hz) || c.velocity_cutoff_Hz > c.control_rate_Hz / 4.0f)
    return {ParamErrorCode::kOutOfRange, "velocity_cutoff_Hz", -1};
  if (!finite_positive(c.bus_volts_per_count))
    return {ParamErrorCode::kOutOfRange, "bus_volts_per_count", -1};
  if (!finite_positive(c.bus_undervoltage_V))
    return {ParamErrorCode::kOutOfRange, "bus_undervoltage_V", -1};
  if (!finite_positive(c.duty_limit) || c.duty_limit > 1.0f)
    return {ParamErrorCode::kOutOfRange, "duty_limit", -1};
  return {};
}

}  // namespace comanip::law
