// firmware/law/law_config_fields.hpp: the walk over LawConfig visits every field of every struct,
// each byte once, with stable names, units and types in a fixed order.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <type_traits>
#include <set>
#include <string>
#include <vector>

#include "firmware/law/law_config_fields.hpp"
#include "firmware/law/rcm_law.hpp"

namespace comanip::law {
namespace {

struct Span {
  const std::byte* at;
  std::size_t size;
};

struct Visit {
  std::vector<Span> spans;
  std::vector<std::string> names;
  std::vector<std::string> units;
  std::vector<FieldType> types;
  std::vector<FieldRole> roles;
};

Visit visit(RcmConfig& c) {
  Visit v;
  for_each_config_field(c, [&](const ConfigField& f, auto& value) {
    using T = std::remove_cvref_t<decltype(value)>;
    v.spans.push_back({reinterpret_cast<const std::byte*>(&value), sizeof(T)});
    char name[96];
    format_field_name(f, name);
    v.names.emplace_back(name);
    v.units.emplace_back(f.unit);
    v.types.push_back(field_type_of<T>());
    v.roles.push_back(f.role);
  });
  return v;
}

// Bytes of [p, p + n) covered by visited fields (fields never overlap: checked below).
template <class M>
std::size_t visited_bytes(const Visit& v, const M& member) {
  const auto* lo = reinterpret_cast<const std::byte*>(&member);
  const auto* hi = lo + sizeof(M);
  std::size_t n = 0;
  for (const Span& s : v.spans)
    if (s.at >= lo && s.at + s.size <= hi) n += s.size;
  return n;
}

// A leaf member (a scalar, an Eigen matrix or vector of floats): every one of its bytes visited.
template <class M>
void leaf(const Visit& v, const M& member, const char* what) {
  EXPECT_EQ(visited_bytes(v, member), sizeof(M)) << what << ": not every element is visited";
}

// The size the members make with the C++ layout rules (each aligned to its own alignment, the
// whole to the struct's): equal to sizeof(S) if the structured binding names every member.
template <class S, class... M>
std::size_t laid_out(const M&...) {
  std::size_t at = 0;
  const auto place = [&](std::size_t size, std::size_t align) { at = (at + align - 1) / align * align + size; };
  (place(sizeof(M), alignof(M)), ...);
  return (at + alignof(S) - 1) / alignof(S) * alignof(S);
}

TEST(LawConfigFields, EveryMemberOfEveryStructIsVisitedOnce) {
  RcmConfig c = reference_rcm_params().config;
  const Visit v = visit(c);
  // No two fields overlap (a field visited twice would).
  std::vector<Span> sorted = v.spans;
  std::sort(sorted.begin(), sorted.end(), [](const Span& a, const Span& b) { return a.at < b.at; });
  for (std::size_t i = 1; i < sorted.size(); ++i) EXPECT_LE(sorted[i - 1].at + sorted[i - 1].size, sorted[i].at);

  // Why both checks below: the visitor lists fields by hand, so a member added to one of these
  // structs would silently be left out of the blob and the file. The structured bindings name
  // every member of each struct: one added or removed makes them fail to compile (a member hidden
  // in padding included, which no size comparison can see). The sizes then show that the members
  // named are the whole struct (sizeof against the layout they make), and that every byte of
  // every leaf member is visited (sizeof of the member against the bytes the visitor visits in
  // it): a matrix element, a vector component or a whole member forgotten by the walk fails.
  const auto& [control_rate, tick_rate, arm, sensor1, sensor2, encoders, motors, velocity_cutoff, bus_vpc,
               bus_under, duty] = c;
  EXPECT_EQ((laid_out<RcmConfig>(control_rate, tick_rate, arm, sensor1, sensor2, encoders, motors, velocity_cutoff,
                                 bus_vpc, bus_under, duty)),
            sizeof(RcmConfig));
  leaf(v, control_rate, "control_rate_Hz");
  leaf(v, tick_rate, "tick_rate_Hz");
  leaf(v, velocity_cutoff, "velocity_cutoff_Hz");
  leaf(v, bus_vpc, "bus_volts_per_count");
  leaf(v, bus_under, "bus_undervoltage_V");
  leaf(v, duty, "duty_limit");

  {
    const auto& [tilt, handle, s1, s2, g, yaw_i, pitch_m, pitch_com, pitch_i, roll_m, roll_com, roll_perp, roll_axial,
                 ins_m, ins_com, ins_perp, ins_axial, qmin, qmax] = arm;
    EXPECT_EQ((laid_out<arm::RcmArmParams<float>>(tilt, handle, s1, s2, g, yaw_i, pitch_m, pitch_com, pitch_i, roll_m,
                                                   roll_com, roll_perp, roll_axial, ins_m, ins_com, ins_perp, ins_axial,
                                                   qmin, qmax)),
              sizeof(arm::RcmArmParams<float>));
    leaf(v, tilt, "arm.pitch_tilt_rad");
    leaf(v, handle, "arm.handle_to_tip_m");
    leaf(v, s1, "arm.sensor1_in_instrument");
    leaf(v, s2, "arm.sensor2_in_instrument");
    leaf(v, g, "arm.gravity_mps2");
    leaf(v, yaw_i, "arm.yaw_inertia_kgm2");
    leaf(v, pitch_m, "arm.pitch_mass_kg");
    leaf(v, pitch_com, "arm.pitch_com_m");
    leaf(v, pitch_i, "arm.pitch_inertia_kgm2");
    leaf(v, roll_m, "arm.roll_mass_kg");
    leaf(v, roll_com, "arm.roll_com_on_axis_m");
    leaf(v, roll_perp, "arm.roll_inertia_perp_kgm2");
    leaf(v, roll_axial, "arm.roll_inertia_axial_kgm2");
    leaf(v, ins_m, "arm.insertion_mass_kg");
    leaf(v, ins_com, "arm.insertion_com_from_tip_m");
    leaf(v, ins_perp, "arm.insertion_inertia_perp_kgm2");
    leaf(v, ins_axial, "arm.insertion_inertia_axial_kgm2");
    leaf(v, qmin, "arm.joint_min");
    leaf(v, qmax, "arm.joint_max");
  }
  for (const sensing::FtSensorConfig* s : {&sensor1, &sensor2}) {
    const auto& [cal, vpc, bias, mass, com, full, margin] = *s;
    EXPECT_EQ((laid_out<sensing::FtSensorConfig>(cal, vpc, bias, mass, com, full, margin)),
              sizeof(sensing::FtSensorConfig));
    leaf(v, cal, "calibration");
    leaf(v, vpc, "volts_per_count");
    leaf(v, bias, "bias_V");
    leaf(v, mass, "carried_mass_kg");
    leaf(v, com, "carried_com_m");
    leaf(v, full, "adc_full_scale_counts");
    leaf(v, margin, "rail_margin_counts");
  }
  for (const encoders::EncoderConfig& e : encoders) {
    const auto& [bits, per_count] = e;
    EXPECT_EQ((laid_out<encoders::EncoderConfig>(bits, per_count)), sizeof(encoders::EncoderConfig));
    leaf(v, bits, "counter_bits");
    leaf(v, per_count, "position_per_count");
  }
  for (const control::MotorConfig& m : motors) {
    const auto& [r, kt, n, imax, apc, zero, rotor] = m;
    EXPECT_EQ((laid_out<control::MotorConfig>(r, kt, n, imax, apc, zero, rotor)), sizeof(control::MotorConfig));
    leaf(v, r, "resistance_ohm");
    leaf(v, kt, "torque_constant_NmA");
    leaf(v, n, "gear_ratio");
    leaf(v, imax, "current_limit_A");
    leaf(v, apc, "amps_per_count");
    leaf(v, zero, "current_zero_counts");
    leaf(v, rotor, "rotor_inertia_kgm2");
  }
}

TEST(LawConfigFields, NamesUnitsTypesAndOrderAreStable) {
  RcmConfig c{};
  const Visit v = visit(c);
  // By hand: 2 rates; the arm 2 + 9 + 9 + 3 + 1 + 1 + 3 + 3 + 4 + 4 + 4 + 4 = 47; a sensor 36 + 1 +
  // 6 (bias) + 1 + 3 + 2 = 49; 2 per encoder, 7 per motor; 4 bus and velocity figures.
  ASSERT_EQ(v.names.size(), 2u + 47u + 2u * 49u + 4u * 2u + 4u * 7u + 4u);
  EXPECT_EQ(config_field_counts().fields, v.names.size());
  EXPECT_EQ(config_field_counts().loaded, v.names.size() - 12u);  // less both sensors' 6 biases
  const std::set<std::string> unique(v.names.begin(), v.names.end());
  EXPECT_EQ(unique.size(), v.names.size());
  const auto at = [&](const std::string& name) -> std::ptrdiff_t {
    const auto it = std::find(v.names.begin(), v.names.end(), name);
    EXPECT_NE(it, v.names.end()) << name;
    return it - v.names.begin();
  };
  EXPECT_EQ(v.names.front(), "control_rate_Hz");
  EXPECT_EQ(v.names[1], "tick_rate_Hz");
  EXPECT_EQ(v.names[2], "arm.pitch_tilt_rad");
  EXPECT_EQ(v.names[3], "arm.handle_to_tip_m");
  EXPECT_EQ(v.names[4], "arm.sensor1_in_instrument[0][0]");
  EXPECT_EQ(v.names[5], "arm.sensor1_in_instrument[0][1]");  // matrices row by row
  EXPECT_EQ(v.names.back(), "duty_limit");
  // Sensor 1 starts after the 2 rates and the arm's 47.
  EXPECT_EQ(at("sensor1.calibration[0][0]"), 49);
  EXPECT_EQ(at("sensor1.calibration[2][5]"), 49 + 2 * 6 + 5);
  EXPECT_EQ(v.units[static_cast<std::size_t>(at("sensor1.calibration[2][5]"))], "N/V");
  EXPECT_EQ(v.units[static_cast<std::size_t>(at("sensor2.calibration[3][0]"))], "N.m/V");
  EXPECT_EQ(v.roles[static_cast<std::size_t>(at("sensor2.bias_V[5]"))], FieldRole::kTare);
  EXPECT_EQ(v.roles[static_cast<std::size_t>(at("sensor2.carried_mass_kg"))], FieldRole::kLoaded);
  EXPECT_EQ(v.types[static_cast<std::size_t>(at("sensor1.adc_full_scale_counts"))], FieldType::kU16);
  EXPECT_EQ(v.types[static_cast<std::size_t>(at("sensor2.rail_margin_counts"))], FieldType::kU16);
  EXPECT_EQ(v.types[static_cast<std::size_t>(at("encoders[1].counter_bits"))], FieldType::kU8);
  EXPECT_EQ(v.units[static_cast<std::size_t>(at("encoders[3].position_per_count"))], "m/count");
  EXPECT_EQ(v.units[static_cast<std::size_t>(at("motors[3].torque_constant_NmA"))], "N.m/A");
  EXPECT_EQ(v.units[static_cast<std::size_t>(at("arm.joint_min[3]"))], "m");
  EXPECT_EQ(v.units[static_cast<std::size_t>(at("arm.joint_max[0]"))], "rad");
  EXPECT_EQ(at("motors[0].resistance_ohm"), 49 + 2 * 49 + 8);
  EXPECT_EQ(v.types[static_cast<std::size_t>(at("arm.handle_to_tip_m"))], FieldType::kF32);
  for (const std::string& u : v.units) EXPECT_FALSE(u.empty());
}

TEST(LawConfigFields, TheVisitorWritesWhereItNames) {
  RcmConfig c{};
  for_each_config_field(c, [](const ConfigField& f, auto& value) {
    char name[96];
    format_field_name(f, name);
    if (std::string(name) == "motors[3].torque_constant_NmA") value = static_cast<std::remove_cvref_t<decltype(value)>>(7);
    if (std::string(name) == "sensor1.calibration[2][5]") value = static_cast<std::remove_cvref_t<decltype(value)>>(9);
    if (std::string(name) == "encoders[2].counter_bits") value = static_cast<std::remove_cvref_t<decltype(value)>>(12);
  });
  EXPECT_EQ(c.motors[3].torque_constant_NmA, 7.0f);
  EXPECT_EQ(c.sensor1.calibration(2, 5), 9.0f);
  EXPECT_EQ(c.encoders[2].counter_bits, 12u);
  // A name longer than the buffer is cut, NUL-terminated.
  char small[8];
  EXPECT_EQ(format_field_name(ConfigField{"motors", 3, "torque_constant_NmA", -1, -1, "", FieldRole::kLoaded}, small),
            7u);
  EXPECT_EQ(std::string(small), "motors[");
}

// validate() checks each field against the range the walk gives it and names it as the walk does:
// in the reference set, every field the walk gives a float range is refused, under its own dotted
// name, when made NaN, and when set just outside its range (the bounds read from the walk, the
// values off them by hand).
TEST(LawConfigFields, ValidateRefusesEachFieldUnderTheWalksName) {
  int checked = 0;
  walk_config_fields([&](const ConfigField& f, auto access) {
    using T = config_field_t<decltype(access)>;
    if (f.range.kind == RangeKind::kUnchecked) return;
    char want[96];
    format_field_name(f, want);
    const auto refused = [&](T bad, ParamErrorCode code) {
      RcmParams p = reference_rcm_params();
      access(p.config) = bad;
      const ParamError e = validate(p);
      char got[96];
      format_error_name(e, got);
      EXPECT_EQ(e.code, code) << want << " = " << +bad;
      EXPECT_STREQ(got, want);
    };
    if constexpr (std::is_same_v<T, float>) refused(std::numeric_limits<float>::quiet_NaN(), ParamErrorCode::kNotFinite);
    switch (f.range.kind) {
      case RangeKind::kClosed:
        if (f.range.min > -range::kInf) refused(static_cast<T>(f.range.min - 1.0f), ParamErrorCode::kOutOfRange);
        if (f.range.max < range::kInf) refused(static_cast<T>(f.range.max + 1.0f), ParamErrorCode::kOutOfRange);
        break;
      case RangeKind::kAboveMin:
        refused(static_cast<T>(f.range.min), ParamErrorCode::kOutOfRange);
        if (f.range.max < range::kInf) refused(static_cast<T>(f.range.max * 1.5f), ParamErrorCode::kOutOfRange);
        break;
      case RangeKind::kNonZero:
        refused(static_cast<T>(0), ParamErrorCode::kOutOfRange);
        if (f.range.min > 0.0f) refused(static_cast<T>(-0.5f * f.range.min), ParamErrorCode::kOutOfRange);
        break;
      default: break;
    }
    ++checked;
  });
  // Ranged: control rate, 2 × (36 + 1 + 6 + 1 + 3) sensor fields, 4 × (2 + 7) joint fields, the
  // velocity cutoff, the bus's two, the duty limit.
  EXPECT_EQ(checked, 1 + 2 * 47 + 4 * 9 + 4);
}

// What validate() checks across fields also names a field of the walk.
TEST(LawConfigFields, ChecksAcrossFieldsNameAFieldOfTheWalk) {
  std::set<std::string> names;
  walk_config_fields([&](const ConfigField& f, auto) {
    char n[96];
    format_field_name(f, n);
    names.insert(n);
  });
  const auto name_of = [](const RcmParams& p) {
    char n[96];
    format_error_name(validate(p), n);
    return std::string(n);
  };
  RcmParams p = reference_rcm_params();
  p.config.tick_rate_Hz = 15000.0f;
  EXPECT_EQ(name_of(p), "tick_rate_Hz");
  p = reference_rcm_params();
  p.config.sensor2.rail_margin_counts = 2048;  // 2 × 2048 ≥ 4095: no span left
  EXPECT_EQ(name_of(p), "sensor2.rail_margin_counts");
  p = reference_rcm_params();
  p.config.velocity_cutoff_Hz = p.config.control_rate_Hz / 3.0f;
  EXPECT_EQ(name_of(p), "velocity_cutoff_Hz");
  p = reference_rcm_params();
  p.config.sensor1.calibration.setZero();
  EXPECT_EQ(name_of(p), "sensor1.calibration");
  for (const char* n : {"tick_rate_Hz", "sensor2.rail_margin_counts", "velocity_cutoff_Hz"})
    EXPECT_EQ(names.count(n), 1u) << n;
  EXPECT_EQ(names.count("sensor1.calibration[0][0]"), 1u);
}

}  // namespace
}  // namespace comanip::law
