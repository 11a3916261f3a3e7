#pragma once
// bxCAN1 (RM0090 §32; registers §32.9, map §32.9.5) at 0x4000 6400 on APB1, with a bridge to the
// outside bus: frames the board transmits come out to the test (take_transmitted, or a listener),
// frames the test injects arrive in FIFO 0 if the node is on the bus and the filters accept them.
//
// Register offsets and bit positions: checked against ST's CMSIS device header (CAN_MCR .. CAN_IER
// bit definitions, through search); CAN_BTR's reset value 0x0123 0000 against the bxCAN chapter's
// text (the RM0390/RM0351 copies of it); the other reset values (MCR 0x0001 0002, MSR 0x0000 0C02,
// TSR 0x1C00 0000, FMR 0x2A1C 0E01) from RM0090 §32.9 as remembered, not re-checked.
//
//   modes (§32.4):   after reset the cell sleeps (SLAK). INRQ with SLEEP clear: initialisation
//                    (INAK = 1, SLAK = 0) at once, or once the frame on the bus has ended. INRQ and
//                    SLEEP clear: normal mode once the cell has seen 11 consecutive recessive bits
//                    (§32.4.1, §32.4.3): 11 bit times at the BTR in force; never while the bus is
//                    stuck dominant. SLEEP alone: sleep (SLAK, SLAKI). MCR.RESET: every register to
//                    its reset value, asleep. BTR is written only in initialisation (§32.9.2).
//   bit time (§32.7.7): t_q = (BRP + 1) / f_PCLK1, bit = (1 + (TS1 + 1) + (TS2 + 1)) t_q.
//   transmit (§32.7.1): TXRQ in TIR takes an empty mailbox (TME = 0; RQCP/TXOK/ALST/TERR of it
//                    cleared); one frame on the bus at a time, chosen by identifier (lowest first,
//                    then the lower mailbox) or with TXFP in request order; it lasts its length in
//                    bits without stuff bits (standard 47 + 8·DLC with the 3-bit intermission,
//                    extended 67 + 8·DLC, a remote frame no data); at its end RQCP, TXOK, TME set
//                    and the frame reaches the bridge. Mailbox registers are write-protected while
//                    the mailbox is not empty. ABRQ aborts a request not yet on the bus. TSR.CODE
//                    is the lowest empty mailbox; LOW is not modelled.
//   receive (§32.7.5): FIFO 0 three deep: FMP0 the count, FULL0 at three (cleared by writing 1),
//                    FOVR0 when a fourth arrives (rc_w1): with RFLM clear it replaces the newest,
//                    with RFLM it is discarded; RFOM0 releases the oldest. The output mailbox is
//                    RIR (STID 31:21, EXID 20:3, IDE 2, RTR 1), RDTR (FMI 15:8, DLC 3:0; TIME 0),
//                    RDLR, RDHR. FIFO 1 is not modelled (its registers read 0).
//   filters (§32.7.4): CAN1's banks are 0 .. CAN2SB − 1 (FMR 13:8); FM1R (1 list), FS1R (1 32-bit),
//                    FFA1R (1 FIFO 1), FA1R (1 active); FMR, FM1R, FS1R, FFA1R written only with
//                    FINIT; a bank's FR1/FR2 only inactive or with FINIT. 32-bit image: STID 31:21,
//                    EXID 20:3, IDE 2, RTR 1; 16-bit: STID 15:5, RTR 4, IDE 3, EXID[17:15] 2:0.
//                    Mask mode: (frame ^ id) & mask == 0; list mode: equality. Priority: 32-bit
//                    before 16-bit, list before mask, then the lower filter number. FMI numbers
//                    the filters of the banks assigned to the FIFO in bank order, active or not
//                    (32-bit mask 1 a bank, 32-bit list and 16-bit mask 2, 16-bit list 4). While
//                    FINIT is set no frame is accepted (assumed: RM0090 does not say so in words).
//   errors (§32.7.6, ISO 11898-1 fault confinement): ESR TEC 23:16 (the low byte of the 9-bit
//                    counter), REC 31:24, LEC 6:4 (software may write it), EWGF at 96, EPVF above
//                    127, BOFF above 255. A frame sent without error: TEC − 1, LEC 0; received:
//                    REC − 1 (to 120 from above 127). In bus-off nothing is sent or received;
//                    with ABOM the cell leaves it by itself after 128 × 11 recessive bits
//                    (1.408 ms at 1 Mbit/s), without ABOM once software has entered and left
//                    initialisation and the same 128 × 11 bits have passed; TEC = REC = 0 then.
//   interrupts (§32.8, RM0090 Table 61): CAN1_TX (IRQ 19) TMEIE and an RQCP; CAN1_RX0 (20)
//                    FMPIE0/FFIE0/FOVIE0 and FMP0 ≠ 0/FULL0/FOVR0; CAN1_SCE (22) ERRIE and ERRI
//                    (set on EWGF/EPVF/BOFF/LEC ≠ 0 with their enables), SLKIE and SLAKI. Level
//                    lines: pended when they rise, and again after a handler while still high.
//
// Fault injection: set_bus_fault (no other node acknowledging: ACK errors, TEC + 8 a try up to
// error passive, where ISO 11898-1 stops counting them; a bus shorted recessive: every frame a
// bit dominant error, TEC + 8, bus-off after 32 tries, ABOM's recovery, and again; a bus stuck
// dominant: nothing starts or arrives, no mode change that needs recessive bits completes),
// inject_bus_off (TEC over 255 now), set_error_counters, ignore_init_request (INAK never follows
// INRQ: the driver's bounded wait to enter initialisation).
//
// Not modelled: bit stuffing's extra bits, arbitration against other nodes' frames (injected
// frames take no bus time), time-triggered mode and the TIME stamps, FIFO 1, wake-up on bus
// activity (AWUM, WKUI), CAN2 (0x4000 6800) and its share of the filter banks beyond CAN2SB, the
// lowest-priority flags TSR.LOW, silent mode's effect on acknowledging others' frames.
#include <array>
#include <cstdint>
#include <vector>

