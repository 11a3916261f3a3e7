#pragma once
// What a driver call reports. Every wait on a hardware flag is a loop with an iteration bound
// (`wait_until`): a flag that never comes (a dead crystal, a CAN bus with no recessive level, a
// peripheral QEMU does not model, board/qemu_netduinoplus2/README.md) gives a named error, never a hang.
#include <cstdint>

namespace comanip::drivers::stm32f4 {

enum class DriverError : std::uint8_t {
  kOk = 0,
  kInvalidConfig,          // arguments outside what the hardware can do (checked before any write)
  kHseTimeout,             // HSERDY never set: crystal missing or not oscillating
  kPllTimeout,             // PLLRDY never set
  kVoltageScaleTimeout,    // PWR_CSR.VOSRDY never set
  kFlashLatencyNotSet,     // FLASH_ACR read back without the wait states written
  kClockSwitchTimeout,     // RCC_CFGR.SWS never showed the PLL
  kDmaStreamBusy,          // a DMA stream did not read EN = 0 after being disabled
  kCanEnterInitTimeout,    // CAN_MSR.INAK never set after INRQ (or SLAK stayed set)
  kCanLeaveInitTimeout,    // INAK never cleared: no 11 recessive bits seen (bus not connected)
  kCanBitTimingInexact,    // no prescaler/segment split gives the bit rate and sample point
  kCanTxMailboxesFull,     // no empty mailbox (TSR.TME0..2 all clear)
  kCanRxFifoEmpty,         // nothing pending in FIFO 0
  kCanBadFrame,            // DLC above 8 or an identifier above 11 bits
  kUsartTxTimeout,         // TXE/TC never set
  kIwdgTimeoutOutOfRange,  // the requested timeout is not reachable with PR/RLR
  kIwdgUpdateTimeout,      // PVU/RVU stayed set (LSI not running)
  kFlashUnlockFailed,      // FLASH_CR.LOCK still set after the key sequence
  kFlashBusyTimeout,       // FLASH_SR.BSY stayed set
  kFlashSectorRefused,     // only the parameter sectors 10 and 11 may be erased
  kFlashAddressRefused,    // outside sectors 10/11 or not word-aligned
  kFlashWriteProtected,    // FLASH_SR.WRPERR
  kFlashAlignmentError,    // FLASH_SR.PGAERR
  kFlashParallelismError,  // FLASH_SR.PGPERR
  kFlashSequenceError,     // FLASH_SR.PGSERR
  kFlashOperationError,    // FLASH_SR.OPERR
};

constexpr const char* to_string(DriverError e) {
  switch (e) {
    case DriverError::kOk: return "ok";
    case DriverError::kInvalidConfig: return "invalid config";
    case DriverError::kHseTimeout: return "HSE ready timeout";
    case DriverError::kPllTimeout: return "PLL lock timeout";
    case DriverError::kVoltageScaleTimeout: return "voltage scale ready timeout";
    case DriverError::kFlashLatencyNotSet: return "flash latency not set";
    case DriverError::kClockSwitchTimeout: return "system clock switch timeout";
    case DriverError::kDmaStreamBusy: return "DMA stream still enabled";
    case DriverError::kCanEnterInitTimeout: return "CAN enter init timeout";
    case DriverError::kCanLeaveInitTimeout: return "CAN leave init timeout";
    case DriverError::kCanBitTimingInexact: return "CAN bit timing inexact";
    case DriverError::kCanTxMailboxesFull: return "CAN TX mailboxes full";
    case DriverError::kCanRxFifoEmpty: return "CAN RX FIFO empty";
    case DriverError::kCanBadFrame: return "CAN bad frame";
    case DriverError::kUsartTxTimeout: return "USART TX timeout";
    case DriverError::kIwdgTimeoutOutOfRange: return "IWDG timeout out of range";
    case DriverError::kIwdgUpdateTimeout: return "IWDG update timeout";
    case DriverError::kFlashUnlockFailed: return "flash unlock failed";
    case DriverError::kFlashBusyTimeout: return "flash busy timeout";
    case DriverError::kFlashSectorRefused: return "flash sector refused";
    case DriverError::kFlashAddressRefused: return "flash address refused";
    case DriverError::kFlashWriteProtected: return "flash write protected";
    case DriverError::kFlashAlignmentError: return "flash alignment error";
    case DriverError::kFlashParallelismError: return "flash parallelism error";
    case DriverError::kFlashSequenceError: return "flash sequence error";
    case DriverError::kFlashOperationError: return "flash operation error";
  }
  return "unknown";
}

// Polls `done()` at most `max_polls` times. Returns whether it became true. The bound is a poll
// count, not a time: each driver names its bound and the time it stands for at its clock.
template <typename Done>
bool wait_until(Done done, std::uint32_t max_polls) {
  for (std::uint32_t i = 0; i < max_polls; ++i) {
    if (done()) return true;
  }
  return false;
}

}  // namespace comanip::drivers::stm32f4
