// The detectors docs/safety.md adds to the catalogue: one stuck gauge among live ones
// (StuckGaugeDetector, reported as sensorN_frozen). Alone, against its threshold worked out here
// from the physics it states (the count's noise); then in the controller: detected within its
// time, latched, the safe state, and how it clears.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "firmware/app/stuck_gauge_detector.hpp"
#include "tests/unit/app/app_rig.hpp"

namespace comanip::app {
namespace {

using test::is_safe;
using test::Rig;

sensing::GaugeCounts live(std::uint32_t k) {
  sensing::GaugeCounts g{};
  for (std::size_t i = 0; i < 6; ++i) g[i] = static_cast<std::uint16_t>(2000 + (k + i) % 2);
  return g;
}

// ---- one stuck gauge ---------------------------------------------------------------------------

TEST(StuckGauge, ReportedExactlyLimitStepsAfterItsLastChangeWhileTheOthersMove) {
  constexpr std::uint32_t kLimit = 500;  // frozen_time_s 50 ms at 10 kHz
  StuckGaugeDetector d;
  FrozenDetector all;
  std::uint32_t k = 0;
  for (; k < 100; ++k) {
    EXPECT_EQ(d.update(live(k), kLimit), 0u);
  }
  // Gauge 3 holds the count of the sample k − 1 (its last change) from sample k on: sample
  // k − 1 + kLimit is the first with kLimit unchanged samples behind it.
  const std::uint16_t held = live(k - 1)[3];
  for (std::uint32_t n = 1; n < kLimit; ++n, ++k) {
    sensing::GaugeCounts g = live(k);
    g[3] = held;
    ASSERT_EQ(d.update(g, kLimit), 0u) << n;
    ASSERT_FALSE(all.update(g, kLimit));  // the sensor as a whole is alive
  }
  sensing::GaugeCounts g = live(k++);
  g[3] = held;
  EXPECT_EQ(d.update(g, kLimit), 0x08u);
  EXPECT_EQ(d.unchanged_steps(3), kLimit);
  EXPECT_FALSE(all.update(g, kLimit));
  // The gauge moves again: no longer reported.
  EXPECT_EQ(d.update(live(k++), kLimit), 0u);
}

TEST(StuckGauge, AllSixHoldingIsTheFrozenDetectorsCaseAndZeroLimitIsOff) {
  constexpr std::uint32_t kLimit = 200;
  StuckGaugeDetector d, off;
  FrozenDetector all;
  const sensing::GaugeCounts g = live(0);
  bool frozen = false;
  for (std::uint32_t k = 0; k < 1000; ++k) {
    ASSERT_EQ(d.update(g, kLimit), 0u);
    ASSERT_EQ(off.update(g, 0), 0u);
    frozen = all.update(g, kLimit);
  }
  EXPECT_TRUE(frozen);
  // Five holding, one alive: all five reported.
  StuckGaugeDetector five;
  std::uint8_t mask = 0;
  for (std::uint32_t k = 0; k < 1000; ++k) {
    sensing::GaugeCounts h = g;
    h[5] = static_cast<std::uint16_t>(1500 + k % 2);
    mask = five.update(h, kLimit);
  }
  EXPECT_EQ(mask, 0x1Fu);
}

// p₀ = 2Φ(1/(2σ)) − 1: the largest probability of one count for a value at a count's centre with
// white Gaussian noise of σ counts (stuck_gauge_detector.hpp).
double most_likely_count_probability(double sigma) { return std::erf(0.5 / (sigma * std::numbers::sqrt2)); }

TEST(StuckGauge, TheThresholdsNoiseFiguresHold) {
  // The simulator's noise: 0.5 mV RMS over 3.3 V / 4096 a count.
  const double sigma_sim = 0.0005 / (3.3 / 4096.0);
  EXPECT_NEAR(sigma_sim, 0.62, 0.005);
  EXPECT_NEAR(most_likely_count_probability(sigma_sim), 0.58, 0.005);
  EXPECT_LT(500.0 * std::log10(most_likely_count_probability(sigma_sim)), -118.0);
  // The floor: 12 gauges at 10 kHz for an hour, fewer than 10⁻⁶ false trips at N = 500.
  const auto false_trips_per_hour = [](double sigma) {
    return 12.0 * 3.6e7 * std::pow(most_likely_count_probability(sigma), 500.0);
  };
  EXPECT_LT(false_trips_per_hour(0.275), 1e-6);
  EXPECT_GT(false_trips_per_hour(0.265), 1e-6);
}

// A live gauge with white Gaussian noise, its value at the centre of a count (the worst case),
// rounded as the simulator's ADC rounds (sim_host/plant/adc.hpp): never reported in 100 s of
// 10 kHz samples, at the simulator's noise and at the stated floor.
void expect_no_false_trip(double sigma_counts, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_counts);
  StuckGaugeDetector d;
  std::uint32_t longest = 0;
  for (std::uint32_t k = 0; k < 1'000'000; ++k) {
    sensing::GaugeCounts g{};
    for (std::size_t i = 0; i < 6; ++i) g[i] = static_cast<std::uint16_t>(std::lround(2048.0 + noise(rng)));
    ASSERT_EQ(d.update(g, 500), 0u) << k;
    for (std::size_t i = 0; i < 6; ++i) longest = std::max(longest, d.unchanged_steps(i));
  }
  // The longest hold of 6·10⁶ gauge samples is about ln(6·10⁶) / ln(1/p₀) samples.
  const double expected = std::log(6.0e6) / -std::log(most_likely_count_probability(sigma_counts));
  EXPECT_LT(static_cast<double>(longest), 2.0 * expected);
  EXPECT_LT(longest, 500u);
}

TEST(StuckGauge, ALiveNoisyGaugeNeverTrips) {
  expect_no_false_trip(0.62, 1);  // the simulator's noise
  expect_no_false_trip(0.27, 2);  // the floor the threshold needs
}

// ---- in the controller -------------------------------------------------------------------------

AppConfig detector_config() {
  AppConfig c;
  c.tare_samples = 20;
  c.frozen_time_s = 0.05f;  // 500 steps at 10 kHz
  return c;
}

TEST(Detectors, OneStuckGaugeLatchesSensorFrozenAfterFrozenTime) {
  Rig r(detector_config());
  ASSERT_TRUE(r.to_armed());
  r.stuck[0] = 0x02;  // gauge 1 of sensor 1 holds the count of the step before: its last change
  r.steps(499);
  EXPECT_EQ(r.last.state, State::kArmed);
  EXPECT_EQ(r.last.stuck_gauges[0], 0u);
  r.step();  // 500 steps after the last change
  EXPECT_EQ(r.last.state, State::kFault);
  EXPECT_EQ(r.last.faults, kFaultSensor1Frozen);
  EXPECT_EQ(r.last.stuck_gauges[0], 0x02u);
  EXPECT_EQ(r.last.stuck_gauges[1], 0u);
  EXPECT_TRUE(is_safe(r.last));
  // Latched; a clear refused while the gauge holds, accepted once it moves: back to idle (the
  // reference and the tare are still good).
  r.steps(100);
  EXPECT_EQ(r.command(Command::kClearFault), CommandResult::kRefusedCauseActive);
  EXPECT_TRUE(is_safe(r.last));
  r.stuck[0] = 0;
  r.step();
  EXPECT_EQ(r.last.state, State::kFault);
  EXPECT_EQ(r.last.faults, kFaultSensor1Frozen);
  EXPECT_EQ(r.command(Command::kClearFault), CommandResult::kAccepted);
  EXPECT_EQ(r.last.state, State::kIdle);
}

}  // namespace
}  // namespace comanip::app
