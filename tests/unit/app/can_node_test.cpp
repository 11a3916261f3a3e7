// The board's end of the CAN protocol (firmware/app/can_node.hpp) against docs/can-protocol.md:
// every expected byte and value below is the document's (its layouts, codes, rules), with the
// application stepped by hand on synthetic samples (app_rig.hpp) and the real passivity gate.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "firmware/app/can_node.hpp"
#include "firmware/app/passivity_gate.hpp"
#include "tests/unit/app/app_rig.hpp"

namespace comanip::app {
namespace {

using can::CanFrame;
using can::Reason;

// Parameter indices of the document's table.
constexpr std::uint8_t kBeta = 0, kKp0 = 1, kKp2 = 11, kKp3 = 16, kDamping3 = 18, kTelemetryRate = 22,
                       kHostTimeout = 23, kBetaRampTime = 24;
constexpr std::uint8_t kNode = 3;

struct Bench {
  test::Rig rig;
  CanNodeConfig cfg;
  std::unique_ptr<CanNode> node;
  std::vector<CanFrame> sent;  // everything the node queued, in order
  std::vector<CanParamSet> saved;

  Bench() {
    rig.feed_host = false;  // the node feeds the supervisor from host frames
    cfg.node = kNode;
    cfg.gate = rcm_passivity_gate<double>();
    node = std::make_unique<CanNode>(*rig.app, cfg);
  }
  std::uint32_t now_ms() const { return rig.k / 10u; }  // 10 kHz
  void drain() {
    CanFrame f;
    while (node->pop_tx(f)) sent.push_back(f);
  }
  // One control period: the interrupt (step, then the node's telemetry tap), then the main loop.
  void step() {
    const BoardOutputs& out = rig.step();
    node->on_step(out, 12.5f, false);
    node->service(now_ms());
    drain();
  }
  void steps(int n) {
    for (int i = 0; i < n; ++i) step();
  }
  void host(const CanFrame& f) {
    node->receive(f, now_ms());
    drain();
  }
  // The frames of one type sent since `from`.
  std::vector<CanFrame> of_type(can::MsgType t, std::size_t from = 0) const {
    std::vector<CanFrame> out;
    for (std::size_t i = from; i < sent.size(); ++i)
      if (can::type_of(sent[i].id) == static_cast<std::uint8_t>(t)) out.push_back(sent[i]);
    return out;
  }
  can::ParamReply last_param_reply() const {
    const auto r = of_type(can::MsgType::kParamReply);
    EXPECT_FALSE(r.empty());
    can::ParamReply m;
    if (!r.empty()) {
      EXPECT_EQ(can::decode(r.back(), m), can::DecodeStatus::kOk);
    }
    return m;
  }
  can::StageReply last_stage_reply() const {
    const auto r = of_type(can::MsgType::kStageReply);
    EXPECT_FALSE(r.empty());
    can::StageReply m;
    if (!r.empty()) {
      EXPECT_EQ(can::decode(r.back(), m), can::DecodeStatus::kOk);
    }
    return m;
  }
  can::CommandReply last_command_reply() const {
    const auto r = of_type(can::MsgType::kCommandReply);
    EXPECT_FALSE(r.empty());
    can::CommandReply m;
    if (!r.empty()) {
      EXPECT_EQ(can::decode(r.back(), m), can::DecodeStatus::kOk);
    }
    return m;
  }
  can::ParamReply write(std::uint8_t index, float v, can::WriteMode mode = can::WriteMode::kImmediate) {
    host(can::encode(kNode, can::ParamWrite{index, mode, v}));
    return last_param_reply();
  }
  can::ParamReply read(std::uint8_t index, can::ParamSource src = can::ParamSource::kInForce) {
    host(can::encode(kNode, can::ParamRead{index, src}));
    return last_param_reply();
  }
  can::StageReply stage(can::StageOp op, std::uint8_t writes = 0) {
    host(can::encode(kNode, can::Stage{op, writes}));
    return last_stage_reply();
  }
  // Sends a command and steps until its reply is queued.
  can::CommandReply command(can::CommandCode c, std::uint8_t token) {
    const std::size_t before = of_type(can::MsgType::kCommandReply).size();
    host(can::encode(kNode, can::Command{c, token}));
    for (int i = 0; i < 5 && of_type(can::MsgType::kCommandReply).size() == before; ++i) step();
    return last_command_reply();
  }
  bool to_idle() {
    if (!rig.configure()) return false;
    step();
    rig.in.absolute_mask = 0xF;
    rig.in.absolute_position = test::kHome;
    step();
    rig.in.absolute_mask = 0;
    for (int i = 0; i < 100000 && rig.last.state != State::kIdle; ++i) {
      rig.app->service();
      host(can::encode(kNode, can::HostHeartbeat{0}));
      step();
    }
    return rig.last.state == State::kIdle;
  }
  const law::Gains<4>& in_force() const { return rig.app->law().active_params().gains; }
};

TEST(CanNode, AnnouncesItselfAtBootAndSendsAHeartbeatEvery100ms) {
  Bench b;
  b.steps(10000);  // 1 s
  const auto version = b.of_type(can::MsgType::kVersion);
  const auto info = b.of_type(can::MsgType::kBoardInfo);
  ASSERT_EQ(version.size(), 1u);
  ASSERT_EQ(info.size(), 1u);
  EXPECT_EQ(version[0].id, (kNode << 6) | 0x0F);  // id = node × 64 + type
  EXPECT_EQ(version[0].data[0], 1u);                // protocol version 1
  can::BoardInfo bi;
  ASSERT_EQ(can::decode(info[0], bi), can::DecodeStatus::kOk);
  EXPECT_EQ(bi.joints, 4u);
  EXPECT_EQ(bi.param_count, 25u);  // indices 0..24 of the table
  EXPECT_EQ(bi.config_length, 0u);
  // Heartbeats at t = 0, 100, …, 900 ms (the step at t = 1000 ms is the 10 000th: its service is
  // at now = 1000 ms): 11.
  const auto hb = b.of_type(can::MsgType::kHeartbeat);
  EXPECT_EQ(hb.size(), 11u);
  can::Heartbeat h;
  ASSERT_EQ(can::decode(hb.back(), h), can::DecodeStatus::kOk);
  EXPECT_EQ(h.state, can::BoardState::kBoot);  // nothing configured
  EXPECT_EQ(h.uptime_ms, 1000u);
  EXPECT_EQ(h.flags & can::kFlagHostPresent, 0u);  // never heard a host
  // Requests with a VersionRequest, broadcast or to this node; another node's is not for us.
  const std::size_t before = b.sent.size();
  b.host(can::encode(can::kBroadcastNode, can::VersionRequest{}));
  b.host(can::encode(7, can::VersionRequest{}));
  EXPECT_EQ(b.of_type(can::MsgType::kVersion, before).size(), 1u);
}

TEST(CanNode, ReadsParametersInForceWithTheTableIndices) {
  Bench b;
  ASSERT_TRUE(b.to_idle());
  const auto ref = law::reference_rcm_params().gains;
  EXPECT_EQ(b.read(kBeta).value, ref.beta);
  EXPECT_EQ(b.read(kDamping3).value, ref.damping[3]);
  EXPECT_EQ(b.read(kTelemetryRate).value, 0.0f);    // off by default
  EXPECT_EQ(b.read(kHostTimeout).value, 0.5f);      // the documented default
  EXPECT_EQ(b.read(kBetaRampTime).value, 2.0f);
  const auto unknown = b.read(200);
  EXPECT_EQ(unknown.result, Reason::kUnknownIndex);
  EXPECT_TRUE(std::isnan(unknown.value));
  EXPECT_EQ(b.read(kBeta, can::ParamSource::kStaged).result, Reason::kNoSession);
}

TEST(CanNode, AnImmediateWriteIsCheckedAloneThenAsAWholeSetThenByTheGate) {
  Bench b;
  ASSERT_TRUE(b.to_idle());
  const float kp3 = b.in_force().kp[3];
  // Alone: range [0, 50], finite.
  auto r = b.write(kKp3, 60.0f);
  EXPECT_EQ(r.result, Reason::kOutOfRange);
  EXPECT_EQ(r.value, kp3);  // the value still in force
  EXPECT_EQ(b.write(kKp3, std::nanf("")).result, Reason::kNotFinite);
  // The gate: K_p of yaw (0) and roll (2) must be equal (docs/passivity.md "K_p unequal on coupled
  // joints"): writing one of them alone makes a non-passive set, refused, nothing changes.
  const float kp0 = b.in_force().kp[0];
  r = b.write(kKp0, kp0 + 0.3f);
  EXPECT_EQ(r.result, Reason::kNotPassive);
  EXPECT_EQ(r.value, kp0);
  b.step();
  EXPECT_EQ(b.in_force().kp[0], kp0);
  // The insertion's K_p is free: accepted, and in force after the next step.
  r = b.write(kKp3, 0.8f);
  EXPECT_EQ(r.result, Reason::kOk);
  EXPECT_EQ(r.value, 0.8f);
  b.step();
  EXPECT_EQ(b.in_force().kp[3], 0.8f);
}

TEST(CanNode, AStagedSetIsAppliedWholeOrNotAtAll) {
  Bench b;
  ASSERT_TRUE(b.to_idle());
  const law::Gains<4> before = b.in_force();
  ASSERT_EQ(b.stage(can::StageOp::kBegin).result, Reason::kOk);
  // While a set is open an immediate gain write is busy.
  EXPECT_EQ(b.write(kKp3, 0.7f).result, Reason::kBusy);
  EXPECT_EQ(b.write(kKp0, 0.9f, can::WriteMode::kStaged).result, Reason::kOk);
  EXPECT_EQ(b.write(kKp0, 99.0f, can::WriteMode::kStaged).result, Reason::kOutOfRange);  // not counted
  EXPECT_EQ(b.read(kKp0, can::ParamSource::kStaged).value, 0.9f);
  EXPECT_EQ(b.write(kTelemetryRate, 100.0f, can::WriteMode::kStaged).result, Reason::kMalformed);
  // Half the pair: the gate refuses the whole set (bad index 255), it stays open, nothing changed.
  auto s = b.stage(can::StageOp::kCommit, 1);
  EXPECT_EQ(s.result, Reason::kNotPassive);
  EXPECT_EQ(s.bad_index, can::kNoIndex);
  b.step();
  EXPECT_EQ(b.in_force().kp[0], before.kp[0]);
  // The other half, then a commit whose count is wrong (a write lost): sequence.
  EXPECT_EQ(b.write(kKp2, 0.9f, can::WriteMode::kStaged).result, Reason::kOk);
  s = b.stage(can::StageOp::kCommit, 1);
  EXPECT_EQ(s.result, Reason::kSequence);
  EXPECT_EQ(s.writes, 2u);
  s = b.stage(can::StageOp::kCommit, 2);
  EXPECT_EQ(s.result, Reason::kOk);
  b.step();
  EXPECT_EQ(b.in_force().kp[0], 0.9f);
  EXPECT_EQ(b.in_force().kp[2], 0.9f);
  EXPECT_EQ(b.in_force().kp[1], before.kp[1]);
  EXPECT_FALSE(b.node->staged_open());
  EXPECT_EQ(b.stage(can::StageOp::kCommit, 0).result, Reason::kNoSession);
  // Abort drops a set.
  ASSERT_EQ(b.stage(can::StageOp::kBegin).result, Reason::kOk);
  EXPECT_EQ(b.write(kKp3, 0.1f, can::WriteMode::kStaged).result, Reason::kOk);
  EXPECT_EQ(b.stage(can::StageOp::kAbort).result, Reason::kOk);
  b.step();
  EXPECT_EQ(b.in_force().kp[3], before.kp[3]);
}

TEST(CanNode, AStagedSetLeftOpenTenSecondsIsAborted) {
  Bench b;
  ASSERT_TRUE(b.to_idle());
  ASSERT_EQ(b.stage(can::StageOp::kBegin).result, Reason::kOk);
  b.steps(99990);  // 9.999 s
  EXPECT_TRUE(b.node->staged_open());
  b.steps(20);
  EXPECT_FALSE(b.node->staged_open());
}

TEST(CanNode, TelemetryRatesTheBusCannotCarryAreRefusedAndBurstsCarryASequence) {
  Bench b;
  ASSERT_TRUE(b.to_idle());
  // The document's table: 500 Hz is over the 50 % budget, 300 Hz is not a whole number of steps.
  EXPECT_EQ(b.write(kTelemetryRate, 500.0f).result, Reason::kBusLoad);
  EXPECT_EQ(b.write(kTelemetryRate, 300.0f).result, Reason::kInconsistent);
  EXPECT_EQ(b.write(kHostTimeout, 0.1f).result, Reason::kInconsistent);  // under 0.25 s
  auto r = b.write(kTelemetryRate, 400.0f);
  EXPECT_EQ(r.result, Reason::kOk);
  const std::size_t from = b.sent.size();
  b.steps(1000);  // 0.1 s at 400 Hz: 40 samples of 9 frames
  const auto status = b.of_type(can::MsgType::kTelemetryStatus, from);
  ASSERT_EQ(status.size(), 40u);
  for (std::size_t i = 0; i < status.size(); ++i) EXPECT_EQ(status[i].data[0], i % 256u) << i;
  std::size_t torques = 0, motion = 0;
  for (std::size_t i = from; i < b.sent.size(); ++i) {
    const std::uint8_t t = can::type_of(b.sent[i].id);
    if (t >= 0x21 && t <= 0x28) ((t - 0x21) % 2 == 0 ? torques : motion)++;
  }
  EXPECT_EQ(torques, 160u);
  EXPECT_EQ(motion, 160u);
  // The step time the board measured: 12.5 µs at 0.01 µs a count.
  EXPECT_EQ(can::get_u16(status.back(), 5), 1250u);
  EXPECT_EQ(b.node->counters().telemetry_dropped, 0u);
}

TEST(CanNode, CommandsAreAnsweredAfterTheStepAndARetriedTokenIsNotActedTwice) {
  Bench b;
  // Before homing: arm refused with wrong_state.
  EXPECT_EQ(b.command(can::CommandCode::kArm, 1).result, Reason::kWrongState);
  ASSERT_TRUE(b.to_idle());
  auto r = b.command(can::CommandCode::kArm, 2);
  EXPECT_EQ(r.result, Reason::kOk);
  EXPECT_EQ(r.state, can::BoardState::kArmed);
  EXPECT_EQ(r.token, 2u);
  // Tare while armed: wrong_state; save while armed: armed.
  EXPECT_EQ(b.command(can::CommandCode::kTare, 3).result, Reason::kWrongState);
  EXPECT_EQ(b.command(can::CommandCode::kSave, 4).result, Reason::kArmed);
  r = b.command(can::CommandCode::kDisarm, 5);
  EXPECT_EQ(r.result, Reason::kOk);
  EXPECT_EQ(r.state, can::BoardState::kIdle);
  // A retry of the disarm (same token): the same reply, and the application saw no new command.
  const std::uint32_t seq = b.rig.app->reply().sequence;
  const std::size_t replies = b.of_type(can::MsgType::kCommandReply).size();
  b.host(can::encode(kNode, can::Command{can::CommandCode::kDisarm, 5}));
  b.step();
  EXPECT_EQ(b.of_type(can::MsgType::kCommandReply).size(), replies + 1);
  EXPECT_EQ(b.rig.app->reply().sequence, seq);
  // Broadcast commands are answered with the board's own id.
  const std::size_t from = b.sent.size();
  b.host(can::encode(can::kBroadcastNode, can::Command{can::CommandCode::kArm, 6}));
  b.steps(2);
  const auto rep = b.of_type(can::MsgType::kCommandReply, from);
  ASSERT_EQ(rep.size(), 1u);
  EXPECT_EQ(can::node_of(rep[0].id), kNode);
  // Save without a parameter store: flash.
  b.command(can::CommandCode::kDisarm, 7);
  EXPECT_EQ(b.command(can::CommandCode::kSave, 8).result, Reason::kFlash);
}

// The token memory lasts 1 s (docs/can-protocol.md "Replies"): a repeat within it is a retry, the
// same token later is a new command.
TEST(CanNode, ATokenIsARetryForOneSecondOnly) {
  Bench b;
  ASSERT_TRUE(b.to_idle());
  ASSERT_EQ(b.command(can::CommandCode::kTare, 9).result, Reason::kOk);
  const std::uint32_t seq = b.rig.app->reply().sequence;
  for (int i = 0; i < 9000 && b.rig.last.state != State::kIdle; ++i) {  // the tare's 0.2 s
    b.rig.app->service();
    b.host(can::encode(kNode, can::HostHeartbeat{0}));
    b.step();
  }
  ASSERT_EQ(b.rig.last.state, State::kIdle);
  b.host(can::encode(kNode, can::Command{can::CommandCode::kTare, 9}));  // 0.2 s later: a retry
  b.steps(3);
  EXPECT_EQ(b.rig.app->reply().sequence, seq);
  b.steps(10000);                                                       // 1 s later: a new tare
  b.host(can::encode(kNode, can::Command{can::CommandCode::kTare, 9}));
  b.steps(3);
  EXPECT_NE(b.rig.app->reply().sequence, seq);
  EXPECT_EQ(b.rig.last.state, State::kTare);
}

TEST(CanNode, SaveHandsTheSetInForceToTheStore) {
  Bench b;
  static std::vector<CanParamSet>* saved = nullptr;
  saved = &b.saved;
  b.cfg.store = {[](void*, const CanParamSet& s) {
                   saved->push_back(s);
                   return Reason::kOk;
                 },
                 nullptr};
  b.node = std::make_unique<CanNode>(*b.rig.app, b.cfg);
  ASSERT_TRUE(b.to_idle());
  ASSERT_EQ(b.write(kKp3, 0.75f).result, Reason::kOk);
  b.steps(1001);  // a heartbeat with "unsaved"
  can::Heartbeat h;
  ASSERT_EQ(can::decode(b.of_type(can::MsgType::kHeartbeat).back(), h), can::DecodeStatus::kOk);
  EXPECT_NE(h.flags & can::kFlagUnsaved, 0u);
  EXPECT_EQ(b.command(can::CommandCode::kSave, 1).result, Reason::kOk);
  ASSERT_EQ(b.saved.size(), 1u);
  EXPECT_EQ(b.saved[0].gains.kp[3], 0.75f);
  EXPECT_EQ(b.saved[0].link.host_timeout_s, 0.5f);
}

TEST(CanNode, RampBetaMovesBetaLinearlyAndWrittenBetaRampsOverTheDefaultTime) {
  Bench b;
  ASSERT_TRUE(b.to_idle());
  ASSERT_EQ(b.write(kTelemetryRate, 100.0f).result, Reason::kOk);
  // Out of range and not finite first: nothing changes.
  // No such command code: malformed, the code and token echoed as they came (bytes [0], [1], [2]).
  b.host(CanFrame{static_cast<std::uint16_t>((kNode << 6) | 0x01), 2, {0, 9}});
  const auto raw = b.of_type(can::MsgType::kCommandReply).back();
  EXPECT_EQ(raw.len, 4u);
  EXPECT_EQ(raw.data[0], 0u);
  EXPECT_EQ(raw.data[1], 9u);
  EXPECT_EQ(raw.data[2], static_cast<std::uint8_t>(Reason::kMalformed));
  b.host(can::encode(kNode, can::RampBeta{1.5f, 100, 1}));
  EXPECT_EQ(b.last_command_reply().result, Reason::kOutOfRange);
  b.host(can::encode(kNode, can::RampBeta{0.001f, 100, 2}));
  EXPECT_EQ(b.last_command_reply().result, Reason::kOutOfRange);
  // β 1 → 0.5 over 100 ms: at step k after the swap β = 1 − 0.5 k/1000.
  b.host(can::encode(kNode, can::RampBeta{0.5f, 100, 3}));
  const auto rr = b.last_command_reply();
  EXPECT_EQ(rr.result, Reason::kOk);
  EXPECT_EQ(static_cast<int>(rr.code), 6);
  b.steps(500);
  EXPECT_NEAR(b.rig.last.telemetry.beta, 0.75f, 1e-3f);
  b.steps(600);
  EXPECT_EQ(b.rig.last.telemetry.beta, 0.5f);
  // A β written as a parameter ramps over beta_ramp_time (2 s by default): half-way after 1 s.
  ASSERT_EQ(b.write(kBeta, 0.3f).result, Reason::kOk);
  b.steps(10000);
  EXPECT_NEAR(b.rig.last.telemetry.beta, 0.4f, 1e-3f);
  can::Heartbeat h;
  ASSERT_EQ(can::decode(b.of_type(can::MsgType::kHeartbeat).back(), h), can::DecodeStatus::kOk);
  EXPECT_NE(h.flags & can::kFlagBetaRamping, 0u);
  b.steps(10001);
  EXPECT_EQ(b.rig.last.telemetry.beta, 0.3f);
  // The telemetry's β field carries the ramped value: 0.3 at 2e-5 a count is 15 000.
  EXPECT_EQ(can::get_u16(b.of_type(can::MsgType::kTelemetryStatus).back(), 3), 15000u);
  // 0: a step, as in the paper.
  ASSERT_EQ(b.write(kBetaRampTime, 0.0f).result, Reason::kOk);
  ASSERT_EQ(b.write(kBeta, 0.6f).result, Reason::kOk);
  b.step();
  EXPECT_EQ(b.rig.last.telemetry.beta, 0.6f);
}

TEST(CanNode, HostSilenceWhileArmedLatchesTheSafeState) {
  Bench b;
  ASSERT_TRUE(b.to_idle());
  ASSERT_EQ(b.command(can::CommandCode::kArm, 1).result, Reason::kOk);
  // Host heartbeats every 100 ms keep it armed for 2 s.
  for (int t = 0; t < 20; ++t) {
    b.host(can::encode(can::kBroadcastNode, can::HostHeartbeat{static_cast<std::uint8_t>(t)}));
    b.steps(1000);
  }
  EXPECT_EQ(b.rig.last.state, State::kArmed);
  b.host(can::encode(kNode, can::HostHeartbeat{20}));
  // Silence: the 0.5 s timeout (5000 steps) trips, into the safe state, latched.
  b.steps(4990);
  EXPECT_EQ(b.rig.last.state, State::kArmed);
  b.steps(20);
  EXPECT_EQ(b.rig.last.state, State::kFault);
  EXPECT_NE(b.rig.last.faults & kFaultHostSilent, 0u);
  EXPECT_TRUE(test::is_safe(b.rig.last));
  // The host comes back: clear is accepted (the cause is gone), arm again needs the command.
  b.host(can::encode(kNode, can::HostHeartbeat{0}));
  EXPECT_EQ(b.command(can::CommandCode::kClearFault, 2).result, Reason::kOk);
  EXPECT_NE(b.rig.last.state, State::kArmed);
}

TEST(CanNode, MalformedRequestsAreRefusedAndOtherNodesIgnored) {
  Bench b;
  ASSERT_TRUE(b.to_idle());
  CanFrame f = can::encode(kNode, can::ParamWrite{kKp3, can::WriteMode::kImmediate, 0.7f});
  f.len = 5;
  b.host(f);
  EXPECT_EQ(b.last_param_reply().result, Reason::kMalformed);
  EXPECT_EQ(b.node->counters().malformed, 1u);
  // A write to another node, or a broadcast ParamWrite, changes nothing and gets no reply.
  const std::size_t n = b.sent.size();
  b.host(can::encode(9, can::ParamWrite{kKp3, can::WriteMode::kImmediate, 0.7f}));
  b.host(can::encode(can::kBroadcastNode, can::ParamWrite{kKp3, can::WriteMode::kImmediate, 0.7f}));
  EXPECT_EQ(b.sent.size(), n);
  b.step();
  EXPECT_NE(b.in_force().kp[3], 0.7f);
  // The configuration blob is not defined yet: begin is out of range (length 0 announced).
  b.host(can::encode(kNode, can::ConfigControl{can::ConfigOp::kBegin, 0, 120, 0}));
  const auto cr = b.of_type(can::MsgType::kConfigReply);
  ASSERT_EQ(cr.size(), 1u);
  EXPECT_EQ(cr[0].data[1], static_cast<std::uint8_t>(Reason::kOutOfRange));
}

}  // namespace
}  // namespace comanip::app
