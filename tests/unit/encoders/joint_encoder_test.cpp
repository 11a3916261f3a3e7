// Encoder decoding (encoders/joint_encoder.hpp): wrap-safe differences and the velocity estimate.
#include <gtest/gtest.h>

#include <cstdint>

#include "firmware/encoders/joint_encoder.hpp"

using comanip::encoders::EncoderConfig;
using comanip::encoders::JointEncoder;

TEST(JointEncoder, WrappedDeltaAcrossTheWrap) {
  EXPECT_EQ(JointEncoder::wrapped_delta(3u, 65533u, 16), 6);       // 65533 → 65535 → 0 → 3
  EXPECT_EQ(JointEncoder::wrapped_delta(65530u, 4u, 16), -10);     // backwards through 0
  EXPECT_EQ(JointEncoder::wrapped_delta(5u, 0xFFFFFFFEu, 32), 7);  // 32-bit wrap
  EXPECT_EQ(JointEncoder::wrapped_delta(0x7FFFu, 0u, 16), 32767);  // the largest step it can tell
}

// A joint turning at a constant 0.5 rad/s through a 16-bit counter that wraps many times: the
// position follows exactly (to one count) and the velocity converges to 0.5 rad/s.
TEST(JointEncoder, PositionAndVelocityThroughManyWraps) {
  const EncoderConfig c{16, 1.0e-5f};  // 10 µrad per count
  JointEncoder e;
  const std::uint32_t start = 65000;
  e.reset(start, 0.25f);
  const double speed = 0.5, T = 1e-4;
  const float alpha = 0.09f;  // ≈150 Hz at 10 kHz
  for (int k = 1; k <= 30000; ++k) {  // 3 s: 150000 counts, 2.3 wraps
    const auto counts = static_cast<std::int64_t>(speed * k * T / 1.0e-5);
    const auto raw = static_cast<std::uint32_t>((start + static_cast<std::uint64_t>(counts)) & 0xFFFFu);
    e.update(raw, c, static_cast<float>(T), alpha);
  }
  EXPECT_NEAR(e.position(c), 0.25f + 1.5f, 2e-5f);
  EXPECT_NEAR(e.velocity(), 0.5f, 0.01f);
}

// The velocity uses the real interval: a missed period (dt doubled, two periods of motion) gives
// the same speed, not twice it.
TEST(JointEncoder, VelocityUsesTheRealInterval) {
  const EncoderConfig c{32, 1.0e-4f};
  JointEncoder e;
  e.reset(0u, 0.0f);
  e.update(20u, c, 2e-4f, 1.0f);  // 20 counts in 0.2 ms: 10 rad/s, unfiltered (α = 1)
  EXPECT_NEAR(e.velocity(), 10.0f, 1e-4f);
}

// The control step's form (the wrap shift given apart, position and velocity returned) against
// update_with_rate() and position(): the same bits, through 16- and 32-bit wraps both ways.
TEST(JointEncoder, StepFormIsUpdateWithRateBitForBit) {
  for (const EncoderConfig c : {EncoderConfig{16, 1.0e-5f}, EncoderConfig{32, -3.1e-6f}, EncoderConfig{12, 2.0e-4f}}) {
    JointEncoder a, b;
    a.reset(65500u, 0.3f);
    b.reset(65500u, 0.3f);
    std::uint32_t raw = 65500u;
    for (int k = 0; k < 2000; ++k) {
      raw += static_cast<std::uint32_t>((k % 7) * 37) - 90u;  // forwards and backwards, across wraps
      const float inv_dt = k % 5 == 0 ? 5000.0f : 10000.0f;
      a.update_with_rate(raw, c, inv_dt, 0.09f);
      const JointEncoder::Reading r = b.step(raw, 32u - c.counter_bits, c.position_per_count, inv_dt, 0.09f);
      ASSERT_EQ(r.position, a.position(c)) << k;
      ASSERT_EQ(r.velocity, a.velocity()) << k;
      ASSERT_EQ(b.counts(), a.counts()) << k;
    }
  }
}
