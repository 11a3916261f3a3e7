#pragma once
// bxCAN (RM0090 §32.9 "CAN registers", map §32.9.5). Layout checked against ST's CMSIS
// CAN_TypeDef (mailboxes at 0x180/0x1B0, filters from 0x200, banks at 0x240); CAN_MCR fields
// against the SVD-derived table; the CAN_BTR formula and CAN_RDTxR (FMI 15:8, DLC 3:0) against
// RM0090 §32.7.7 and §32.9.3.
#include <cstddef>

#include "drivers/stm32f4/registers/reg.hpp"

namespace comanip::drivers::stm32f4 {

struct CanTxMailbox {
  Reg TIR;   // STID[31:21], EXID[20:3], IDE 2, RTR 1, TXRQ 0
  Reg TDTR;  // DLC[3:0]
  Reg TDLR;  // data bytes 0..3 (byte 0 in bits 7:0)
  Reg TDHR;  // data bytes 4..7
};
struct CanRxFifo {
  Reg RIR;   // STID[31:21], EXID[20:3], IDE 2, RTR 1
  Reg RDTR;  // TIME[31:16], FMI[15:8], DLC[3:0]
  Reg RDLR;
  Reg RDHR;
};
struct CanFilterBank {
  Reg FR1;
  Reg FR2;
};

struct CanRegs {
  Reg MCR;   // 0x000 §32.9.2
  Reg MSR;   // 0x004
  Reg TSR;   // 0x008
  Reg RF0R;  // 0x00C
  Reg RF1R;  // 0x010
  Reg IER;   // 0x014
  Reg ESR;   // 0x018
  Reg BTR;   // 0x01C
  Reg reserved0[88];
  CanTxMailbox TX[3];  // 0x180
  CanRxFifo RX[2];     // 0x1B0
  Reg reserved1[12];
  Reg FMR;    // 0x200 §32.9.4
  Reg FM1R;   // 0x204
  Reg reserved2;
  Reg FS1R;   // 0x20C
  Reg reserved3;
  Reg FFA1R;  // 0x214
  Reg reserved4;
  Reg FA1R;   // 0x21C
  Reg reserved5[8];
  CanFilterBank FB[28];  // 0x240
};
static_assert(offsetof(CanRegs, BTR) == 0x01C);
static_assert(offsetof(CanRegs, TX) == 0x180);
static_assert(offsetof(CanRegs, RX) == 0x1B0);
static_assert(offsetof(CanRegs, FMR) == 0x200);
static_assert(offsetof(CanRegs, FS1R) == 0x20C);
static_assert(offsetof(CanRegs, FFA1R) == 0x214);
static_assert(offsetof(CanRegs, FA1R) == 0x21C);
static_assert(offsetof(CanRegs, FB) == 0x240);
static_assert(sizeof(CanRegs) == 0x320);

namespace can {
// CAN_MCR
inline constexpr std::uint32_t kMcrInrq = bit(0);
inline constexpr std::uint32_t kMcrSleep = bit(1);
inline constexpr std::uint32_t kMcrTxfp = bit(2);
inline constexpr std::uint32_t kMcrRflm = bit(3);
inline constexpr std::uint32_t kMcrNart = bit(4);
inline constexpr std::uint32_t kMcrAwum = bit(5);
inline constexpr std::uint32_t kMcrAbom = bit(6);
inline constexpr std::uint32_t kMcrTtcm = bit(7);
inline constexpr std::uint32_t kMcrReset = bit(15);
inline constexpr std::uint32_t kMcrDbf = bit(16);
// CAN_MSR
inline constexpr std::uint32_t kMsrInak = bit(0);
inline constexpr std::uint32_t kMsrSlak = bit(1);
// CAN_TSR: TME0..2 (transmit mailbox empty)
constexpr std::uint32_t tme(unsigned mailbox) { return bit(26u + mailbox); }
// CAN_RF0R
inline constexpr unsigned kFmpPos = 0, kFmpWidth = 2;
inline constexpr std::uint32_t kRfFull = bit(3);
inline constexpr std::uint32_t kRfFovr = bit(4);
inline constexpr std::uint32_t kRfRfom = bit(5);
// CAN_IER
inline constexpr std::uint32_t kIerFmpie0 = bit(1);
// CAN_BTR
inline constexpr unsigned kBrpPos = 0, kBrpWidth = 10;
inline constexpr unsigned kTs1Pos = 16, kTs1Width = 4;
inline constexpr unsigned kTs2Pos = 20, kTs2Width = 3;
inline constexpr unsigned kSjwPos = 24, kSjwWidth = 2;
inline constexpr std::uint32_t kBtrLbkm = bit(30);
inline constexpr std::uint32_t kBtrSilm = bit(31);
// CAN_TIxR / CAN_RIxR
inline constexpr std::uint32_t kIdTxrq = bit(0);
inline constexpr std::uint32_t kIdRtr = bit(1);
inline constexpr std::uint32_t kIdIde = bit(2);
inline constexpr unsigned kStidPos = 21, kStidWidth = 11;
// CAN_FMR
inline constexpr std::uint32_t kFmrFinit = bit(0);
// 16-bit filter image (RM0090 §32.7.4, Figure "Filter bank scale configuration"):
// STID[10:0] at 15:5, RTR 4, IDE 3, EXID[17:15] at 2:0.
inline constexpr unsigned kF16StidPos = 5;
inline constexpr std::uint32_t kF16Rtr = bit(4);
inline constexpr std::uint32_t kF16Ide = bit(3);
}  // namespace can

}  // namespace comanip::drivers::stm32f4
