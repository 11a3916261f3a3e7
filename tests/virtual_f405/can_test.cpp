// The board's CAN path on the virtual bxCAN1 (sim_host/virtual_f405/bxcan_model.hpp): the driver
// (drivers/stm32f4/bxcan.cpp) and the board's link (board/joint_ctrl_f405/can_link.cpp), both
// unmodified, with the protocol's node (firmware/app/can_node.cpp) in the plant loop of F405Rig.
// The expectations are the manual's and the protocol's numbers: 1 Mbit/s from APB1 = 42 MHz
// (docs/can-protocol.md "Physical layer"; the bit time (BRP + 1)(3 + TS1 + TS2) / f_PCLK1 of
// RM0090 §32.7.7), identifiers node << 6 | type and the message layouts of docs/can-protocol.md,
// a heartbeat every 100 ms ± 10 ms, host_timeout 0.5 s by default, bus-off left after
// 128 × 11 recessive bits (RM0090 §32.7.6), docs/safety.md's "CAN bus-off" reaction.
// Each test in its own process (the board's state is static).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "board/joint_ctrl_f405/board_io.hpp"
#include "board/joint_ctrl_f405/can_link.hpp"
#include "drivers/stm32f4/registers/memory_map.hpp"
#include "firmware/app/faults.hpp"
#include "firmware/can/can_messages.hpp"
#include "sim_host/runner/plant_setup.hpp"
#include "sim_host/scenario/scenario_file.hpp"
#include "sim_host/virtual_f405/virtual_f405.hpp"
#include "sim_host/board_f405/f405_rig.hpp"

