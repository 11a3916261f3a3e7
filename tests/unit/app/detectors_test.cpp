// The detectors docs/safety.md adds to the catalogue: one stuck gauge among live ones
// (GaugeHoldDetector, reported as sensorN_frozen), an encoder jump (EncoderJumpDetector,
// encoder_jump) and a stalled control interrupt (StallMonitor, a board fault). Each alone, against its threshold worked out here from the physics it states
// (the count's noise, the motor's no-load speed); then in the controller: detected within its
// time, latched, the safe state, and how it clears.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "firmware/app/encoder_jump_detector.hpp"
#include "firmware/app/stall_monitor.hpp"
#include "firmware/app/gauge_hold_detector.hpp"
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

TEST(GaugeHold, AStuckGaugeIsReportedExactlyLimitStepsAfterItsLastChangeWhileTheOthersMove) {
  constexpr std::uint32_t kLimit = 500;  // frozen_time_s 50 ms at 10 kHz
  GaugeHoldDetector d;
  std::uint32_t k = 0;
  for (; k < 100; ++k) {
    const GaugeHold h = d.update(live(k), kLimit);
    EXPECT_EQ(h.stuck, 0u);
    EXPECT_FALSE(h.frozen);
  }
  // Gauge 3 holds the count of the sample k − 1 (its last change) from sample k on: sample
  // k − 1 + kLimit is the first with kLimit unchanged samples behind it.
  const std::uint16_t held = live(k - 1)[3];
  for (std::uint32_t n = 1; n < kLimit; ++n, ++k) {
    sensing::GaugeCounts g = live(k);
    g[3] = held;
    const GaugeHold h = d.update(g, kLimit);
    ASSERT_EQ(h.stuck, 0u) << n;
    ASSERT_FALSE(h.frozen) << n;  // the sensor as a whole is alive
  }
  sensing::GaugeCounts g = live(k++);
  g[3] = held;
  const GaugeHold h = d.update(g, kLimit);
  EXPECT_EQ(h.stuck, 0x08u);
  EXPECT_FALSE(h.frozen);
  EXPECT_EQ(d.unchanged_steps(3), kLimit);
  // The gauge moves again: no longer reported.
  EXPECT_EQ(d.update(live(k++), kLimit).stuck, 0u);
}

// All six holding: the frozen sensor (a dead ADC, a stopped DMA), not six stuck gauges; exactly
// limit steps after the last change of any of them, and one gauge changing by a count is a live
// sensor again.
TEST(GaugeHold, AllSixHoldingIsAFrozenSensorExactlyLimitStepsAfterTheLastChange) {
  constexpr std::uint32_t kLimit = 500;
  GaugeHoldDetector d;
  sensing::GaugeCounts g;
  for (std::uint16_t k = 0; k < 100; ++k) {
    g.fill(static_cast<std::uint16_t>(2000 + k % 2));
    ASSERT_FALSE(d.update(g, kLimit).frozen);
  }
  // The last change is at the sample that reads 2100; then kLimit − 1 identical samples pass...
  g.fill(2100);
  EXPECT_FALSE(d.update(g, kLimit).frozen);
  for (std::uint32_t k = 1; k < kLimit; ++k) ASSERT_FALSE(d.update(g, kLimit).frozen) << k;
  // ...and the kLimit-th trips, as frozen with no gauge reported stuck.
  const GaugeHold h = d.update(g, kLimit);
  EXPECT_TRUE(h.frozen);
  EXPECT_EQ(h.stuck, 0u);
  EXPECT_TRUE(d.update(g, kLimit).frozen);
  // One gauge changing by one count: the other five are now stuck gauges of a live sensor.
  g[5] = 2101;
  const GaugeHold after = d.update(g, kLimit);
  EXPECT_FALSE(after.frozen);
  EXPECT_EQ(after.stuck, 0x1Fu);
}

TEST(GaugeHold, OneChangingGaugeKeepsTheSensorAliveAndTheOthersAreReported) {
  constexpr std::uint32_t kLimit = 200;
  GaugeHoldDetector five;
  sensing::GaugeCounts g;
  g.fill(1500);
  GaugeHold h;
  for (std::uint32_t k = 0; k < 5000; ++k) {
    g[3] = static_cast<std::uint16_t>(1500 + (k % 2));  // five gauges dead, one alive
    h = five.update(g, kLimit);
    ASSERT_FALSE(h.frozen) << k;
  }
  EXPECT_EQ(h.stuck, 0x37u);
}

