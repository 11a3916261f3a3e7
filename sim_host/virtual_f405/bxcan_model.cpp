#include "sim_host/virtual_f405/bxcan_model.hpp"

#include <string>

namespace comanip::sim::vf405 {
namespace {

// Reset values (RM0090 §32.9; see the header for which were checked).
constexpr std::uint32_t kMcrResetValue = 0x00010002u;  // DBF, SLEEP
constexpr std::uint32_t kBtrResetValue = 0x01230000u;  // SJW 1, TS2 2, TS1 3, BRP 0
constexpr std::uint32_t kFmrResetValue = 0x2A1C0E01u;  // CAN2SB 14, FINIT
constexpr std::uint32_t kFmrCan2sbMask = 0x3Fu << 8;
// Writable bits.
constexpr std::uint32_t kMcrWritable = 0x000180FFu;  // INRQ .. TTCM, RESET, DBF
constexpr std::uint32_t kIerWritable = 0x00038F7Fu;
constexpr std::uint32_t kBtrWritable = 0xC37F03FFu;  // SILM, LBKM, SJW 25:24, TS2 22:20, TS1 19:16, BRP 9:0
constexpr unsigned kRecessiveBitsToJoin = 11;         // §32.4.1, §32.4.3
constexpr unsigned kRecoveryBits = 128u * 11u;        // §32.7.6: 128 occurrences of 11 recessive bits

// A frame's arbitration field as the 32-bit filter image / TIR layout: STID 31:21, EXID 20:3, IDE 2, RTR 1.
std::uint32_t image32(const CanBusFrame& f) noexcept {
  const std::uint32_t id = f.extended ? ((f.id & 0x1FFFFFFFu) << 3) | BxCanModel::kIdIde : (f.id & 0x7FFu) << 21;
  return id | (f.rtr ? BxCanModel::kIdRtr : 0u);
}
// The 16-bit image: STID 15:5, RTR 4, IDE 3, EXID[17:15] 2:0.
std::uint32_t image16(const CanBusFrame& f) noexcept {
  const std::uint32_t stid = f.extended ? (f.id >> 18) & 0x7FFu : f.id & 0x7FFu;
  const std::uint32_t exid_hi = f.extended ? (f.id >> 15) & 7u : 0u;
  return (stid << 5) | (f.rtr ? 1u << 4 : 0u) | (f.extended ? 1u << 3 : 0u) | exid_hi;
}

}  // namespace

BxCanModel::BxCanModel(const VirtualClock& clock, Violations& violations, CoreModel& core, RccModel& rcc)
    : clock_(clock), violations_(violations), core_(core), rcc_(rcc) {
  reset();
}

void BxCanModel::reset() {
  mcr_ = kMcrResetValue;
  ier_ = 0;
  btr_ = kBtrResetValue;
  rf1r_ = 0;
  mode_ = target_ = Mode::kSleep;
  erri_ = wkui_ = slaki_ = false;
  transition_at_ = kNever;
  wants_recessive_ = false;
  tx_ = {};
  next_order_ = 0;
  on_bus_ = -1;
  attempt_end_ = kNever;
  bus_free_at_ = clock_.now();
  fifo_ = {};
  fifo_count_ = 0;
  full0_ = fovr0_ = false;
  tec_ = rec_ = 0;
  lec_ = 0;
  recovery_at_ = kNever;
  recovery_armed_ = false;
  fmr_ = kFmrResetValue;
  fm1r_ = fs1r_ = ffa1r_ = fa1r_ = 0;
  // The filter registers' reset value is undefined (§32.9.4): whatever they hold, a bank is
  // inactive at reset.
  next_event_ = kNever;
  line_high_ = {};
  // The bridge's log, the bus fault and the injected init failure belong to the outside world:
  // a reset of the chip keeps them.
}

Picoseconds BxCanModel::bit_time_ps() noexcept {
  const std::uint32_t brp = (btr_ & 0x3FFu) + 1u;
  const std::uint32_t ts1 = ((btr_ >> 16) & 0xFu) + 1u;
  const std::uint32_t ts2 = ((btr_ >> 20) & 0x7u) + 1u;
  return cycles_to_ps(static_cast<std::uint64_t>(brp) * (1u + ts1 + ts2), rcc_.pclk1_Hz());
}

unsigned BxCanModel::frame_bits(bool extended, bool rtr, unsigned dlc) noexcept {
  // SOF, arbitration, control, data, CRC 15 + delimiter, ACK slot + delimiter, EOF 7, intermission 3.
  const unsigned bytes = rtr ? 0u : (dlc > 8u ? 8u : dlc);
  return (extended ? 67u : 47u) + 8u * bytes;
}

// ---- registers -------------------------------------------------------------------------------

std::uint32_t BxCanModel::msr() const noexcept {
  std::uint32_t v = 0;
  if (mode_ == Mode::kInit) v |= kMsrInak;
  if (mode_ == Mode::kSleep) v |= kMsrSlak;
  if (erri_) v |= kMsrErri;
  if (wkui_) v |= kMsrWkui;
  if (slaki_) v |= kMsrSlaki;
  if (on_bus_ >= 0) v |= kMsrTxm;
  if (fault_ != CanBusFault::kStuckDominant) v |= kMsrSamp | kMsrRx;  // RX idles recessive
  return v;
}

std::uint32_t BxCanModel::tsr() const noexcept {
  std::uint32_t v = 0;
  int code = -1;
  for (unsigned m = 0; m < 3u; ++m) {
    const Mailbox& b = tx_[m];
    const unsigned at = 8u * m;
    if (b.rqcp) v |= 1u << at;
    if (b.txok) v |= 1u << (at + 1u);
    if (b.alst) v |= 1u << (at + 2u);
    if (b.terr) v |= 1u << (at + 3u);
    if (!b.pending) {
      v |= 1u << (26u + m);  // TME
      if (code < 0) code = static_cast<int>(m);
    }
  }
  if (code > 0) v |= static_cast<std::uint32_t>(code) << 24;
  return v;
}

std::uint32_t BxCanModel::rf0r() const noexcept {
  return fifo_count_ | (full0_ ? kRfFull : 0u) | (fovr0_ ? kRfFovr : 0u);
}

std::uint32_t BxCanModel::esr() const noexcept {
  std::uint32_t v = 0;
  if (tec_ >= 96u || rec_ >= 96u) v |= kEsrEwgf;
  if (tec_ > 127u || rec_ > 127u) v |= kEsrEpvf;
  if (tec_ > 255u) v |= kEsrBoff;
  return v | (static_cast<std::uint32_t>(lec_ & 7u) << 4) | ((tec_ & 0xFFu) << 16) | ((rec_ & 0xFFu) << 24);
}

std::uint32_t BxCanModel::read(std::uint32_t offset) {
  update();
  switch (offset) {
    case kMcr: return mcr_;
    case kMsr: return msr();
    case kTsr: return tsr();
    case kRf0r: return rf0r();
    case kRf1r: return rf1r_;
    case kIer: return ier_;
    case kEsr: return esr();
    case kBtr: return btr_;
    case kFmr: return fmr_;
    case kFm1r: return fm1r_;
    case kFs1r: return fs1r_;
    case kFfa1r: return ffa1r_;
    case kFa1r: return fa1r_;
    default: break;
  }
  if (offset >= kTx0 && offset < kRx0) {
    const Mailbox& b = tx_[(offset - kTx0) / 16u];
    switch ((offset - kTx0) % 16u) {
      case 0: return b.tir;
      case 4: return b.tdtr;
      case 8: return b.tdlr;
      default: return b.tdhr;
    }
  }
  if (offset >= kRx0 && offset < kRx1) {
    if (fifo_count_ == 0u) return 0u;  // no message: the output mailbox's content is undefined
    const RxSlot& s = fifo_[0];
    switch ((offset - kRx0) % 16u) {
      case 0: return s.rir;
      case 4: return s.rdtr;
      case 8: return s.rdlr;
      default: return s.rdhr;
    }
  }
  if (offset >= kFb0 && offset < kFb0 + 8u * kBanks) return fr_[(offset - kFb0) / 8u][((offset - kFb0) % 8u) / 4u];
  return 0u;  // FIFO 1's mailbox and the reserved words
}

void BxCanModel::write(std::uint32_t offset, std::uint32_t value) {
  update();
  switch (offset) {
    case kMcr: write_mcr(value); break;
    case kMsr:  // ERRI, WKUI, SLAKI: rc_w1
      if ((value & kMsrErri) != 0u) erri_ = false;
      if ((value & kMsrWkui) != 0u) wkui_ = false;
      if ((value & kMsrSlaki) != 0u) slaki_ = false;
      break;
    case kTsr: write_tsr(value); break;
    case kRf0r:
      if ((value & kRfFull) != 0u) full0_ = false;
      if ((value & kRfFovr) != 0u) fovr0_ = false;
      if ((value & kRfRfom) != 0u && fifo_count_ > 0u) {
        fifo_[0] = fifo_[1];
        fifo_[1] = fifo_[2];
        fifo_[2] = {};
        --fifo_count_;
      }
      break;
    case kRf1r: break;  // FIFO 1 not modelled
    case kIer: ier_ = value & kIerWritable; break;
    case kEsr: lec_ = static_cast<std::uint8_t>((value >> 4) & 7u); break;  // LEC rw; the rest read-only
    case kBtr:
      if (mode_ != Mode::kInit) {
        violations_.add("CAN1: BTR written outside initialisation mode (ignored; RM0090 §32.9.2)");
      } else {
        btr_ = value & kBtrWritable;
      }
      break;
    case kFmr:
    case kFm1r:
    case kFs1r:
    case kFfa1r:
    case kFa1r: write_filter_config(offset, value); break;
    default:
      if (offset >= kTx0 && offset < kRx0) {
        write_mailbox((offset - kTx0) / 16u, ((offset - kTx0) % 16u) / 4u, value);
      } else if (offset >= kFb0 && offset < kFb0 + 8u * kBanks) {
        const unsigned bank = (offset - kFb0) / 8u;
        if ((fmr_ & kFmrFinit) == 0u && ((fa1r_ >> bank) & 1u) != 0u) {
          violations_.add("CAN1: filter bank " + std::to_string(bank) +
                          " written while active and FINIT = 0 (ignored; RM0090 §32.9.4)");
        } else {
          fr_[bank][((offset - kFb0) % 8u) / 4u] = value;
        }
      }
      break;
  }
  schedule();
  lines();
}

void BxCanModel::write_mcr(std::uint32_t value) {
  const Picoseconds now = clock_.now();
  if ((value & kMcrReset) != 0u) {  // software master reset: reset values, sleep (§32.9.2)
    const CanBusFault fault = fault_;
    const bool ignore = ignore_inrq_;
    reset();
    fault_ = fault;
    ignore_inrq_ = ignore;
    return;
  }
  const std::uint32_t before = mcr_;
  mcr_ = value & kMcrWritable & ~kMcrReset;
  const bool inrq = (mcr_ & kMcrInrq) != 0u, sleep = (mcr_ & kMcrSleep) != 0u;
  if ((before & (kMcrInrq | kMcrSleep)) == (mcr_ & (kMcrInrq | kMcrSleep))) return;
  if (inrq && !sleep) {
    if (ignore_inrq_) return;  // injected: INAK never follows
    target_ = Mode::kInit;
    wants_recessive_ = false;
    // A frame on the bus ends first (§32.4.1: the cell waits for the current activity to end);
    // already in initialisation, a pending change back to normal is cancelled.
    transition_at_ = mode_ == Mode::kInit ? kNever : on_bus_ >= 0 ? attempt_end_ : now;
    if (bus_off()) recovery_armed_ = true;
  } else if (sleep) {
    if (!inrq) {
      target_ = Mode::kSleep;
      wants_recessive_ = false;
      transition_at_ = mode_ == Mode::kSleep ? kNever : on_bus_ >= 0 ? attempt_end_ : now;
    }
  } else {  // both clear: normal mode after 11 recessive bits
    if (mode_ != Mode::kNormal) {
      target_ = Mode::kNormal;
      wants_recessive_ = true;
      transition_at_ = fault_ == CanBusFault::kStuckDominant ? kNever : now + kRecessiveBitsToJoin * bit_time_ps();
      // Without ABOM the bus-off recovery starts when software leaves initialisation (§32.7.6).
      if (bus_off() && (mcr_ & kMcrAbom) == 0u && recovery_armed_ && fault_ != CanBusFault::kStuckDominant) {
        recovery_at_ = now + kRecoveryBits * bit_time_ps();
      }
    }
  }
}

void BxCanModel::write_tsr(std::uint32_t value) {
  for (unsigned m = 0; m < 3u; ++m) {
    Mailbox& b = tx_[m];
    const unsigned at = 8u * m;
    if ((value & (1u << at)) != 0u) b.rqcp = b.txok = b.alst = b.terr = false;  // RQCP clears the others (§32.9.2)
    if ((value & (1u << (at + 7u))) != 0u && b.pending && on_bus_ != static_cast<int>(m)) {  // ABRQ
      b.pending = false;
      b.rqcp = true;
      b.txok = false;
    }
  }
}

void BxCanModel::write_mailbox(unsigned m, unsigned word, std::uint32_t value) {
  Mailbox& b = tx_[m];
  if (b.pending) {
    violations_.add("CAN1: TX mailbox " + std::to_string(m) + " written while not empty (write-protected; RM0090 §32.9.3)");
    return;
  }
  switch (word) {
    case 0:
      b.tir = value & ~kTirTxrq;
      if ((value & kTirTxrq) != 0u) {
        b.pending = true;
        b.requested_at = clock_.now();
        b.order = next_order_++;
        b.rqcp = b.txok = b.alst = b.terr = false;
      }
      break;
    case 1: b.tdtr = value & 0xFFFF010Fu; break;  // TIME, TGT, DLC
    case 2: b.tdlr = value; break;
    default: b.tdhr = value; break;
  }
}

void BxCanModel::write_filter_config(std::uint32_t offset, std::uint32_t value) {
  if (offset == kFmr) {
    // CAN2SB only with FINIT set; FINIT itself always.
    const std::uint32_t can2sb = (fmr_ & kFmrFinit) != 0u ? value & kFmrCan2sbMask : fmr_ & kFmrCan2sbMask;
    if ((fmr_ & kFmrFinit) == 0u && (value & kFmrCan2sbMask) != (fmr_ & kFmrCan2sbMask)) {
      violations_.add("CAN1: FMR.CAN2SB written with FINIT = 0 (ignored; RM0090 §32.9.4)");
    }
    fmr_ = (kFmrResetValue & ~(kFmrCan2sbMask | kFmrFinit)) | can2sb | (value & kFmrFinit);
    return;
  }
  if (offset == kFa1r) {  // FA1R may change at any time
    fa1r_ = value & 0x0FFFFFFFu;
    return;
  }
  if ((fmr_ & kFmrFinit) == 0u) {
    violations_.add("CAN1: filter configuration register 0x" + std::to_string(offset) +
                    " written with FINIT = 0 (ignored; RM0090 §32.9.4)");
    return;
  }
  const std::uint32_t v = value & 0x0FFFFFFFu;
  if (offset == kFm1r) fm1r_ = v;
  else if (offset == kFs1r) fs1r_ = v;
  else ffa1r_ = v;
}

// ---- the bus -----------------------------------------------------------------------------------

bool BxCanModel::accept(const CanBusFrame& f, unsigned& fmi) const noexcept {
  if ((fmr_ & kFmrFinit) != 0u) return false;
  const unsigned can1_banks = (fmr_ & kFmrCan2sbMask) >> 8;
  // The best match by §32.7.4's priority: rank 0 32-bit list, 1 32-bit mask, 2 16-bit list,
  // 3 16-bit mask; then the lower filter number.
  int best_rank = 4;
  unsigned best_fmi = 0;
  unsigned number = 0;  // FMI of the bank's first filter, counting FIFO 0's banks only
  const std::uint32_t i32 = image32(f);
  const std::uint32_t i16 = image16(f);
  for (unsigned bank = 0; bank < can1_banks && bank < kBanks; ++bank) {
    if (((ffa1r_ >> bank) & 1u) != 0u) continue;  // FIFO 1's
    const bool list = ((fm1r_ >> bank) & 1u) != 0u, wide = ((fs1r_ >> bank) & 1u) != 0u;
    const unsigned filters = wide ? (list ? 2u : 1u) : (list ? 4u : 2u);
    if (((fa1r_ >> bank) & 1u) != 0u) {
      const std::uint32_t r1 = fr_[bank][0], r2 = fr_[bank][1];
      const int rank = (wide ? 0 : 2) + (list ? 0 : 1);
      for (unsigned k = 0; k < filters; ++k) {
        bool hit = false;
        if (wide && list) {
          hit = ((k == 0u ? r1 : r2) & ~1u) == (i32 & ~1u);
        } else if (wide) {
          hit = ((i32 ^ r1) & r2 & ~1u) == 0u;
        } else {
          const std::uint32_t reg = k < 2u ? r1 : r2;
          if (list) {
            hit = ((reg >> (16u * (k % 2u))) & 0xFFFFu) == i16;
          } else {
            const std::uint32_t r = k == 0u ? r1 : r2;
            hit = ((i16 ^ (r & 0xFFFFu)) & (r >> 16)) == 0u;
          }
        }
        if (hit && rank < best_rank) {
          best_rank = rank;
          best_fmi = number + k;
        }
      }
    }
    number += filters;
  }
  if (best_rank == 4) return false;
  fmi = best_fmi;
  return true;
}

void BxCanModel::store(const CanBusFrame& f, unsigned fmi) {
  RxSlot s{};
  s.rir = image32(f);
  s.rdtr = (f.dlc & 0xFu) | ((fmi & 0xFFu) << 8);
  for (unsigned k = 0; k < 4u; ++k) {
    s.rdlr |= static_cast<std::uint32_t>(f.data[k]) << (8u * k);
    s.rdhr |= static_cast<std::uint32_t>(f.data[4u + k]) << (8u * k);
  }
  if (fifo_count_ == 3u) {
    fovr0_ = true;
    ++overruns_;
    if ((mcr_ & kMcrRflm) == 0u) fifo_[2] = s;  // the newest is overwritten (§32.7.5)
    return;
  }
  fifo_[fifo_count_++] = s;
  if (fifo_count_ == 3u) full0_ = true;
}

bool BxCanModel::inject(const CanBusFrame& frame) {
  update();
  bool stored = false;
  if (on_bus() && fault_ != CanBusFault::kStuckDominant && fault_ != CanBusFault::kShortedRecessive) {
    unsigned fmi = 0;
    if (accept(frame, fmi)) {
      const unsigned before = overruns_;
      store(frame, fmi);
      stored = overruns_ == before;
    } else {
      ++rejected_;
    }
    if (rec_ > 127u) rec_ = 120u; else if (rec_ > 0u) --rec_;  // received without error (§32.7.6)
  }
  schedule();
  lines();
  return stored;
}

std::vector<CanBusFrame> BxCanModel::take_transmitted() {
  update();
  std::vector<CanBusFrame> out;
  out.swap(transmitted_);
  return out;
}

void BxCanModel::start_next(Picoseconds t) noexcept {
  if (on_bus_ >= 0 || !on_bus() || fault_ == CanBusFault::kStuckDominant) return;
  if (target_ != mode_ && transition_at_ != kNever) return;  // leaving normal mode: nothing new starts
  int pick = -1;
  for (unsigned m = 0; m < 3u; ++m) {
    const Mailbox& b = tx_[m];
    if (!b.pending) continue;
    if (pick < 0) { pick = static_cast<int>(m); continue; }
    const Mailbox& p = tx_[static_cast<unsigned>(pick)];
    // TXFP: request order; else the identifier's priority (lower arbitration field first; a
    // lower mailbox number at equal identifiers, §32.7.1).
    const bool better = (mcr_ & kMcrTxfp) != 0u ? b.order < p.order : (b.tir >> 1) < (p.tir >> 1);
    if (better) pick = static_cast<int>(m);
  }
  if (pick < 0) return;
  const Mailbox& b = tx_[static_cast<unsigned>(pick)];
  Picoseconds start = t > bus_free_at_ ? t : bus_free_at_;
  if (b.requested_at > start) start = b.requested_at;
  const bool ext = (b.tir & kIdIde) != 0u, rtr = (b.tir & kIdRtr) != 0u;
  on_bus_ = pick;
  attempt_end_ = start + frame_bits(ext, rtr, b.tdtr & 0xFu) * bit_time_ps();
  ++attempts_;
}

void BxCanModel::set_tec(unsigned tec, Picoseconds t) noexcept {
  const std::uint32_t before = esr();
  const bool was_off = bus_off();
  tec_ = tec;
  if (!was_off && bus_off()) {
    ++bus_off_entries_;
    recovery_armed_ = false;
    // With ABOM the recovery sequence starts at once (§32.7.6); a bus stuck dominant gives no
    // recessive bit to count.
    recovery_at_ = (mcr_ & kMcrAbom) != 0u && fault_ != CanBusFault::kStuckDominant ? t + kRecoveryBits * bit_time_ps()
                                                                                     : kNever;
  }
  error_flags_changed(before);
}

void BxCanModel::error_flags_changed(std::uint32_t before) noexcept {
  const std::uint32_t now = esr();
  const std::uint32_t rose = now & ~before;
  if (((rose & kEsrEwgf) != 0u && (ier_ & kIerEwgie) != 0u) || ((rose & kEsrEpvf) != 0u && (ier_ & kIerEpvie) != 0u) ||
      ((rose & kEsrBoff) != 0u && (ier_ & kIerBofie) != 0u)) {
    erri_ = true;
  }
}

void BxCanModel::finish_attempt(Picoseconds t) {
  Mailbox& b = tx_[static_cast<unsigned>(on_bus_)];
  on_bus_ = -1;
  attempt_end_ = kNever;
  bus_free_at_ = t;
  const bool loopback = (btr_ & kBtrLbkm) != 0u, silent = (btr_ & kBtrSilm) != 0u;
  CanBusFrame f{};
  f.extended = (b.tir & kIdIde) != 0u;
  f.id = f.extended ? (b.tir >> 3) & 0x1FFFFFFFu : (b.tir >> 21) & 0x7FFu;
  f.rtr = (b.tir & kIdRtr) != 0u;
  f.dlc = static_cast<std::uint8_t>(b.tdtr & 0xFu);
  for (unsigned k = 0; k < 4u; ++k) {
    f.data[k] = static_cast<std::uint8_t>((b.tdlr >> (8u * k)) & 0xFFu);
    f.data[4u + k] = static_cast<std::uint8_t>((b.tdhr >> (8u * k)) & 0xFFu);
  }
  f.end_ps = t;
  // In loopback the cell acknowledges its own frame (§32.5.2); else another node must.
  std::uint8_t error = kLecNone;
  if (!loopback) {
    if (fault_ == CanBusFault::kShortedRecessive) error = kLecBitDominant;
    else if (fault_ == CanBusFault::kNoAcknowledge) error = kLecAck;
  }
  if (error == kLecNone) {
    b.pending = false;
    b.rqcp = b.txok = true;
    lec_ = kLecNone;
    if (tec_ > 0u) set_tec(tec_ - 1u, t);
    if (!silent) {
      transmitted_.push_back(f);
      if (listener_ != nullptr) listener_(listener_context_, f);
    }
    if (loopback) {
      unsigned fmi = 0;
      if (accept(f, fmi)) store(f, fmi); else ++rejected_;
    }
    return;
  }
  lec_ = error;
  if ((ier_ & kIerLecie) != 0u) erri_ = true;
  b.terr = true;
  // ISO 11898-1 fault confinement: +8 for a transmitter's error, except an ACK error of an
  // error-passive transmitter (the lone node stays error passive, never bus-off).
  if (!(error == kLecAck && tec_ > 127u)) set_tec(tec_ + 8u, t);
  if ((mcr_ & kMcrNart) != 0u) {  // one attempt only
    b.pending = false;
    b.rqcp = true;
  }
}

void BxCanModel::set_bus_fault(CanBusFault fault) noexcept {
  update();
  fault_ = fault;
  const Picoseconds now = clock_.now();
  if (fault == CanBusFault::kStuckDominant) {
    if (wants_recessive_) transition_at_ = kNever;
    if (bus_off()) recovery_at_ = kNever;
  } else {
    // Recessive bits from now: what was waiting for them counts from here.
    if (wants_recessive_ && transition_at_ == kNever && target_ != mode_) {
      transition_at_ = now + kRecessiveBitsToJoin * bit_time_ps();
    }
    if (bus_off() && recovery_at_ == kNever && ((mcr_ & kMcrAbom) != 0u || recovery_armed_)) {
      recovery_at_ = now + kRecoveryBits * bit_time_ps();
    }
  }
  schedule();
  lines();
}

void BxCanModel::inject_bus_off() noexcept {
  update();
  if (!bus_off()) set_tec(256u, clock_.now());
  if (on_bus_ >= 0) {  // the frame on the bus is abandoned; its mailbox stays pending
    bus_free_at_ = clock_.now();
    on_bus_ = -1;
    attempt_end_ = kNever;
  }
  schedule();
  lines();
}

void BxCanModel::set_error_counters(unsigned tec, unsigned rec) noexcept {
  update();
  const std::uint32_t before = esr();
  rec_ = rec;
  set_tec(tec, clock_.now());
  error_flags_changed(before);
  schedule();
  lines();
}

// ---- time --------------------------------------------------------------------------------------

void BxCanModel::schedule() noexcept {
  if (on_bus_ < 0) start_next(clock_.now());
  Picoseconds next = kNever;
  if (transition_at_ < next) next = transition_at_;
  if (recovery_at_ < next && bus_off()) next = recovery_at_;
  if (on_bus_ >= 0 && attempt_end_ < next) next = attempt_end_;
  next_event_ = next;
}

void BxCanModel::update() noexcept {
  const Picoseconds now = clock_.now();
  if (now < next_event_) return;
  // Events in time order, each at its own instant; a stalled mailbox on a bus nobody
  // acknowledges makes one event a frame (about 9,000 a second at 1 Mbit/s).
  for (unsigned guard = 0; guard < 1'000'000u; ++guard) {
    Picoseconds t = kNever;
    int which = -1;
    if (transition_at_ <= now && transition_at_ < t) { t = transition_at_; which = 0; }
    if (bus_off() && recovery_at_ <= now && recovery_at_ < t) { t = recovery_at_; which = 1; }
    if (on_bus_ >= 0 && attempt_end_ <= now && attempt_end_ < t) { t = attempt_end_; which = 2; }
    if (which < 0) break;
    if (which == 0) {
      mode_ = target_;
      transition_at_ = kNever;
      wants_recessive_ = false;
      if (mode_ == Mode::kSleep) {
        slaki_ = true;
      }
    } else if (which == 1) {
      const std::uint32_t before = esr();
      tec_ = rec_ = 0;
      recovery_at_ = kNever;
      recovery_armed_ = false;
      ++recoveries_;
      last_recovery_ps_ = t;
      bus_free_at_ = t;
      error_flags_changed(before);
    } else {
      finish_attempt(t);
    }
    if (on_bus_ < 0) start_next(t);
  }
  schedule();
  lines();
}

void BxCanModel::lines() noexcept {
  const bool any_rqcp = tx_[0].rqcp || tx_[1].rqcp || tx_[2].rqcp;
  const std::array<bool, 4> high{
      (ier_ & kIerTmeie) != 0u && any_rqcp,
      ((ier_ & kIerFmpie0) != 0u && fifo_count_ != 0u) || ((ier_ & kIerFfie0) != 0u && full0_) ||
          ((ier_ & kIerFovie0) != 0u && fovr0_),
      false,
      ((ier_ & kIerErrie) != 0u && erri_) || ((ier_ & kIerSlkie) != 0u && slaki_) || ((ier_ & kIerWkuie) != 0u && wkui_),
  };
  static constexpr unsigned kIrq[4] = {kTxIrq, kRx0Irq, kRx1Irq, kSceIrq};
  for (unsigned k = 0; k < 4u; ++k) {
    if (high[k] && !line_high_[k]) core_.set_pending(kIrq[k]);
    line_high_[k] = high[k];
  }
}

void BxCanModel::reassert_lines() noexcept {
  static constexpr unsigned kIrq[4] = {kTxIrq, kRx0Irq, kRx1Irq, kSceIrq};
  for (unsigned k = 0; k < 4u; ++k) {
    if (line_high_[k]) core_.set_pending(kIrq[k]);
  }
}

}  // namespace comanip::sim::vf405
