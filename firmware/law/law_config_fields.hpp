#pragma once
// The one list of the law's configuration fields (LawConfig for the 4-joint RCM arm): every scalar
// of LawConfig, its sub-structs (RcmArmParams, FtSensorConfig, EncoderConfig, MotorConfig) and
// their matrices, with a stable dotted name ("sensor1.calibration[2][5]", "arm.handle_to_tip_m",
// "motors[3].torque_constant_NmA"), a unit, its range and its type, in a fixed order: the
// declaration order of the structs, matrices row by row. validate() (its range checks and the
// names its errors give), the configuration blob (firmware/can/config_blob.hpp), the tool's TOML
// file (host_tools/can/tool/config_file.*) and the docs follow from this walk; a field added to
// one of the structs without a line here fails tests/unit/can/law_config_fields_test.cpp.
//
//   for_each_config_field(config, f):  f(const ConfigField&, float& | std::uint16_t& | std::uint8_t&)
//   walk_config_fields(w):             w(const ConfigField&, accessor), accessor(config) -> the field
//                                      (usable in constant expressions: no config object needed)
//
// The sensors' biases (sensorN.bias_V[i]) are visited with role kTare: the board's tare sets them
// (JointController keeps the tare's across a reconfiguration), so neither the blob nor the file
// carries them.
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

#include <limits>

#include "firmware/arm/rcm_arm_params.hpp"
#include "firmware/law/law_params.hpp"