namespace {

namespace app = comanip::app;
namespace board = comanip::board;
namespace can = comanip::can;
namespace d = comanip::drivers::stm32f4;
namespace mm = comanip::drivers::stm32f4::memory_map;
namespace vf = comanip::sim::vf405;
using comanip::sim::F405Rig;

constexpr std::uint8_t kNode = 1;
constexpr double kBit_s = 1e-6;                   // 1 Mbit/s (docs/can-protocol.md)
constexpr double kRecovery_s = 128 * 11 * kBit_s;  // RM0090 §32.7.6: 128 × 11 recessive bits
constexpr double kHostTimeout_s = 0.5;            // docs/can-protocol.md, parameter 23's default
constexpr double kPeriod_s = 1e-4;                // the control period (10 kHz): one can_pump each

// docs/can-protocol.md's identifiers: node << 6 | type.
constexpr std::uint32_t id_of(std::uint8_t node, std::uint8_t type) { return (static_cast<std::uint32_t>(node) << 6) | type; }
constexpr std::uint8_t kHeartbeat = 0x04, kParamRead = 0x06, kParamReply = 0x08, kVersionRequest = 0x0E, kVersion = 0x0F;

// A CAN1 register as the driver sees it, through the register facade (the bus decodes it).
std::uint32_t can1_reg(std::uint32_t offset) {
  return static_cast<std::uint32_t>(*reinterpret_cast<d::Reg*>(mm::kCan1 + offset));
}

float f32_at(const vf::CanBusFrame& f, unsigned at) {
  std::uint32_t u = 0;
  for (unsigned k = 0; k < 4; ++k) u |= static_cast<std::uint32_t>(f.data[at + k]) << (8 * k);
  float v;
  static_assert(sizeof v == sizeof u);
  __builtin_memcpy(&v, &u, sizeof v);
  return v;
}

std::uint32_t u24_at(const vf::CanBusFrame& f, unsigned at) {
  std::uint32_t u = 0;
  for (unsigned k = 0; k < 3; ++k) u |= static_cast<std::uint32_t>(f.data[at + k]) << (8 * k);
  return u;
}

std::vector<vf::CanBusFrame> with_id(const std::vector<vf::CanBusFrame>& all, std::uint32_t id) {
  std::vector<vf::CanBusFrame> out;
  for (const auto& f : all) {
    if (f.id == id && !f.extended) out.push_back(f);
  }
  return out;
}

// The board's bring-up up to CAN1 on a bare virtual MCU (main.cpp's steps 1-5).
board::BringUpResult bring_up_to_can() {
  for (const board::BringUpResult& r : {board::early_init(), board::bring_up_clocks(), board::bring_up_peripherals()}) {
    if (!r.ok()) return r;
  }
  return board::bring_up_can(kNode);
}

// The plant loop with CAN: the paper's scenario's setup, brought up and armed by the host's side.
struct CanRig {
  comanip::sim::Scenario scenario;
  comanip::sim::PlantSetup setup;
  F405Rig rig;
  static comanip::sim::Scenario load() {
    auto loaded = comanip::sim::load_scenario_file(COMANIP_SCENARIO_DIR "/paper_beta_switch.toml");
    return std::get<comanip::sim::Scenario>(loaded);
  }
  static comanip::sim::PlantSetup plant(const comanip::sim::Scenario& s) {
    comanip::sim::PlantSetup p = comanip::sim::resolve_plant(s);
    p.params.start_time_s = -0.5;
    return p;
  }
  CanRig() : scenario(load()), setup(plant(scenario)), rig(scenario.law, comanip::sim::RcmPlant(setup.params, scenario.initial_q)) {
    rig.enable_can(kNode);
  }
  void run_s(double seconds) {
    const auto n = static_cast<long>(std::lround(seconds / kPeriod_s));
    for (long k = 0; k < n; ++k) rig.step();
  }
};

// ---- bring-up ----------------------------------------------------------------------------------

TEST(VirtualCan, BringUpReachesNormalModeAtOneMegabit) {
  vf::VirtualF405 vm;
  const board::BringUpResult r = bring_up_to_can();
  ASSERT_TRUE(r.ok()) << board::bring_up_step_name(r.step) << " " << static_cast<int>(r.error);
  EXPECT_EQ(vm.can1().mode(), vf::BxCanModel::Mode::kNormal);
  const std::uint32_t msr = can1_reg(0x004);
  EXPECT_EQ(msr & 3u, 0u) << "INAK and SLAK both clear: normal mode (RM0090 §32.4)";
  // RM0090 §32.7.7: bit time = (BRP + 1) · (1 + (TS1 + 1) + (TS2 + 1)) / f_PCLK1, at 42 MHz.
  const std::uint32_t btr = can1_reg(0x01C);
  const double tq = static_cast<double>((btr & 0x3FFu) + 1u) / 42e6;
  const double bit = tq * static_cast<double>(1u + (((btr >> 16) & 0xFu) + 1u) + (((btr >> 20) & 7u) + 1u));
  EXPECT_NEAR(bit, kBit_s, 1e-12);
  EXPECT_EQ(btr & 0xC0000000u, 0u) << "neither loopback nor silent: on the bus";
  EXPECT_NE(can1_reg(0x000) & (1u << 6), 0u) << "ABOM: the automatic bus-off recovery docs/safety.md relies on";
  EXPECT_NE(can1_reg(0x014) & (1u << 1), 0u) << "FMPIE0: FIFO 0's message-pending interrupt";
  EXPECT_TRUE(vm.core().enabled(vf::BxCanModel::kRx0Irq)) << "CAN1_RX0 (IRQ 20) enabled in the NVIC";
  EXPECT_TRUE(vm.violations().empty()) << vm.violations().front();
  EXPECT_TRUE(vm.unmodelled_accesses().empty());
}

TEST(VirtualCan, AnInitRequestNeverAcknowledgedEndsInTheBoundedWait) {
  vf::VirtualF405 vm;
  vm.can1().ignore_init_request();
  for (const board::BringUpResult& r : {board::early_init(), board::bring_up_clocks(), board::bring_up_peripherals()}) {
    ASSERT_TRUE(r.ok());
  }
  const double t0 = vm.now_s();
  const board::BringUpResult r = board::bring_up_can(kNode);
  const double waited = vm.now_s() - t0;
  EXPECT_EQ(r.step, board::BringUpStep::kCan);
  EXPECT_EQ(r.error, d::DriverError::kCanEnterInitTimeout);
  EXPECT_STREQ(board::bring_up_step_name(r.step), "CAN1");  // what main.cpp's fault path prints
  // Bounded: well inside the 100 ms watchdog main.cpp starts later, and not an instant give-up
  // (INAK needs a few APB1 cycles on the chip).
  EXPECT_LT(waited, 0.1);
  EXPECT_GT(waited, 1e-4);
  EXPECT_EQ(vm.can1().mode(), vf::BxCanModel::Mode::kSleep);
}

TEST(VirtualCan, ABusStuckDominantNeverLetsTheNodeJoin) {
  vf::VirtualF405 vm;
  vm.can1().set_bus_fault(vf::CanBusFault::kStuckDominant);  // no 11 recessive bits ever (RM0090 §32.4.1)
  const board::BringUpResult r = bring_up_to_can();
  EXPECT_EQ(r.step, board::BringUpStep::kCan);
  EXPECT_EQ(r.error, d::DriverError::kCanLeaveInitTimeout);
  EXPECT_EQ(vm.can1().mode(), vf::BxCanModel::Mode::kInit);
}

void can1_write(std::uint32_t offset, std::uint32_t value) { *reinterpret_cast<d::Reg*>(mm::kCan1 + offset) = value; }

// RM0090 §32.7.4 on the model itself, with banks the board does not use written register by
// register: 32-bit list and mask filters beside the board's 16-bit bank 0, the priority rules
// (32-bit before 16-bit, list before mask) and the filter match index (FIFO 0's banks numbered in
// order, an inactive bank counted, a FIFO 1 bank not).
TEST(VirtualCan, FilterScalesModesPriorityAndMatchIndexFollowTheManual) {
  vf::VirtualF405 vm;
  ASSERT_TRUE(bring_up_to_can().ok());
  const auto std32 = [](std::uint32_t id) { return id << 21; };
  can1_write(0x200, 0x2A1C0E01u);        // FMR: FINIT, CAN2SB 14
  can1_write(0x20C, 0b1111110u);         // FS1R: banks 1..6 32-bit
  can1_write(0x204, (1u << 1) | (1u << 6));  // FM1R: banks 1 and 6 list
  can1_write(0x214, 1u << 5);            // FFA1R: bank 5 to FIFO 1
  can1_write(0x240 + 8 * 1, std32(0x123));  can1_write(0x244 + 8 * 1, std32(0x124));  // list: filters 2, 3
  can1_write(0x240 + 8 * 2, std32(0x000));  can1_write(0x244 + 8 * 2, std32(0x700));  // mask 0x000..0x0FF: 4
  can1_write(0x240 + 8 * 3, std32(0x120));  can1_write(0x244 + 8 * 3, std32(0x7F0));  // mask 0x120..0x12F: 5
  can1_write(0x240 + 8 * 4, std32(0x7FF));  can1_write(0x244 + 8 * 4, std32(0x7FF));  // inactive: 6
  can1_write(0x240 + 8 * 5, 0u);            can1_write(0x244 + 8 * 5, 0u);            // FIFO 1, everything
  can1_write(0x240 + 8 * 6, std32(0x7FE));  can1_write(0x244 + 8 * 6, std32(0x7FD));  // list: 7, 8
  can1_write(0x21C, 0b1101111u);         // FA1R: banks 0..3, 5, 6 (bank 4 inactive)
  can1_write(0x200, 0x2A1C0E00u);        // FINIT off
  ASSERT_TRUE(vm.violations().empty()) << vm.violations().front();
  struct Case {
    std::uint32_t id;
    bool stored;
    unsigned fmi;
  };
  const Case cases[] = {
      {0x045, true, 4},   // bank 0's 16-bit filter 0 (node 1) and bank 2's 32-bit mask: 32-bit first
      {0x005, true, 4},   // broadcast: 16-bit filter 1 and bank 2 again
      {0x105, false, 0},  // neither bank 0 nor the 32-bit FIFO 0 banks; bank 5 takes it to FIFO 1
      {0x123, true, 2},   // bank 1's list and bank 3's mask: list first
      {0x12A, true, 5},   // bank 3's mask alone
      {0x7FD, true, 8},   // bank 6's second id: numbered after inactive bank 4, FIFO 1's bank 5 skipped
  };
  for (const Case& k : cases) {
    vf::CanBusFrame f{};
    f.id = k.id;
    f.dlc = 1;
    EXPECT_EQ(vm.can1().inject(f), k.stored) << std::hex << k.id;
    if (!k.stored) continue;
    EXPECT_EQ(can1_reg(0x1B0) >> 21, k.id) << "RIR.STID";
    EXPECT_EQ((can1_reg(0x1B4) >> 8) & 0xFFu, k.fmi) << std::hex << k.id;
    can1_write(0x00C, 1u << 5);  // RFOM0
    EXPECT_EQ(can1_reg(0x00C) & 3u, 0u);
  }
}

// RM0090 §32.9: BTR "can only be accessed by the software when the CAN hardware is in
// initialization mode", the filter configuration only with FINIT, a bank's registers only while it
// is inactive or FINIT set, a mailbox only while empty. Each such write is ignored and reported.
TEST(VirtualCan, WritesTheManualForbidsAreIgnoredAndReported) {
  vf::VirtualF405 vm;
  ASSERT_TRUE(bring_up_to_can().ok());
  ASSERT_TRUE(vm.violations().empty());
  const std::uint32_t btr = can1_reg(0x01C);
  can1_write(0x01C, btr + 1u);  // normal mode
  EXPECT_EQ(can1_reg(0x01C), btr);
  const std::uint32_t fm1r = can1_reg(0x204);
  can1_write(0x204, fm1r | 1u);  // FINIT clear
  EXPECT_EQ(can1_reg(0x204), fm1r);
  const std::uint32_t fr1 = can1_reg(0x240);
  can1_write(0x240, ~fr1);  // bank 0 active
  EXPECT_EQ(can1_reg(0x240), fr1);
  can1_write(0x184, 8u);  // TDT0R of mailbox 0 while it is empty: allowed
  EXPECT_EQ(can1_reg(0x184) & 0xFu, 8u);
  ASSERT_EQ(vm.violations().size(), 3u);
  EXPECT_NE(vm.violations()[0].find("BTR"), std::string::npos);
  EXPECT_NE(vm.violations()[1].find("FINIT"), std::string::npos);
  EXPECT_NE(vm.violations()[2].find("bank 0"), std::string::npos);
}

// RM0090 §32.7.1's transmit priority with the driver's can_transmit: by identifier (TXFP clear)
// or in request order (TXFP, the board's setting); each frame then takes its length on the wire,
// a CAN 2.0A data frame of n bytes being 44 + 8n bits plus the 3-bit intermission before the next
// (ISO 11898-1; stuff bits not modelled), 111 µs at 1 Mbit/s for 8 bytes.
void transmit_three_and_start(bool request_order, std::vector<vf::CanBusFrame>& out) {
  vf::VirtualF405 vm;
  for (const board::BringUpResult& r : {board::early_init(), board::bring_up_clocks(), board::bring_up_peripherals()}) {
    ASSERT_TRUE(r.ok());
  }
  d::CanRegs& regs = mm::at<d::CanRegs>(mm::kCan1);
  ASSERT_EQ(d::can_init(regs, d::CanConfig{}), d::DriverError::kOk);  // 1 Mbit/s at 42 MHz, TXFP
  if (!request_order) can1_write(0x000, can1_reg(0x000) & ~(1u << 2));
  for (std::uint16_t id : {std::uint16_t{0x300}, std::uint16_t{0x100}, std::uint16_t{0x200}}) {
    d::CanFrame f{};
    f.id = id;
    f.dlc = 8;
    ASSERT_EQ(d::can_transmit(regs, f).error, d::DriverError::kOk);  // queued: nothing leaves in initialisation
  }
  EXPECT_EQ(d::can_free_tx_mailboxes(regs), 0u);
  const double t0 = vm.now_s();
  ASSERT_EQ(d::can_start(regs), d::DriverError::kOk);
  vm.advance_s(1e-3);
  out = vm.can1().take_transmitted();
  ASSERT_EQ(out.size(), 3u);
  // The first starts once the node has joined (11 recessive bits) and ends 111 bits later.
  EXPECT_NEAR(vf::ps_to_seconds(out[0].end_ps) - t0, (11 + 111) * kBit_s, 1e-6);
  for (std::size_t k = 1; k < 3; ++k) EXPECT_NEAR(vf::ps_to_seconds(out[k].end_ps - out[k - 1].end_ps), 111 * kBit_s, 1e-9);
  EXPECT_EQ(d::can_free_tx_mailboxes(regs), 3u);
  EXPECT_EQ(can1_reg(0x008) & 0x00030303u, 0x00030303u) << "RQCP and TXOK of each mailbox";
}

TEST(VirtualCan, MailboxesLeaveByIdentifierOrInRequestOrderAtTheFrameLength) {
  std::vector<vf::CanBusFrame> by_id;
  transmit_three_and_start(false, by_id);
  ASSERT_EQ(by_id.size(), 3u);
  EXPECT_EQ(by_id[0].id, 0x100u);
  EXPECT_EQ(by_id[1].id, 0x200u);
  EXPECT_EQ(by_id[2].id, 0x300u);
}

TEST(VirtualCan, WithTxfpTheMailboxesLeaveInRequestOrder) {
  std::vector<vf::CanBusFrame> in_order;
  transmit_three_and_start(true, in_order);
  ASSERT_EQ(in_order.size(), 3u);
  EXPECT_EQ(in_order[0].id, 0x300u);
  EXPECT_EQ(in_order[1].id, 0x100u);
  EXPECT_EQ(in_order[2].id, 0x200u);
}

// ---- frames both ways ------------------------------------------------------------------------

TEST(VirtualCan, TheHeartbeatReachesTheHostEvery100ms) {
  CanRig c;
  ASSERT_TRUE(c.rig.bring_up(0.0)) << c.rig.why();
  c.run_s(1.0);
  const auto all = c.rig.can_host_take();
  const auto hb = with_id(all, id_of(kNode, kHeartbeat));
  ASSERT_GE(hb.size(), 14u);  // 1.5 s since the node started (bring-up 0.5 s + 1 s)
  for (std::size_t k = 1; k < hb.size(); ++k) {
    const double dt = vf::ps_to_seconds(hb[k].end_ps - hb[k - 1].end_ps);
    EXPECT_NEAR(dt, 0.1, 0.01) << "heartbeat " << k;
    // uptime: bytes 5..7, 10 ms a count
    EXPECT_NEAR(static_cast<double>(u24_at(hb[k], 5) - u24_at(hb[k - 1], 5)) * 1e-2, 0.1, 0.01) << "uptime";
  }
  const vf::CanBusFrame& last = hb.back();
  EXPECT_EQ(last.dlc, 8u);
  EXPECT_EQ(last.data[0], 4u) << "BoardState armed";
  EXPECT_NE(last.data[1] & 1u, 0u) << "flag 0: host present (the rig's host heartbeats)";
  EXPECT_EQ(last.data[2] | last.data[3], 0u) << "no fault latched";
  EXPECT_EQ(with_id(all, id_of(kNode, kVersion)).size(), 1u) << "Version once at boot";
  EXPECT_TRUE(c.rig.mcu().violations().empty()) << c.rig.mcu().violations().front();
}

TEST(VirtualCan, AParamReadIsAnsweredWithTheValueInForce) {
  CanRig c;
  ASSERT_TRUE(c.rig.bring_up(0.0)) << c.rig.why();
  (void)c.rig.can_host_take();
  const std::uint32_t received = c.rig.can_node()->counters().received;
  can::CanFrame req{};
  req.id = static_cast<std::uint16_t>(id_of(kNode, kParamRead));
  req.len = 2;
  req.data[0] = 23;  // host_timeout
  req.data[1] = 0;   // the value in force
  ASSERT_TRUE(c.rig.can_host_send(req)) << "the node's filter takes its own ParamRead";
  c.run_s(0.01);
  const auto replies = with_id(c.rig.can_host_take(), id_of(kNode, kParamReply));
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].dlc, 8u);
  EXPECT_EQ(replies[0].data[0], 23u);
  EXPECT_EQ(replies[0].data[2], 0u) << "result ok";
  EXPECT_EQ(f32_at(replies[0], 4), 0.5f) << "host_timeout's default";
  EXPECT_GT(c.rig.can_node()->counters().received, received);
  const board::CanLinkStats k = board::can_link_stats();
  EXPECT_EQ(k.rx_ring_dropped, 0u);
  EXPECT_EQ(k.rx_fifo_overruns, 0u);
  EXPECT_EQ(k.tx_errors, 0u);
}