#include "sim_host/virtual_f405/core_model.hpp"
#include "sim_host/virtual_f405/peripheral.hpp"
#include "sim_host/virtual_f405/rcc_model.hpp"

namespace comanip::sim::vf405 {

// A frame on the bus, either way.
struct CanBusFrame {
  std::uint32_t id = 0;  // 11-bit standard or 29-bit extended identifier
  bool extended = false;
  bool rtr = false;
  std::uint8_t dlc = 0;  // 0..15 as on the wire (9..15 carry 8 bytes)
  std::array<std::uint8_t, 8> data{};
  Picoseconds end_ps = 0;  // the instant its end of frame was on the bus (transmitted frames)
};

enum class CanBusFault : std::uint8_t {
  kNone,               // another node (the bridge's host) acknowledges every frame
  kNoAcknowledge,      // the node is alone: ACK errors, TEC up to error passive
  kShortedRecessive,   // every frame sent fails (bit dominant error): bus-off after 32 tries
  kStuckDominant,      // no recessive bit: nothing goes, nothing arrives, no 11-bit idle
};

class BxCanModel final : public Peripheral {
 public:
  static constexpr std::uintptr_t kBase = 0x40006400u;  // RM0090 §2.3 Table 1
  static constexpr unsigned kApb1EnBit = 25;            // RCC_APB1ENR CAN1EN (§7.3.13)
  static constexpr unsigned kTxIrq = 19, kRx0Irq = 20, kRx1Irq = 21, kSceIrq = 22;  // Table 61
  // Offsets (§32.9.5).
  static constexpr std::uint32_t kMcr = 0x000, kMsr = 0x004, kTsr = 0x008, kRf0r = 0x00C, kRf1r = 0x010,
                                 kIer = 0x014, kEsr = 0x018, kBtr = 0x01C, kTx0 = 0x180, kRx0 = 0x1B0,
                                 kRx1 = 0x1C0, kFmr = 0x200, kFm1r = 0x204, kFs1r = 0x20C, kFfa1r = 0x214,
                                 kFa1r = 0x21C, kFb0 = 0x240;
  // Bits (§32.9.2-4; CMSIS CAN_*_Pos).
  static constexpr std::uint32_t kMcrInrq = 1u << 0, kMcrSleep = 1u << 1, kMcrTxfp = 1u << 2, kMcrRflm = 1u << 3,
                                 kMcrNart = 1u << 4, kMcrAwum = 1u << 5, kMcrAbom = 1u << 6, kMcrTtcm = 1u << 7,
                                 kMcrReset = 1u << 15, kMcrDbf = 1u << 16;
  static constexpr std::uint32_t kMsrInak = 1u << 0, kMsrSlak = 1u << 1, kMsrErri = 1u << 2, kMsrWkui = 1u << 3,
                                 kMsrSlaki = 1u << 4, kMsrTxm = 1u << 8, kMsrRxm = 1u << 9, kMsrSamp = 1u << 10,
                                 kMsrRx = 1u << 11;
  static constexpr std::uint32_t kRfFull = 1u << 3, kRfFovr = 1u << 4, kRfRfom = 1u << 5;
  static constexpr std::uint32_t kIerTmeie = 1u << 0, kIerFmpie0 = 1u << 1, kIerFfie0 = 1u << 2,
                                 kIerFovie0 = 1u << 3, kIerEwgie = 1u << 8, kIerEpvie = 1u << 9,
                                 kIerBofie = 1u << 10, kIerLecie = 1u << 11, kIerErrie = 1u << 15,
                                 kIerWkuie = 1u << 16, kIerSlkie = 1u << 17;
  static constexpr std::uint32_t kEsrEwgf = 1u << 0, kEsrEpvf = 1u << 1, kEsrBoff = 1u << 2;
  static constexpr std::uint32_t kTirTxrq = 1u << 0, kIdRtr = 1u << 1, kIdIde = 1u << 2;
  static constexpr std::uint32_t kBtrLbkm = 1u << 30, kBtrSilm = 1u << 31;
  static constexpr std::uint32_t kFmrFinit = 1u << 0;
  // LEC codes (§32.9.2 CAN_ESR).
  static constexpr std::uint8_t kLecNone = 0, kLecAck = 3, kLecBitRecessive = 4, kLecBitDominant = 5;
  static constexpr unsigned kBanks = 28;

