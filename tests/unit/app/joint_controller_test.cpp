// The state machine, homing, tare, the command slot, the watchdog answer and the soft limits.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "firmware/control/motor_model.hpp"
#include "firmware/sensing/tare.hpp"
#include "tests/unit/app/app_rig.hpp"

namespace comanip::app {
namespace {

using test::is_safe;
using test::Rig;

TEST(JointController, ExplicitStateSequenceFromBootToArmed) {
  AppConfig cfg;
  cfg.tare_samples = 10;
  Rig r(cfg);
  std::vector<State> seen;
  auto record = [&] { seen.push_back(r.step().state); };
  record();  // 1: nothing configured
  record();  // 2
  ASSERT_TRUE(r.configure());
  record();  // 3: the law swaps the set in: homing
  r.in.absolute_mask = 0xF;
  r.in.absolute_position = test::kHome;
  record();  // 4: referenced: tare (waiting for the main loop's buffer)
  r.in.absolute_mask = 0;
  for (int k = 0; k < 11; ++k) record();  // 5: window opens; 6..15: ten samples averaged
  r.app->service();                       // the main loop stages and commits the new bias
  record();                               // 16: swapped in: idle
  ASSERT_EQ(r.app->post(Command::kArm), 1u);
  record();  // 17: armed
  const std::vector<State> expected{State::kBoot, State::kBoot,   State::kHoming, State::kTare, State::kTare,
                                    State::kTare, State::kTare,   State::kTare,   State::kTare, State::kTare,
                                    State::kTare, State::kTare,   State::kTare,   State::kTare, State::kTare,
                                    State::kIdle, State::kArmed};
  EXPECT_EQ(seen, expected);
  EXPECT_EQ(r.app->reply().result, CommandResult::kAccepted);
}

TEST(JointController, NeverArmsBeforeHomingTareAndIdle) {
  AppConfig cfg;
  cfg.tare_samples = 50;
  Rig r(cfg);
  // Boot.
  EXPECT_EQ(r.command(Command::kArm), CommandResult::kRefusedState);
  EXPECT_TRUE(is_safe(r.last));
  EXPECT_EQ(r.last.state, State::kBoot);
  ASSERT_TRUE(r.configure());
  r.step();
  // Homing, however long: three joints indexed, the fourth not.
  r.in.index_mask = 0x7;
  r.step();
  r.in.index_mask = 0;
  for (int k = 0; k < 1000; ++k) {
    if (k % 100 == 0) {
      EXPECT_EQ(r.command(Command::kArm), CommandResult::kRefusedState);
    }
    r.step();
    ASSERT_EQ(r.last.state, State::kHoming);
    ASSERT_FALSE(r.last.motor_enable);
    ASSERT_EQ(r.last.duty, (JointArray{}));
  }
  EXPECT_EQ(r.last.homed_mask, 0x7);
  // Tare.
  r.in.index_mask = 0x8;
  r.step();
  r.in.index_mask = 0;
  ASSERT_EQ(r.last.state, State::kTare);
  EXPECT_EQ(r.command(Command::kArm), CommandResult::kRefusedState);
  EXPECT_TRUE(is_safe(r.last));
  ASSERT_TRUE(r.run_until(State::kIdle));
  EXPECT_TRUE(is_safe(r.last));
  EXPECT_EQ(r.command(Command::kArm), CommandResult::kAccepted);
  EXPECT_EQ(r.last.state, State::kArmed);
  EXPECT_TRUE(r.last.motor_enable);
  EXPECT_FALSE(r.last.brake_engaged);
  EXPECT_FALSE(r.last.safe_state);
  EXPECT_EQ(r.command(Command::kDisarm), CommandResult::kAccepted);
  EXPECT_EQ(r.last.state, State::kIdle);
  EXPECT_TRUE(is_safe(r.last));
}

TEST(JointController, HomingByIndexReferencesEachJointFromItsPulse) {
  Rig r;
  ASSERT_TRUE(r.configure());
  r.step();
  const auto p = law::reference_rcm_params();
  // Joint j's index at counter value c_j; the counters then move on (and the 16-bit ones wrap)
  // before the last joint is indexed.
  const std::array<std::uint32_t, 4> at_index{500u, 65000u, 100u, 70000u};
  for (std::size_t j = 0; j < 4; ++j) {
    r.in.index_mask = static_cast<std::uint8_t>(1u << j);
    r.in.index_counts[j] = at_index[j];
    r.sample.encoder_counts[j] = at_index[j] + 3u;
    r.step();
    ASSERT_EQ(r.last.homed_mask, (1u << (j + 1)) - 1u);
    r.in.index_mask = 0;
    // Moves after the index: +1000 counts in 10 steps (joint 1's 16-bit counter wraps).
    for (int k = 0; k < 10; ++k) {
      r.sample.encoder_counts[j] = (r.sample.encoder_counts[j] + 100u) & (j == 1 || j == 2 ? 0xFFFFu : 0xFFFFFFFFu);
      r.step();
    }
  }
  ASSERT_EQ(r.last.state, State::kTare);
  r.step();
  // q_j = index position + (counts since the index) · position per count: 1003 counts each.
  for (std::size_t j = 0; j < 4; ++j) {
    const float expected = r.config.index_position[j] + 1003.0f * p.config.encoders[j].position_per_count;
    EXPECT_NEAR(r.last.telemetry.q[j], expected, 1e-6f) << j;
  }
}

// An absolute position the joint cannot be at (not finite, or beyond its range by more than the
// hard limit's margin: the arm's range and AppConfig::joint_limit_margin) references no joint: the
// homing step latches encoder_jump for that joint instead, the clear is refused while the reading
// persists, and a plausible reading then homes as usual.
TEST(JointController, AnAbsolutePositionTheJointCannotHaveReferencesNothingAndLatchesEncoderJump) {
  const auto arm = law::reference_rcm_params().config.arm;
  const AppConfig defaults;
  const float beyond = arm.joint_max(1) + 2.0f * defaults.joint_limit_margin[1];
  for (const float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), beyond}) {
    AppConfig cfg;
    cfg.tare_samples = 10;
    Rig r(cfg);
    ASSERT_TRUE(r.configure());
    r.step();
    ASSERT_EQ(r.last.state, State::kHoming);
    r.in.absolute_mask = 0xF;
    r.in.absolute_position = test::kHome;
    r.in.absolute_position[1] = bad;
    r.step();
    EXPECT_EQ(r.last.state, State::kFault) << bad;
    EXPECT_EQ(r.last.faults, kFaultEncoderJump) << bad;
    EXPECT_EQ(r.last.encoder_jumped, 0x2u) << bad;
    EXPECT_EQ(r.last.homed_mask, 0u) << "nothing referenced from a set with an impossible reading";
    EXPECT_TRUE(is_safe(r.last));
    EXPECT_EQ(r.command(Command::kClearFault), CommandResult::kRefusedCauseActive) << bad;
    // The reading within the joint's range by the margin: cleared, homed, tared.
    r.in.absolute_position[1] = arm.joint_max(1) + 0.5f * defaults.joint_limit_margin[1];
    EXPECT_EQ(r.command(Command::kClearFault), CommandResult::kAccepted) << bad;
    r.step();
    r.in.absolute_mask = 0;
    EXPECT_TRUE(r.run_until(State::kIdle, 1000)) << bad;
  }
}

