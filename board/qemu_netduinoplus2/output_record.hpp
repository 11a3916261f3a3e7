#pragma once
// One control step's outputs as 32-bit words (float fields by their bits), in a fixed order that
// the emulated image prints and the host comparison (tests/target/host_vs_target.cpp) reads back,
// and a running FNV-1a hash over them, so that bit-identical runs are recognised exactly.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "firmware/law/law_io.hpp"

namespace comanip::board::emulated {

// How a word is compared between host and target.
enum class FieldKind : std::uint8_t {
  kExact,        // integer: tick, status
  kDuty,         // PWM duty (dimensionless)
  kJointState,   // q, q̇
  kTorque,       // N·m or N (joint space), and the tip force
  kWrench,       // N, N·m
  kMeasured,     // straight conversions of the inputs: bus voltage, currents, β
};

struct Field {
  const char* name;
  FieldKind kind;
};

inline constexpr std::size_t kRecordWords = 4 + 5 + 9 * 4 + 2 * 6;  // 57

namespace detail {
constexpr std::array<Field, kRecordWords> make_fields() {
  std::array<Field, kRecordWords> f{};
  std::size_t i = 0;
  const char* const duty[] = {"duty[0]", "duty[1]", "duty[2]", "duty[3]"};
  for (const char* n : duty) f[i++] = {n, FieldKind::kDuty};
  f[i++] = {"tick", FieldKind::kExact};
  f[i++] = {"status", FieldKind::kExact};
  f[i++] = {"beta", FieldKind::kMeasured};
  f[i++] = {"bus_V", FieldKind::kMeasured};
  f[i++] = {"tip_force_command_N", FieldKind::kTorque};
  struct Group {
    const char* names[4];
    FieldKind kind;
  };
  const Group groups[] = {
      {{"q[0]", "q[1]", "q[2]", "q[3]"}, FieldKind::kJointState},
      {{"qd[0]", "qd[1]", "qd[2]", "qd[3]"}, FieldKind::kJointState},
      {{"tau_s[0]", "tau_s[1]", "tau_s[2]", "tau_s[3]"}, FieldKind::kTorque},
      {{"tau_e[0]", "tau_e[1]", "tau_e[2]", "tau_e[3]"}, FieldKind::kTorque},
      {{"tau_d[0]", "tau_d[1]", "tau_d[2]", "tau_d[3]"}, FieldKind::kTorque},
      {{"eps[0]", "eps[1]", "eps[2]", "eps[3]"}, FieldKind::kTorque},
      {{"tau[0]", "tau[1]", "tau[2]", "tau[3]"}, FieldKind::kTorque},
      {{"current_A[0]", "current_A[1]", "current_A[2]", "current_A[3]"}, FieldKind::kMeasured},
      {{"tm.duty[0]", "tm.duty[1]", "tm.duty[2]", "tm.duty[3]"}, FieldKind::kDuty},
  };
  for (const Group& g : groups) {
    for (const char* n : g.names) f[i++] = {n, g.kind};
  }
  const char* const organ[] = {"organ_f[0]", "organ_f[1]", "organ_f[2]",
                               "organ_m[0]", "organ_m[1]", "organ_m[2]"};
  const char* const surgeon[] = {"surgeon_f[0]", "surgeon_f[1]", "surgeon_f[2]",
                                 "surgeon_m[0]", "surgeon_m[1]", "surgeon_m[2]"};
  for (const char* n : organ) f[i++] = {n, FieldKind::kWrench};
  for (const char* n : surgeon) f[i++] = {n, FieldKind::kWrench};
  return f;
}
}  // namespace detail

inline constexpr std::array<Field, kRecordWords> kFields = detail::make_fields();

inline std::uint32_t float_bits(float x) {
  std::uint32_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}
inline float bits_float(std::uint32_t u) {
  float x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

using Record = std::array<std::uint32_t, kRecordWords>;

inline Record record_words(const law::Outputs<4>& o) {
  Record r{};
  std::size_t i = 0;
  for (const float d : o.duty) r[i++] = float_bits(d);
  const law::Telemetry<4>& t = o.telemetry;
  r[i++] = t.tick;
  r[i++] = t.status;
  r[i++] = float_bits(t.beta);
  r[i++] = float_bits(t.bus_V);
  r[i++] = float_bits(t.tip_force_command_N);
  for (const auto* joint : {&t.q, &t.qd, &t.tau_s, &t.tau_e, &t.tau_d, &t.eps, &t.tau, &t.current_A,
                            &t.duty}) {
    for (const float v : *joint) r[i++] = float_bits(v);
  }
  for (const float v : t.organ_on_instrument) r[i++] = float_bits(v);
  for (const float v : t.surgeon_on_instrument) r[i++] = float_bits(v);
  return r;
}

// FNV-1a (32-bit) over the words' little-endian bytes.
inline constexpr std::uint32_t kFnvOffset = 2166136261u;
inline std::uint32_t fnv1a(std::uint32_t h, const Record& r) {
  for (const std::uint32_t w : r) {
    for (int b = 0; b < 4; ++b) {
      h ^= (w >> (8 * b)) & 0xFFu;
      h *= 16777619u;
    }
  }
  return h;
}

// Steps of a run whose whole record is printed ("T" lines); every step prints its duties and
// status ("D" lines). USART output costs ~16 µs a character in QEMU, so the full record goes out
// every tenth step only; the hash covers every word of every step.
inline constexpr std::uint32_t kFullRecordEvery = 10;

}  // namespace comanip::board::emulated
