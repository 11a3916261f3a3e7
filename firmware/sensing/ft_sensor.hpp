#pragma once
// One 6-axis force/torque sensor, from raw ADC counts to the external wrench in F_r (docs/control-law.md
// step 1): counts → volts → minus bias (tare) → 6×6 calibration → wrench at O_i in F_i → minus the
// weight of what the sensor carries, rotated with the pose → rotated into F_r.
//
// Sign convention: the calibrated reading is the wrench that the world applies on the sensor's tool
// side (the carried body) at O_i. For sensor 1 that is −w_e (organ on instrument, at O1); for
// sensor 2 it is −w_s (surgeon on instrument, at O2). A static carried body of mass m with centre
// of mass c (in F_i, from O_i) adds its weight [m g_i; c × m g_i], g_i = R_iᵀ g, which is removed.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/math/geometry.hpp"
#include "firmware/math/static_for.hpp"

namespace comanip::sensing {

using Vec3f = math::Vec3<float>;
using Vec6f = math::Vec6<float>;
using Mat3f = math::Mat3<float>;
using Mat6f = math::Mat6<float>;

using GaugeCounts = std::array<std::uint16_t, 6>;

struct FtSensorConfig {
  // Gauge volts (bias removed) → [f; m] at O_i in F_i, N and N·m.
  Mat6f calibration = Mat6f::Identity();
  // ADC scale referred to the gauge (ADC reference over full scale, divided by the amplifier gain).
  float volts_per_count = 3.3f / 4096.0f;
  // Per-gauge offset in volts, set by the tare (includes the ADC's mid-rail offset).
  Vec6f bias_V = Vec6f::Constant(1.65f);
  // What the sensor carries between itself and the contact point.
  float carried_mass_kg = 0.0f;
  Vec3f carried_com_m = Vec3f::Zero();  // in F_i, from O_i
  // A gauge within this many counts of either rail is saturated (or its cable is off).
  std::uint16_t adc_full_scale_counts = 4095;
  std::uint16_t rail_margin_counts = 8;
};

struct FtReading {
  Vec6f wrench_r;   // external wrench on the instrument at O_i, in F_r
  bool saturated;   // a gauge at a rail: the wrench is not to be trusted
};

// The carried body's weight as the sensor sees it, in F_i at O_i.
inline Vec6f carried_weight_wrench(const FtSensorConfig& c, const Mat3f& R_sensor,
                                   const Vec3f& gravity_r) {
  const Vec3f f = c.carried_mass_kg * (R_sensor.transpose() * gravity_r);
  Vec6f w;
  w << f, c.carried_com_m.cross(f);
  return w;
}

inline bool gauge_saturated(const FtSensorConfig& c, const GaugeCounts& counts) {
  for (const std::uint16_t n : counts) {
    if (n <= c.rail_margin_counts ||
        n >= static_cast<std::uint16_t>(c.adc_full_scale_counts - c.rail_margin_counts)) {
      return true;
    }
  }
  return false;
}

inline Vec6f gauge_volts(const FtSensorConfig& c, const GaugeCounts& counts) {
  Vec6f v;
  for (int i = 0; i < 6; ++i) v(i) = static_cast<float>(counts[static_cast<std::size_t>(i)]) * c.volts_per_count;
  return v;
}

inline FtReading read_wrench(const FtSensorConfig& c, const GaugeCounts& counts,
                             const Mat3f& R_sensor, const Vec3f& gravity_r) {
  const Vec6f w_sensor = c.calibration * (gauge_volts(c, counts) - c.bias_V) -
                         carried_weight_wrench(c, R_sensor, gravity_r);
  return {math::rotate_wrench(R_sensor, w_sensor), gauge_saturated(c, counts)};
}

// ---- the control step's form of read_wrench (docs/control-law.md "How the step evaluates it") --
// read_wrench() with everything that does not depend on the sample folded in when a parameter set
// is staged, and the result left in the instrument frame F_ins (the step takes T12 and Jᵀ there,
// where both are a few products; RcmArm4::joint_torques). For sensor i with F_i = R_ins S (S: the
// sensor in the instrument frame) and k = volts_per_count, the wrench in the instrument frame is
//   w_ins = diag(S, S) [C (k n − b) − W_i(Sᵀ g_ins)],   g_ins = R_insᵀ g,
// where W_i(g_i) = [m g_i; c × m g_i]. S is a rotation (RcmArmParams' validation: SᵀS = 1 and
// det S = +1, to 1e-4), so diag(S, S) W_i(Sᵀ g_ins) = [m g_ins; (m S c) × g_ins], and
//   w_ins = A (n − b/k) − [m g_ins; (m S c) × g_ins],   A = diag(S, S) C k (6×6):
// one 6×6 multiply-accumulate on the centred counts (n − b/k: no cancellation of large terms, the
// same accuracy as the volts form), the carried weight from g_ins with m and m S c. read_wrench's
// result in F_r is diag(R_ins, R_ins) w_ins. The saturation test is one unsigned comparison a gauge.
struct FoldedSensor {
  std::array<std::array<float, 6>, 6> gain;  // A by columns: gain[i][r] = A(r, i)
  std::array<float, 6> bias_counts;          // b / k
  float carried_mass_kg;                     // m
  Vec3f carried_moment_kgm;                  // m S c: the carried body's first moment about O_i, in F_ins
  std::uint32_t first_ok;  // rail_margin + 1: counts − first_ok wraps below the lower rail band
  std::uint32_t ok_width;  // full_scale − 2 rail_margin − 1: the gauge is fine iff counts − first_ok < ok_width
};

inline FoldedSensor fold_sensor(const FtSensorConfig& c, const Mat3f& sensor_in_instrument) {
  FoldedSensor f{};
  Mat6f rot = Mat6f::Zero();
  rot.topLeftCorner<3, 3>() = sensor_in_instrument;
  rot.bottomRightCorner<3, 3>() = sensor_in_instrument;
  const Mat6f A = rot * c.calibration * c.volts_per_count;
  for (Eigen::Index i = 0; i < 6; ++i) {
    const auto column = static_cast<std::size_t>(i);
    for (Eigen::Index r = 0; r < 6; ++r) f.gain[column][static_cast<std::size_t>(r)] = A(r, i);
    f.bias_counts[column] = c.bias_V(i) / c.volts_per_count;
  }
  f.carried_mass_kg = c.carried_mass_kg;
  f.carried_moment_kgm = c.carried_mass_kg * (sensor_in_instrument * c.carried_com_m);
  f.first_ok = static_cast<std::uint32_t>(c.rail_margin_counts) + 1u;
  f.ok_width = static_cast<std::uint32_t>(c.adc_full_scale_counts) - 2u * c.rail_margin_counts - 1u;
  return f;
}

struct FoldedReading {
  Vec6f wrench_ins;  // external wrench on the instrument at O_i, in the instrument frame F_ins
  bool saturated;    // a gauge at a rail: the wrench is not to be trusted
};

// The external wrench at O_i in F_ins and the saturation flag: read_wrench(c, counts, R_ins S, g)
// is [R_ins f; R_ins m] of it, up to float rounding; gravity_ins = R_insᵀ g.
inline FoldedReading read_folded(const FoldedSensor& f, const GaugeCounts& counts, const Vec3f& gravity_ins) {
  // −[m g_ins; (m S c) × g_ins], then A's columns times each gauge's centred count, summed in six
  // floats (the gauges and rows written out by static_for: in registers, where an Eigen vector
  // summed column by column goes through memory at every gauge, docs/target-benchmarks.md §1).
  const Vec3f weight_N = f.carried_mass_kg * gravity_ins;
  const Vec3f weight_moment_Nm = f.carried_moment_kgm.cross(gravity_ins);
  std::array<float, 6> w{-weight_N(0), -weight_N(1), -weight_N(2), -weight_moment_Nm(0), -weight_moment_Nm(1), -weight_moment_Nm(2)};
  bool saturated = false;
  math::static_for<6>([&](auto i) {
    const std::uint32_t n = counts[i];
    saturated |= n - f.first_ok >= f.ok_width;
    const float centred = static_cast<float>(n) - f.bias_counts[i];
    math::static_for<6>([&](auto r) { w[r] += f.gain[i][r] * centred; });
  });
  return {Vec6f(w[0], w[1], w[2], w[3], w[4], w[5]), saturated};
}

}  // namespace comanip::sensing
