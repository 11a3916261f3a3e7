#pragma once
// bxCAN1 (RM0090 §32): initialisation handshake, bit timing, standard-ID acceptance filters, TX
// mailboxes, RX FIFO 0.
//
// Bit timing (RM0090 §32.7.7): t_q = (BRP + 1) t_PCLK; bit = 1 + (TS1 + 1) + (TS2 + 1) quanta;
// the sample point sits after SYNC_SEG + BS1. `can_bit_timing` searches the split: the number of
// quanta per bit N in 8..25 must divide PCLK / bitrate exactly (an inexact rate is refused, never
// rounded), BS1 = 1..16, BS2 = 2..8 (at least the 2 quanta of information processing time of
// ISO 11898-1), SJW = 1, and the sample point closest to the target wins (ties: more quanta).
// At APB1 = 42 MHz, 1 M, 500 k and 250 kbit/s come out at N = 14, BS1 = 11, BS2 = 2: sample
// point 12/14 = 85.7 %, the nearest to 87.5 % (CiA 301's recommendation) that 42 MHz allows at
// those rates; 125 kbit/s reaches 87.5 % exactly (N = 16, BS1 = 13, BS2 = 2).
#include <array>
#include <cstddef>
#include <cstdint>

#include "drivers/stm32f4/registers/can.hpp"
#include "drivers/stm32f4/status.hpp"

