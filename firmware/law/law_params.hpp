#pragma once
// The law's parameters, in two groups:
//  - Gains: what an experimenter tunes live (β, C_τ, B, G's cutoff, the limits). Each is one line
//    of COMANIP_LAW_GAINS below (docs/parameters.md): its name, unit, range, default, the member
//    of Gains<n> it sets and whether it is one value per joint. The members of Gains<n>, their
//    defaults, the GainSpec constants, the range checks (validate_gains), the CAN parameter table
//    (firmware/can/can_params.hpp), the [gains] keys of the scenario and passivity files and the
//    docs' tables all come from that list.
//  - LawConfig: what describes the hardware (sensor calibration, carried weights, geometry, motors,
//    encoders, rates), loaded from a file and changed rarely; its fields, with their ranges, are
//    the walk of firmware/law/law_config_fields.hpp.
// A parameter set is validated as a whole (validate(), law_config_fields.hpp) before it can be
// committed.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "firmware/control/motor_model.hpp"
#include "firmware/encoders/joint_encoder.hpp"
#include "firmware/math/near_whole.hpp"
#include "firmware/sensing/ft_sensor.hpp"
#include "firmware/sensing/tare.hpp"

namespace comanip::law {

// Where a gain sits in the walk, and so in the CAN parameter table: the kScalar gains first, then
// the kPerJoint gains joint by joint (kp[0], ki[0], …, kp[1], …), then the kScalarAfter gains.
// A new scalar gain is kScalarAfter at the end of the list, so that the indices before it stay.
enum class GainShape : std::uint8_t { kScalar, kPerJoint, kScalarAfter };

struct GainSpec {
  const char* name;     // the key in the CAN table, the TOML files and the docs
  const char* unit;     // "a | b": a for the revolute joints, b for the insertion
  float min;            // the range: [min, max]
  float max;
  bool per_joint;
  float default_value;  // of every joint for a per-joint gain
  const char* meaning = "";  // the docs' column (the paper's symbol)
};

// The gains, one line each (docs/parameters.md, "Adding a gain"):
//   X(spec constant, member of Gains<n>, name, unit, min, max, default, GainShape, meaning)
// Ranges: what a parameter may be set to at all. Whether a whole set is safe is the passivity
// gate's question, asked on top of these.
// clang-format off
#define COMANIP_LAW_GAINS(X)                                                                                          \
  X(kBetaSpec,        beta,                "beta",              "1",                 0.01f,  1.0f,    1.0f,  kScalar,      \
    "β, the force-scaling factor (1/β up to 100)")                                                                      \
  X(kKpSpec,          kp,                  "kp",                "1",                 0.0f,   50.0f,   1.0f,  kPerJoint,    \
    "K_p of C_τ (diagonal)")                                                                                            \
  X(kKiSpec,          ki_per_s,            "ki",                "1/s",               0.0f,   2000.0f, 20.0f, kPerJoint,    \
    "K_i of C_τ (diagonal)")                                                                                            \
  X(kDampingSpec,     damping,             "damping",           "N.m.s/rad | N.s/m", 0.001f, 100.0f,  0.5f,  kPerJoint,    \
    "B (diagonal)")                                                                                                     \
  X(kCutoffSpec,      filter_cutoff_Hz,    "filter_cutoff",     "Hz",                0.1f,   200.0f,  5.0f,  kPerJoint,    \
    "f_c of G(s) = ω_c/(s + ω_c), ω_c = 2π f_c")                                                                        \
  X(kTorqueLimitSpec, torque_limit,        "torque_limit",      "N.m | N",           0.0f,   100.0f,  3.0f,  kPerJoint,    \
    "|τ| limit")                                                                                                        \
  X(kOrganForceSpec,  organ_force_limit_N, "organ_force_limit", "N",                 0.1f,   40.0f,   10.0f, kScalarAfter, \
    "|commanded tip force| ceiling")
// clang-format on

#define COMANIP_GAIN_SPEC(spec, member, name, unit, lo, hi, def, shape, meaning) \
  inline constexpr GainSpec spec{name, unit, lo, hi, GainShape::shape == GainShape::kPerJoint, def, meaning};
COMANIP_LAW_GAINS(COMANIP_GAIN_SPEC)
#undef COMANIP_GAIN_SPEC

namespace detail {
template <int n, GainShape shape>
struct GainValue {
  using type = float;
  static constexpr float make(float v) { return v; }
};
template <int n>
struct GainValue<n, GainShape::kPerJoint> {
  using type = std::array<float, static_cast<std::size_t>(n)>;
  static constexpr type make(float v) {
    type j{};
    j.fill(v);
    return j;
  }
};
}  // namespace detail

template <int n>
struct Gains {
  using Joint = std::array<float, static_cast<std::size_t>(n)>;
  static Joint all(float v) { return detail::GainValue<n, GainShape::kPerJoint>::make(v); }
#define COMANIP_GAIN_MEMBER(spec, member, name, unit, lo, hi, def, shape, meaning) \
  typename detail::GainValue<n, GainShape::shape>::type member = detail::GainValue<n, GainShape::shape>::make(def);
  COMANIP_LAW_GAINS(COMANIP_GAIN_MEMBER)
#undef COMANIP_GAIN_MEMBER
};

namespace detail {
// The gains of one GainShape: f(spec, value&, joint) for the given joint (kPerJoint) or −1.
template <GainShape pass, class G, class F>
void visit_gains(G& g, int joint, F& f) {
#define COMANIP_GAIN_VISIT(spec, member, name, unit, lo, hi, def, shape, meaning)    \
  if constexpr (GainShape::shape == pass) {                                          \
    if constexpr (pass == GainShape::kPerJoint) {                                    \
      f(spec, g.member[static_cast<std::size_t>(joint)], joint);                     \
    } else {                                                                         \
      f(spec, g.member, -1);                                                         \
    }                                                                                \
  }
  COMANIP_LAW_GAINS(COMANIP_GAIN_VISIT)
#undef COMANIP_GAIN_VISIT
}
}  // namespace detail

// Visits every gain value with its spec: f(const GainSpec&, value&, int joint), joint −1 for a
// scalar gain, in the CAN table's order (GainShape).
template <int n, class G, class F>
void for_each_gain(G& g, F&& f) {
  detail::visit_gains<GainShape::kScalar>(g, -1, f);
  for (int j = 0; j < n; ++j) detail::visit_gains<GainShape::kPerJoint>(g, j, f);
  detail::visit_gains<GainShape::kScalarAfter>(g, -1, f);
}

// Visits every gain once, as the files hold it: f(const GainSpec&, member&) with member a float
// or, per joint, Gains<n>::Joint, in the list's order (the [gains] tables of the scenario and
// passivity files).
template <int n, class G, class F>
void for_each_gain_member(G& g, F&& f) {
#define COMANIP_GAIN_MEMBER_VISIT(spec, member, name, unit, lo, hi, def, shape, meaning) f(spec, g.member);
  COMANIP_LAW_GAINS(COMANIP_GAIN_MEMBER_VISIT)
#undef COMANIP_GAIN_MEMBER_VISIT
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

// A parameter's dotted name: "kp[2]" (a gain of joint 2), "duty_limit", "motors[1].resistance_ohm",
// "sensor1.calibration[2][5]" — the names of the CAN table, the walker
// (law_config_fields.hpp) and the tool's configuration file. group_index follows the group if
// there is one, else the name. Into `out` (NUL-terminated, truncated to N − 1): its length.
template <std::size_t N>
constexpr std::size_t format_dotted_name(const char* group, int group_index, const char* name, int i, int j,
                                         char (&out)[N]) {
  static_assert(N >= 2);
  std::size_t k = 0;
  const auto put = [&](char c) {
    if (k + 1 < N) out[k++] = c;
  };
  const auto puts = [&](const char* s) {
    for (; *s != '\0'; ++s) put(*s);
  };
  const auto index = [&](int v) {
    put('[');
    char digits[12]{};
    int d = 0;
    unsigned u = v < 0 ? 0u : static_cast<unsigned>(v);
    do {
      digits[d++] = static_cast<char>('0' + u % 10u);
      u /= 10u;
    } while (u != 0u);
    while (d > 0) put(digits[--d]);
    put(']');
  };
  if (group[0] != '\0') {
    puts(group);
    if (group_index >= 0) index(group_index);
    put('.');
    puts(name);
  } else {
    puts(name);
    if (group_index >= 0) index(group_index);
  }
  if (i >= 0) index(i);
  if (j >= 0) index(j);
  out[k] = '\0';
  return k;
}

struct ParamError {
  ParamErrorCode code = ParamErrorCode::kOk;
  const char* name = "";   // the offending gain, or the configuration field's member
  int joint = -1;          // its joint (a gain, motors[j], encoders[j]), or −1
  const char* group = "";  // a configuration field's group ("motors", "sensor1"), else ""
  int i = -1, j = -1;      // a configuration field's element (vector, matrix row and column)
  explicit operator bool() const { return code != ParamErrorCode::kOk; }
};

// The offending parameter's dotted name (format_dotted_name).
template <std::size_t N>
constexpr std::size_t format_error_name(const ParamError& e, char (&out)[N]) {
  return format_dotted_name(e.group, e.joint, e.name, e.i, e.j, out);
}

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

// validate(LawParams): the gains against their specs (validate_gains), then the configuration's
// fields against the ranges of the walk and the checks across fields (validate_config, found by
// argument-dependent lookup in law_config_fields.hpp, included below).
template <int n, class ArmParams>
ParamError validate(const LawParams<n, ArmParams>& p) {
  if (const ParamError e = validate_gains<n>(p.gains)) return e;
  return validate_config(p.config, p.gains);
}

}  // namespace comanip::law

// The configuration's walk, with validate_config (it includes this header back: the definitions
// above are what it needs).
#include "firmware/law/law_config_fields.hpp"
