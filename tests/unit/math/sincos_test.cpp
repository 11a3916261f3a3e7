// math::sincos (firmware/math/sincos.hpp), the control step's sin/cos: its error against double
// sin/cos on a dense grid, the bound its header states (2.5e-7 absolute for |x| ≤ 100), the joint
// ranges, the quadrant boundaries, and non-finite arguments.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "firmware/math/sincos.hpp"

namespace {

// Grid density: the emulated target computes the double references in software, 100× fewer points.
#if defined(__arm__)
constexpr int kDensity = 100;
#else
constexpr int kDensity = 1;
#endif

struct MaxError {
  double sin = 0.0, cos = 0.0;
};

MaxError sweep(double lo, double hi, int points) {
  MaxError e;
  for (int i = 0; i <= points; ++i) {
    const float x = static_cast<float>(lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(points));
    const comanip::math::SinCos sc = comanip::math::sincos(x);
    const double xd = static_cast<double>(x);
    e.sin = std::fmax(e.sin, std::fabs(static_cast<double>(sc.s) - std::sin(xd)));
    e.cos = std::fmax(e.cos, std::fabs(static_cast<double>(sc.c) - std::cos(xd)));
  }
  return e;
}

}  // namespace

TEST(SinCos, WithinTheStatedBoundUpTo100) {
  const MaxError e = sweep(-100.0, 100.0, 2000000 / kDensity);
  std::printf("sincos: max |error| on [-100, 100]: sin %.3g, cos %.3g\n", e.sin, e.cos);
  EXPECT_LE(e.sin, 2.5e-7);
  EXPECT_LE(e.cos, 2.5e-7);
}

// The step's angles: q1 and q3 in ±π, q2 + θ0 in (0, π).
TEST(SinCos, OnTheJointRanges) {
  const MaxError e = sweep(-3.2, 3.2, 400000 / kDensity);
  std::printf("sincos: max |error| on [-3.2, 3.2]: sin %.3g, cos %.3g\n", e.sin, e.cos);
  EXPECT_LE(e.sin, 2.0e-7);
  EXPECT_LE(e.cos, 2.0e-7);
}

// Exact values where they are representable, and the signs either side of each quadrant edge.
TEST(SinCos, QuadrantsAndSpecialPoints) {
  const comanip::math::SinCos z = comanip::math::sincos(0.0f);
  EXPECT_EQ(z.s, 0.0f);
  EXPECT_EQ(z.c, 1.0f);
  const float half_pi = 1.57079632679f;
  for (int k = -8; k <= 8; ++k) {
    for (const float d : {-1e-3f, 1e-3f}) {
      // Through a volatile: one rounded value for both sides (FMA contraction could otherwise
      // fuse the product and the sum differently for the two uses).
      volatile float x_rounded = static_cast<float>(k) * half_pi + d;
      const float x = x_rounded;
      const comanip::math::SinCos sc = comanip::math::sincos(x);
      EXPECT_NEAR(static_cast<double>(sc.s), std::sin(static_cast<double>(x)), 2.5e-7) << k;
      EXPECT_NEAR(static_cast<double>(sc.c), std::cos(static_cast<double>(x)), 2.5e-7) << k;
    }
  }
}

TEST(SinCos, NonFiniteGivesNaN) {
  for (const float x : {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                        std::numeric_limits<float>::quiet_NaN()}) {
    const comanip::math::SinCos sc = comanip::math::sincos(x);
    EXPECT_TRUE(std::isnan(sc.s));
    EXPECT_TRUE(std::isnan(sc.c));
  }
}
