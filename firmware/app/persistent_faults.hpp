#pragma once
// The latched faults as a record that survives a watchdog (or any warm) reset: the application
// writes it whenever its latch changes, and reads it back when it is constructed. The board backs
// it with .noinit RAM (board/stm32f405/fault_latch.cpp, next to the CPU-fault record); the
// simulator with an ordinary object, and a "reset" is a new controller on the same record.
//
// Power-on RAM holds noise: a magic word and a seal over the fields tell a record this code wrote
// from it (noise passes with a chance of about 2^-64). The record is volatile so that every store
// reaches RAM before whatever reset follows.
#include <cstdint>

namespace comanip::app {

struct PersistentFaults {
  std::uint32_t magic;
  std::uint32_t latched;     // FaultBit word
  std::uint32_t first;       // the first fault that latched (one bit)
  std::uint32_t i2t_motors;  // bit j: motor j's I²t model tripped
  std::uint32_t board_code;  // the board's fault code reported with kFaultBoard, else 0
  std::uint32_t check;       // seal over the words above
};

struct FaultSnapshot {
  std::uint32_t latched = 0;
  std::uint32_t first = 0;
  std::uint32_t i2t_motors = 0;
  std::uint32_t board_code = 0;
};

// True, with the snapshot, if `r` holds a valid record with at least one fault latched.
bool load_faults(const volatile PersistentFaults& r, FaultSnapshot& out) noexcept;
// Writes the snapshot (an empty one erases the record).
void store_faults(volatile PersistentFaults& r, const FaultSnapshot& s) noexcept;

}  // namespace comanip::app