namespace comanip::drivers::stm32f4 {

namespace can {
// CAN_ESR (RM0090 §32.9.2 "CAN error status register"; positions checked against ST's CMSIS
// stm32f4xx device headers: EWGF 0, EPVF 1, BOFF 2, LEC 6:4, TEC 23:16, REC 31:24). Here rather
// than in registers/can.hpp (another owner's file at the time); to move there.
inline constexpr std::uint32_t kEsrEwgf = bit(0);
inline constexpr std::uint32_t kEsrEpvf = bit(1);
inline constexpr std::uint32_t kEsrBoff = bit(2);
inline constexpr unsigned kEsrLecPos = 4, kEsrLecWidth = 3;
inline constexpr unsigned kEsrTecPos = 16, kEsrTecWidth = 8;
inline constexpr unsigned kEsrRecPos = 24, kEsrRecWidth = 8;
}  // namespace can

struct CanBitTiming {
  bool ok = false;
  std::uint32_t prescaler = 0;      // BRP + 1
  std::uint32_t bs1_tq = 0;         // TS1 + 1
  std::uint32_t bs2_tq = 0;         // TS2 + 1
  std::uint32_t sjw_tq = 0;         // SJW + 1
  std::uint32_t tq_per_bit = 0;
  std::uint32_t sample_point_permille = 0;
};

constexpr CanBitTiming can_bit_timing(std::uint32_t pclk_Hz, std::uint32_t bitrate,
                                      std::uint32_t target_permille = 875, std::uint32_t tolerance_permille = 50) {
  CanBitTiming best{};
  if (bitrate == 0u || bitrate > 1'000'000u) return best;
  std::uint32_t best_err = 0xFFFFFFFFu;
  for (std::uint32_t n = 25; n >= 8; --n) {
    const std::uint64_t per_bit = static_cast<std::uint64_t>(bitrate) * n;
    if (pclk_Hz % per_bit != 0u) continue;
    const std::uint64_t brp = pclk_Hz / per_bit;
    if (brp < 1u || brp > 1024u) continue;
    for (std::uint32_t bs2 = 2; bs2 <= 8; ++bs2) {
      const std::uint32_t bs1 = n - 1u - bs2;
      if (bs1 < 1u || bs1 > 16u) continue;
      const std::uint32_t sp = (1000u * (1u + bs1) + n / 2u) / n;
      const std::uint32_t err = sp > target_permille ? sp - target_permille : target_permille - sp;
      if (err < best_err) {  // strictly better: at equal error the larger n (seen first) stays
        best_err = err;
        best = {true, static_cast<std::uint32_t>(brp), bs1, bs2, 1u, n, sp};
      }
    }
  }
  if (!best.ok || best_err > tolerance_permille) return CanBitTiming{};
  return best;
}

constexpr std::uint32_t can_btr_value(const CanBitTiming& t) {
  return field(t.prescaler - 1u, can::kBrpPos, can::kBrpWidth) | field(t.bs1_tq - 1u, can::kTs1Pos, can::kTs1Width) |
         field(t.bs2_tq - 1u, can::kTs2Pos, can::kTs2Width) | field(t.sjw_tq - 1u, can::kSjwPos, can::kSjwWidth);
}

static_assert(can_bit_timing(42'000'000u, 1'000'000u).ok);
static_assert(can_bit_timing(42'000'000u, 1'000'000u).prescaler == 3u);

struct CanConfig {
  std::uint32_t pclk_Hz = 42'000'000;
  std::uint32_t bitrate = 1'000'000;
  std::uint32_t sample_point_permille = 875;
  bool loopback = false;  // LBKM: self-test without a bus
  bool silent = false;    // SILM
};

// Handshakes are bounded: entering initialisation needs the peripheral clock only; leaving it
// needs 11 consecutive recessive bits on RX, i.e. a connected, idle bus (RM0090 §32.4.1).
inline constexpr std::uint32_t kCanInitPolls = 100'000;

// Enters initialisation mode (INRQ, wait INAK; SLEEP cleared, wait SLAK = 0), sets MCR and BTR.
// The peripheral stays in initialisation until `can_start`.
DriverError can_init(CanRegs& can, const CanConfig& c);
// Leaves initialisation (INRQ = 0, wait INAK = 0): the node joins the bus.
DriverError can_start(CanRegs& can);

// A bank of two 16-bit filters: two (id, mask) pairs, or four exact ids in list mode. Standard
// data frames only: the masks also compare RTR and IDE, and ids are written with both at 0.
struct CanFilter16 {
  std::uint8_t bank = 0;  // 0..13 (CAN1's share with CAN2SB at its reset value 14)
  bool list_mode = false;
  std::array<std::uint16_t, 4> values{};  // mask mode: id0, mask0, id1, mask1; list: id0..id3
};
constexpr std::uint32_t can_filter16_id(std::uint16_t id) { return static_cast<std::uint32_t>(id) << can::kF16StidPos; }
constexpr std::uint32_t can_filter16_mask(std::uint16_t mask) {
  return (static_cast<std::uint32_t>(mask) << can::kF16StidPos) | can::kF16Rtr | can::kF16Ide;
}
// Filter bank images FR1, FR2 of one CanFilter16 (low half word first, RM0090 §32.7.4).
struct CanFilterImage {
  std::uint32_t fr1 = 0, fr2 = 0;
};
constexpr CanFilterImage can_filter_image(const CanFilter16& f) {
  const auto& v = f.values;
  if (f.list_mode) {
    return {(can_filter16_id(v[1]) << 16) | can_filter16_id(v[0]), (can_filter16_id(v[3]) << 16) | can_filter16_id(v[2])};
  }
  return {(can_filter16_mask(v[1]) << 16) | can_filter16_id(v[0]), (can_filter16_mask(v[3]) << 16) | can_filter16_id(v[2])};
}

// Programs and activates the banks, all assigned to FIFO 0 (FINIT held meanwhile).
DriverError can_configure_filters(CanRegs& can, const CanFilter16* filters, std::size_t count);

struct CanFrame {
  std::uint16_t id = 0;  // 11-bit standard identifier
  std::uint8_t dlc = 0;  // 0..8
  bool rtr = false;
  std::array<std::uint8_t, 8> data{};
  std::uint8_t filter_index = 0;  // FMI of a received frame
  bool fifo_overrun = false;      // a frame was lost before this one was read
};

struct CanTxResult {
  DriverError error = DriverError::kOk;
  std::uint8_t mailbox = 0;
};
// Writes the frame into the first empty mailbox and requests transmission; never waits.
CanTxResult can_transmit(CanRegs& can, const CanFrame& f);
// Reads and releases the oldest frame of FIFO 0; never waits.
DriverError can_receive_fifo0(CanRegs& can, CanFrame& out);
inline void can_enable_rx_interrupt(CanRegs& can) { set_bits(can.IER, can::kIerFmpie0); }
// Frames waiting in FIFO 0 (FMP0: 0..3).
inline std::uint32_t can_fifo0_pending(const CanRegs& can) { return (can.RF0R >> can::kFmpPos) & 3u; }
// Empty transmit mailboxes (TME0..2): how many frames can_transmit takes now without refusing.
inline std::uint32_t can_free_tx_mailboxes(const CanRegs& can) {
  const std::uint32_t tsr = can.TSR;
  return ((tsr & can::tme(0)) != 0u ? 1u : 0u) + ((tsr & can::tme(1)) != 0u ? 1u : 0u) +
         ((tsr & can::tme(2)) != 0u ? 1u : 0u);
}

// The error state of the node (CAN_ESR): error counters and the ISO 11898-1 states. With ABOM
// (can_init sets it) the controller leaves bus-off by itself after 128 × 11 recessive bits; while
// error passive it keeps retransmitting (NART = 0), so the mailboxes stay occupied.
enum class CanBusState : std::uint8_t { kActive = 0, kWarning = 1, kPassive = 2, kBusOff = 3 };
struct CanErrorStatus {
  CanBusState state = CanBusState::kActive;
  std::uint8_t tec = 0;  // transmit error counter
  std::uint8_t rec = 0;  // receive error counter
  std::uint8_t lec = 0;  // last error code (0 none, 1 stuff, 2 form, 3 ack, 4 bit recessive, 5 bit dominant, 6 CRC, 7 set by software)
};
constexpr CanErrorStatus can_error_status_from(std::uint32_t esr) {
  CanErrorStatus s{};
  s.state = (esr & can::kEsrBoff) != 0u   ? CanBusState::kBusOff
            : (esr & can::kEsrEpvf) != 0u ? CanBusState::kPassive
            : (esr & can::kEsrEwgf) != 0u ? CanBusState::kWarning
                                          : CanBusState::kActive;
  s.tec = static_cast<std::uint8_t>((esr >> can::kEsrTecPos) & 0xFFu);
  s.rec = static_cast<std::uint8_t>((esr >> can::kEsrRecPos) & 0xFFu);
  s.lec = static_cast<std::uint8_t>((esr >> can::kEsrLecPos) & 7u);
  return s;
}
inline CanErrorStatus can_error_status(const CanRegs& can) { return can_error_status_from(can.ESR); }
constexpr const char* to_string(CanBusState s) {
  switch (s) {
    case CanBusState::kActive: return "error active";
    case CanBusState::kWarning: return "error warning";
    case CanBusState::kPassive: return "error passive";
    case CanBusState::kBusOff: return "bus-off";
  }
  return "unknown";
}

}  // namespace comanip::drivers::stm32f4