TEST(JointController, HomingCoastsWithTheBrakeReleasedOnlyIfConfigured) {
  Rig r;
  ASSERT_TRUE(r.configure());
  r.step();
  ASSERT_EQ(r.last.state, State::kHoming);
  EXPECT_FALSE(r.last.brake_engaged);
  EXPECT_FALSE(r.last.safe_state);
  EXPECT_FALSE(r.last.motor_enable);
  AppConfig held;
  held.homing_brake_released = false;
  Rig h(held);
  ASSERT_TRUE(h.configure());
  h.step();
  ASSERT_EQ(h.last.state, State::kHoming);
  EXPECT_TRUE(is_safe(h.last));
}

TEST(JointController, TareZeroesTheWrenchAtTheTarePose) {
  AppConfig cfg;
  cfg.tare_samples = 500;
  Rig r(cfg);
  // Offsets of the kind a real bridge has: up to ±60 counts away from mid-rail.
  r.base1 = {2100, 1990, 2048, 2060, 2011, 2075};
  r.base2 = {1988, 2102, 2033, 2047, 2090, 2001};
  ASSERT_TRUE(r.configure());
  r.step();
  r.home();
  r.step();
  // Before the tare the reference biases (1.65 V) read those offsets as a wrench of several N.
  const auto& before = r.last.telemetry.organ_on_instrument;
  EXPECT_GT(std::fabs(before[0]) + std::fabs(before[1]) + std::fabs(before[2]), 0.5f);
  ASSERT_TRUE(r.run_until(State::kIdle));
  // After it, the same raw counts (averaged over the noise pattern) read no external wrench.
  std::array<double, 6> organ{}, surgeon{};
  for (int k = 0; k < 500; ++k) {
    r.step();
    for (std::size_t i = 0; i < 6; ++i) {
      organ[i] += static_cast<double>(r.last.telemetry.organ_on_instrument[i]) / 500.0;
      surgeon[i] += static_cast<double>(r.last.telemetry.surgeon_on_instrument[i]) / 500.0;
    }
  }
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(organ[i], 0.0, 2e-3) << i;  // N (one count is about 10 mN)
    EXPECT_NEAR(surgeon[i], 0.0, 2e-3) << i;
  }
  // The bias is the one sensing::tare_bias gives for the mean volts at the home pose.
  const auto p = law::reference_rcm_params();
  law::RcmArm arm(p.config.arm);
  const auto kin = arm.kinematics(law::RcmLaw::JointVector(test::kHome[0], test::kHome[1], test::kHome[2], test::kHome[3]));
  sensing::Vec6f v1;
  for (int i = 0; i < 6; ++i) v1(i) = static_cast<float>(r.base1[static_cast<std::size_t>(i)]) * p.config.sensor1.volts_per_count;
  const auto t1 = sensing::tare_bias(p.config.sensor1, v1, kin.R_sensor1, p.config.arm.gravity_mps2);
  ASSERT_TRUE(t1.ok);
  EXPECT_LT((r.app->law().active_params().config.sensor1.bias_V - t1.bias_V).cwiseAbs().maxCoeff(), 1e-5f);
  // A later configure() keeps the tare's biases.
  ASSERT_TRUE(r.configure());
  r.step();
  EXPECT_LT((r.app->law().active_params().config.sensor1.bias_V - t1.bias_V).cwiseAbs().maxCoeff(), 1e-5f);
}

