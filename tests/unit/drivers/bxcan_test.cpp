// bxCAN1: bit timing (RM0090 §32.7.7), init handshake, filters (§32.7.4), TX mailbox, RX FIFO 0.
#include <gtest/gtest.h>

#include "drivers/stm32f4/bxcan.hpp"

using namespace comanip::drivers::stm32f4;

TEST(BxCanBitTiming, OneMegabitFromApb1At42MHz) {
  // 42 MHz / 1 Mbit/s = 42 = BRP * N with N in 8..25: N = 14 (BRP 3) or 21 (BRP 2).
  // N = 21: BS1 at most 16 -> sample point 17/21 = 81.0 %. N = 14: BS1 11, BS2 2 -> 12/14
  // = 85.7 % (BS1 12, BS2 1 is refused: BS2 >= 2). Nearest to 87.5 %: N = 14.
  const CanBitTiming t = can_bit_timing(42'000'000u, 1'000'000u);
  ASSERT_TRUE(t.ok);
  EXPECT_EQ(t.prescaler, 3u);
  EXPECT_EQ(t.tq_per_bit, 14u);
  EXPECT_EQ(t.bs1_tq, 11u);
  EXPECT_EQ(t.bs2_tq, 2u);
  EXPECT_EQ(t.sjw_tq, 1u);
  EXPECT_EQ(t.sample_point_permille, 857u);
  // BTR: BRP = 2 (9:0), TS1 = 10 (19:16) -> 0xA0000, TS2 = 1 (22:20) -> 0x100000, SJW = 0.
  EXPECT_EQ(can_btr_value(t), 0x001A0002u);
}