// docs/can-protocol.md: "A broadcast arm is refused by every board with broadcast (18) and arms
// none"; an Arm addressed to the node (id 0x041) arms it, answered by a CommandReply (0x042:
// code, token, result, state).
TEST(VirtualCan, ABroadcastArmIsRefusedAndAnAddressedArmArmsTheBoard) {
  CanRig c;
  c.rig.set_arm_on_idle(false);
  ASSERT_TRUE(c.rig.bring_up(0.0)) << c.rig.why();
  ASSERT_EQ(c.rig.app().state(), app::State::kIdle);
  (void)c.rig.can_host_take();
  constexpr std::uint8_t kCommand = 0x01, kCommandReply = 0x02, kArm = 1;
  can::CanFrame arm{};
  arm.id = static_cast<std::uint16_t>(id_of(0, kCommand));
  arm.len = 2;
  arm.data = {kArm, 0x11, 0, 0, 0, 0, 0, 0};
  ASSERT_TRUE(c.rig.can_host_send(arm));
  c.run_s(0.02);
  auto replies = with_id(c.rig.can_host_take(), id_of(kNode, kCommandReply));
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].dlc, 4u);
  EXPECT_EQ(replies[0].data[0], kArm);
  EXPECT_EQ(replies[0].data[1], 0x11u) << "token";
  EXPECT_EQ(replies[0].data[2], 18u) << "broadcast";
  EXPECT_EQ(c.rig.app().state(), app::State::kIdle);

  arm.id = static_cast<std::uint16_t>(id_of(kNode, kCommand));
  arm.data[1] = 0x12;
  ASSERT_TRUE(c.rig.can_host_send(arm));
  c.run_s(0.02);
  replies = with_id(c.rig.can_host_take(), id_of(kNode, kCommandReply));
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].data[1], 0x12u);
  EXPECT_EQ(replies[0].data[2], 0u) << "ok";
  EXPECT_EQ(replies[0].data[3], 4u) << "BoardState armed";
  EXPECT_EQ(c.rig.app().state(), app::State::kArmed);
}

