// math::near_whole against its definition, |x − round(x)| ≤ tol with libm's round: on every float
// next to each whole number and each half from 0 to 2^12, on 1,000,000 floats spread over
// [2^12, 2^25] (bit patterns in steps), and at the float extremes of the range.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>

#include "firmware/math/near_whole.hpp"

namespace {

bool by_definition(float x, float tol) { return std::fabs(x - std::round(x)) <= tol; }

void expect_agrees(float x) {
  for (const float tol : {0.0f, 1e-6f, 1e-3f, 0.25f, 0.49f}) {
    ASSERT_EQ(comanip::math::near_whole(x, tol), by_definition(x, tol)) << "x " << x << " tol " << tol;
  }
}

}  // namespace

TEST(NearWhole, AgreesWithRoundAroundWholesAndHalves) {
  for (int k = 0; k <= 8192; ++k) {  // k/2: every whole number and every half up to 4096
    const float c = static_cast<float>(k) * 0.5f;
    float x = c;
    for (int i = 0; i < 40; ++i) x = std::nextafter(x, 0.0f);
    for (int i = 0; i < 80; ++i) {
      expect_agrees(x);
      x = std::nextafter(x, INFINITY);
    }
  }
}

TEST(NearWhole, AgreesWithRoundOverTheWideRange) {
  const std::uint32_t lo = std::bit_cast<std::uint32_t>(4096.0f), hi = std::bit_cast<std::uint32_t>(33554432.0f);
  const std::uint32_t stride = (hi - lo) / 1'000'000u;
  for (std::uint32_t b = lo; b <= hi; b += stride) expect_agrees(std::bit_cast<float>(b));
  expect_agrees(8388607.5f);
  expect_agrees(8388608.0f);
  expect_agrees(16777215.0f);
  expect_agrees(3.0e38f);
}