TEST(GaugeHold, ZeroLimitIsOff) {
  GaugeHoldDetector d;
  sensing::GaugeCounts g;
  g.fill(7);
  for (int k = 0; k < 10000; ++k) {
    const GaugeHold h = d.update(g, 0);
    ASSERT_FALSE(h.frozen);
    ASSERT_EQ(h.stuck, 0u);
  }
  EXPECT_EQ(d.unchanged_steps(0), 9999u);
}

// p₀ = 2Φ(1/(2σ)) − 1: the largest probability of one count for a value at a count's centre with
// white Gaussian noise of σ counts (gauge_hold_detector.hpp).
double most_likely_count_probability(double sigma) { return std::erf(0.5 / (sigma * std::numbers::sqrt2)); }

TEST(GaugeHold, TheThresholdsNoiseFiguresHold) {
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
  GaugeHoldDetector d;
  std::uint32_t longest = 0;
  for (std::uint32_t k = 0; k < 1'000'000; ++k) {
    sensing::GaugeCounts g{};
    for (std::size_t i = 0; i < 6; ++i) g[i] = static_cast<std::uint16_t>(std::lround(2048.0 + noise(rng)));
    const GaugeHold h = d.update(g, 500);
    ASSERT_EQ(h.stuck, 0u) << k;
    ASSERT_FALSE(h.frozen) << k;
    for (std::size_t i = 0; i < 6; ++i) longest = std::max(longest, d.unchanged_steps(i));
  }
  // The longest hold of 6·10⁶ gauge samples is about ln(6·10⁶) / ln(1/p₀) samples.
  const double expected = std::log(6.0e6) / -std::log(most_likely_count_probability(sigma_counts));
  EXPECT_LT(static_cast<double>(longest), 2.0 * expected);
  EXPECT_LT(longest, 500u);
}

TEST(GaugeHold, ALiveNoisyGaugeNeverTrips) {
  expect_no_false_trip(0.62, 1);  // the simulator's noise
  expect_no_false_trip(0.27, 2);  // the floor the threshold needs
}

// ---- encoder jump ------------------------------------------------------------------------------

// 2 × the no-load speed at the bus measurement's full scale, for the reference motors, worked out
// from their data: V_fs = 4095 · 3.3 · 11 / 4096 V, ω₀ = V_fs / k_t at the motor (k_t 0.02 V·s/rad),
// 4096 counts a motor turn (every joint: the encoders are on the motor shafts).
double reference_bound_counts_per_step() {
  const double v_fs = 4095.0 * 3.3 * 11.0 / 4096.0;
  const double motor_rad_per_s = v_fs / 0.02;
  return 2.0 * motor_rad_per_s * 4096.0 / (2.0 * std::numbers::pi) / 10000.0;
}

TEST(EncoderJump, BoundIsTwiceTheNoLoadSpeedAtTheBusFullScale) {
  const double bound = reference_bound_counts_per_step();
  EXPECT_NEAR(bound, 236.58, 0.01);
  const auto p = law::reference_rcm_params();
  const float v_fs = static_cast<float>(kAdcMaxCounts) * p.config.bus_volts_per_count;
  for (std::size_t j = 0; j < 4; ++j) {
    const double per_step =
        static_cast<double>(max_encoder_counts_per_s(p.config.motors[j], p.config.encoders[j], v_fs)) / 10000.0;
    EXPECT_NEAR(per_step, bound, 1e-4 * bound) << j;
  }
  // In joint units: 36.3 rad/s on the rotations, 7.26 m/s on the insertion.
  EXPECT_NEAR(bound * 1e4 * static_cast<double>(p.config.encoders[0].position_per_count), 36.29, 0.01);
  EXPECT_NEAR(bound * 1e4 * static_cast<double>(p.config.encoders[3].position_per_count), 7.258, 0.001);
}

