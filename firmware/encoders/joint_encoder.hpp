#pragma once
// A joint's position and velocity from a raw quadrature counter value.
//
// The counter is `counter_bits` wide (TIM3/TIM4 are 16-bit, TIM2/TIM5 32-bit) and wraps. The step
// difference is taken modulo 2^bits and sign-extended, so it is right across a wrap as long as the
// joint moves less than half the counter range between two samples (at 16 bits and 10 kHz that is
// 327 million counts a second: never reached).
//
// Velocity: the position difference over the sample interval (from the tick count, so a missed
// period does not double the estimate), through a first-order low-pass. A single count per period
// is a large step at 10 kHz; the filter trades that quantisation noise for a lag of 1/(2π f_v).
#include <cstdint>

namespace comanip::encoders {

struct EncoderConfig {
  std::uint8_t counter_bits = 32;  // 1..32
  float position_per_count = 1.0f;  // rad (revolute) or m (prismatic) per count, signed
};

class JointEncoder {
 public:
  // Take `raw` as the reading at joint position `position` (homing sets this).
  void reset(std::uint32_t raw, float position) {
    last_raw_ = raw;
    counts_ = 0;
    position_at_reset_ = position;
    velocity_ = 0.0f;
  }

  // Sign-extended difference of two `bits`-wide counter values.
  static std::int32_t wrapped_delta(std::uint32_t raw, std::uint32_t last, std::uint8_t bits) {
    return wrapped_delta_shift(raw, last, 32u - bits);
  }
  // The same with shift = 32 − bits (the control step takes it once per parameter set).
  static std::int32_t wrapped_delta_shift(std::uint32_t raw, std::uint32_t last, std::uint32_t shift) {
    const std::uint32_t d = (raw - last) << shift;
    return static_cast<std::int32_t>(d) >> shift;
  }

  // dt_s: time since the previous sample; alpha: the velocity filter's coefficient.
  void update(std::uint32_t raw, const EncoderConfig& c, float dt_s, float alpha) {
    const std::int32_t delta = wrapped_delta(raw, last_raw_, c.counter_bits);
    last_raw_ = raw;
    counts_ += delta;
    const float speed = static_cast<float>(delta) * c.position_per_count / dt_s;
    velocity_ += alpha * (speed - velocity_);
  }

  // update() with the interval's reciprocal (the control step takes it once for all joints).
  void update_with_rate(std::uint32_t raw, const EncoderConfig& c, float inv_dt_s, float alpha) {
    const std::int32_t delta = wrapped_delta(raw, last_raw_, c.counter_bits);
    last_raw_ = raw;
    counts_ += delta;
    const float speed = static_cast<float>(delta) * c.position_per_count * inv_dt_s;
    velocity_ += alpha * (speed - velocity_);
  }

  // update_with_rate() then position() and velocity(), for the control step: the wrap shift
  // 32 − counter_bits and position_per_count given apart (prepared when a parameter set is
  // staged). The same arithmetic, so the same bits.
  struct Reading {
    float position, velocity;
  };
  Reading step(std::uint32_t raw, std::uint32_t shift, float per_count, float inv_dt_s,
                                      float alpha) {
    const std::int32_t delta = wrapped_delta_shift(raw, last_raw_, shift);
    last_raw_ = raw;
    counts_ += delta;
    const float speed = static_cast<float>(delta) * per_count * inv_dt_s;
    const float v = velocity_ + alpha * (speed - velocity_);
    velocity_ = v;
    return {position_at_reset_ + static_cast<float>(counts_) * per_count, v};
  }

  float position(const EncoderConfig& c) const {
    return position_at_reset_ + static_cast<float>(counts_) * c.position_per_count;
  }
  float velocity() const { return velocity_; }
  std::int32_t counts() const { return counts_; }

 private:
  std::uint32_t last_raw_ = 0;
  std::int32_t counts_ = 0;  // since reset; the joint's travel bounds it far below 2^31
  float position_at_reset_ = 0.0f;
  float velocity_ = 0.0f;
};

}  // namespace comanip::encoders
