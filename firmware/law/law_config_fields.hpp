#pragma once
// The one list of the law's configuration fields (LawConfig for the 4-joint RCM arm): every scalar
// of LawConfig, its sub-structs (RcmArmParams, FtSensorConfig, EncoderConfig, MotorConfig) and
// their matrices, with a stable dotted name ("sensor1.calibration[2][5]", "arm.handle_to_tip_m",
// "motors[3].torque_constant_NmA"), a unit and its type, in a fixed order: the declaration order
// of the structs, matrices row by row. The configuration blob (firmware/can/config_blob.hpp), the
// tool's TOML file (host_tools/can/tool/config_file.*) and the docs follow from this walk; a field
// added to one of the structs without a line here fails tests/unit/can/law_config_fields_test.cpp.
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

#include "firmware/arm/rcm_arm_params.hpp"
#include "firmware/law/law_params.hpp"

namespace comanip::law {

using RcmConfig = LawConfig<4, arm::RcmArmParams<float>>;

enum class FieldType : std::uint8_t { kF32 = 1, kU16 = 2, kU8 = 3 };
enum class FieldRole : std::uint8_t {
  kLoaded = 0,  // carried by the configuration blob and the file
  kTare = 1,    // set by the board's tare (the sensors' biases): in neither
};

struct ConfigField {
  const char* group = "";   // "", "arm", "sensor1", "sensor2", "encoders", "motors"
  int group_index = -1;     // encoders[j], motors[j]; −1 for a struct member
  const char* name = "";    // the member's name
  int i = -1;               // vector element or matrix row; −1 for a scalar
  int j = -1;               // matrix column; −1 unless a matrix
  const char* unit = "";
  FieldRole role = FieldRole::kLoaded;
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
  static_assert(N >= 2);
  std::size_t n = 0;
  const auto put = [&](char c) {
    if (n + 1 < N) out[n++] = c;
  };
  const auto puts = [&](const char* s) {
    for (; *s != '\0'; ++s) put(*s);
  };
  const auto index = [&](int v) {
    put('[');
    char digits[12]{};
    int k = 0;
    unsigned u = v < 0 ? 0u : static_cast<unsigned>(v);
    do {
      digits[k++] = static_cast<char>('0' + u % 10u);
      u /= 10u;
    } while (u != 0u);
    while (k > 0) put(digits[--k]);
    put(']');
  };
  if (f.group[0] != '\0') {
    puts(f.group);
    if (f.group_index >= 0) index(f.group_index);
    put('.');
  }
  puts(f.name);
  if (f.i >= 0) index(f.i);
  if (f.j >= 0) index(f.j);
  out[n] = '\0';
  return n;
}

namespace detail {

// Each helper calls w(field, accessor) with accessor(config) -> the field's lvalue; `sel(config)`
// selects the sub-struct.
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
      w(ConfigField{g, -1, "calibration", i, j, i < 3 ? "N/V" : "N.m/V", FieldRole::kLoaded},
        [sel, i, j](auto& c) -> auto& { return sel(c).calibration(i, j); });
  w(ConfigField{g, -1, "volts_per_count", -1, -1, "V/count", FieldRole::kLoaded},
    [sel](auto& c) -> auto& { return sel(c).volts_per_count; });
  for (int i = 0; i < 6; ++i)
    w(ConfigField{g, -1, "bias_V", i, -1, "V", FieldRole::kTare}, [sel, i](auto& c) -> auto& { return sel(c).bias_V(i); });
  w(ConfigField{g, -1, "carried_mass_kg", -1, -1, "kg", FieldRole::kLoaded},
    [sel](auto& c) -> auto& { return sel(c).carried_mass_kg; });
  for (int i = 0; i < 3; ++i)
    w(ConfigField{g, -1, "carried_com_m", i, -1, "m", FieldRole::kLoaded},
      [sel, i](auto& c) -> auto& { return sel(c).carried_com_m(i); });
  w(ConfigField{g, -1, "adc_full_scale_counts", -1, -1, "count", FieldRole::kLoaded},
    [sel](auto& c) -> auto& { return sel(c).adc_full_scale_counts; });
  w(ConfigField{g, -1, "rail_margin_counts", -1, -1, "count", FieldRole::kLoaded},
    [sel](auto& c) -> auto& { return sel(c).rail_margin_counts; });
}

}  // namespace detail

// The walk itself: w(const ConfigField&, accessor) for every field, in the fixed order.
template <class W>
constexpr void walk_config_fields(W&& w) {
  const auto top = [&](const char* name, const char* unit, auto member) {
    w(ConfigField{"", -1, name, -1, -1, unit, FieldRole::kLoaded}, [member](auto& c) -> auto& { return c.*member; });
  };
  top("control_rate_Hz", "Hz", &RcmConfig::control_rate_Hz);
  top("tick_rate_Hz", "Hz", &RcmConfig::tick_rate_Hz);
  detail::walk_arm(w, [](auto& c) -> auto& { return c.arm; });
  detail::walk_sensor(w, "sensor1", [](auto& c) -> auto& { return c.sensor1; });
  detail::walk_sensor(w, "sensor2", [](auto& c) -> auto& { return c.sensor2; });
  for (std::size_t k = 0; k < 4; ++k) {
    const int j = static_cast<int>(k);
    w(ConfigField{"encoders", j, "counter_bits", -1, -1, "bit", FieldRole::kLoaded},
      [k](auto& c) -> auto& { return c.encoders[k].counter_bits; });
    w(ConfigField{"encoders", j, "position_per_count", -1, -1, j < 3 ? "rad/count" : "m/count", FieldRole::kLoaded},
      [k](auto& c) -> auto& { return c.encoders[k].position_per_count; });
  }
  for (std::size_t k = 0; k < 4; ++k) {
    const int j = static_cast<int>(k);
    const auto motor = [&](const char* name, const char* unit, auto member) {
      w(ConfigField{"motors", j, name, -1, -1, unit, FieldRole::kLoaded},
        [k, member](auto& c) -> auto& { return c.motors[k].*member; });
    };
    using M = control::MotorConfig;
    motor("resistance_ohm", "ohm", &M::resistance_ohm);
    motor("torque_constant_NmA", "N.m/A", &M::torque_constant_NmA);
    motor("gear_ratio", j < 3 ? "rad/rad" : "rad/m", &M::gear_ratio);
    motor("current_limit_A", "A", &M::current_limit_A);
    motor("amps_per_count", "A/count", &M::amps_per_count);
    motor("current_zero_counts", "count", &M::current_zero_counts);
    motor("rotor_inertia_kgm2", "kg.m2", &M::rotor_inertia_kgm2);
  }
  top("velocity_cutoff_Hz", "Hz", &RcmConfig::velocity_cutoff_Hz);
  top("bus_volts_per_count", "V/count", &RcmConfig::bus_volts_per_count);
  top("bus_undervoltage_V", "V", &RcmConfig::bus_undervoltage_V);
  top("duty_limit", "1", &RcmConfig::duty_limit);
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

}  // namespace comanip::law