// docs/can-protocol.md "Telemetry": at telemetry_rate (parameter 22) one sample a period of the
// rate, a burst of 1 + 2·4 frames (TelemetryStatus 0x20, then TelemetryTorques/Motion j at
// 0x21 + 2j/0x22 + 2j) with one sequence number, incremented by one a sample; the duty sent is the
// one the bridges were given (i8 × 0.01 in TelemetryTorques byte 7), β at 2·10⁻⁵ (bytes 3..4).
TEST(VirtualCan, AParamWriteOfTheTelemetryRateStartsTheBurstsAtThatRate) {
  CanRig c;
  ASSERT_TRUE(c.rig.bring_up(0.0)) << c.rig.why();
  (void)c.rig.can_host_take();
  can::CanFrame w{};
  w.id = static_cast<std::uint16_t>(id_of(kNode, 0x07));  // ParamWrite
  w.len = 6;
  w.data[0] = 22;  // telemetry_rate
  w.data[1] = 0;   // immediate
  const float rate_Hz = 100.0f;
  std::uint32_t u = 0;
  __builtin_memcpy(&u, &rate_Hz, sizeof u);
  for (unsigned k = 0; k < 4; ++k) w.data[2 + k] = static_cast<std::uint8_t>(u >> (8 * k));
  ASSERT_TRUE(c.rig.can_host_send(w));
  c.run_s(0.01);
  const auto replies = with_id(c.rig.can_host_take(), id_of(kNode, kParamReply));
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].data[1], 2u) << "op: write immediate";
  EXPECT_EQ(replies[0].data[2], 0u) << "ok";
  EXPECT_EQ(f32_at(replies[0], 4), rate_Hz);
  c.run_s(0.5);
  const auto all = c.rig.can_host_take();
  const auto status = with_id(all, id_of(kNode, 0x20));
  ASSERT_GE(status.size(), 48u);
  ASSERT_LE(status.size(), 51u) << "100 Hz over 0.5 s";
  for (std::size_t k = 1; k < status.size(); ++k) {
    EXPECT_EQ(static_cast<std::uint8_t>(status[k].data[0] - status[k - 1].data[0]), 1u) << "seq";
    EXPECT_NEAR(vf::ps_to_seconds(status[k].end_ps - status[k - 1].end_ps), 0.01, 1e-3);
  }
  for (std::uint8_t type = 0x21; type <= 0x28; ++type) {
    const auto frames = with_id(all, id_of(kNode, type));
    ASSERT_EQ(frames.size(), status.size()) << "type 0x" << std::hex << int{type};
    EXPECT_EQ(frames.back().data[0], status.back().data[0]) << "one sequence number a burst";
  }
  const double beta = static_cast<double>(status.back().data[3] | (status.back().data[4] << 8)) * 2e-5;
  EXPECT_NEAR(beta, static_cast<double>(c.scenario.law.gains.beta), 2e-5);
  for (std::size_t j = 0; j < 4; ++j) {
    const auto torques = with_id(all, id_of(kNode, static_cast<std::uint8_t>(0x21 + 2 * j)));
    const double duty = static_cast<double>(static_cast<std::int8_t>(torques.back().data[7])) * 0.01;
    // Half the 0.01 step, the compares' 2/4200 and a period's change of the duty.
    EXPECT_NEAR(duty, static_cast<double>(c.rig.applied_duty()[j]), 0.01) << "joint " << j;
  }
}

