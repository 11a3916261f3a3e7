#pragma once
// A controller on synthetic raw samples, stepped by hand: the tests' stand-in for the board.
// Gauges sit at mid-rail with a ±2-count pattern of period 5 (a live ADC never repeats a whole
// sensor for long, and its mean over a tare window of a multiple of 5 samples is exactly the
// base), currents at their zero, the bus at 24 V, the tick +1 per step.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>

#include "firmware/app/joint_controller.hpp"

namespace comanip::app::test {

inline constexpr std::uint16_t kMidRail = 2048;
inline constexpr std::uint16_t kCurrentZero = 2048;
inline constexpr std::uint16_t kBus24V = 2708;  // 24 V / (3.3 · 11 / 4096)
// The reference pose: the index positions of AppConfig's defaults.
inline const JointArray kHome{0.0f, 0.2f, 0.0f, 0.08f};

struct Rig {
  AppConfig config{};
  PersistentFaults record{};
  std::unique_ptr<JointController> app;
  Sample sample{};
  BoardInputs in{};
  std::array<std::uint16_t, 6> base1{}, base2{};
  bool noise1 = true;     // vary sensor 1's gauges (off: it looks frozen)
  bool noise2 = true;
  // Bit g: gauge g of sensor 1 (sensor 2) holds the count it read at the step before (stuck).
  std::array<std::uint8_t, 2> stuck{};
  // Counts added to each joint's counter before every step (a joint moving at a constant speed).
  std::array<std::uint32_t, kJointCount> encoder_rate{};
  std::uint32_t tick_offset = 0;  // added to the tick (a jump is a missed period)
  bool feed_host = true;  // call host_alive() before every step
  std::uint32_t k = 0;    // steps taken
  BoardOutputs last{};

  explicit Rig(const AppConfig& c = AppConfig{}) : config(c) {
    // The synthetic samples obey no dynamics (the currents at zero hold nothing against gravity),
    // so the momentum observer would read gravity as an unexplained torque and latch
    // sensor_residual once armed: off here. It is tested on its own (test_app_sensor_residual)
    // and in closed loop on the plant (test_fault_injection, test_sensor_residual_scenarios).
    config.residual_threshold = {0.0f, 0.0f, 0.0f, 0.0f};
    base1.fill(kMidRail);
    base2.fill(kMidRail);
    sample.motor_current_counts.fill(kCurrentZero);
    sample.bus_voltage_counts = kBus24V;
    sample.encoder_counts = {1000u, 2000u, 3000u, 4000u};
    reset();
  }
  // A new controller on the same persistent record: what a watchdog reset does.
  void reset() { app = std::make_unique<JointController>(config, &record); }

  const BoardOutputs& step() {
    ++k;
    sample.tick = k + tick_offset;
    for (std::size_t g = 0; g < 6; ++g) {
      const int n = static_cast<int>((k * 7u + g * 3u) % 5u) - 2;
      if ((stuck[0] & (1u << g)) == 0u) sample.sensor1_counts[g] = static_cast<std::uint16_t>(base1[g] + (noise1 ? n : 0));
      if ((stuck[1] & (1u << g)) == 0u) sample.sensor2_counts[g] = static_cast<std::uint16_t>(base2[g] + (noise2 ? n : 0));
    }
    for (std::size_t j = 0; j < kJointCount; ++j) sample.encoder_counts[j] += encoder_rate[j];
    if (feed_host) app->host_alive();
    last = app->step(sample, in);
    return last;
  }
  void steps(std::uint32_t n) {
    for (std::uint32_t i = 0; i < n; ++i) step();
  }
  // Posts `c`, steps once, returns the reply to it.
  CommandResult command(Command c) {
    const std::uint32_t seq = app->post(c);
    EXPECT_NE(seq, 0u);
    step();
    const CommandReply r = app->reply();
    EXPECT_EQ(r.sequence, seq);
    EXPECT_EQ(r.command, c);
    return r.result;
  }

  bool configure() { return !app->configure(law::reference_rcm_params()); }
  // Absolute reference at kHome for one step.
  void home() {
    in.absolute_mask = 0xF;
    in.absolute_position = kHome;
    step();
    in.absolute_mask = 0;
  }
  // Steps (with the main loop's service() between steps) until `s` or `limit` steps.
  bool run_until(State s, std::uint32_t limit = 100000) {
    for (std::uint32_t i = 0; i < limit; ++i) {
      app->service();
      if (step().state == s) return true;
    }
    return false;
  }
  bool to_idle() {
    if (!configure()) return false;
    step();
    home();
    return run_until(State::kIdle);
  }
  bool to_armed() { return to_idle() && command(Command::kArm) == CommandResult::kAccepted; }
};

// The safe state (docs/board-firmware.md) as the outputs express it.
inline bool is_safe(const BoardOutputs& o) {
  for (float d : o.duty) {
    if (d != 0.0f) return false;
  }
  return !o.motor_enable && o.safe_state && o.brake_engaged;
}

}  // namespace comanip::app::test