TEST(BxCanBitTiming, FiveHundredAndTwoFiftyKilobit) {
  // 500 k: 84 = BRP * N, N in {12, 14, 21}: 83.3 %, 85.7 %, 81.0 % -> N = 14, BRP 6.
  CanBitTiming t = can_bit_timing(42'000'000u, 500'000u);
  ASSERT_TRUE(t.ok);
  EXPECT_EQ(t.prescaler, 6u);
  EXPECT_EQ(can_btr_value(t), 0x001A0005u);
  // 250 k: 168 = BRP * N, N in {8, 12, 14, 21, 24}: best 85.7 % at N = 14, BRP 12.
  t = can_bit_timing(42'000'000u, 250'000u);
  ASSERT_TRUE(t.ok);
  EXPECT_EQ(t.prescaler, 12u);
  EXPECT_EQ(t.sample_point_permille, 857u);
  EXPECT_EQ(can_btr_value(t), 0x001A000Bu);
}

TEST(BxCanBitTiming, OneTwentyFiveKilobitHitsTheTarget) {
  // 336 = BRP * N; N = 16 (BRP 21): BS1 13, BS2 2 -> 14/16 = 87.5 % exactly.
  const CanBitTiming t = can_bit_timing(42'000'000u, 125'000u);
  ASSERT_TRUE(t.ok);
  EXPECT_EQ(t.tq_per_bit, 16u);
  EXPECT_EQ(t.prescaler, 21u);
  EXPECT_EQ(t.sample_point_permille, 875u);
  EXPECT_EQ(can_btr_value(t), 0x001C0014u);  // BRP 20, TS1 12, TS2 1
}

TEST(BxCanBitTiming, RefusedWhenInexact) {
  EXPECT_FALSE(can_bit_timing(42'000'000u, 800'000u).ok);    // 52.5 quanta-prescaler product
  EXPECT_FALSE(can_bit_timing(42'000'000u, 2'000'000u).ok);  // above classic CAN's 1 Mbit/s
  EXPECT_FALSE(can_bit_timing(42'000'000u, 0u).ok);
  EXPECT_FALSE(can_bit_timing(42'000'000u, 1'000'000u, 875u, 10u).ok);  // 85.7 % is 18 permille off
}

TEST(BxCanInit, EntersInitAndWritesMcrBtr) {
  CanRegs c{};
  c.MCR = 0x00010002u;  // reset value: SLEEP, DBF
  c.MSR = can::kMsrInak;
  EXPECT_EQ(can_init(c, CanConfig{}), DriverError::kOk);
  // INRQ (0), TXFP (2), ABOM (6), DBF (16) -> 0x00010045.
  EXPECT_EQ(c.MCR, 0x00010045u);
  EXPECT_EQ(c.BTR, 0x001A0002u);
  CanConfig lb{};
  lb.loopback = true;
  EXPECT_EQ(can_init(c, lb), DriverError::kOk);
  EXPECT_EQ(c.BTR, 0x401A0002u);  // LBKM (30)
}

TEST(BxCanInit, InitAcknowledgeNeverComes) {
  CanRegs c{};
  EXPECT_EQ(can_init(c, CanConfig{}), DriverError::kCanEnterInitTimeout);
  EXPECT_EQ(c.BTR, 0u);
  c.MSR = can::kMsrInak | can::kMsrSlak;  // still asleep
  EXPECT_EQ(can_init(c, CanConfig{}), DriverError::kCanEnterInitTimeout);
}

TEST(BxCanInit, InexactRateRefusedBeforeAnyWrite) {
  CanRegs c{};
  c.MCR = 0x00010002u;
  CanConfig cfg{};
  cfg.bitrate = 800'000;
  EXPECT_EQ(can_init(c, cfg), DriverError::kCanBitTimingInexact);
  EXPECT_EQ(c.MCR, 0x00010002u);
}

TEST(BxCanInit, LeavingInitNeedsTheBus) {
  CanRegs c{};
  c.MCR = 0x00010045u;
  c.MSR = can::kMsrInak;  // no 11 recessive bits ever seen
  EXPECT_EQ(can_start(c), DriverError::kCanLeaveInitTimeout);
  EXPECT_EQ(c.MCR, 0x00010044u);  // INRQ cleared all the same
  c.MSR = 0u;
  EXPECT_EQ(can_start(c), DriverError::kOk);
}

TEST(BxCanFilters, MaskAndListBanks) {
  CanRegs c{};
  c.FMR = 0x2A1C0E01u;  // reset value: CAN2SB = 14, FINIT
  const CanFilter16 f[2] = {
      // mask: 0x100..0x1FF (mask 0x700) and exactly 0x000 (mask 0x7FF)
      {0, false, {0x100, 0x700, 0x000, 0x7FF}},
      {1, true, {0x123, 0x124, 0x7FF, 0x001}},
  };
  EXPECT_EQ(can_configure_filters(c, f, 2), DriverError::kOk);
  // 16-bit image: STID at 15:5, RTR 4, IDE 3. id 0x100 -> 0x2000; mask 0x700 -> 0xE000 | RTR |
  // IDE = 0xE018; FR1 = mask << 16 | id.
  EXPECT_EQ(c.FB[0].FR1, 0xE0182000u);
  EXPECT_EQ(c.FB[0].FR2, 0xFFF80000u);  // mask 0x7FF -> 0xFFE0 | 0x18; id 0
  // list: 0x123 -> 0x2460, 0x124 -> 0x2480, 0x7FF -> 0xFFE0, 0x001 -> 0x0020.
  EXPECT_EQ(c.FB[1].FR1, 0x24802460u);
  EXPECT_EQ(c.FB[1].FR2, 0x0020FFE0u);
  EXPECT_EQ(c.FM1R, 0x2u);   // bank 1 in list mode
  EXPECT_EQ(c.FS1R, 0u);     // 16-bit scale
  EXPECT_EQ(c.FFA1R, 0u);    // FIFO 0
  EXPECT_EQ(c.FA1R, 0x3u);
  EXPECT_EQ(c.FMR, 0x2A1C0E00u);  // FINIT released
}

TEST(BxCanFilters, RefusesExtendedIdsAndBanksOfCan2) {
  CanRegs c{};
  const CanFilter16 bad_id{0, true, {0x800, 0, 0, 0}};
  EXPECT_EQ(can_configure_filters(c, &bad_id, 1), DriverError::kInvalidConfig);
  const CanFilter16 bad_bank{14, true, {1, 2, 3, 4}};
  EXPECT_EQ(can_configure_filters(c, &bad_bank, 1), DriverError::kInvalidConfig);
  EXPECT_EQ(c.FMR, 0u);
}

TEST(BxCanTx, FirstEmptyMailbox) {
  CanRegs c{};
  c.TSR = can::tme(0) | can::tme(1) | can::tme(2);
  CanFrame f{};
  f.id = 0x123;
  f.dlc = 8;
  f.data = {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88};
  CanTxResult r = can_transmit(c, f);
  EXPECT_EQ(r.error, DriverError::kOk);
  EXPECT_EQ(r.mailbox, 0u);
  EXPECT_EQ(c.TX[0].TIR, 0x24600001u);  // 0x123 << 21 | TXRQ
  EXPECT_EQ(c.TX[0].TDTR, 8u);
  EXPECT_EQ(c.TX[0].TDLR, 0x44332211u);  // byte 0 in bits 7:0
  EXPECT_EQ(c.TX[0].TDHR, 0x88776655u);
  c.TSR = can::tme(2);
  f.rtr = true;
  f.dlc = 0;
  r = can_transmit(c, f);
  EXPECT_EQ(r.mailbox, 2u);
  EXPECT_EQ(c.TX[2].TIR, 0x24600003u);  // + RTR
}

TEST(BxCanTx, FullAndBadFrames) {
  CanRegs c{};
  CanFrame f{};
  EXPECT_EQ(can_transmit(c, f).error, DriverError::kCanTxMailboxesFull);
  c.TSR = can::tme(0);
  f.id = 0x800;
  EXPECT_EQ(can_transmit(c, f).error, DriverError::kCanBadFrame);
  f.id = 1;
  f.dlc = 9;
  EXPECT_EQ(can_transmit(c, f).error, DriverError::kCanBadFrame);
  EXPECT_EQ(c.TX[0].TIR, 0u);
}

TEST(BxCanRx, ReadsAndReleasesFifo0) {
  CanRegs c{};
  CanFrame f{};
  EXPECT_EQ(can_receive_fifo0(c, f), DriverError::kCanRxFifoEmpty);
  c.RF0R = 1u;  // FMP0 = 1
  c.RX[0].RIR = 0x321u << 21;
  c.RX[0].RDTR = (0xABCDu << 16) | (3u << 8) | 4u;  // TIME, FMI 3, DLC 4
  c.RX[0].RDLR = 0xDDCCBBAAu;
  EXPECT_EQ(can_receive_fifo0(c, f), DriverError::kOk);
  EXPECT_EQ(f.id, 0x321u);
  EXPECT_EQ(f.dlc, 4u);
  EXPECT_FALSE(f.rtr);
  EXPECT_EQ(f.filter_index, 3u);
  EXPECT_EQ(f.data[0], 0xAAu);
  EXPECT_EQ(f.data[3], 0xDDu);
  EXPECT_FALSE(f.fifo_overrun);
  EXPECT_EQ(c.RF0R, 0x20u);  // RFOM0 written
}

TEST(BxCanRx, OverrunAndExtendedFrames) {
  CanRegs c{};
  CanFrame f{};
  c.RF0R = 1u | can::kRfFovr;
  c.RX[0].RIR = (0x10u << 21) | can::kIdRtr;
  c.RX[0].RDTR = 12u;  // DLC 12 on the wire: 8 bytes
  EXPECT_EQ(can_receive_fifo0(c, f), DriverError::kOk);
  EXPECT_TRUE(f.fifo_overrun);
  EXPECT_TRUE(f.rtr);
  EXPECT_EQ(f.dlc, 8u);
  EXPECT_EQ(c.RF0R, 0x30u);  // RFOM0 and FOVR0 cleared together
  c.RF0R = 1u;
  c.RX[0].RIR = can::kIdIde;
  EXPECT_EQ(can_receive_fifo0(c, f), DriverError::kCanBadFrame);
  EXPECT_EQ(c.RF0R, 0x20u);  // released all the same
  c.RF0R = 3u | can::kRfFull;  // three pending: FULL0 set (RM0090: set by hardware, cleared by software)
  c.RX[0].RIR = 0x10u << 21;
  EXPECT_EQ(can_receive_fifo0(c, f), DriverError::kOk);
  EXPECT_FALSE(f.fifo_overrun);
  EXPECT_EQ(c.RF0R, 0x28u);  // RFOM0 and FULL0 (rc_w1) in one write
}

TEST(BxCanStatus, ErrorStateFromEsr) {
  // ESR (RM0090 §32.9.2): EWGF 0, EPVF 1, BOFF 2, LEC 6:4, TEC 23:16, REC 31:24.
  // REC 133 (0x85), TEC 128 (0x80), LEC 3 (acknowledgment error), EWGF | EPVF: error passive.
  CanErrorStatus s = can_error_status_from(0x85800033u);
  EXPECT_EQ(s.state, CanBusState::kPassive);
  EXPECT_EQ(s.tec, 128u);
  EXPECT_EQ(s.rec, 133u);
  EXPECT_EQ(s.lec, 3u);
  // TEC 248 with BOFF (and the two lower flags, which stay set in bus-off): bus-off wins.
  s = can_error_status_from(0x00F80007u);
  EXPECT_EQ(s.state, CanBusState::kBusOff);
  EXPECT_EQ(s.tec, 248u);
  // TEC 96 reaches the warning limit only: EWGF.
  EXPECT_EQ(can_error_status_from(0x00600001u).state, CanBusState::kWarning);
  EXPECT_EQ(can_error_status_from(0u).state, CanBusState::kActive);
  CanRegs can{};
  can.ESR = 0x00F80007u;
  EXPECT_EQ(can_error_status(can).state, CanBusState::kBusOff);
}

TEST(BxCanStatus, FreeMailboxesAndPendingFrames) {
  CanRegs can{};
  EXPECT_EQ(can_free_tx_mailboxes(can), 0u);
  can.TSR = (1u << 26) | (1u << 28);  // TME0, TME2
  EXPECT_EQ(can_free_tx_mailboxes(can), 2u);
  can.TSR = 7u << 26;
  EXPECT_EQ(can_free_tx_mailboxes(can), 3u);
  can.RF0R = 0x13u;  // FMP0 = 3, FOVR0 (bit 4)
  EXPECT_EQ(can_fifo0_pending(can), 3u);
  can.RF0R = 0x08u;  // FULL0 only (bit 3): FMP0 = 0
  EXPECT_EQ(can_fifo0_pending(can), 0u);
}
