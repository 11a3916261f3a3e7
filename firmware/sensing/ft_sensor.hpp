#pragma once
// One 6-axis force/torque sensor, from raw ADC counts to the external wrench in F_r (DESIGN.md §2
// step 1): counts → volts → minus bias (tare) → 6×6 calibration → wrench at O_i in F_i → minus the
// weight of what the sensor carries, rotated with the pose → rotated into F_r.
//
// Sign convention: the calibrated reading is the wrench that the world applies on the sensor's tool
// side (the carried body) at O_i. For sensor 1 that is −w_e (organ on instrument, at O1); for
// sensor 2 it is −w_s (surgeon on instrument, at O2). A static carried body of mass m with centre
// of mass c (in F_i, from O_i) adds its weight [m g_i; c × m g_i], g_i = R_iᵀ g, which is removed.
#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "firmware/math/geometry.hpp"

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

}  // namespace comanip::sensing