TEST(JointController, TareWindowRestartsWhileTheArmMoves) {
  AppConfig cfg;
  cfg.tare_samples = 100;
  Rig r(cfg);
  ASSERT_TRUE(r.configure());
  r.step();
  r.home();
  // Joint 0 creeps at 1 count per step: 1.5e-5 rad per 1e-4 s = 0.15 rad/s > the rest speed.
  for (int k = 0; k < 1000; ++k) {
    r.sample.encoder_counts[0] += 1u;
    r.app->service();
    ASSERT_EQ(r.step().state, State::kTare);
  }
  EXPECT_TRUE(r.run_until(State::kIdle, 5000));
}

TEST(JointController, RetareFromIdleOnly) {
  AppConfig cfg;
  cfg.tare_samples = 20;
  Rig r(cfg);
  ASSERT_TRUE(r.to_armed());
  EXPECT_EQ(r.command(Command::kTare), CommandResult::kRefusedState);
  EXPECT_EQ(r.command(Command::kDisarm), CommandResult::kAccepted);
  EXPECT_EQ(r.command(Command::kTare), CommandResult::kAccepted);
  EXPECT_EQ(r.last.state, State::kTare);
  // configure() is refused while the tare runs (it would race the bias).
  EXPECT_EQ(r.app->configure(law::reference_rcm_params()).code, law::ParamErrorCode::kBusy);
  EXPECT_TRUE(r.run_until(State::kIdle, 100));
}

