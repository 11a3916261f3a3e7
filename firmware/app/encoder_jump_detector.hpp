#pragma once
// An encoder jump or a burst of lost counts after homing (docs/safety.md, "encoder jump or count
// loss"): the counter moved between two control steps by more than any reachable speed allows.
// A noisy index or A/B line, a counter reset by a glitch, a timer reprogrammed, a cable
// reconnected: the position the law and the passivity gate use is then wrong by the jump, and the
// joint limits, the kinematics and the gravity model follow it.
//
// The bound: a DC motor driven from the bus turns at most at its no-load speed, V_bus / k_t
// (back-EMF equal to the bus; k_t in N·m/A = V·s/rad), the joint at that over the gear ratio N.
// The largest bus the board can see is the bus measurement's full scale, 4095 counts ×
// bus_volts_per_count (36.3 V for the reference board's 3.3 V · 11 divider, against a 24 V bus).
// A hand back-driving the arm can push past the no-load speed, so a margin of 2 is taken:
//     |Δcounts| ≤ 2 · V_fs / (k_t · |N| · |position_per_count|) · Δt
// (Δt from the sample's tick, so a missed period allows two periods' travel). For the reference
// motors (k_t 0.02 N·m/A, N = 100 rad/rad and 500 rad/m, 4096 counts a motor turn) that is
// 2 · 1815 rad/s at the motor = 36.3 rad/s on the rotations and 7.26 m/s on the insertion:
// 236.6 counts per 10 kHz step on every joint (the bound is on the motor shaft, where the
// encoders are).
//
// Not detected: a jump smaller than the bound (up to 236 counts: 3.6 mrad on a rotation, 0.73 mm
// on the insertion), and counts lost a few at a time (slow drift of the reference); docs/safety.md
// says what covers those (nothing but the joint limits).
//
// Constant time, no allocation; one per joint, called from the control interrupt.
#include <cmath>
#include <cstdint>

#include "firmware/control/motor_model.hpp"
#include "firmware/encoders/joint_encoder.hpp"

namespace comanip::app {

// Margin over the no-load speed at the bus measurement's full scale (above).
inline constexpr float kEncoderSpeedMargin = 2.0f;

// The largest counter speed (counts/s) a joint can reach: kEncoderSpeedMargin times the motor's
// no-load speed at bus_max_V. Infinite (never trips) only if the configuration's product
// k_t · N · position_per_count is 0, which law::validate refuses.
inline float max_encoder_counts_per_s(const control::MotorConfig& m, const encoders::EncoderConfig& e,
                                      float bus_max_V) {
  return kEncoderSpeedMargin * bus_max_V / std::fabs(m.torque_constant_NmA * m.gear_ratio * e.position_per_count);
}

class EncoderJumpDetector {
 public:
  // One sample of a `counter_bits`-wide counter. `max_delta_counts`: the largest |Δ| the bound
  // allows over the time since the previous sample. `check`: the joint is referenced (a jump
  // before its reference is taken is harmless: the reference comes after it). The counter is
  // followed in every case, so that checking starts from the sample before. True: a jump.
  bool update(std::uint32_t raw, std::uint8_t counter_bits, float max_delta_counts, bool check) {
    const std::int32_t delta = encoders::JointEncoder::wrapped_delta(raw, last_, counter_bits);
    const bool primed = primed_;
    last_ = raw;
    primed_ = true;
    last_delta_ = primed ? delta : 0;
    // Written so that a NaN bound trips.
    return primed && check && !(std::fabs(static_cast<float>(delta)) <= max_delta_counts);
  }
  // The counter's change at the last sample (0 at the first).
  std::int32_t last_delta() const { return last_delta_; }

 private:
  std::uint32_t last_ = 0;
  std::int32_t last_delta_ = 0;
  bool primed_ = false;
};

}  // namespace comanip::app
