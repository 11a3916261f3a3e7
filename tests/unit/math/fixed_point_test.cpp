// Q7.24 arithmetic against exact rational results.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "firmware/math/fixed_point.hpp"

using comanip::math::Q7_24;

TEST(FixedPoint, RoundTripIsWithinHalfAnLsb) {
  for (const float x : {0.0f, 1.0f, -1.0f, 3.14159265f, -0.001234f, 127.5f, -127.9f, 6.0e-8f}) {
    EXPECT_NEAR(Q7_24::from_float(x).to_float(), x, 0.5f * Q7_24::kLsb + 1e-7f * std::fabs(x));
  }
}

TEST(FixedPoint, ProductsRoundToNearest) {
  // 1.5 × 2.25 = 3.375 exactly representable.
  EXPECT_EQ((Q7_24::from_float(1.5f) * Q7_24::from_float(2.25f)).raw(),
            Q7_24::from_float(3.375f).raw());
  // Smallest positive × 0.5 is half an LSB: rounds up (away from the truncation bias) to one LSB.
  EXPECT_EQ((Q7_24::from_raw(1) * Q7_24::from_float(0.5f)).raw(), 1);
  // −1 LSB × 0.5 = −½ LSB rounds to 0 (round half up), never to −1 as truncation would.
  EXPECT_EQ((Q7_24::from_raw(-1) * Q7_24::from_float(0.5f)).raw(), 0);
}

TEST(FixedPoint, SaturatesInsteadOfWrapping) {
  const Q7_24 big = Q7_24::from_float(100.0f);
  EXPECT_EQ((big + big).raw(), INT32_MAX);
  EXPECT_EQ((-big - big).raw(), INT32_MIN);
  EXPECT_EQ((big * big).raw(), INT32_MAX);
  EXPECT_EQ((big * -big).raw(), INT32_MIN);
  EXPECT_EQ((-Q7_24::lowest()).raw(), INT32_MAX);
  EXPECT_EQ(Q7_24::from_float(1e9f).raw(), INT32_MAX);
  EXPECT_EQ(Q7_24::from_float(-1e9f).raw(), INT32_MIN);
  EXPECT_EQ(Q7_24::from_float(NAN).raw(), 0);
}

TEST(FixedPoint, DivisionRoundsAndGuardsZero) {
  EXPECT_EQ((Q7_24::from_float(1.0f) / Q7_24::from_float(4.0f)).raw(), Q7_24::from_float(0.25f).raw());
  EXPECT_EQ((Q7_24::from_float(-1.0f) / Q7_24::from_float(4.0f)).raw(), Q7_24::from_float(-0.25f).raw());
  // 1/3 = 5592405.33 LSB → 5592405.
  EXPECT_EQ((Q7_24::from_float(1.0f) / Q7_24::from_float(3.0f)).raw(), 5592405);
  EXPECT_EQ((Q7_24::from_float(-2.0f) / Q7_24::from_float(3.0f)).raw(), -11184811);
  EXPECT_EQ((Q7_24::from_float(1.0f) / Q7_24{}).raw(), INT32_MAX);
  EXPECT_EQ((Q7_24::from_float(-1.0f) / Q7_24{}).raw(), INT32_MIN);
}

TEST(FixedPoint, ComparisonsFollowValues) {
  EXPECT_TRUE(Q7_24::from_float(-0.5f) < Q7_24::from_float(0.25f));
  EXPECT_TRUE(Q7_24::from_float(2.0f) > Q7_24::from_float(1.999f));
  EXPECT_TRUE(Q7_24::from_float(1.0f) == Q7_24::from_raw(1 << 24));
}