TEST(VirtualCan, AFrameForAnotherNodeIsNotDeliveredAndABroadcastIs) {
  CanRig c;
  ASSERT_TRUE(c.rig.bring_up(0.0)) << c.rig.why();
  c.rig.set_host_heartbeats(false);  // only the test's frames on the bus (0.02 s: within host_timeout)
  (void)c.rig.can_host_take();
  const std::uint32_t received = c.rig.can_node()->counters().received;
  const unsigned rejected = c.rig.mcu().can1().rejected_by_filters();
  can::CanFrame other{};
  other.id = static_cast<std::uint16_t>(id_of(2, kParamRead));
  other.len = 2;
  other.data[0] = 23;
  EXPECT_FALSE(c.rig.can_host_send(other)) << "node 2's ParamRead: bank 0 passes node 1 and broadcast only";
  EXPECT_EQ(c.rig.mcu().can1().rejected_by_filters(), rejected + 1u);
  c.run_s(0.01);
  EXPECT_TRUE(with_id(c.rig.can_host_take(), id_of(kNode, kParamReply)).empty());
  EXPECT_EQ(c.rig.can_node()->counters().received, received);

  can::CanFrame version{};
  version.id = static_cast<std::uint16_t>(id_of(0, kVersionRequest));
  version.len = 0;
  EXPECT_TRUE(c.rig.can_host_send(version)) << "broadcast: node 0";
  c.run_s(0.01);
  EXPECT_EQ(with_id(c.rig.can_host_take(), id_of(kNode, kVersion)).size(), 1u);
}

