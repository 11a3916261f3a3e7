#include "drivers/stm32f4/bxcan.hpp"

namespace comanip::drivers::stm32f4 {

DriverError can_init(CanRegs& can, const CanConfig& c) {
  const CanBitTiming t = can_bit_timing(c.pclk_Hz, c.bitrate, c.sample_point_permille);
  if (!t.ok) return DriverError::kCanBitTimingInexact;  // refused before any register is touched

  modify(can.MCR, can::kMcrSleep, can::kMcrInrq);
  if (!wait_until([&] { return (can.MSR & (can::kMsrInak | can::kMsrSlak)) == can::kMsrInak; }, kCanInitPolls)) {
    return DriverError::kCanEnterInitTimeout;
  }
  // Automatic bus-off recovery, TX in request order, frozen while the core is halted by a debugger.
  can.MCR = can::kMcrInrq | can::kMcrAbom | can::kMcrTxfp | can::kMcrDbf;
  can.BTR = can_btr_value(t) | (c.loopback ? can::kBtrLbkm : 0u) | (c.silent ? can::kBtrSilm : 0u);
  return DriverError::kOk;
}

DriverError can_start(CanRegs& can) {
  clear_bits(can.MCR, can::kMcrInrq);
  if (!wait_until([&] { return (can.MSR & can::kMsrInak) == 0u; }, kCanInitPolls)) {
    return DriverError::kCanLeaveInitTimeout;
  }
  return DriverError::kOk;
}

DriverError can_configure_filters(CanRegs& can, const CanFilter16* filters, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    if (filters[i].bank > 13u) return DriverError::kInvalidConfig;
    for (std::uint16_t v : filters[i].values) {
      if (v > 0x7FFu) return DriverError::kInvalidConfig;
    }
  }
  set_bits(can.FMR, can::kFmrFinit);
  for (std::size_t i = 0; i < count; ++i) {
    const CanFilter16& f = filters[i];
    const std::uint32_t b = bit(f.bank);
    clear_bits(can.FA1R, b);  // a bank is written only while inactive
    clear_bits(can.FS1R, b);  // dual 16-bit scale
    if (f.list_mode) set_bits(can.FM1R, b); else clear_bits(can.FM1R, b);
    clear_bits(can.FFA1R, b);  // FIFO 0
    const CanFilterImage img = can_filter_image(f);
    can.FB[f.bank].FR1 = img.fr1;
    can.FB[f.bank].FR2 = img.fr2;
    set_bits(can.FA1R, b);
  }
  clear_bits(can.FMR, can::kFmrFinit);
  return DriverError::kOk;
}

CanTxResult can_transmit(CanRegs& can, const CanFrame& f) {
  if (f.id > 0x7FFu || f.dlc > 8u) return {DriverError::kCanBadFrame, 0};
  const std::uint32_t tsr = can.TSR;
  for (std::uint8_t m = 0; m < 3u; ++m) {
    if ((tsr & can::tme(m)) == 0u) continue;
    CanTxMailbox& mb = can.TX[m];
    mb.TDTR = f.dlc;
    mb.TDLR = static_cast<std::uint32_t>(f.data[0]) | (static_cast<std::uint32_t>(f.data[1]) << 8) |
              (static_cast<std::uint32_t>(f.data[2]) << 16) | (static_cast<std::uint32_t>(f.data[3]) << 24);
    mb.TDHR = static_cast<std::uint32_t>(f.data[4]) | (static_cast<std::uint32_t>(f.data[5]) << 8) |
              (static_cast<std::uint32_t>(f.data[6]) << 16) | (static_cast<std::uint32_t>(f.data[7]) << 24);
    // The identifier last: TXRQ in the same write hands the mailbox to the hardware.
    mb.TIR = field(f.id, can::kStidPos, can::kStidWidth) | (f.rtr ? can::kIdRtr : 0u) | can::kIdTxrq;
    return {DriverError::kOk, m};
  }
  return {DriverError::kCanTxMailboxesFull, 0};
}

DriverError can_receive_fifo0(CanRegs& can, CanFrame& out) {
  const std::uint32_t rf = can.RF0R;
  if ((rf & field_mask(can::kFmpPos, can::kFmpWidth)) == 0u) return DriverError::kCanRxFifoEmpty;
  const CanRxFifo& mb = can.RX[0];
  const std::uint32_t rir = mb.RIR;
  const std::uint32_t rdtr = mb.RDTR;
  const std::uint32_t lo = mb.RDLR;
  const std::uint32_t hi = mb.RDHR;
  // Release the mailbox (RFOM0) and clear an overrun (FOVR0) and a full FIFO (FULL0) in one write:
  // both are rc_w1 and only software clears them (RM0090 §32.9.3, CAN_RF0R), so FULL0 would
  // otherwise stay set after the FIFO drained. Clearing it with three frames pending is harmless:
  // the release leaves two.
  const bool overrun = (rf & can::kRfFovr) != 0u;
  can.RF0R = can::kRfRfom | (overrun ? can::kRfFovr : 0u) | (rf & can::kRfFull);
  if ((rir & can::kIdIde) != 0u) return DriverError::kCanBadFrame;  // extended: the filters let none in
  out.id = static_cast<std::uint16_t>((rir >> can::kStidPos) & 0x7FFu);
  out.rtr = (rir & can::kIdRtr) != 0u;
  const std::uint32_t dlc = rdtr & 0xFu;
  out.dlc = static_cast<std::uint8_t>(dlc > 8u ? 8u : dlc);  // DLC 9..15 on the wire mean 8 bytes
  out.filter_index = static_cast<std::uint8_t>((rdtr >> 8) & 0xFFu);
  for (unsigned k = 0; k < 4u; ++k) {
    out.data[k] = static_cast<std::uint8_t>((lo >> (8u * k)) & 0xFFu);
    out.data[4u + k] = static_cast<std::uint8_t>((hi >> (8u * k)) & 0xFFu);
  }
  out.fifo_overrun = overrun;
  return DriverError::kOk;
}

}  // namespace comanip::drivers::stm32f4