namespace comanip::law {

using RcmConfig = LawConfig<4, arm::RcmArmParams<float>>;

enum class FieldType : std::uint8_t { kF32 = 1, kU16 = 2, kU8 = 3 };
enum class FieldRole : std::uint8_t {
  kLoaded = 0,  // carried by the configuration blob and the file
  kTare = 1,    // set by the board's tare (the sensors' biases): in neither
};

// What a field may hold on its own. Checks across fields (tick rate against control rate, G's
// cutoff against the control rate, the ADC margins, an invertible calibration, the arm model's
// geometry) are validate_config's, after the walk.
enum class RangeKind : std::uint8_t {
  kUnchecked,   // by a check across fields (the arm's params_error, the tick rate)
  kFinite,      // any finite value
  kClosed,      // [min, max]
  kAboveMin,    // (min, max]
  kNonZero,     // finite, ≠ 0 and |v| ≥ min
};
struct FieldRange {
  RangeKind kind = RangeKind::kUnchecked;
  float min = 0.0f;
  float max = std::numeric_limits<float>::infinity();
};
namespace range {
inline constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr FieldRange unchecked() { return {}; }
constexpr FieldRange finite() { return {RangeKind::kFinite, -kInf, kInf}; }
constexpr FieldRange closed(float lo, float hi) { return {RangeKind::kClosed, lo, hi}; }
constexpr FieldRange at_least(float lo) { return {RangeKind::kClosed, lo, kInf}; }
constexpr FieldRange positive(float hi = kInf) { return {RangeKind::kAboveMin, 0.0f, hi}; }
constexpr FieldRange nonzero(float min_magnitude = 0.0f) { return {RangeKind::kNonZero, min_magnitude, kInf}; }
}  // namespace range

// A value against its range: kOk, kNotFinite or kOutOfRange.
constexpr ParamErrorCode range_error(const FieldRange& r, float v) {
  if (r.kind == RangeKind::kUnchecked) return ParamErrorCode::kOk;
  if (!(v - v == 0.0f)) return ParamErrorCode::kNotFinite;  // NaN or ±Inf (constexpr std::isfinite)
  switch (r.kind) {
    case RangeKind::kUnchecked:
    case RangeKind::kFinite: return ParamErrorCode::kOk;
    case RangeKind::kClosed: return v >= r.min && v <= r.max ? ParamErrorCode::kOk : ParamErrorCode::kOutOfRange;
    case RangeKind::kAboveMin: return v > r.min && v <= r.max ? ParamErrorCode::kOk : ParamErrorCode::kOutOfRange;
    case RangeKind::kNonZero:
      return v != 0.0f && (v >= r.min || v <= -r.min) ? ParamErrorCode::kOk : ParamErrorCode::kOutOfRange;
  }
  return ParamErrorCode::kOutOfRange;
}

struct ConfigField {
  const char* group = "";   // "", "arm", "sensor1", "sensor2", "encoders", "motors"
  int group_index = -1;     // encoders[j], motors[j]; −1 for a struct member
  const char* name = "";    // the member's name
  int i = -1;               // vector element or matrix row; −1 for a scalar
  int j = -1;               // matrix column; −1 unless a matrix
  const char* unit = "";
  FieldRole role = FieldRole::kLoaded;
  FieldRange range{};
};

template <class T>
constexpr FieldType field_type_of() {
  if constexpr (std::is_same_v<T, float>) {
    return FieldType::kF32;
  } else if constexpr (std::is_same_v<T, std::uint16_t>) {
    return FieldType::kU16;
  } else {
    static_assert(std::is_same_v<T, std::uint8_t>, "a configuration field is float, uint16 or uint8");
    return FieldType::kU8;
  }
}
constexpr std::size_t field_size(FieldType t) { return t == FieldType::kF32 ? 4u : t == FieldType::kU16 ? 2u : 1u; }
constexpr const char* field_type_name(FieldType t) {
  return t == FieldType::kF32 ? "f32" : t == FieldType::kU16 ? "u16" : "u8";
}

// The dotted name into `out` (NUL-terminated, truncated to N − 1): its length.
template <std::size_t N>
constexpr std::size_t format_field_name(const ConfigField& f, char (&out)[N]) {
  return format_dotted_name(f.group, f.group_index, f.name, f.i, f.j, out);
}

// The error validate() gives for a field.
constexpr ParamError field_error(ParamErrorCode code, const ConfigField& f) {
  return {code, f.name, f.group_index, f.group, f.i, f.j};
}

namespace detail {

// Each helper calls w(field, accessor) with accessor(config) -> the field's lvalue; `sel(config)`
// selects the sub-struct.
// The arm's fields are checked by the arm model's own params_error (firmware/arm/rcm_arm_params.hpp),
// which knows its geometry (rotations, the joint ranges against the singularities): unchecked here.
template <class W, class Sel>
constexpr void walk_arm(W& w, Sel sel) {
  const char* g = "arm";
  const auto scalar = [&](const char* name, const char* unit, auto member) {
    w(ConfigField{g, -1, name, -1, -1, unit, FieldRole::kLoaded},
      [sel, member](auto& c) -> auto& { return sel(c).*member; });
  };
  const auto vec3 = [&](const char* name, const char* unit, auto member) {
    for (int i = 0; i < 3; ++i)
      w(ConfigField{g, -1, name, i, -1, unit, FieldRole::kLoaded},
        [sel, member, i](auto& c) -> auto& { return (sel(c).*member)(i); });
  };
  const auto mat3 = [&](const char* name, auto member) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        w(ConfigField{g, -1, name, i, j, "1", FieldRole::kLoaded},
          [sel, member, i, j](auto& c) -> auto& { return (sel(c).*member)(i, j); });
  };
  const auto joints = [&](const char* name, auto member) {
    for (int i = 0; i < 4; ++i)
      w(ConfigField{g, -1, name, i, -1, i < 3 ? "rad" : "m", FieldRole::kLoaded},
        [sel, member, i](auto& c) -> auto& { return (sel(c).*member)(i); });
  };
  using A = arm::RcmArmParams<float>;
  scalar("pitch_tilt_rad", "rad", &A::pitch_tilt_rad);
  scalar("handle_to_tip_m", "m", &A::handle_to_tip_m);
  mat3("sensor1_in_instrument", &A::sensor1_in_instrument);
  mat3("sensor2_in_instrument", &A::sensor2_in_instrument);
  vec3("gravity_mps2", "m/s2", &A::gravity_mps2);
  scalar("yaw_inertia_kgm2", "kg.m2", &A::yaw_inertia_kgm2);
  scalar("pitch_mass_kg", "kg", &A::pitch_mass_kg);
  vec3("pitch_com_m", "m", &A::pitch_com_m);
  vec3("pitch_inertia_kgm2", "kg.m2", &A::pitch_inertia_kgm2);
  scalar("roll_mass_kg", "kg", &A::roll_mass_kg);
  scalar("roll_com_on_axis_m", "m", &A::roll_com_on_axis_m);
  scalar("roll_inertia_perp_kgm2", "kg.m2", &A::roll_inertia_perp_kgm2);
  scalar("roll_inertia_axial_kgm2", "kg.m2", &A::roll_inertia_axial_kgm2);
  scalar("insertion_mass_kg", "kg", &A::insertion_mass_kg);
  scalar("insertion_com_from_tip_m", "m", &A::insertion_com_from_tip_m);
  scalar("insertion_inertia_perp_kgm2", "kg.m2", &A::insertion_inertia_perp_kgm2);
  scalar("insertion_inertia_axial_kgm2", "kg.m2", &A::insertion_inertia_axial_kgm2);
  joints("joint_min", &A::joint_min);
  joints("joint_max", &A::joint_max);
}

template <class W, class Sel>
constexpr void walk_sensor(W& w, const char* g, Sel sel) {
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      w(ConfigField{g, -1, "calibration", i, j, i < 3 ? "N/V" : "N.m/V", FieldRole::kLoaded, range::finite()},
        [sel, i, j](auto& c) -> auto& { return sel(c).calibration(i, j); });
  w(ConfigField{g, -1, "volts_per_count", -1, -1, "V/count", FieldRole::kLoaded, range::positive()},
    [sel](auto& c) -> auto& { return sel(c).volts_per_count; });
  for (int i = 0; i < 6; ++i)
    w(ConfigField{g, -1, "bias_V", i, -1, "V", FieldRole::kTare, range::finite()},
      [sel, i](auto& c) -> auto& { return sel(c).bias_V(i); });
  w(ConfigField{g, -1, "carried_mass_kg", -1, -1, "kg", FieldRole::kLoaded, range::at_least(0.0f)},
    [sel](auto& c) -> auto& { return sel(c).carried_mass_kg; });
  for (int i = 0; i < 3; ++i)
    w(ConfigField{g, -1, "carried_com_m", i, -1, "m", FieldRole::kLoaded, range::finite()},
      [sel, i](auto& c) -> auto& { return sel(c).carried_com_m(i); });
  // The two counts are checked together: twice the margin below the full scale (validate_config).
  w(ConfigField{g, -1, "adc_full_scale_counts", -1, -1, "count", FieldRole::kLoaded},
    [sel](auto& c) -> auto& { return sel(c).adc_full_scale_counts; });
  w(ConfigField{g, -1, "rail_margin_counts", -1, -1, "count", FieldRole::kLoaded},
    [sel](auto& c) -> auto& { return sel(c).rail_margin_counts; });
}

}  // namespace detail