TEST(VirtualCan, AFourthFrameBeforeTheInterruptIsAFifoOverrunTheBoardCounts) {
  CanRig c;
  ASSERT_TRUE(c.rig.bring_up(0.0)) << c.rig.why();
  const board::CanLinkStats before = board::can_link_stats();
  c.rig.set_host_heartbeats(false);
  can::CanFrame hb = can::encode(can::kBroadcastNode, can::HostHeartbeat{7});
  // Four frames with no interrupt taken in between: FIFO 0 holds three (RM0090 §32.7.5).
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(c.rig.can_host_send(hb));
  EXPECT_NE(can1_reg(0x00C) & (1u << 3), 0u) << "FULL0";
  EXPECT_FALSE(c.rig.can_host_send(hb));
  EXPECT_NE(can1_reg(0x00C) & (1u << 4), 0u) << "FOVR0";
  c.rig.mcu().run_interrupts();
  const board::CanLinkStats after = board::can_link_stats();
  EXPECT_EQ(after.rx_frames - before.rx_frames, 3u);
  EXPECT_EQ(after.rx_fifo_overruns - before.rx_fifo_overruns, 1u);
  EXPECT_EQ(can1_reg(0x00C) & 3u, 0u) << "FMP0: the interrupt emptied FIFO 0";
  EXPECT_EQ(can1_reg(0x00C) & (1u << 3), 0u) << "FULL0 cleared (rc_w1: only software clears it)";
  EXPECT_EQ(can1_reg(0x00C) & (1u << 4), 0u) << "FOVR0 cleared";
}