  enum class Mode : std::uint8_t { kSleep, kInit, kNormal };

  BxCanModel(const VirtualClock& clock, Violations& violations, CoreModel& core, RccModel& rcc);

  std::uint32_t read(std::uint32_t offset) override;
  void write(std::uint32_t offset, std::uint32_t value) override;
  void reset() override;

  // What is due at the clock's now (mode changes, frames ending, the bus-off recovery); cheap when
  // nothing is (the virtual MCU calls it at every access).
  void update() noexcept;
  // After a handler returned: a level line still high pends its interrupt again.
  void reassert_lines() noexcept;

  // ---- the bridge ----------------------------------------------------------------------------
  // A frame from another node, its end on the bus now. True if it went into FIFO 0 (the node on
  // the bus, a filter of FIFO 0 accepting it; an overrun counts as not stored).
  bool inject(const CanBusFrame& frame);
  // Frames the board transmitted since the last call, in the order they ended.
  std::vector<CanBusFrame> take_transmitted();
  using Listener = void (*)(void* context, const CanBusFrame& frame);
  void set_listener(Listener listener, void* context) noexcept { listener_ = listener; listener_context_ = context; }

  // ---- fault injection -------------------------------------------------------------------------
  void set_bus_fault(CanBusFault fault) noexcept;
  void inject_bus_off() noexcept;
  void set_error_counters(unsigned tec, unsigned rec) noexcept;
  void ignore_init_request(bool on = true) noexcept { ignore_inrq_ = on; }