// The walk itself: w(const ConfigField&, accessor) for every field, in the fixed order.
template <class W>
constexpr void walk_config_fields(W&& w) {
  const auto top = [&](const char* name, const char* unit, FieldRange r, auto member) {
    w(ConfigField{"", -1, name, -1, -1, unit, FieldRole::kLoaded, r}, [member](auto& c) -> auto& { return c.*member; });
  };
  top("control_rate_Hz", "Hz", range::closed(500.0f, 40000.0f), &RcmConfig::control_rate_Hz);
  // A whole multiple of the control rate (validate_config).
  top("tick_rate_Hz", "Hz", range::unchecked(), &RcmConfig::tick_rate_Hz);
  detail::walk_arm(w, [](auto& c) -> auto& { return c.arm; });
  detail::walk_sensor(w, "sensor1", [](auto& c) -> auto& { return c.sensor1; });
  detail::walk_sensor(w, "sensor2", [](auto& c) -> auto& { return c.sensor2; });
  for (std::size_t k = 0; k < 4; ++k) {
    const int j = static_cast<int>(k);
    w(ConfigField{"encoders", j, "counter_bits", -1, -1, "bit", FieldRole::kLoaded, range::closed(2.0f, 32.0f)},
      [k](auto& c) -> auto& { return c.encoders[k].counter_bits; });
    w(ConfigField{"encoders", j, "position_per_count", -1, -1, j < 3 ? "rad/count" : "m/count", FieldRole::kLoaded,
                  range::nonzero()},
      [k](auto& c) -> auto& { return c.encoders[k].position_per_count; });
  }
  for (std::size_t k = 0; k < 4; ++k) {
    const int j = static_cast<int>(k);
    const auto motor = [&](const char* name, const char* unit, FieldRange r, auto member) {
      w(ConfigField{"motors", j, name, -1, -1, unit, FieldRole::kLoaded, r},
        [k, member](auto& c) -> auto& { return c.motors[k].*member; });
    };
    using M = control::MotorConfig;
    motor("resistance_ohm", "ohm", range::positive(), &M::resistance_ohm);
    motor("torque_constant_NmA", "N.m/A", range::positive(), &M::torque_constant_NmA);
    motor("gear_ratio", j < 3 ? "rad/rad" : "rad/m", range::nonzero(1e-3f), &M::gear_ratio);  // signed
    motor("current_limit_A", "A", range::positive(), &M::current_limit_A);
    motor("amps_per_count", "A/count", range::nonzero(), &M::amps_per_count);
    motor("current_zero_counts", "count", range::finite(), &M::current_zero_counts);
    motor("rotor_inertia_kgm2", "kg.m2", range::at_least(0.0f), &M::rotor_inertia_kgm2);
  }
  // At most a quarter of the control rate (validate_config).
  top("velocity_cutoff_Hz", "Hz", range::positive(), &RcmConfig::velocity_cutoff_Hz);
  top("bus_volts_per_count", "V/count", range::positive(), &RcmConfig::bus_volts_per_count);
  top("bus_undervoltage_V", "V", range::positive(), &RcmConfig::bus_undervoltage_V);
  top("duty_limit", "1", range::positive(1.0f), &RcmConfig::duty_limit);  // bootstrap headroom
}

