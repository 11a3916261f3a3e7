// The supervisor: every fault latches, forces the safe outputs within the step its cause appears,
// survives a simulated reset through the persistent record, and clears only by command once its
// cause is gone. Detection times (I²t, frozen sensor, host silence) against numbers worked out
// here from the configuration.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "tests/unit/app/app_rig.hpp"

namespace comanip::app {
namespace {

using test::is_safe;
using test::Rig;

struct FaultCase {
  const char* name;
  std::uint32_t bit;
  std::function<void(Rig&)> inject;  // the cause is present from the next step on
  std::function<void(Rig&)> remove;
  std::uint32_t steps_to_trip;       // steps from the injection to the latch (frozen: the first
                                     // constant sample is the last change, 500 steps follow)
  bool one_shot;                     // the cause lasts one step (an event)
  bool armed_only;                   // a fault only while armed
};

AppConfig supervised_config() {
  AppConfig c;
  c.tare_samples = 20;
  c.host_timeout_s = 0.01f;  // 100 steps at 10 kHz
  c.frozen_time_s = 0.05f;   // 500 steps
  return c;
}

// Steps for joint 4 driven at `rate` counts a step from its home (0.08 m) to pass the 0.2 m range
// plus its 5 mm margin: q4 per count is 2π / (4096 · 500) m.
std::uint32_t steps_beyond_insertion_limit(std::uint32_t rate) {
  const double per_step = static_cast<double>(rate) * 2.0 * std::numbers::pi / (4096.0 * 500.0);
  return static_cast<std::uint32_t>(std::floor((0.205 - 0.08) / per_step)) + 1u;
}

std::vector<FaultCase> fault_cases() {
  // The stuck gauge holds the count it read at the step before the injection: its last change,
  // frozen_time_s · 10 kHz = 500 steps before the trip. A whole sensor frozen trips at the same
  // step: the rig's noise pattern is 0 on one gauge at every step, so that gauge read its base
  // already at the step before the injection (its last change), and it is then a gauge held for
  // 500 steps while another changed 499 steps ago (the all-six rule alone would need 501).
  // The encoder jump: 500 counts in a step, beyond 2 × the no-load speed at the bus
  // measurement's full scale (236.6 counts a step, EncoderJump.BoundIsTwiceTheNoLoadSpeedAtTheBusFullScale).
  // Joint 4 is driven to its limit at 200 counts a step, under that bound.
  return {
      {"estop", kFaultEstop, [](Rig& r) { r.in.estop = true; }, [](Rig& r) { r.in.estop = false; }, 1, false, false},
      {"driver_fault", kFaultDriver, [](Rig& r) { r.in.driver_fault_mask = 0x4; },
       [](Rig& r) { r.in.driver_fault_mask = 0; }, 1, false, false},
      {"sensor1_saturated", kFaultSensor1Saturated, [](Rig& r) { r.base1[0] = 4093; },
       [](Rig& r) { r.base1[0] = test::kMidRail; }, 1, false, false},
      {"sensor2_saturated", kFaultSensor2Saturated, [](Rig& r) { r.base2[3] = 5; },
       [](Rig& r) { r.base2[3] = test::kMidRail; }, 1, false, false},
      {"sensor1_frozen", kFaultSensor1Frozen, [](Rig& r) { r.noise1 = false; }, [](Rig& r) { r.noise1 = true; }, 500,
       false, false},
      {"sensor2_frozen", kFaultSensor2Frozen, [](Rig& r) { r.noise2 = false; }, [](Rig& r) { r.noise2 = true; }, 500,
       false, false},
      {"bus_undervoltage", kFaultBusUndervoltage, [](Rig& r) { r.sample.bus_voltage_counts = 1000; },  // 8.9 V
       [](Rig& r) { r.sample.bus_voltage_counts = test::kBus24V; }, 1, false, true},
      {"over_current", kFaultOverCurrent, [](Rig& r) { r.sample.motor_current_counts[1] = 4095; },  // 5.0 A
       [](Rig& r) { r.sample.motor_current_counts[1] = test::kCurrentZero; }, 1, false, false},
      {"sensor1_gauge_stuck", kFaultSensor1Frozen, [](Rig& r) { r.stuck[0] = 0x04; },
       [](Rig& r) { r.stuck[0] = 0; }, 500, false, false},
      {"sensor2_two_gauges_stuck", kFaultSensor2Frozen, [](Rig& r) { r.stuck[1] = 0x21; },
       [](Rig& r) { r.stuck[1] = 0; }, 500, false, false},
      {"encoder_jump", kFaultEncoderJump, [](Rig& r) { r.sample.encoder_counts[1] += 500u; }, [](Rig&) {}, 1, true,
       false},
      {"tick_irregular (overrun)", kFaultOverrun, [](Rig& r) { r.tick_offset += 3; }, [](Rig&) {}, 1, true, false},
      {"overrun", kFaultOverrun, [](Rig& r) { r.in.overrun = true; }, [](Rig& r) { r.in.overrun = false; }, 1, false,
       false},
      {"joint_limit", kFaultJointLimit, [](Rig& r) { r.encoder_rate[3] = 200u; },
       [](Rig& r) { r.encoder_rate[3] = 0u; }, steps_beyond_insertion_limit(200u), false, false},
      {"host_silent", kFaultHostSilent, [](Rig& r) { r.feed_host = false; }, [](Rig& r) { r.feed_host = true; }, 100,
       false, true},
  };
}

TEST(Supervisor, EveryFaultLatchesIntoTheSafeStateSurvivesAResetAndClearsOnlyWhenGone) {
  for (const FaultCase& f : fault_cases()) {
    SCOPED_TRACE(f.name);
    Rig r(supervised_config());
    ASSERT_TRUE(r.to_armed());
    ASSERT_TRUE(r.last.motor_enable);

    // The cause appears: no latch before its detection time, the safe state in the very step.
    f.inject(r);
    for (std::uint32_t k = 1; k < f.steps_to_trip; ++k) {
      r.step();
      ASSERT_EQ(r.last.state, State::kArmed) << k;
    }
    ASSERT_NE(r.app->post(Command::kClearFault), 0u);  // processed in the step the fault appears
    r.step();
    EXPECT_EQ(r.last.state, State::kFault);
    EXPECT_EQ(r.last.faults & f.bit, f.bit);
    EXPECT_EQ(r.app->first_fault(), f.bit);
    EXPECT_TRUE(is_safe(r.last));
    EXPECT_EQ(r.app->reply().result, CommandResult::kRefusedCauseActive);

    // Latched: the cause staying or not, it holds without a command; a clear is refused while
    // the cause persists.
    if (!f.one_shot && !f.armed_only) {
      r.steps(50);
      EXPECT_EQ(r.command(Command::kClearFault), CommandResult::kRefusedCauseActive);
      EXPECT_EQ(r.last.state, State::kFault);
      EXPECT_TRUE(is_safe(r.last));
    }
    EXPECT_EQ(r.command(Command::kArm), CommandResult::kRefusedFaultLatched);

    // A watchdog reset: a new controller on the same record, the cause still there.
    r.reset();
    r.step();
    EXPECT_EQ(r.last.state, State::kFault);
    EXPECT_EQ(r.last.faults & f.bit, f.bit);
    EXPECT_TRUE(is_safe(r.last));
    ASSERT_TRUE(r.configure());
    r.steps(f.steps_to_trip + 5);  // the law configured, the detectors primed
    if (!f.one_shot && !f.armed_only && f.bit != kFaultJointLimit) {  // (no position before homing)
      EXPECT_EQ(r.command(Command::kClearFault), CommandResult::kRefusedCauseActive);
    }
    EXPECT_EQ(r.last.state, State::kFault);

    // The cause gone: still latched, until the clear.
    f.remove(r);
    r.steps(200);
    EXPECT_EQ(r.last.state, State::kFault);
    EXPECT_TRUE(is_safe(r.last));
    EXPECT_EQ(r.command(Command::kClearFault), CommandResult::kAccepted);
    EXPECT_EQ(r.last.faults, 0u);
    EXPECT_EQ(r.last.state, State::kHoming);  // the reset lost the reference
    FaultSnapshot s;
    EXPECT_FALSE(load_faults(r.record, s));  // the record is erased too
  }
}

TEST(Supervisor, ArmedOnlyFaultsDoNotLatchWhileIdle) {
  Rig r(supervised_config());
  ASSERT_TRUE(r.to_idle());
  r.sample.bus_voltage_counts = 1000;
  r.feed_host = false;
  r.steps(500);
  EXPECT_EQ(r.last.state, State::kIdle);
  EXPECT_EQ(r.last.faults, 0u);
  // ...but they refuse the arming.
  EXPECT_EQ(r.command(Command::kArm), CommandResult::kRefusedCauseActive);
  r.feed_host = true;
  r.step();
  EXPECT_EQ(r.command(Command::kArm), CommandResult::kRefusedBusUndervoltage);
  r.sample.bus_voltage_counts = test::kBus24V;
  EXPECT_EQ(r.command(Command::kArm), CommandResult::kAccepted);
}

TEST(Supervisor, ClearResumesWhereTheSequenceWasInterrupted) {
  Rig r(supervised_config());
  // A fault before the law is configured: held in fault, back to boot when cleared.
  r.in.estop = true;
  r.step();
  EXPECT_EQ(r.last.state, State::kFault);
  r.in.estop = false;
  EXPECT_EQ(r.command(Command::kClearFault), CommandResult::kAccepted);
  EXPECT_EQ(r.last.state, State::kBoot);
  // Homed, faulted during the tare: back to the tare, then idle.
  ASSERT_TRUE(r.configure());
  r.step();
  r.home();
  EXPECT_EQ(r.last.state, State::kTare);
  r.in.estop = true;
  r.step();
  r.in.estop = false;
  EXPECT_EQ(r.command(Command::kClearFault), CommandResult::kAccepted);
  EXPECT_EQ(r.last.state, State::kTare);
  ASSERT_TRUE(r.run_until(State::kIdle, 200));
  // Armed, faulted: back to idle, never straight to armed.
  ASSERT_EQ(r.command(Command::kArm), CommandResult::kAccepted);
  r.in.driver_fault_mask = 1;
  r.step();
  r.in.driver_fault_mask = 0;
  EXPECT_EQ(r.command(Command::kClearFault), CommandResult::kAccepted);
  EXPECT_EQ(r.last.state, State::kIdle);
  EXPECT_TRUE(is_safe(r.last));
}

TEST(Supervisor, I2tTripsAtTheAnalyticTimeAndClearsOnceCooled) {
  Rig r(supervised_config());
  ASSERT_TRUE(r.to_idle());
  // Motor 2 at 819 counts above zero: i = 819 · 10/4096 = 1.99951171875 A, below the 3 A limit.
  // Defaults: i_cont 1 A, i_peak 3 A for 1 s: E_max = 8 A²s, t = 8 / (i² − 1) = 2.66840 s.
  const double i = 819.0 * 10.0 / 4096.0;
  const double trip_steps = std::ceil(8.0 / (i * i - 1.0) / 1e-4);  // 26,685
  r.sample.motor_current_counts[2] = static_cast<std::uint16_t>(test::kCurrentZero + 819);
  std::uint32_t n = 0;
  while (r.last.state != State::kFault && n < 40000) {
    r.step();
    ++n;
  }
  EXPECT_NEAR(static_cast<double>(n), trip_steps, 1.0);
  EXPECT_EQ(r.last.faults, kFaultI2t);
  EXPECT_EQ(r.last.i2t_motors, 0x4);
  EXPECT_TRUE(is_safe(r.last));
  // At rest the model sheds i_cont² = 1 A² a second: from E_max to half of it takes 4 s.
  r.sample.motor_current_counts[2] = test::kCurrentZero;
  r.steps(39990);
  EXPECT_EQ(r.command(Command::kClearFault), CommandResult::kRefusedCauseActive);
  // A reset in between restarts the tripped motor's model hot (its state was lost).
  r.reset();
  ASSERT_TRUE(r.configure());
  r.steps(39990);
  EXPECT_EQ(r.command(Command::kClearFault), CommandResult::kRefusedCauseActive);
  r.steps(20);
  EXPECT_EQ(r.command(Command::kClearFault), CommandResult::kAccepted);
}

TEST(Supervisor, FrozenSensorDetectedAfterExactlyItsTime) {
  AppConfig c = supervised_config();
  c.frozen_time_s = 0.02f;  // 200 steps
  Rig r(c);
  ASSERT_TRUE(r.to_idle());
  // The rig's noise is 0 on one gauge at every step (period 5, offsets 3g mod 5): that gauge read
  // its base at the step before the injection, its last change; the others change once more.
  r.noise2 = false;
  r.steps(199);
  EXPECT_EQ(r.last.faults, 0u);
  r.step();  // the 200th sample after that gauge's last change
  EXPECT_EQ(r.last.faults, kFaultSensor2Frozen);
  EXPECT_TRUE(is_safe(r.last));
  // Disabled: never.
  c.frozen_time_s = 0.0f;
  Rig off(c);
  ASSERT_TRUE(off.to_idle());
  off.noise1 = off.noise2 = false;
  off.steps(20000);
  EXPECT_EQ(off.last.faults, 0u);
}

TEST(Supervisor, HostSilenceTripsAfterItsTimeoutWhileArmedAndIsOffByDefault) {
  Rig r(supervised_config());  // 0.01 s: 100 steps
  ASSERT_TRUE(r.to_armed());
  r.feed_host = false;  // the last host_alive() was seen in the previous step
  r.steps(99);
  EXPECT_EQ(r.last.state, State::kArmed);
  r.step();
  EXPECT_EQ(r.last.faults, kFaultHostSilent);
  EXPECT_TRUE(is_safe(r.last));
  Rig d;  // defaults: no timeout
  ASSERT_TRUE(d.to_armed());
  d.feed_host = false;
  d.steps(50000);
  EXPECT_EQ(d.last.state, State::kArmed);
}

TEST(Supervisor, BoardFaultIsReportedOnceAndClearsWithAnAcknowledge) {
  Rig r(supervised_config());
  ASSERT_TRUE(r.to_idle());
  r.app->report_board_fault(3);  // e.g. a MemManage before the reset
  r.step();
  EXPECT_EQ(r.last.faults, kFaultBoard);
  EXPECT_TRUE(is_safe(r.last));
  FaultSnapshot s;
  ASSERT_TRUE(load_faults(r.record, s));
  EXPECT_EQ(s.board_code, 3u);
  r.steps(10);
  EXPECT_EQ(r.command(Command::kClearFault), CommandResult::kAccepted);  // a past event: no cause
  EXPECT_EQ(r.last.state, State::kIdle);
}

TEST(Supervisor, SeveralFaultsKeepTheFirst) {
  Rig r(supervised_config());
  ASSERT_TRUE(r.to_armed());
  r.sample.motor_current_counts[0] = 4095;
  r.step();
  r.in.estop = true;
  r.step();
  EXPECT_EQ(r.last.faults, kFaultOverCurrent | kFaultEstop);
  EXPECT_EQ(r.app->first_fault(), kFaultOverCurrent);
  r.reset();
  r.step();
  EXPECT_EQ(r.app->first_fault(), kFaultOverCurrent);
  EXPECT_EQ(r.app->faults(), kFaultOverCurrent | kFaultEstop);
}

}  // namespace
}  // namespace comanip::app