  // ---- what tests read -------------------------------------------------------------------------
  Mode mode() const noexcept { return mode_; }
  bool bus_off() const noexcept { return tec_ > 255u; }
  unsigned tec() const noexcept { return tec_; }
  unsigned rec() const noexcept { return rec_; }
  // One bit time at the BTR in force and the PCLK1 the RCC model gives now.
  Picoseconds bit_time_ps() noexcept;
  std::uint32_t btr() const noexcept { return btr_; }
  unsigned bus_off_entries() const noexcept { return bus_off_entries_; }
  unsigned bus_off_recoveries() const noexcept { return recoveries_; }
  Picoseconds last_recovery_ps() const noexcept { return last_recovery_ps_; }
  unsigned rejected_by_filters() const noexcept { return rejected_; }
  unsigned fifo0_overruns() const noexcept { return overruns_; }
  unsigned fifo0_level() const noexcept { return fifo_count_; }
  unsigned transmit_attempts() const noexcept { return attempts_; }

 private:
  struct Mailbox {
    std::uint32_t tir = 0, tdtr = 0, tdlr = 0, tdhr = 0;
    bool pending = false;
    Picoseconds requested_at = 0;
    std::uint64_t order = 0;
    bool rqcp = false, txok = false, alst = false, terr = false;
  };
  struct RxSlot {
    std::uint32_t rir = 0, rdtr = 0, rdlr = 0, rdhr = 0;
  };
  static constexpr Picoseconds kNever = ~Picoseconds{0};

  std::uint32_t msr() const noexcept;
  std::uint32_t tsr() const noexcept;
  std::uint32_t rf0r() const noexcept;
  std::uint32_t esr() const noexcept;
  void write_mcr(std::uint32_t value);
  void write_tsr(std::uint32_t value);
  void write_mailbox(unsigned m, unsigned word, std::uint32_t value);
  void write_filter_config(std::uint32_t offset, std::uint32_t value);
  bool on_bus() const noexcept { return mode_ == Mode::kNormal && !bus_off(); }
  bool accept(const CanBusFrame& f, unsigned& fmi) const noexcept;
  void store(const CanBusFrame& f, unsigned fmi);
  void start_next(Picoseconds t) noexcept;
  void finish_attempt(Picoseconds t);
  void set_tec(unsigned tec, Picoseconds t) noexcept;
  void error_flags_changed(std::uint32_t before) noexcept;
  void schedule() noexcept;
  void lines() noexcept;
  static unsigned frame_bits(bool extended, bool rtr, unsigned dlc) noexcept;

  const VirtualClock& clock_;
  Violations& violations_;
  CoreModel& core_;
  RccModel& rcc_;

  std::uint32_t mcr_ = 0, ier_ = 0, btr_ = 0, rf1r_ = 0;
  Mode mode_ = Mode::kSleep;
  bool erri_ = false, wkui_ = false, slaki_ = false;
  Mode target_ = Mode::kSleep;
  Picoseconds transition_at_ = kNever;  // when target_ is reached
  bool wants_recessive_ = false;        // the transition needs 11 recessive bits
  std::array<Mailbox, 3> tx_{};
  std::uint64_t next_order_ = 0;
  int on_bus_ = -1;                     // the mailbox whose frame is on the bus
  Picoseconds attempt_end_ = kNever;
  Picoseconds bus_free_at_ = 0;
  std::array<RxSlot, 3> fifo_{};
  unsigned fifo_count_ = 0;
  bool full0_ = false, fovr0_ = false;
  unsigned tec_ = 0, rec_ = 0;
  std::uint8_t lec_ = 0;
  Picoseconds recovery_at_ = kNever;
  bool recovery_armed_ = false;          // without ABOM: software has requested initialisation
  std::uint32_t fmr_ = 0, fm1r_ = 0, fs1r_ = 0, ffa1r_ = 0, fa1r_ = 0;
  std::array<std::array<std::uint32_t, 2>, kBanks> fr_{};
  CanBusFault fault_ = CanBusFault::kNone;
  bool ignore_inrq_ = false;
  std::vector<CanBusFrame> transmitted_;
  Listener listener_ = nullptr;
  void* listener_context_ = nullptr;
  Picoseconds next_event_ = kNever;
  std::array<bool, 4> line_high_{};  // TX, RX0, RX1, SCE
  unsigned bus_off_entries_ = 0, recoveries_ = 0, rejected_ = 0, overruns_ = 0, attempts_ = 0;
  Picoseconds last_recovery_ps_ = 0;
};

}  // namespace comanip::sim::vf405