TEST(JointController, CommandSlotHoldsOneCommandAndRepliesBySequence) {
  Rig r;
  const std::uint32_t a = r.app->post(Command::kDisarm);
  EXPECT_EQ(a, 1u);
  EXPECT_EQ(r.app->post(Command::kArm), 0u);  // still queued: the interrupt has not taken it
  EXPECT_EQ(r.app->reply().result, CommandResult::kNone);
  r.step();
  EXPECT_EQ(r.app->reply().sequence, a);
  EXPECT_EQ(r.app->reply().result, CommandResult::kAccepted);
  const std::uint32_t b = r.app->post(Command::kArm);
  EXPECT_EQ(b, 2u);
  r.step();
  EXPECT_EQ(r.app->reply().sequence, b);
  EXPECT_EQ(r.app->reply().command, Command::kArm);
  EXPECT_EQ(r.app->reply().result, CommandResult::kRefusedState);
  EXPECT_EQ(r.app->post(Command::kNone), 0u);
}

TEST(JointController, WatchdogMayFeedOnlyWhileTheLoopRunsOnTime) {
  Rig r;
  EXPECT_FALSE(r.app->watchdog_may_feed());  // no step yet
  r.step();
  EXPECT_TRUE(r.app->watchdog_may_feed());
  EXPECT_FALSE(r.app->watchdog_may_feed());  // no step since the last answer: the ISR stopped?
  ASSERT_TRUE(r.to_idle());
  EXPECT_TRUE(r.app->watchdog_may_feed());
  r.in.overrun = true;
  r.step();
  EXPECT_FALSE(r.app->watchdog_may_feed());  // the last step overran
  r.in.overrun = false;
  r.step();
  EXPECT_TRUE(r.app->watchdog_may_feed());  // on time again (the overrun stays latched)
  EXPECT_EQ(r.last.state, State::kFault);
  r.tick_offset += 5;  // a missed period
  r.step();
  EXPECT_FALSE(r.app->watchdog_may_feed());
  r.step();
  EXPECT_TRUE(r.app->watchdog_may_feed());
  // A latched fault alone does not stop the feeding: the safe state holds it.
  r.in.estop = true;
  r.steps(10);
  EXPECT_TRUE(r.app->watchdog_may_feed());
}

TEST(JointController, InvalidAppConfigNeverLeavesBoot) {
  AppConfig bad;
  bad.tare_samples = 0;
  EXPECT_STREQ(config_error(bad), "tare_samples");
  Rig r(bad);
  ASSERT_TRUE(r.configure());
  r.steps(10);
  EXPECT_EQ(r.last.state, State::kBoot);
  EXPECT_TRUE(is_safe(r.last));
  EXPECT_STREQ(r.app->config_problem(), "tare_samples");
  EXPECT_EQ(config_error(AppConfig{}), nullptr);
}

