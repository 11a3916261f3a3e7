// The I²t model against its analytic time to trip (the gauges' hold detector: detectors_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "firmware/app/protection.hpp"

namespace comanip::app {
namespace {

constexpr float kDt = 1.0e-4f;  // 10 kHz

// Steps until the model trips at a constant current (0 if not within max_steps).
std::uint32_t steps_to_trip(I2tModel& m, const I2tConfig& c, float i, std::uint32_t max_steps) {
  for (std::uint32_t k = 1; k <= max_steps; ++k) {
    if (m.update(i, c, kDt)) return k;
  }
  return 0;
}

TEST(I2t, LimitFromPeakRating) {
  // E_max = (i_peak² − i_cont²) t_peak = (9 − 1) · 1 = 8 A²s.
  const I2tConfig c{1.0f, 3.0f, 1.0f};
  EXPECT_FLOAT_EQ(c.limit_A2s(), 8.0f);
  EXPECT_TRUE(c.valid());
  EXPECT_FALSE((I2tConfig{2.0f, 1.0f, 1.0f}.valid()));  // peak below continuous
  EXPECT_FALSE((I2tConfig{1.0f, 3.0f, 0.0f}.valid()));
}

TEST(I2t, TripTimeMatchesAnalyticAtConstantOvercurrent) {
  const I2tConfig c{1.0f, 3.0f, 1.0f};
  // t = E_max / (i² − i_cont²): 2 A → 8/3 s = 26,666.7 steps; 3 A → 1 s; 1.5 A → 6.4 s.
  struct Case {
    float current_A;
    double analytic_steps;
  };
  for (const Case& k : {Case{2.0f, 8.0 / 3.0 / 1e-4}, Case{3.0f, 1.0 / 1e-4}, Case{1.5f, 8.0 / 1.25 / 1e-4},
                        Case{-2.0f, 8.0 / 3.0 / 1e-4}}) {
    I2tModel m;
    const std::uint32_t n = steps_to_trip(m, c, k.current_A, 200000);
    // The first step at which the sum reaches E_max: ceil of the analytic count, within one step
    // (dt = 1e-4 is not exact in float).
    EXPECT_NEAR(static_cast<double>(n), std::ceil(k.analytic_steps), 1.0) << "i = " << k.current_A;
  }
}

TEST(I2t, NeverTripsAtOrBelowTheContinuousCurrent) {
  const I2tConfig c{1.0f, 3.0f, 1.0f};
  I2tModel m;
  EXPECT_EQ(steps_to_trip(m, c, 1.0f, 300000), 0u);  // 30 s at the rating
  EXPECT_EQ(m.energy_A2s(), 0.0f);
  EXPECT_EQ(steps_to_trip(m, c, 0.5f, 1000), 0u);
  EXPECT_EQ(m.energy_A2s(), 0.0f);  // clamped: no credit is stored below the rating
}

TEST(I2t, CoolsAtTheContinuousRatingWhenIdle) {
  const I2tConfig c{1.0f, 3.0f, 1.0f};
  I2tModel m;
  // 1 s at 2 A stores (4 − 1) · 1 = 3 A²s; at 0 A it sheds i_cont² = 1 A² per second: 3 s.
  for (int k = 0; k < 10000; ++k) m.update(2.0f, c, kDt);
  EXPECT_NEAR(m.energy_A2s(), 3.0f, 1e-4f);
  for (int k = 0; k < 20000; ++k) m.update(0.0f, c, kDt);
  EXPECT_NEAR(m.energy_A2s(), 1.0f, 1e-4f);
  for (int k = 0; k < 10001; ++k) m.update(0.0f, c, kDt);
  EXPECT_EQ(m.energy_A2s(), 0.0f);
}

TEST(I2t, HotStartTripsAtOnce) {
  const I2tConfig c{1.0f, 3.0f, 1.0f};
  I2tModel m;
  m.set_hot(c);
  EXPECT_TRUE(m.update(1.0f, c, kDt));   // at the rating E stays at E_max
  EXPECT_FALSE(m.update(0.0f, c, kDt));  // and falls below it as soon as the motor rests
}

TEST(I2t, NonFiniteCurrentResetsInsteadOfPoisoning) {
  const I2tConfig c{1.0f, 3.0f, 1.0f};
  I2tModel m;
  m.update(std::nanf(""), c, kDt);
  EXPECT_EQ(m.energy_A2s(), 0.0f);
  EXPECT_EQ(steps_to_trip(m, c, 3.0f, 20000), 10000u);
}

}  // namespace
}  // namespace comanip::app