TEST(EncoderJump, TripsAboveTheBoundOnlyOnceReferencedAndAcrossWraps) {
  const auto bound = static_cast<float>(reference_bound_counts_per_step());
  EncoderJumpDetector d;
  EXPECT_FALSE(d.update(60000u, 16, bound, true));  // the first sample: nothing to compare with
  // 236 counts a step, through the 16-bit counter's wrap: under the bound.
  std::uint32_t raw = 60000u;
  for (int k = 0; k < 100; ++k) {
    raw = (raw + 236u) & 0xFFFFu;
    ASSERT_FALSE(d.update(raw, 16, bound, true)) << k;
  }
  EXPECT_EQ(d.last_delta(), 236);
  raw = (raw - 237u) & 0xFFFFu;  // 237 backwards: over it
  EXPECT_TRUE(d.update(raw, 16, bound, true));
  EXPECT_EQ(d.last_delta(), -237);
  // Not referenced: followed, not checked; checked again from the next sample.
  raw += 5000u;
  EXPECT_FALSE(d.update(raw, 16, bound, false));
  EXPECT_FALSE(d.update(raw + 10u, 16, bound, true));
  // A NaN bound (a configuration the law refuses) trips.
  EXPECT_TRUE(d.update(raw + 11u, 16, std::nanf(""), true));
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

TEST(Detectors, EncoderJumpLatchesInItsStepAndSendsTheClearBackToHoming) {
  Rig r(detector_config());
  ASSERT_TRUE(r.to_armed());
  // 236 counts in a step (under the 236.6 bound) on joint 3: nothing.
  r.sample.encoder_counts[2] += 236u;
  r.step();
  EXPECT_EQ(r.last.state, State::kArmed);
  EXPECT_EQ(r.last.faults, 0u);
  // 237: an encoder jump, in that very step.
  r.sample.encoder_counts[2] -= 237u;
  r.step();
  EXPECT_EQ(r.last.state, State::kFault);
  EXPECT_EQ(r.last.faults, kFaultEncoderJump);
  EXPECT_EQ(r.last.encoder_jumped, 0x4u);
  EXPECT_TRUE(is_safe(r.last));
  // Latched; the jump is an event, the clear is accepted at the next step and goes to homing:
  // the reference the jump spoilt is taken again (the tare is kept).
  r.steps(10);
  EXPECT_EQ(r.last.faults, kFaultEncoderJump);
  EXPECT_TRUE(is_safe(r.last));
  EXPECT_EQ(r.command(Command::kClearFault), CommandResult::kAccepted);
  EXPECT_EQ(r.last.state, State::kHoming);
  EXPECT_EQ(r.last.homed_mask, 0u);
  r.home();
  EXPECT_EQ(r.last.state, State::kIdle);
}

TEST(Detectors, EncoderJumpBeforeAJointIsReferencedIsIgnored) {
  Rig r(detector_config());
  ASSERT_TRUE(r.configure());
  r.step();
  ASSERT_EQ(r.last.state, State::kHoming);
  r.sample.encoder_counts[0] += 100000u;  // no joint referenced yet
  r.step();
  EXPECT_EQ(r.last.faults, 0u);
  // Joint 1 referenced by its index, the others not: a jump on joint 1 faults, on joint 2 not.
  r.in.index_mask = 0x1;
  r.in.index_counts[0] = r.sample.encoder_counts[0];
  r.step();
  r.in.index_mask = 0;
  ASSERT_EQ(r.last.homed_mask, 0x1u);
  r.sample.encoder_counts[1] += 1000u;
  r.step();
  EXPECT_EQ(r.last.faults, 0u);
  r.sample.encoder_counts[0] += 1000u;
  r.step();
  EXPECT_EQ(r.last.faults, kFaultEncoderJump);
  EXPECT_EQ(r.last.encoder_jumped, 0x1u);
  EXPECT_TRUE(is_safe(r.last));
}

TEST(Detectors, AMissedPeriodAllowsTwoPeriodsOfTravelAndLatchesOverrun) {
  Rig r(detector_config());
  ASSERT_TRUE(r.to_armed());
  // One period missed: the tick advances by 2, the counter by 2 × 236 counts (under 2 × 236.6).
  r.tick_offset += 1;
  r.sample.encoder_counts[3] += 472u;
  r.step();
  EXPECT_EQ(r.last.state, State::kFault);
  EXPECT_EQ(r.last.faults, kFaultOverrun);  // the tick check, folded into overrun
  EXPECT_EQ(r.last.encoder_jumped, 0u);
  EXPECT_TRUE(is_safe(r.last));
  EXPECT_FALSE(r.app->watchdog_may_feed());
}

// ---- a stalled control interrupt ---------------------------------------------------------------

// The board's two interrupts on one time line of 10 µs ticks: the control step every 10 ticks
// (10 kHz) at a phase of its own, the monitor's check every 100 (1 kHz). The bound is the
// header's: from the last step that ran to the check that trips, at most two check periods.
struct StallTimeline {
  static constexpr int kControlEvery = 10, kCheckEvery = 100;
  int control_phase = 0, check_phase = 0;
  // Runs until tick `until`; steps stop at `stall_from` (never if < 0). Returns the tick of the
  // first tripping check (−1: none) and the last step's tick in `last_step`.
  int run(int until, int stall_from, int& last_step, bool expected_during_stall = false) {
    StallMonitor m;
    std::uint32_t steps = 0;
    last_step = -1;
    for (int t = 0; t < until; ++t) {
      const bool stalled = stall_from >= 0 && t >= stall_from;
      if (!stalled && t % kControlEvery == control_phase) {
        ++steps;
        last_step = t;
      }
      if (t % kCheckEvery == check_phase && m.check(steps, stalled && expected_during_stall)) return t;
    }
    return -1;
  }
};

TEST(StallMonitor, TripsWithinTwoCheckPeriodsOfTheLastStepWhateverThePhases) {
  int worst = 0;
  for (int control_phase = 0; control_phase < StallTimeline::kControlEvery; control_phase += 3) {
    for (int check_phase = 0; check_phase < StallTimeline::kCheckEvery; check_phase += 7) {
      for (int stall_from = 5000; stall_from < 5000 + StallTimeline::kCheckEvery; ++stall_from) {
        StallTimeline line{control_phase, check_phase};
        int last_step = 0;
        const int trip = line.run(20000, stall_from, last_step);
        ASSERT_GE(trip, stall_from) << control_phase << " " << check_phase << " " << stall_from;
        ASSERT_LE(trip - last_step, 2 * StallTimeline::kCheckEvery) << control_phase << " " << check_phase << " " << stall_from;
        worst = std::max(worst, trip - last_step);
      }
    }
  }
  // The bound is reached (a stall just after a check that had seen the last step), not only met.
  EXPECT_GT(worst, 2 * StallTimeline::kCheckEvery - StallTimeline::kControlEvery);
}

TEST(StallMonitor, ARunningLoopNeverTripsAndAnExpectedStallIsNotJudged) {
  StallTimeline line{4, 37};
  int last_step = 0;
  EXPECT_EQ(line.run(200000, -1, last_step), -1);  // 2 s of steps: ten a check
  // A flash erase of 1.5 s (expected): nothing, and the loop that never comes back after it trips
  // at the first check that is judged again.
  StallMonitor m;
  EXPECT_FALSE(m.check(0, false));  // before the first step: not judged
  EXPECT_FALSE(m.check(0, false));
  EXPECT_FALSE(m.check(10, false));  // the loop runs
  EXPECT_FALSE(m.check(20, false));
  for (int k = 0; k < 1500; ++k) ASSERT_FALSE(m.check(20, true));
  EXPECT_FALSE(m.check(30, false));  // resumed
  EXPECT_TRUE(m.check(30, false));   // stalled
  EXPECT_TRUE(m.check(40, false));   // latched: the caller keeps the outputs safe
  EXPECT_TRUE(m.stalled());
}

TEST(StallMonitor, AReportedStallLatchesTheBoardFaultWithItsCodeWhileArmed) {
  Rig r;
  ASSERT_TRUE(r.to_armed());
  r.app->report_board_fault(kBoardFaultControlStalled);  // the SysTick's report, during the stall
  r.step();                                               // the first step that runs again
  EXPECT_EQ(r.last.faults, kFaultBoard);
  EXPECT_TRUE(is_safe(r.last));
  FaultSnapshot s;
  ASSERT_TRUE(load_faults(r.record, s));
  EXPECT_EQ(s.board_code, kBoardFaultControlStalled);
}

}  // namespace
}  // namespace comanip::app