// can_link.hpp: "Error passive: the mailboxes keep retransmitting (a bus without another node
// never acknowledges)". ISO 11898-1's fault confinement: +8 for each ACK error up to error passive
// (TEC 128 after 16), none after it, so the lone node never reaches bus-off.
TEST(VirtualCan, ANodeAloneOnTheBusGoesErrorPassiveAndNeverBusOff) {
  CanRig c;
  ASSERT_TRUE(c.rig.bring_up(0.0)) << c.rig.why();
  c.rig.set_host_heartbeats(false);  // no other node: no host either (0.3 s, within host_timeout)
  c.rig.mcu().can1().set_bus_fault(vf::CanBusFault::kNoAcknowledge);
  (void)c.rig.can_host_take();
  c.run_s(0.3);
  const board::CanLinkStats k = board::can_link_stats();
  EXPECT_EQ(k.status.state, d::CanBusState::kPassive);
  EXPECT_EQ(k.status.tec, 128u);
  EXPECT_EQ(k.status.lec, 3u) << "ACK error";
  EXPECT_EQ(k.passive_events, 1u);
  EXPECT_EQ(k.bus_off_events, 0u);
  EXPECT_TRUE(c.rig.can_host_take().empty()) << "nothing acknowledged, nothing delivered";
  EXPECT_GT(c.rig.mcu().can1().transmit_attempts(), 100u) << "the mailbox keeps retransmitting";
  // A node acknowledging again: the waiting frames go out, each success TEC − 1.
  c.rig.mcu().can1().set_bus_fault(vf::CanBusFault::kNone);
  c.run_s(0.01);
  EXPECT_FALSE(c.rig.can_host_take().empty());
  EXPECT_LT(board::can_link_stats().status.tec, 128u);
  EXPECT_EQ(board::can_link_stats().status.state, d::CanBusState::kWarning);
}

