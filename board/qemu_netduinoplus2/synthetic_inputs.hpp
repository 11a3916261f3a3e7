#pragma once
// The emulated board's sensors: a deterministic sequence of raw samples, in integer arithmetic
// only, so that the emulated image and the host build (tests/target/host_vs_target.cpp) feed the
// law bit-identical inputs. QEMU models no ADC, DMA or encoder timer (README.md beside this file); this stands
// for the sample the drivers would deliver each control period.
//
// Step k = 1, 2, … of the sequence (k = 0 is the sample the encoders are referenced on):
//   encoders  triangle waves of a few counts a step about raw values chosen to wrap: joint 1
//             (32-bit) about 2^31, joints 2 and 3 (16-bit) across 0xFFFF→0 and 0→0xFFFF, joint 4
//             (32-bit) across 0xFFFFFFFF→0; speeds 0.05–0.4 rad/s and 0.05 m/s;
//   sensor 1  (organ) mid-rail plus a slow contact ramp and small waves; gauge 5 sits at the
//             rail on step 613 (kSensor1Saturated);
//   sensor 2  (surgeon) a steady push of ~1000 counts (≈10 N at the handle) plus a slow wave and a
//             10 Hz tremor: the commanded tip force crosses the 10 N ceiling after ~550 steps
//             (kForceCeiling);
//   currents  mid-scale plus waves (±0.5 A); joint 2 reads 3.4 A on step 777 (kOverCurrent);
//   bus       24 V ± 6 counts;
//   tick      k, plus one from step 500 on: step 500 follows a missed period (kTickIrregular).
#include <array>
#include <cstdint>

#include "firmware/law/law_io.hpp"

namespace comanip::board::emulated {

inline constexpr int kJoints = 4;
using Sample = law::RawSample<kJoints>;

// The pose the encoders are referenced at: three rotations (rad), then the insertion (m).
inline constexpr std::array<float, kJoints> kReferencePose = {0.0f, 0.2f, 0.0f, 0.08f};

// Triangle wave of period `period` steps (even) and amplitude `amplitude`: 0 at k = 0, rising.
constexpr std::int32_t triangle(std::uint32_t k, std::uint32_t period, std::int32_t amplitude) {
  const std::uint32_t half = period / 2, quarter = period / 4;
  const std::uint32_t phase = (k + quarter) % period;  // shifted so that it starts at 0
  const std::uint32_t v = phase < half ? phase : period - phase;  // 0 … half
  return (2 * static_cast<std::int32_t>(v) - static_cast<std::int32_t>(half)) * amplitude /
         static_cast<std::int32_t>(half);
}

constexpr std::uint16_t counts(std::int32_t v) {
  return static_cast<std::uint16_t>(v < 0 ? 0 : (v > 4095 ? 4095 : v));
}

constexpr Sample synthetic_sample(std::uint32_t k) {
  Sample s{};
  const auto ki = static_cast<std::int32_t>(k);
  // Encoders: raw counter values (the law takes differences modulo the counter width).
  s.encoder_counts[0] = 0x7FFFFF00u + static_cast<std::uint32_t>(triangle(k, 800, 400));
  s.encoder_counts[1] = (65000u + static_cast<std::uint32_t>(triangle(k, 1000, 700))) & 0xFFFFu;
  s.encoder_counts[2] = (100u - static_cast<std::uint32_t>(triangle(k, 500, 300))) & 0xFFFFu;
  s.encoder_counts[3] = 0xFFFFFF00u + static_cast<std::uint32_t>(triangle(k, 1000, 400));
  // Sensor 1, the organ: contact ramp on the axial force gauge, small waves elsewhere.
  const std::int32_t ramp = ki / 4 < 150 ? ki / 4 : 150;
  s.sensor1_counts[0] = counts(2048 + 12 + triangle(k, 360, 25));
  s.sensor1_counts[1] = counts(2048 - 7 + triangle(k, 440, 18));
  s.sensor1_counts[2] = counts(2048 + ramp + triangle(k, 200, 6));
  s.sensor1_counts[3] = counts(2048 + 3 + triangle(k, 520, 9));
  s.sensor1_counts[4] = counts(2048 - 5 + triangle(k, 300, 7));
  s.sensor1_counts[5] = counts(k == 613 ? 4095 : 2048 + 2 + triangle(k, 640, 4));
  // Sensor 2, the surgeon: a steady push with a slow wave and a 10 Hz tremor (1000 steps at 10 kHz).
  const std::int32_t tremor = triangle(k, 1000, 20);
  s.sensor2_counts[0] = counts(2048 + 1000 + triangle(k, 700, 60) + tremor);
  s.sensor2_counts[1] = counts(2048 - 300 + triangle(k, 300, 120));
  s.sensor2_counts[2] = counts(2048 - 180 + tremor);
  s.sensor2_counts[3] = counts(2048 + 40 + triangle(k, 900, 15));
  s.sensor2_counts[4] = counts(2048 - 25 + triangle(k, 420, 10));
  s.sensor2_counts[5] = counts(2048 + 10 + tremor / 4);
  for (std::uint32_t j = 0; j < static_cast<std::uint32_t>(kJoints); ++j) {
    s.motor_current_counts[j] = counts(2048 + triangle(k + 37 * j, 250 + 50 * j, 200));
  }
  if (k == 777) s.motor_current_counts[1] = counts(2048 + 1400);
  s.bus_voltage_counts = static_cast<std::uint16_t>(2708 + triangle(k, 900, 6));
  s.tick = k + (k >= 500 ? 1u : 0u);
  return s;
}

}  // namespace comanip::board::emulated