// The type of the field an accessor reaches.
template <class Accessor>
using config_field_t = std::remove_cvref_t<std::invoke_result_t<Accessor, RcmConfig&>>;

// Visits every field of `c`: f(const ConfigField&, value&) with value float, std::uint16_t or
// std::uint8_t (const for a const config).
template <class F>
void for_each_config_field(RcmConfig& c, F&& f) {
  walk_config_fields([&](const ConfigField& field, auto access) { f(field, access(c)); });
}
template <class F>
void for_each_config_field(const RcmConfig& c, F&& f) {
  walk_config_fields([&](const ConfigField& field, auto access) { f(field, access(c)); });
}

// Counts of the walk (constant expressions).
struct ConfigFieldCounts {
  std::size_t fields = 0;         // every field, the tare's included
  std::size_t loaded = 0;         // role kLoaded: what the blob and the file carry
  std::size_t loaded_bytes = 0;   // their bytes in the blob (f32 4, u16 2, u8 1)
};
constexpr ConfigFieldCounts config_field_counts() {
  ConfigFieldCounts n{};
  walk_config_fields([&](const ConfigField& f, auto access) {
    ++n.fields;
    if (f.role != FieldRole::kLoaded) return;
    ++n.loaded;
    n.loaded_bytes += field_size(field_type_of<config_field_t<decltype(access)>>());
  });
  return n;
}

namespace detail {
inline ParamErrorCode check_range(FieldRange r, float v) { return range_error(r, v); }
inline ParamError check_sensor(const sensing::FtSensorConfig& s, const char* group) {
  // The rails' margins must leave a span between them.
  if (2u * s.rail_margin_counts >= s.adc_full_scale_counts)
    return {ParamErrorCode::kOutOfRange, "rail_margin_counts", -1, group};
  // A calibration matrix that cannot be inverted cannot be tared against.
  if (!sensing::calibration_invertible(s.calibration))
    return {ParamErrorCode::kInconsistent, "calibration", -1, group};
  return {};
}
}  // namespace detail

// The configuration: every field against its range, in the walk's order, then the checks across
// fields. The errors name a field as the walk does (field_error, format_error_name). The gains
// are for G's cutoff against the control rate.
inline ParamError validate_config(const RcmConfig& c, const Gains<4>& g) {
  ParamError err{};
  walk_config_fields([&](const ConfigField& f, auto access) {
    // An unchecked field (the arm's, checked below) costs no code: its range is a constant here.
    if (err || f.range.kind == RangeKind::kUnchecked) return;
    const ParamErrorCode code = detail::check_range(f.range, static_cast<float>(access(c)));
    if (code != ParamErrorCode::kOk) err = field_error(code, f);
  });
  if (err) return err;
  const float ticks_per_step = c.tick_rate_Hz / c.control_rate_Hz;
  if (!std::isfinite(ticks_per_step) || ticks_per_step < 1.0f || ticks_per_step > 1.0e6f ||
      !math::near_whole(ticks_per_step, 1e-3f)) {
    return {ParamErrorCode::kInconsistent, "tick_rate_Hz", -1};
  }
  for (int j = 0; j < 4; ++j) {
    // G must stay well below the control rate, so that the discrete filter matches the
    // continuous G(s) the passivity analysis is done with.
    if (g.filter_cutoff_Hz[static_cast<std::size_t>(j)] > c.control_rate_Hz / 20.0f)
      return {ParamErrorCode::kInconsistent, kCutoffSpec.name, j};
  }
  if (c.velocity_cutoff_Hz > c.control_rate_Hz / 4.0f) return {ParamErrorCode::kOutOfRange, "velocity_cutoff_Hz", -1};
  if (const ParamError e = detail::check_sensor(c.sensor1, "sensor1")) return e;
  if (const ParamError e = detail::check_sensor(c.sensor2, "sensor2")) return e;
  // The arm model's own check, found by argument-dependent lookup in the arm's namespace.
  if (const char* bad = params_error(c.arm)) return {ParamErrorCode::kOutOfRange, bad, -1};
  return {};
}

}  // namespace comanip::law