// ---- bus-off (docs/safety.md "CAN bus-off") ---------------------------------------------------

TEST(VirtualCan, BusOffIsCountedAndAbomRejoinsAfter128x11RecessiveBits) {
  CanRig c;
  ASSERT_TRUE(c.rig.bring_up(0.0)) << c.rig.why();
  c.run_s(0.05);
  (void)c.rig.can_host_take();
  const double t0 = c.rig.mcu().now_s();
  c.rig.mcu().can1().inject_bus_off();
  c.rig.step();
  EXPECT_EQ(board::can_link_stats().status.state, d::CanBusState::kBusOff) << "the main loop read BOFF";
  EXPECT_EQ(board::can_link_stats().bus_off_events, 1u);
  c.run_s(0.01);
  EXPECT_EQ(c.rig.mcu().can1().bus_off_recoveries(), 1u);
  EXPECT_NEAR(vf::ps_to_seconds(c.rig.mcu().can1().last_recovery_ps()) - t0, kRecovery_s, 2 * kBit_s);
  EXPECT_EQ(board::can_link_stats().status.state, d::CanBusState::kActive);
  EXPECT_EQ(board::can_link_stats().status.tec, 0u);
  // No fault latched; the board stays armed (1.4 ms is far below host_timeout) and its heartbeats
  // go out again.
  c.run_s(0.3);
  EXPECT_EQ(c.rig.app().state(), app::State::kArmed);
  EXPECT_EQ(c.rig.app().faults(), 0u);
  const auto hb = with_id(c.rig.can_host_take(), id_of(kNode, kHeartbeat));
  EXPECT_GE(hb.size(), 3u);
  for (const auto& f : hb) EXPECT_GT(vf::ps_to_seconds(f.end_ps), t0 + kRecovery_s);
}

TEST(VirtualCan, ABusOffLongerThanTheHostTimeoutWhileArmedEndsInHostSilent) {
  CanRig c;
  ASSERT_TRUE(c.rig.bring_up(0.0)) << c.rig.why();
  c.run_s(0.05);
  ASSERT_EQ(c.rig.app().state(), app::State::kArmed);
  // The bus shorted: every frame the board sends fails (TEC + 8), bus-off after 32, ABOM rejoins
  // after 128 × 11 bits, and again; the host's heartbeats never arrive.
  c.rig.mcu().can1().inject_bus_off();
  c.rig.mcu().can1().set_bus_fault(vf::CanBusFault::kShortedRecessive);
  const double last_host = c.rig.last_host_frame_s();
  double latched_at = -1.0;
  for (int k = 0; k < 10000 && latched_at < 0.0; ++k) {
    c.rig.step();
    if ((c.rig.app().faults() & app::kFaultHostSilent) != 0u) latched_at = c.rig.mcu().now_s();
  }
  ASSERT_GT(latched_at, 0.0) << "host_silent never latched";
  EXPECT_NEAR(latched_at - last_host, kHostTimeout_s, 3 * kPeriod_s);
  EXPECT_NE(c.rig.app().state(), app::State::kArmed);
  EXPECT_GE(board::can_link_stats().bus_off_events, 2u) << "bus-off, recovery, bus-off again";
  EXPECT_GE(c.rig.mcu().can1().bus_off_recoveries(), 1u);
  // The short removed: the next recovery, then the heartbeat says host_silent (bit 13 of faults).
  c.rig.mcu().can1().set_bus_fault(vf::CanBusFault::kNone);
  (void)c.rig.can_host_take();
  c.run_s(0.3);
  const auto hb = with_id(c.rig.can_host_take(), id_of(kNode, kHeartbeat));
  ASSERT_FALSE(hb.empty());
  const std::uint32_t faults = u24_at(hb.back(), 2);  // bytes 2..4
  EXPECT_NE(faults & (1u << 13), 0u) << "host_silent";
  EXPECT_EQ(hb.back().data[0], 5u) << "BoardState fault";
}

}  // namespace
