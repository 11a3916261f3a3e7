#pragma once
// The parameter store's flash on the board: sectors 10 (A) and 11 (B) (linker/stm32f405xg_memory.ld,
// PARAM_A / PARAM_B) through drivers/stm32f4/flash_storage, for app::ParamStoreAB
// (firmware/app/param_store_format.hpp). Main loop only.
//
// An erase of a 128 KB sector stalls every fetch from flash for 1-2 s (up to 4 s): the control
// interrupt, the CAN interrupt and the main loop all wait, the motors held in the safe state by the
// timers' registers (a save is refused while armed: by the node, and again here). Around it the
// board (board_io.hpp, flash_stall_begin/end) lengthens the IWDG to 8 s nominal (5.4 s at the
// fastest LSI) and tells the control interrupt that the gap in its tick is this stall, not a missed
// period; afterwards the IWDG is back at 100 ms. A word program stalls 16 µs: nothing to do.
#include <cstdint>

#include "drivers/stm32f4/status.hpp"
#include "firmware/app/param_store_format.hpp"

namespace comanip::board {

class F405ParamFlash final : public app::ParamFlash {
 public:
  std::uint32_t sector_words() const noexcept override;
  bool read(int sector, std::uint32_t word, std::uint32_t* out, std::uint32_t n) noexcept override;
  bool erase(int sector) noexcept override;
  bool program(int sector, std::uint32_t word, const std::uint32_t* words, std::uint32_t n) noexcept override;

  // The driver's error of the last failed erase or program (kOk if none failed yet).
  drivers::stm32f4::DriverError last_error() const noexcept { return last_error_; }
  bool refused_armed() const noexcept { return refused_armed_; }

 private:
  drivers::stm32f4::DriverError last_error_ = drivers::stm32f4::DriverError::kOk;
  bool refused_armed_ = false;
};

}  // namespace comanip::board