// protection_error (joint_controller.hpp): a configuration's protection limits against the
// board's ratings in AppConfig, refused by name before anything is staged. The reference current
// sense reads (0 − 2048) · 10/4096 = −5 A and (4095 − 2048) · 10/4096 = 4.998 A at its rails.
TEST(JointController, ProtectionLimitsBeyondTheBoardsRatingsAreRefusedByName) {
  law::RcmParams p = law::reference_rcm_params();
  p.config.motors[1].current_limit_A = 4.5f;  // over the default 3 A peak rating
  Rig r;
  law::ParamError e = r.app->configure(p);
  EXPECT_EQ(e.code, law::ParamErrorCode::kOutOfRange);
  EXPECT_STREQ(e.name, "current_limit_A");
  EXPECT_STREQ(e.group, "motors");
  EXPECT_EQ(e.joint, 1);
  EXPECT_FALSE(r.app->configured());
  r.steps(10);
  EXPECT_EQ(r.last.state, State::kBoot);
  // A motor rated 6 A peak takes 4.5 A (the rating decides, not a constant), but not 5 A: the
  // sense saturates at 4.998 A first, so over-current could never trip.
  AppConfig rated;
  rated.i2t[1].peak_A = 6.0f;
  Rig big(rated);
  EXPECT_FALSE(big.app->configure(p));
  p.config.motors[1].current_limit_A = 5.0f;
  EXPECT_STREQ(big.app->configure(p).name, "current_limit_A");
  // The bus floor: 7.9 V under the default 8 V, taken by a board rated down to 5 V.
  p = law::reference_rcm_params();
  p.config.bus_undervoltage_V = 7.9f;
  Rig r2;
  EXPECT_STREQ(r2.app->configure(p).name, "bus_undervoltage_V");
  AppConfig low;
  low.bus_undervoltage_floor_V = 5.0f;
  Rig r3(low);
  EXPECT_FALSE(r3.app->configure(p));
  // A 16-bit full scale on a 12-bit gauge ADC: the rail is never reached.
  p = law::reference_rcm_params();
  p.config.sensor2.adc_full_scale_counts = 65535;
  Rig r4;
  e = r4.app->configure(p);
  EXPECT_STREQ(e.name, "adc_full_scale_counts");
  EXPECT_STREQ(e.group, "sensor2");
  EXPECT_EQ(protection_error(law::reference_rcm_params().config, AppConfig{}).code, law::ParamErrorCode::kOk);
}

TEST(JointController, SoftLimitRemovesOnlyTheOutwardTorque) {
  // Insertion homed 3 mm beyond its soft limit (0.2 m), within the 5 mm margin, and pushed by
  // the surgeon both ways: the app's duty is the bare law's unless the law's torque points
  // further out, where it is the zero-torque duty (at rest: 0).
  AppConfig cfg;
  cfg.tare_samples = 20;
  int clamped_runs = 0;
  for (int sign : {+1, -1}) {
    Rig r(cfg);
    ASSERT_TRUE(r.configure());
    r.step();
    r.in.absolute_mask = 0xF;
    r.in.absolute_position = {0.0f, 0.2f, 0.0f, 0.203f};
    r.step();
    r.in.absolute_mask = 0;
    ASSERT_TRUE(r.run_until(State::kIdle));
    ASSERT_EQ(r.command(Command::kArm), CommandResult::kAccepted);
    // The bare law, with the same (tared) set, referenced at the same sample.
    law::RcmLaw bare;
    ASSERT_FALSE(bare.stage(r.app->law().active_params()));
    ASSERT_TRUE(bare.commit());
    law::RcmLaw::JointVector q;
    for (int j = 0; j < 4; ++j) q(j) = r.last.telemetry.q[static_cast<std::size_t>(j)];
    bare.reset(r.sample, q);
    // Handle pushed along its axis (gauge 2 of sensor 2 ≈ f_z): 150 counts ≈ 1.5 N.
    r.base2[2] = static_cast<std::uint16_t>(2048 + sign * 150);
    bool clamped = false;
    for (int k = 0; k < 2000; ++k) {
      r.step();
      const auto b = bare.step(r.sample);
      for (std::size_t j = 0; j < 4; ++j) {
        const bool outward = j == 3 && b.telemetry.tau[j] > 0.0f;
        ASSERT_EQ((static_cast<unsigned>(r.last.limit_clamped) >> j) & 1u, outward ? 1u : 0u) << k << " " << j;
        if (outward) {
          ASSERT_EQ(r.last.duty[j], 0.0f);
          clamped = true;
        } else {
          ASSERT_NEAR(r.last.duty[j], b.duty[j], 1e-6f) << k << " " << j;
        }
      }
    }
    ASSERT_EQ(r.last.state, State::kArmed);
    clamped_runs += clamped ? 1 : 0;
  }
  EXPECT_GE(clamped_runs, 1);  // at least one of the two pushes drives it outward
}

}  // namespace
}  // namespace comanip::app
